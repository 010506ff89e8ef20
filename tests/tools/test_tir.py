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
        f"{EXAMPLE}: neither PTX1 nor LONGITUDINAL_STIFFNESS: the relaxation length is the FMU's default",)
    parameters = tire.fmu_parameters()
    assert {k: parameters[k] for k in ("r", "FZMIN", "FZMAX", "KPUMIN", "KPUMAX")} == {
        "r": 0.3135, "FZMIN": 100.0, "FZMAX": 10000.0, "KPUMIN": -1.5, "KPUMAX": 1.5}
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
    path = _edited(tmp_path, {"LENGTH                   = 'meter'": "LENGTH = 'mm'",
                              "FORCE                    = 'newton'": "FORCE = 'kN'",
                              "= 0.3135": "= 313.5", "= 16.7 ": "= 16700 ", "= 4000 ": "= 4 ", "= 10000 ": "= 10 ",
                              "LMUX                     = 1": "LMUX = 0.5", "LKX                      = 1": "LKX = 2",
                              "LFZO                     = 1": "LFZO = 1.25"})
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


PRESSURE = {"[LONGITUDINAL_COEFFICIENTS]": "[OPERATING_CONDITIONS]\nINFLPRES = 240000\nNOMPRES = 200000\n"
                                          "[LONGITUDINAL_COEFFICIENTS]\nPPX1 = -0.3\nPPX2 = 0.1\n"
                                          "PPX3 = -0.2\nPPX4 = 0.5\nPTX1 = 2.0"}


def test_inflation_pressure_terms_of_mf61_are_fmu_parameters(tmp_path):
    tire = read_tir(_edited(tmp_path, dict(PRESSURE, **{"FITTYP                   = 6 ": "FITTYP = 61 "})))
    assert tire.coefficients == read_tir(EXAMPLE).coefficients  # not folded: the pressure is a parameter
    assert tire.pressure == {"PPX1": -0.3, "PPX2": 0.1, "PPX3": -0.2, "PPX4": 0.5, "INFLPRES": 240000.0,
                             "NOMPRES": 200000.0, "PRESMIN": 1e4, "PRESMAX": 1e6}
    assert any("PRESMIN is" in w or "no PRESMIN" in w for w in tire.warnings)
    assert tire.relaxation_length == pytest.approx(2.0 * 0.3135)
    p = dict(MAGIC_FORMULA.default_parameters(), **tire.fmu_parameters())
    dpi = 0.2
    B, C, mux = shape_factors(4000.0, **p)
    assert mux == pytest.approx(1.21 * (1 - 0.2 * dpi + 0.5 * dpi ** 2), rel=1e-15)
    assert B * C * mux == pytest.approx(21.51 * (1 - 0.3 * dpi + 0.1 * dpi ** 2), rel=1e-15)


def test_mf52_has_no_pressure_terms(tmp_path):
    tire = read_tir(_edited(tmp_path, PRESSURE))
    assert tire.pressure == {} and "FITTYP 6 (MF 5.2) has no inflation-pressure terms" in tire.warnings[0]


@pytest.mark.parametrize("replacements, message", [
    ({"[UNITS]": "[UNITS"}, ":12: malformed section header '[UNITS'"),
    ({"PCX1                     = 1.685": "PCX1 = one"}, ":64: PCX1 = 'one' is neither a number nor a quoted string"),
    ({"PKX1                     = 21.51": "PKX1 21.51"}, ": expected KEY = value in [LONGITUDINAL_COEFFICIENTS]"),
    ({"PEX4                     = 0 ": ""}, ": no PEX4 in [LONGITUDINAL_COEFFICIENTS]"),
    ({"FNOMIN                   = 4000": "FNOMIN = -4000"}, ": FNOMIN = -4000.0 must be > 0"),
    ({"FORCE                    = 'newton'": "FORCE = 'pond'"}, ": unknown FORCE unit 'pond'"),
    ({"PHX2                     = 0.002": "PHX2 = 0.002\nPHX2 = 0.003"}, ": PHX2 given twice"),
    ({"[MDI_HEADER]": "FILE_TYPE = 'tir'\n[MDI_HEADER]"}, ":1: \"FILE_TYPE = 'tir'\" before the first [SECTION]"),
])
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
    path = _edited(tmp_path, {"TYRESIDE                 = 'LEFT'": "TYRESIDE = 'LEFT! $'  $ a comment",
                              "FITTYP                   = 6 ": "FITTYP = 61 ",
                              "LMUX                     = 1": "LMUX = 0.8",
                              "PVX1                     = 0 ": "PVX1 = 0.01 "})
    tire = read_tir(path)
    assert tire.coefficients["PVX1"] == pytest.approx(0.01 * 10 * 0.8 / (1 + 9 * 0.8), rel=1e-15)
    assert tire.coefficients["PDX1"] == pytest.approx(0.8 * 1.21, rel=1e-15)  # the peak: LMUX itself
