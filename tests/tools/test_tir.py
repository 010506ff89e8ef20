"""The .tir reader: the example file, units, scaling, and a one-line error for every malformed file."""

from pathlib import Path

import pytest

from tirefriction.fmi.interface import MAGIC_FORMULA
from tirefriction.models.magic_formula import COEFFICIENTS, shape_factors
from tirefriction.tools.tir import TirError, read_tir

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "data" / "205_60R15.tir"


def test_the_example_tire_is_the_magic_formula_fmus_default():
    tire = read_tir(EXAMPLE)
    defaults = MAGIC_FORMULA.default_parameters()
    assert tire.coefficients == {key: defaults[key] for key in COEFFICIENTS}
    assert (tire.unloaded_radius, tire.measurement_speed, tire.max_load) == (0.3135, 16.7, 10000.0)
    assert tire.relaxation_length is None and tire.warnings == (  # MF 5.2 without PTX1 and [STRUCTURAL]
        f"{EXAMPLE}: neither PTX1 nor LONGITUDINAL_STIFFNESS: the relaxation length is the FMU's default",
    )
    parameters = tire.fmu_parameters()
    assert {k: parameters[k] for k in ("r", "FZMIN", "FZMAX", "KPUMIN", "KPUMAX")} == {
        "r": 0.3135,
        "FZMIN": 100.0,
        "FZMAX": 10000.0,
        "KPUMIN": -1.5,
        "KPUMAX": 1.5,
    }
    assert tire.fittyp == 6 and tire.pressure == {}  # MF 5.2: the FMU's pressure terms stay 0
    # the FMU's defaults are the example's, but for the radius (the FMU's effective r, the file's unloaded one)
    assert all(parameters[k] == defaults[k] for k in parameters if k != "r")


def _edited(tmp_path, replacements: dict, name="tire.tir") -> Path:
    text = EXAMPLE.read_text()
    for old, new in replacements.items():
        assert old in text
        text = text.replace(old, new)
    path = tmp_path / name
    path.write_text(text)
    return path


def test_units_and_scaling_factors_are_applied(tmp_path):
    path = _edited(
        tmp_path,
        {
            "LENGTH                   = 'meter'": "LENGTH = 'mm'",
            "FORCE                    = 'newton'": "FORCE = 'kN'",
            "= 0.3135": "= 313.5",
            "= 16.7 ": "= 16700 ",
            "= 4000 ": "= 4 ",
            "= 10000 ": "= 10 ",
            "LMUX                     = 1": "LMUX = 0.5",
            "LKX                      = 1": "LKX = 2",
            "LFZO                     = 1": "LFZO = 1.25",
        },
    )
    tire, reference = read_tir(path), read_tir(EXAMPLE)
    assert tire.unloaded_radius == pytest.approx(0.3135, rel=1e-15)
    assert tire.measurement_speed == pytest.approx(16.7, rel=1e-15) and tire.max_load == 10000.0
    assert tire.coefficients["FNOMIN"] == 5000.0
    assert tire.coefficients["PDX1"] == 0.5 * 1.21 and tire.coefficients["PKX2"] == 2 * -0.163
    # the folded coefficients give the scaled formula: at the scaled nominal load (dfz = 0) the
    # peak is LMUX*PDX1 and the slip stiffness BCD = Kx/Fz is LKX*PKX1
    B, C, mux = shape_factors(5000.0, **tire.coefficients)
    assert mux == 0.5 * 1.21 and B * C * mux == pytest.approx(2 * 21.51, rel=1e-15)
    assert reference.coefficients["FNOMIN"] == 4000.0


PRESSURE = {
    "[LONGITUDINAL_COEFFICIENTS]": "[OPERATING_CONDITIONS]\nINFLPRES = 240000\nNOMPRES = 200000\n"
    "[LONGITUDINAL_COEFFICIENTS]\nPPX1 = -0.3\nPPX2 = 0.1\n"
    "PPX3 = -0.2\nPPX4 = 0.5\nPTX1 = 2.0"
}


def test_inflation_pressure_terms_of_mf61_are_fmu_parameters(tmp_path):
    tire = read_tir(_edited(tmp_path, dict(PRESSURE, **{"FITTYP                   = 6 ": "FITTYP = 61 "})))
    assert tire.coefficients == read_tir(EXAMPLE).coefficients  # not folded: the pressure is a parameter
    assert tire.pressure == {
        "PPX1": -0.3,
        "PPX2": 0.1,
        "PPX3": -0.2,
        "PPX4": 0.5,
        "INFLPRES": 240000.0,
        "NOMPRES": 200000.0,
        "PRESMIN": 1e4,
        "PRESMAX": 1e6,
    }
    assert any("PRESMIN is" in w or "no PRESMIN" in w for w in tire.warnings)
    assert tire.relaxation_length == pytest.approx(2.0 * 0.3135)
    p = dict(MAGIC_FORMULA.default_parameters(), **tire.fmu_parameters())
    dpi = 0.2
    B, C, mux = shape_factors(4000.0, **p)
    assert mux == pytest.approx(1.21 * (1 - 0.2 * dpi + 0.5 * dpi**2), rel=1e-15)
    assert B * C * mux == pytest.approx(21.51 * (1 - 0.3 * dpi + 0.1 * dpi**2), rel=1e-15)


def test_mf52_has_no_pressure_terms(tmp_path):
    tire = read_tir(_edited(tmp_path, PRESSURE))
    assert tire.pressure == {} and "FITTYP 6 (MF 5.2) has no inflation-pressure terms" in tire.warnings[0]


@pytest.mark.parametrize(
    "replacements, message",
    [
        ({"[UNITS]": "[UNITS"}, ":12: malformed section header '[UNITS'"),
        (
            {"PCX1                     = 1.685": "PCX1 = one"},
            ":64: PCX1 = 'one' is neither a number nor a quoted string",
        ),
        ({"PKX1                     = 21.51": "PKX1 21.51"}, ": expected KEY = value in [LONGITUDINAL_COEFFICIENTS]"),
        ({"PEX4                     = 0 ": ""}, ": no PEX4 in [LONGITUDINAL_COEFFICIENTS]"),
        ({"FNOMIN                   = 4000": "FNOMIN = -4000"}, ": FNOMIN = -4000.0 must be > 0"),
        ({"FORCE                    = 'newton'": "FORCE = 'pond'"}, ": unknown FORCE unit 'pond'"),
        ({"PHX2                     = 0.002": "PHX2 = 0.002\nPHX2 = 0.003"}, ": PHX2 given twice"),
        ({"[MDI_HEADER]": "FILE_TYPE = 'tir'\n[MDI_HEADER]"}, ":1: \"FILE_TYPE = 'tir'\" before the first [SECTION]"),
    ],
)
def test_a_malformed_file_is_one_line_naming_the_file_and_line(tmp_path, replacements, message):
    path = _edited(tmp_path, replacements)
    with pytest.raises(TirError) as error:
        read_tir(path)
    text = str(error.value)
    assert "\n" not in text and text.startswith(str(path)) and message in text


def test_a_missing_file():
    with pytest.raises(TirError, match="no_such.tir: cannot read"):
        read_tir("no_such.tir")


def test_the_fit_command_reports_a_malformed_file_in_one_line_with_exit_code_2(tmp_path, capsys):
    from tirefriction.cli import main

    path = _edited(tmp_path, {"PCX1                     = 1.685": "PCX1 = 1.685.0"})
    assert main(["fit", "--model", "LuGreLumped", "--tir", str(path)]) == 2
    error = capsys.readouterr().err
    assert error.count("\n") == 1 and f"{path}:" in error and "PCX1 = '1.685.0' is neither a number" in error


def test_comment_characters_inside_quotes_and_the_mf61_vertical_shift(tmp_path):
    path = _edited(
        tmp_path,
        {
            "TYRESIDE                 = 'LEFT'": "TYRESIDE = 'LEFT! $'  $ a comment",
            "FITTYP                   = 6 ": "FITTYP = 61 ",
            "LMUX                     = 1": "LMUX = 0.8",
            "PVX1                     = 0 ": "PVX1 = 0.01 ",
        },
    )
    tire = read_tir(path)
    assert tire.coefficients["PVX1"] == pytest.approx(0.01 * 10 * 0.8 / (1 + 9 * 0.8), rel=1e-15)
    assert tire.coefficients["PDX1"] == pytest.approx(0.8 * 1.21, rel=1e-15)  # the peak: LMUX itself


DATA = Path(__file__).resolve().parents[1] / "data" / "tir"


@pytest.mark.parametrize(
    "replacements, message",
    [
        (
            {"FITTYP                   = 6 ": "FITTYP = 99 "},
            ":21: FITTYP = 99.0 is not a Magic Formula version (5: MF 5.1",
        ),
        ({"FITTYP                   = 6 ": "FITTYP = 'six' "}, ":21: FITTYP = 'six' is not a Magic Formula version"),
        (
            {"FITTYP                   = 6 ": "$ no FITTYP "},
            ":20: no FITTYP in [MODEL] and PROPERTY_FILE_FORMAT = 'MF-TYRE' names no Magic Formula version",
        ),
    ],
)
def test_an_unknown_or_missing_version_is_refused(tmp_path, replacements, message):
    path = _edited(tmp_path, replacements)
    with pytest.raises(TirError) as error:
        read_tir(path)
    assert str(error.value).startswith(str(path)) and message in str(error.value)


def test_a_missing_fittyp_is_taken_from_the_property_file_format(tmp_path):
    path = _edited(tmp_path, {"FITTYP                   = 6 ": "$ no FITTYP ", "'MF-TYRE'": "'PAC2002'"})
    assert read_tir(path).fittyp == 6
    assert read_tir(DATA / "HMMWV_Pac02Tire.tir").fittyp == 6  # Chrono's PAC2002 files have no FITTYP


@pytest.mark.parametrize(
    "name, line, text",
    [
        ("obfuscated.tir", 29, "INFLPRES is empty: the nominal pressure NOMPRES = 97000 Pa is used"),
        ("obfuscated.tir", 116, "KPUMIN is empty: MFeval's default -1.5"),
        ("obfuscated.tir", 113, "FZMAX is empty: FZMAX = 4*FNOMIN = 11000 N"),
        (
            "obfuscated_v52.tir",
            31,
            "MASS = kg is neither a number nor a quoted string: dropped (the longitudinal force does not use it)",
        ),
        ("obfuscated_v52.tir", 141, "FITTYP 6 (MF 5.2) has no inflation-pressure terms: PPX1..PPX4 are not used"),
    ],
)
def test_the_files_read_by_mfeval_are_read_with_a_warning_where_a_value_is_dropped(name, line, text):
    """Refused before: an empty value (obfuscated.tir line 18), a [SHAPE] without a {...} header
    (Chrono's FEDA line 71), an unquoted word as a value (obfuscated_v52.tir line 31)."""
    assert f"{DATA / name}:{line}: {text}" in read_tir(DATA / name).warnings
    assert read_tir(DATA / "335_65R22_5_G275MSA_60psi.tir").slip_range == (-0.8, 0.0)


def test_an_unquoted_word_the_force_uses_is_refused(tmp_path):
    path = _edited(tmp_path, {"LONGVL                   = 16.7": "LONGVL = fast"})
    with pytest.raises(TirError, match=r":24: LONGVL = 'fast' is neither a number nor a quoted string"):
        read_tir(path)


def test_the_relaxation_length_rules():
    """MF 5.x: PTX1*LSGKP*R0*LFZO at FNOMIN*LFZO (MFeval's calculateRelax, MF 5.2 branch); MF 6.1
    without PTX1: Kx/Cx there, Kx = FNOMIN*PKX1*(1 + PPX1*dpi + PPX2*dpi^2), Cx =
    LONGITUDINAL_STIFFNESS*(1 + PCFX3*dpi) (the MF 6.1 branch); neither: the FMU's default, a warning."""
    hmmwv = read_tir(DATA / "HMMWV_Pac02Tire.tir")
    assert hmmwv.relaxation_length == pytest.approx(1.5 * 1.0 * 0.4699 * 0.580904846, rel=1e-15)
    mf61 = read_tir(DATA / "MagicFormula61_Parameters.tir")  # INFLPRES = NOMPRES: dpi = 0
    assert mf61.relaxation_length == pytest.approx(6752 * mf61.coefficients["PKX1"] / 391219.8116, rel=1e-15)
    feda = read_tir(DATA / "335_65R22_5_G275MSA_60psi.tir")  # PTX1 = 0, no [STRUCTURAL]
    assert feda.relaxation_length is None and any("neither PTX1 nor" in w for w in feda.warnings)
