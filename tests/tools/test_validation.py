"""`tirefriction validate`: every FMU of the project passes in both backends; deliberately wrong
FMUs fail with a message naming the check, the variable and the size of the error; bad commands
exit 2 before any run."""

import dataclasses
import json
import os
import re
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path
from xml.etree import ElementTree

import pytest

from tirefriction.build import fmu_sources
from tirefriction.cli import main
from tirefriction.fmi.interface import MODELS
from tirefriction.fmi.native import available_platforms, build_native_fmu
from tirefriction.tools.validation.cases import SHIPPED
from tirefriction.tools.validation.validate import CORNER_TOLERANCE_LIMIT, tolerance, validate_isolated


@pytest.mark.parametrize("name", MODELS)
def test_every_fmu_of_the_project_passes(fmu_paths, name):
    report = validate_isolated(fmu_paths[name])
    assert report.model == name
    assert report.passed, [check.problems for check in report.checks if not check.passed]
    names = {check.name for check in report.checks}
    assert {"model description", "model structure"} <= names
    assert any(name.startswith("bad input") for name in names)
    assert sum(re.fullmatch(r".* h=0\.00[15]|.* h=0\.01", n) is not None for n in names) >= 3


def failed_problems(report) -> list:
    return [problem for check in report.checks if not check.passed for problem in check.problems]


def rewritten(fmu: Path, folder: Path, edit) -> Path:
    """A copy of the FMU whose modelDescription.xml is edit(text)."""
    copy = folder / fmu.name
    with zipfile.ZipFile(fmu) as source, zipfile.ZipFile(copy, "w", zipfile.ZIP_DEFLATED) as target:
        for item in source.infolist():
            data = source.read(item.filename)
            if item.filename == "modelDescription.xml":
                data = edit(data.decode()).encode()
            target.writestr(item, data)
    return copy


def test_a_unit_declared_wrong_fails_naming_the_variable(fmu_paths, tmp_path):
    def km_per_hour(text):
        start = text.index('<ScalarVariable name="v"')
        end = text.index("</ScalarVariable>", start)
        assert 'unit="m/s"' in text[start:end]
        return text[:start] + text[start:end].replace('unit="m/s"', 'unit="km/h"') + text[end:]

    report = validate_isolated(rewritten(fmu_paths["LuGreLumped"], tmp_path, km_per_hour))
    assert not report.passed
    problems = failed_problems(report)
    assert any("v has unit 'km/h', the model's is 'm/s'" in p for p in problems), problems


def test_a_missing_output_dependency_fails_naming_it(fmu_paths, tmp_path):
    """F's initial value depends on Fn (F = Fn*mu at the start); an FMU that leaves Fn out of F's
    <InitialUnknowns> dependencies tells a host there is no loop where there is one."""
    description = MODELS["LuGreLumped"]
    index = {v.name: str(i + 1) for i, v in enumerate(description.variables)}

    def without_fn(text):
        initial = text[text.index("<InitialUnknowns>") :]
        unknown = re.search(rf'<Unknown index="{index["F"]}" dependencies="([^"]*)"', initial)
        kept = " ".join(d for d in unknown.group(1).split() if d != index["Fn"])
        fixed = initial.replace(unknown.group(0), f'<Unknown index="{index["F"]}" dependencies="{kept}"', 1)
        return text[: text.index("<InitialUnknowns>")] + fixed

    report = validate_isolated(rewritten(fmu_paths["LuGreLumped"], tmp_path, without_fn))
    problems = [p for check in report.checks if check.name == "model structure" for p in check.problems]
    assert any(p.startswith("F changes with Fn in initialization mode") for p in problems), problems


def native_lugre_lumped(folder: Path, old: str, new: str) -> Path:
    """The native LuGreLumped built from its model.c with every `old` replaced by `new`."""
    if "linux64" not in available_platforms():
        pytest.skip("no gcc for linux64 here")
    model_c = (fmu_sources() / "native" / "LuGreLumped" / "model.c").read_text()
    assert old in model_c
    (folder / "LuGreLumped").mkdir()
    (folder / "LuGreLumped" / "model.c").write_text(model_c.replace(old, new))
    return build_native_fmu(
        MODELS["LuGreLumped"], fmu_sources() / "native", folder / "fmu", ["linux64"], model_root=folder
    )


@pytest.fixture(scope="module")
def changed_coefficient(tmp_path_factory) -> Path:
    """sigma2's term 10 % larger in the force."""
    return native_lugre_lumped(tmp_path_factory.mktemp("changed"), "+ P(sigma2) * vr;", "+ 1.1 * P(sigma2) * vr;")


def test_an_fmu_that_crashes_fails_without_ending_the_validator(tmp_path, capsys):
    """A step that writes through a null pointer: the validating process ends with SIGSEGV, the
    validator reports it and goes on."""
    crashing = native_lugre_lumped(
        tmp_path,
        "double law_step(const double *values, double *state, double *work, double h, double *cost) {",
        "double law_step(const double *values, double *state, double *work, double h, double *cost) {\n"
        "    *(volatile int *)0 = 0;",
    )
    report = validate_isolated(crashing)
    assert not report.passed
    assert "the FMU ended the validating process (exit code -11" in report.checks[0].problems[0]
    assert main(["validate", str(crashing), "--quiet"]) == 1


def test_an_input_bound_the_fmu_does_not_enforce_fails(tmp_path):
    """A native LuGreLumped declared and built with v up to 1e9 m/s: its description's range is not
    the model's, and it takes the step at v = 2001 m/s that the model refuses."""
    if "linux64" not in available_platforms():
        pytest.skip("no gcc for linux64 here")
    model = MODELS["LuGreLumped"]
    wide = dataclasses.replace(model.inputs[0], max=1e9)
    assert wide.name == "v"
    fmu = build_native_fmu(
        dataclasses.replace(model, inputs=(wide, *model.inputs[1:])), fmu_sources() / "native", tmp_path, ["linux64"]
    )
    problems = failed_problems(validate_isolated(fmu))
    assert any("v has max = 1000000000.0, the model's is 1000" in p for p in problems), problems
    assert "bad input v = 2001.0 in a step: the step was taken (fmi2OK)" in problems, problems


def test_a_changed_coefficient_fails_naming_case_variable_and_error(changed_coefficient):
    report = validate_isolated(changed_coefficient)
    problems = failed_problems(report)
    assert problems
    for h in ("0.001", "0.005", "0.01"):  # at every step size, with the case, the output and the error
        line = next(p for p in problems if p.startswith(f"slip-steps at h = {h} s: "))
        assert re.search(r": (F|F_mean|mu) = .* at t = .* s, reference .*: error \d\.\d\de-0\d of its size", line), line
        assert "> rtol 1e-09" in line


EULER = '''"""LuGreLumped with an explicit Euler step of the bristles inside (a deliberately wrong FMU)."""
from tirefriction.fmi.friction_laws import LUGRE_LUMPED, friction_model
from tirefriction.models.lumped import lumped_lugre_friction, lumped_lugre_rate, lumped_lugre_steady_state


def euler_step(z, v, omega, h, **p):
    z_end = z + h * lumped_lugre_rate(z, v, omega, **p)
    return z_end, 0.5 * (lumped_lugre_friction(z, v, omega, **p)[1] + lumped_lugre_friction(z_end, v, omega, **p)[1])


MODELS = {
    "LuGreLumped": friction_model(
        name="LuGreLumped",
        description=LUGRE_LUMPED.description,
        parameters=LUGRE_LUMPED.parameters,
        step=euler_step,
        friction=lumped_lugre_friction,
        steady_state=lumped_lugre_steady_state,
        initial_force_dependencies=("v", "omega", "Fn", "sigma1", "v_d", "sigma2", "r"),
    )
}
'''
# in a fresh process: one that has loaded pythonfmu FMUs imports pythonfmu from their resources
BUILD = """import sys
from pathlib import Path

import euler_lugre
from tirefriction.build import build_python_fmus

print(*build_python_fmus(Path(sys.argv[1]), extra=(euler_lugre,), registry=False))
"""


@pytest.fixture(scope="module")
def explicit_euler(tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("euler")
    (folder / "euler_lugre.py").write_text(EULER)
    done = subprocess.run(
        [sys.executable, "-c", BUILD, str(folder / "fmus")],
        cwd=folder,
        capture_output=True,
        text=True,
        env=dict(os.environ, PYTHONPATH=str(folder)),
    )
    assert done.returncode == 0, done.stderr[-3000:]
    return Path(done.stdout.strip())


def test_an_explicit_euler_step_inside_fails_at_every_step_size(explicit_euler):
    report = validate_isolated(explicit_euler)
    problems = failed_problems(report)
    for case in ("slip-steps", "own-regimes"):
        for h in ("0.001", "0.005", "0.01"):
            line = next(p for p in problems if p.startswith(f"{case} at h = {h} s: "))
            error = float(re.search(r"error (\S+) of its size", line).group(1))
            assert error > 1e-3, line  # Euler at a*h of order 1: far off, not rounding


def test_the_junit_report_and_the_exit_codes(fmu_paths, changed_coefficient, tmp_path, capsys):
    junit = tmp_path / "results.xml"
    assert main(["validate", str(fmu_paths["Dahl"]), "--junit", str(junit), "--quiet"]) == 0
    suites = ElementTree.parse(junit).getroot()
    assert suites.tag == "testsuites" and suites.get("failures") == "0"
    assert int(suites.get("tests")) == len(suites.findall("testsuite/testcase")) > 10
    assert main(["validate", str(fmu_paths["Dahl"]), str(changed_coefficient), "--junit", str(junit), "--quiet"]) == 1
    suites = ElementTree.parse(junit).getroot()
    failures = suites.findall("testsuite/testcase/failure")
    assert failures and all("error" in f.get("message") or "rtol" in f.get("message") for f in failures[:3])
    assert "1 FMUs failed validation" in capsys.readouterr().err


def test_a_start_value_the_fmu_does_not_use_fails(fmu_paths, tmp_path):
    """The reference runs with the FMU's own parameter values, its start values: a description
    that declares sigma0 = 60 for a model that runs with 40 fails every case."""

    def sigma0_60(text):
        start = text.index('<ScalarVariable name="sigma0"')
        end = text.index("</ScalarVariable>", start)
        assert 'start="40.0"' in text[start:end]
        return text[:start] + text[start:end].replace('start="40.0"', 'start="60.0"') + text[end:]

    report = validate_isolated(rewritten(fmu_paths["LuGreLumped"], tmp_path, sigma0_60))
    failed = [check for check in report.checks if not check.passed]
    assert {check.name for check in failed} >= {"slip-steps h=0.001", "own-regimes h=0.01"}
    assert all("reference computed with the FMU's own parameter values" in c.notes for c in failed)


def test_a_reference_is_computed_where_the_parameters_are_not_the_case_files(fmu_paths, tmp_path):
    """Cases whose expected outputs were made with other parameter values: the validator computes
    the reference with the FMU's (and passes)."""
    cases = tmp_path / "cases"
    shutil.copytree(SHIPPED / "LuGreLumped", cases / "LuGreLumped")
    manifest = cases / "LuGreLumped" / "slip-steps.json"
    data = json.loads(manifest.read_text())
    data["parameters"]["sigma0"] = 1000.0
    for name in data["expected"].values():  # expected outputs that the FMU cannot match
        path = cases / "LuGreLumped" / name
        header, *rows = path.read_text().splitlines()
        wrong = [row.split(",")[0] + ",1e9" * header.count(",") for row in rows]
        path.write_text("\n".join([header, *wrong]) + "\n")
    manifest.write_text(json.dumps(data))
    report = validate_isolated(fmu_paths["LuGreLumped"], cases=cases)
    assert report.passed, failed_problems(report)
    slip_steps = [check for check in report.checks if check.name.startswith("slip-steps")]
    assert slip_steps and all("reference computed with the FMU's own parameter values" in c.notes for c in slip_steps)


def test_a_stricter_rtol_is_applied(fmu_paths):
    """--rtol replaces the cases' tolerance: the corner module's converged reference differs from
    its substeps at rtol = 1e-6 by more than 1e-9."""
    report = validate_isolated(fmu_paths["DahlCorner"], rtol=1e-9)
    assert any("> rtol 1e-09" in p for p in failed_problems(report))


def test_an_fmu_made_elsewhere_is_validated_by_the_model_it_names(fmu_paths, tmp_path, capsys):
    """Another model identifier (binaries renamed): unknown without --model, passes with it."""
    fmu = fmu_paths["LuGreLumped"]
    supplier = tmp_path / "SupplierTire.fmu"
    with zipfile.ZipFile(fmu) as source, zipfile.ZipFile(supplier, "w") as target:
        for item in source.infolist():
            data, name = source.read(item.filename), item.filename
            if name == "modelDescription.xml":
                data = data.replace(b'modelIdentifier="LuGreLumped"', b'modelIdentifier="SupplierTire"')
                data = data.replace(b'modelName="LuGreLumped"', b'modelName="SupplierTire"')
            elif name.startswith("binaries/") and Path(name).stem == "LuGreLumped":
                name = str(Path(name).with_stem("SupplierTire"))
            target.writestr(name, data)
    assert main(["validate", str(supplier), "--quiet"]) == 2
    assert "give the model it follows with --model" in capsys.readouterr().err
    assert main(["validate", str(supplier), "--model", "LuGreLumped", "--quiet"]) == 0


def broken_cases(folder: Path, file: str, edit) -> Path:
    """A copy of the shipped Dahl cases in folder/cases with file edited (edit(text) -> text)."""
    cases = folder / "cases"
    shutil.copytree(SHIPPED / "Dahl", cases / "Dahl")
    path = cases / "Dahl" / file
    path.write_text(edit(path.read_text()))
    return cases


def manifest_edit(**changes):
    def edit(text):
        return json.dumps(dict(json.loads(text), **changes))

    return edit


def line_edit(number: int, line: str):
    def edit(text):
        lines = text.splitlines()
        lines[number - 1] = line
        return "\n".join(lines) + "\n"

    return edit


BROKEN_CASES = {
    "not a number": ("slip-steps.in.csv", line_edit(3, "0.05,x,1,2"), "slip-steps.in.csv:3: not a row of numbers"),
    "rtol": ("slip-steps.json", manifest_edit(rtol="x"), "slip-steps.json:1: rtol = 'x' must be a finite number > 0"),
    "step 0": (
        "slip-steps.json",
        manifest_edit(steps=[0]),
        "slip-steps.json:1: a step = 0 must be a finite number > 0",
    ),
    "model": (
        "slip-steps.json",
        manifest_edit(model="Wheel"),
        "slip-steps.json:1: model 'Wheel' in the folder of Dahl",
    ),
    "parameter": (
        "slip-steps.json",
        manifest_edit(set_parameters={"sigma9": 1.0}),
        "slip-steps.json:1: set_parameters names sigma9, not parameters of Dahl",
    ),
    "a row missing": (
        "slip-steps.h0.01.csv",
        lambda text: text.rsplit("\n", 2)[0] + "\n",
        "45 rows, the communication points of h = 0.01 up to 0.45 are 46",
    ),
    "a time shifted": ("slip-steps.h0.01.csv", line_edit(5, "0.031,0,0,0,0,0,0"), "slip-steps.h0.01.csv:5: time 0.031"),
    "bad-input file": (
        "bad-input.json",
        lambda text: text.replace('"case": "slip-steps"', '"case": "nope"'),
        "no case 'nope'",
    ),
}


@pytest.mark.parametrize(
    "arguments, message",
    [
        (["missing.fmu"], "missing.fmu: no such file or folder"),
        (["EMPTY"], "no .fmu file in this folder"),
        (["NOTFMU"], "not an FMU"),
        (["DAHL", "--model", "Nope"], "--model 'Nope' is none of"),
        (["DAHL", "--cases", "EMPTY"], "no case manifest (*.json) for Dahl"),
        (["DAHL", "--rtol", "-1"], "--rtol"),
        (["DAHL", "--junit", "EMPTY"], "not a file in an existing folder"),
    ]
    + [(["WHEEL", "DAHL", "--cases", f"BROKEN:{key}"], BROKEN_CASES[key][2]) for key in BROKEN_CASES],
)
def test_bad_commands_exit_2_with_one_line_before_any_run(fmu_paths, tmp_path, capsys, arguments, message):
    """Every FMU identified and every case file checked before the first FMU runs (no report line)."""
    (tmp_path / "EMPTY").mkdir()
    (tmp_path / "NOTFMU.fmu").write_text("not a zip")
    substitutes = {"EMPTY": tmp_path / "EMPTY", "NOTFMU": tmp_path / "NOTFMU.fmu", "DAHL": fmu_paths["Dahl"]}
    substitutes["WHEEL"] = fmu_paths["Wheel"]
    for argument in arguments:
        if argument.startswith("BROKEN:"):
            file, edit, _ = BROKEN_CASES[argument.removeprefix("BROKEN:")]
            cases = broken_cases(tmp_path, file, edit)
            shutil.copytree(SHIPPED / "Wheel", cases / "Wheel")
            substitutes[argument] = cases
    assert exit_code(["validate"] + [str(substitutes.get(a, a)) for a in arguments] + ["--quiet"]) == 2
    captured = capsys.readouterr()
    assert message in captured.err and captured.err.count("\n") == 1, captured.err
    assert "PASS" not in captured.out and "FAIL" not in captured.out


def test_an_fmu_with_more_variables_is_validated_by_the_model_it_follows(fmu_paths):
    """OneWheel has Wheel's inputs, its output omega (the same equation) and its parameters, and
    more (v, Fn, m, g): validated as a Wheel with its own parameter values (J = 1 kg*m^2, v0 = 20
    m/s), it passes, the outputs Wheel lacks left alone."""
    report = validate_isolated(fmu_paths["OneWheel"], "Wheel")
    assert report.model == "Wheel" and report.passed, failed_problems(report)
    assert any("reference computed with the FMU's own parameter values" in c.notes for c in report.checks)


def test_a_corner_module_is_held_to_its_own_rtol_up_to_a_limit():
    corner = MODELS["DahlCorner"]
    assert tolerance(corner, 1e-6, {"rtol": 1e-6}, None) == pytest.approx(1e-3)
    assert tolerance(corner, 1e-6, {"rtol": 1e-1}, None) == CORNER_TOLERANCE_LIMIT == 1e-2
    assert tolerance(MODELS["Dahl"], 1e-9, {}, None) == 1e-9
    assert tolerance(corner, 1e-6, {"rtol": 1e-1}, 1e-7) == 1e-7


def exit_code(argv: list) -> int:
    """main's return value, or the code of argparse's exit."""
    try:
        return main(argv)
    except SystemExit as done:
        return done.code
