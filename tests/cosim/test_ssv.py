"""Parameter sets: SSV files (schema-valid, exact round trip), bindings in SSP files, --parameters and --set."""

import numpy as np
import pytest
from fmpy.ssp.ssd import validate_tree
from lxml import etree

from tirefriction.build import BOUND_ROAD, NAMED_SET_MODELS, build_named_sets
from tirefriction.cli import main
from tirefriction.cosim.ssv import ParameterSetError, read_ssv, write_ssv
from tirefriction.cosim.system import CosimulationError, System
from tirefriction.fmi.interface import FRICTION_MODELS, LUGRE_DISTRIBUTED
from tirefriction.scenarios import STIFF_TIRE

VARIABLES = {v.name: v for v in LUGRE_DISTRIBUTED.parameters}


def test_a_parameter_set_is_schema_valid_and_round_trips_exactly(tmp_path):
    rng = np.random.default_rng(1)
    values = dict(LUGRE_DISTRIBUTED.default_parameters(), sigma0=float(rng.uniform(1, 1e3)), mu_c=1 / 3, N=250)
    path = write_ssv(tmp_path / "set.ssv", "a set", values, VARIABLES, description="test")
    validate_tree(etree.parse(str(path)).getroot(), "SystemStructureParameterValues.xsd")
    back = read_ssv(path)
    assert back == values and type(back["N"]) is int  # repr of a double reads back exactly


@pytest.mark.parametrize(
    "text, message",
    [
        ("<a/>", "set.ssv:1: <a> is not an ssv:ParameterSet"),
        (
            "<ssv:ParameterSet xmlns:ssv='http://ssp-standard.org/SSP1/SystemStructureParameterValues' version='1.0'"
            " name='x'>\n<ssv:Parameters>\n<ssv:Parameter name='mu_c'><ssv:Real value='fast'/></ssv:Parameter>"
            "</ssv:Parameters></ssv:ParameterSet>",
            "set.ssv:3: mu_c = 'fast' is not a Real",
        ),
        ("<ssv:ParameterSet", "set.ssv:1: not XML"),
    ],
)
def test_a_malformed_parameter_set_names_the_file_and_line(tmp_path, text, message):
    path = tmp_path / "set.ssv"
    path.write_text(text)
    with pytest.raises(ParameterSetError, match=message):
        read_ssv(path)


@pytest.fixture
def bound_ssp(dist, backend):
    suffix = "-native" if backend == "native" else ""
    return dist / "ssp" / "roads" / f"OneWheelBraking-{'-'.join(BOUND_ROAD)}{suffix}.ssp"


def test_the_system_applies_the_ssps_bindings_and_set_wins(bound_ssp, tmp_path):
    system = System.from_ssp(bound_ssp)
    try:
        sigma0 = system.components["tire"].get(["sigma0"])[0]
    finally:
        system.free()
    assert sigma0 != LUGRE_DISTRIBUTED.default_parameters()["sigma0"]
    system = System.from_ssp(bound_ssp, {"tire.sigma0": 99.0})
    try:
        assert system.components["tire"].get(["sigma0"]) == [99.0]
    finally:
        system.free()


def test_cosim_parameters_applies_a_set_to_a_component(bound_ssp, dist, tmp_path, capsys):
    plain = bound_ssp.parents[1] / bound_ssp.name.replace("-" + BOUND_ROAD[1], "")
    path = write_ssv(tmp_path / "stiff.ssv", "stiff", {"sigma0": 181.54, "mu_s": 1.55}, VARIABLES)
    runs = {}
    for name, extra in (
        ("set", ["--parameters", f"tire={path}"]),
        ("auto", ["--parameters", str(path)]),
        ("both", ["--parameters", str(path), "--set", "tire.sigma0=50"]),
    ):
        out = tmp_path / f"{name}.csv"
        assert main(["cosim", str(plain), "--step", "0.01", "--stop", "0.3", "--quiet", "--out", str(out), *extra]) == 0
        runs[name] = np.genfromtxt(out, delimiter=",", names=True)
    assert np.array_equal(runs["set"]["tireF"], runs["auto"]["tireF"])
    assert not np.array_equal(runs["set"]["tireF"], runs["both"]["tireF"])
    bad = tmp_path / "bad.ssv"
    bad.write_text("<a/>")
    assert (
        main(
            [
                "cosim",
                str(plain),
                "--step",
                "0.01",
                "--stop",
                "0.3",
                "--out",
                str(tmp_path / "x.csv"),
                "--parameters",
                str(bad),
            ]
        )
        == 2
    )
    assert "bad.ssv:1: <a> is not an ssv:ParameterSet" in capsys.readouterr().err
    with pytest.raises(CosimulationError):
        System.from_ssp(plain, {"tire.nothing": 1.0})


def _rewritten(ssp, out, edit, drop=()):
    """A copy of an SSP with its SystemStructure.ssd edited (edit(text) -> text) and members dropped."""
    import zipfile

    with zipfile.ZipFile(ssp) as source, zipfile.ZipFile(out, "w") as target:
        for item in source.infolist():
            if item.filename in drop:
                continue
            data = source.read(item.filename)
            if item.filename == "SystemStructure.ssd":
                data = edit(data.decode()).encode()
            target.writestr(item, data)
    return out


def _with_system_binding(ssp, out, name: str, value: float, prefix: str = ""):
    """A copy of an SSP whose system binds name = value inline (prefix: the binding's prefix)."""
    binding = (
        f"<ssd:ParameterBindings><ssd:ParameterBinding{f' prefix={prefix!r}' if prefix else ''}>"
        "<ssd:ParameterValues><ssv:ParameterSet xmlns:ssv='http://ssp-standard.org/SSP1/"
        f"SystemStructureParameterValues' version='1.0' name='system'><ssv:Parameters><ssv:Parameter "
        f"name='{name}'><ssv:Real value='{value!r}'/></ssv:Parameter></ssv:Parameters></ssv:ParameterSet>"
        "</ssd:ParameterValues></ssd:ParameterBinding></ssd:ParameterBindings><ssd:Elements>"
    )
    return _rewritten(ssp, out, lambda s: s.replace("<ssd:Elements>", binding, 1))


def test_bindings_beside_the_ssp_inline_and_at_the_system_level(bound_ssp, tmp_path):
    import zipfile

    with zipfile.ZipFile(bound_ssp) as archive:
        member = next(n for n in archive.namelist() if n.endswith(".ssv"))
        (tmp_path / "beside.ssv").write_bytes(archive.read(member))
        expected = read_ssv(tmp_path / "beside.ssv")
    beside = _rewritten(bound_ssp, tmp_path / "beside.ssp", lambda s: s.replace(member, "beside.ssv"), drop=(member,))
    inline = _with_system_binding(bound_ssp, tmp_path / "inline.ssp", "tire.mu_c", 0.0625)
    system = System.from_ssp(inline)
    try:  # the system's binding applies to tire.mu_c, the component's .ssv to the rest
        assert system.components["tire"].get(["mu_c", "sigma0"]) == [0.0625, expected["sigma0"]]
    finally:
        system.free()
    system = System.from_ssp(beside)
    try:
        assert system.components["tire"].get(["sigma0", "mu_s"]) == [expected["sigma0"], expected["mu_s"]]
    finally:
        system.free()
    missing = _rewritten(bound_ssp, tmp_path / "missing.ssp", lambda s: s, drop=(member,))
    with pytest.raises(CosimulationError, match=r"missing.ssp: SystemStructure.ssd:\d+: parameter binding source"):
        System.from_ssp(missing)


def test_values_in_other_units_are_converted_to_the_fmus_si_units(tmp_path):
    path = tmp_path / "mm.ssv"
    path.write_text(
        "<ssv:ParameterSet xmlns:ssv='http://ssp-standard.org/SSP1/SystemStructureParameterValues' "
        "xmlns:ssc='http://ssp-standard.org/SSP1/SystemStructureCommon' version='1.0' name='x'>"
        "<ssv:Parameters><ssv:Parameter name='L'><ssv:Real value='250' unit='mm'/></ssv:Parameter>"
        "<ssv:Parameter name='r'><ssv:Real value='0.3' unit='m'/></ssv:Parameter></ssv:Parameters>"
        "<ssv:Units><ssc:Unit name='mm'><ssc:BaseUnit m='1' factor='0.001'/></ssc:Unit></ssv:Units>"
        "</ssv:ParameterSet>"
    )
    assert read_ssv(path) == {"L": 0.25, "r": 0.3}
    path.write_text(path.read_text().replace("unit='m'", "unit='furlong'"))
    with pytest.raises(ParameterSetError, match="unit 'furlong' is defined neither"):
        read_ssv(path)


def test_a_system_binding_prefix_is_prepended_to_the_names(bound_ssp, tmp_path):
    """SSP 1.0: prefix="tire." over a set of bare names binds them to the tire."""
    prefixed = _with_system_binding(bound_ssp, tmp_path / "prefixed.ssp", "mu_s", 1.1, prefix="tire.")
    system = System.from_ssp(prefixed)
    try:
        assert system.components["tire"].get(["mu_s"]) == [1.1]
    finally:
        system.free()


def test_a_set_for_another_model_or_component_is_named_as_such(bound_ssp, tmp_path, capsys):
    from tirefriction.fmi.interface import DAHL

    plain = bound_ssp.parents[1] / bound_ssp.name.replace("-" + BOUND_ROAD[1], "")
    dahl = write_ssv(tmp_path / "dahl.ssv", "dahl", DAHL.default_parameters(), {v.name: v for v in DAHL.parameters})
    run = ["cosim", str(plain), "--step", "0.01", "--stop", "0.1", "--out", str(tmp_path / "x.csv"), "--parameters"]
    for where, message in (
        (str(dahl), "no component of"),
        (f"tire={dahl}", "beta is not a parameter of tire"),
        (f"tyre={dahl}", "no component 'tyre' in"),
    ):
        assert main(run + [where]) == 2
        error = capsys.readouterr().err
        assert error.count("\n") == 1 and message in error and "tire (LuGreDistributed)" in error


def test_the_named_sets_are_written_in_full(tmp_path):
    """dist/sets/stiff-<Model>.ssv: the sigma0 = 181.54 set over the model's defaults, every parameter but r."""
    paths = {path.stem: path for path in build_named_sets(tmp_path)}
    for name in NAMED_SET_MODELS:
        model = FRICTION_MODELS[name]
        expected = {k: v for k, v in dict(model.default_parameters(), **STIFF_TIRE).items() if k != "r"}
        assert read_ssv(paths[f"stiff-{name}"]) == expected
