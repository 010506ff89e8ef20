"""The shipped reference cases: written anew they equal the files (no drift), their expected outputs
agree with the independent references of tests/reference.py, the exact models' outputs do not
depend on the step size, and every case file read back is the case."""

import contextlib
import io
import json
import math

import numpy as np
import pytest
import reference

from tirefriction.cli import main
from tirefriction.fmi.interface import MODELS
from tirefriction.models.kinematics import at_rest
from tirefriction.tools.validation.bad_input import read_bad_inputs
from tirefriction.tools.validation.cases import (
    BAD_INPUT_FILE,
    SHIPPED,
    builtin_cases,
    held_inputs,
    read_case,
    read_cases,
)

CASES = {f"{case.model}/{case.name}": case for case in builtin_cases()}


@pytest.fixture(scope="module")
def written(tmp_path_factory) -> tuple:
    """(the folder `tirefriction reference-cases` wrote, what it printed): once for the module,
    which runs whole on one worker (tests/conftest.py: SHARED_FIXTURES)."""
    folder = tmp_path_factory.mktemp("cases")
    with contextlib.redirect_stdout(io.StringIO()) as printed:
        assert main(["reference-cases", "--out", str(folder)]) == 0
    return folder, printed.getvalue()


@pytest.mark.parametrize("key", CASES)
def test_the_shipped_files_are_what_the_package_writes(key, written):
    """No drift: the expected outputs within 1e-12 of each output's size, manifests and inputs equal."""
    case = CASES[key]
    new_files, shipped = written[0] / case.model, SHIPPED / case.model
    assert json.loads((new_files / f"{case.name}.json").read_text()) == json.loads(
        (shipped / f"{case.name}.json").read_text()
    )
    assert (new_files / f"{case.name}.in.csv").read_text() == (shipped / f"{case.name}.in.csv").read_text()
    assert (new_files / BAD_INPUT_FILE).read_text() == (shipped / BAD_INPUT_FILE).read_text()
    new, old = read_case(new_files / f"{case.name}.json"), read_case(shipped / f"{case.name}.json")
    for h in case.steps:
        a, b = np.array(new.expected[h]), np.array(old.expected[h])
        size = np.maximum(np.max(np.abs(b), axis=0), 1e-300)
        assert np.all(np.abs(a - b) <= 1e-12 * size), f"{key} at h = {h}: regenerate the cases"


def test_the_command_writes_every_case(written):
    folder, printed = written
    assert sorted(p.relative_to(folder).as_posix() for p in folder.glob("*/*.json")) == sorted(
        [f"{key}.json" for key in CASES] + [f"{model}/{BAD_INPUT_FILE}" for model in MODELS]
    )
    assert sorted(p.relative_to(folder) for p in folder.rglob("*")) == sorted(
        p.relative_to(SHIPPED) for p in SHIPPED.rglob("*")
    )
    assert f"{len(CASES)} cases, {len(MODELS)} bad-input files" in printed


@pytest.mark.parametrize("name", MODELS)
def test_the_bad_values_are_the_rows_of_the_interface_table(name):
    """Every input NaN, inf and past each bound it has, every parameter past one bound, step sizes
    that are not > 0 and finite, a step past the stop time, every fixed parameter changed after
    initialization to a value inside its bounds, as files."""
    model = MODELS[name]
    bad_inputs = read_bad_inputs(SHIPPED, model)
    values = bad_inputs.values
    assert bad_inputs.refused_step == ("fmi2Discard", "fmi2Error")
    first = builtin_cases()[[c.model for c in builtin_cases()].index(name)]
    assert bad_inputs.case == first.name
    for v in model.inputs:
        tried = [b.value for b in values if b.variable == v.name and b.when == "step"]
        assert any(math.isnan(x) for x in tried) and math.inf in tried
        assert all(v.bound_violation(x) for x in tried)
        assert len(tried) == 2 + (v.min is not None) + (v.max is not None)
    for p in model.parameters:
        (tried,) = [b.value for b in values if b.variable == p.name and b.when == "initialization"]
        assert p.bound_violation(tried), p.name
        changed = [b.value for b in values if b.variable == p.name and b.when == "after initialization"]
        assert len(changed) == (not p.tunable)
        assert all(p.bound_violation(x) is None and x != p.start for x in changed)
    steps = [b.value for b in values if b.when == "step size"]
    assert steps[:2] == [0.0, -first.steps[0]] and math.isnan(steps[2]) and steps[3] == math.inf
    assert [b.value for b in values if b.when == "stop time"] == [first.steps[0]]


@pytest.mark.parametrize("key", CASES)
def test_a_case_read_back_is_the_case(key):
    case = CASES[key]
    files = read_case(SHIPPED / case.model / f"{case.name}.json")
    assert files.case.rows() == case.rows() and files.case.stop_time == case.stop_time
    assert files.case.parameters == case.parameters and files.case.steps == case.steps
    assert files.parameters == dict(MODELS[case.model].default_parameters(), **case.parameters)
    assert [f.case.name for f in read_cases(SHIPPED, case.model)] == sorted(
        c.name for c in builtin_cases() if c.model == case.model
    )


def held_steps(case, h: float) -> list:
    """[(h, inputs), ...] of every step of the case at step h."""
    rows = case.rows()
    return [(h, held_inputs(rows, k * h, h)) for k in range(round(case.stop_time / h))]


def exact_bristle_run(run, steps: list, p: dict) -> list:
    """(z, F, F_mean) per step of an independent exact run, from rest, where a step at rest (the
    package's rule: |v|, |omega| <= 1e-5) releases the bristles: the run starts again after it."""
    rows, segment = [], []

    def flush():
        rows.extend(run(segment, p) if segment else [])
        segment.clear()

    for h, inputs in steps:
        if at_rest(inputs["v"], inputs["omega"]):
            flush()
            rows.append((0.0, 0.0, 0.0))
        else:
            segment.append((h, inputs["v"], inputs["omega"], max(inputs["Fn"], 0.0)))
    flush()
    return rows


@pytest.mark.parametrize(
    "key, run",
    [
        ("LuGreLumped/slip-steps", reference.lumped_run),
        ("LuGreLumped/own-regimes", reference.lumped_run),
        ("Dahl/slip-steps", reference.dahl_run_beta1),
    ],
)
def test_the_expected_bristle_outputs_are_the_exact_solution(key, run):
    """z, F and F_mean of the shipped files against the 40-digit exact solution of held steps."""
    case = CASES[key]
    files = read_case(SHIPPED / case.model / f"{case.name}.json")
    names = [v.name for v in MODELS[case.model].outputs]
    columns = [1 + names.index(n) for n in ("z", "F", "F_mean")]
    for h in case.steps:
        exact = np.array(exact_bristle_run(run, held_steps(case, h), files.parameters))
        expected = np.array(files.expected[h])[1:, columns]
        size = np.max(np.abs(exact), axis=0)
        assert np.all(np.abs(expected - exact) <= 1e-12 * size), (key, h)


def test_the_expected_patch_force_is_the_characteristics_solution():
    """The distributed patch's F and F_mean over the slip steps at 20 m/s (0 to 0.2 s: every step's
    material longer than L/N, nothing merged) against the characteristics solution."""
    case = CASES["LuGreDistributed/slip-steps"]
    files = read_case(SHIPPED / case.model / f"{case.name}.json")
    names = [v.name for v in MODELS[case.model].outputs]
    for h in (0.005, 0.01):
        steps = held_steps(case, h)[: round(0.2 / h)]
        patch = reference.ExactPatch([(h, s["v"], s["omega"]) for h, s in steps], files.parameters)
        expected = np.array(files.expected[h])[1 : len(steps) + 1]
        loads = np.array([s["Fn"] for _, s in steps])
        exact_F = loads * np.array([patch.force(k) for k in range(len(steps))])
        exact_mean = loads * np.array([patch.mean_force(k) for k in range(len(steps))])
        size = np.max(np.abs(exact_F))
        assert np.all(np.abs(expected[:, 1 + names.index("F")] - exact_F) <= 1e-9 * size)
        assert np.all(np.abs(expected[:, 1 + names.index("F_mean")] - exact_mean) <= 1e-9 * size)


def test_the_brake_ramp_is_its_closed_form():
    case = CASES["BrakeTorque/ramp"]
    files = read_case(SHIPPED / case.model / f"{case.name}.json")
    p = files.parameters
    for h in case.steps:
        table = np.array(files.expected[h])
        ramp = p["T_max"] * np.clip((table[:, 0] - p["t_start"]) / p["t_ramp"], 0.0, 1.0)
        assert np.allclose(table[:, 1], ramp, rtol=0.0, atol=1e-9 * p["T_max"])


@pytest.mark.parametrize("key", [k for k, c in CASES.items() if not c.model.endswith("Corner")])
def test_an_exact_model_gives_the_same_values_at_every_step(key):
    """Exact for held inputs: at the points the step sizes share, every output but the step means
    (the keys a step returns) is the same to rounding."""
    case = CASES[key]
    model = MODELS[case.model]
    files = read_case(SHIPPED / case.model / f"{case.name}.json")
    p = files.parameters
    rows = case.rows()
    _, means = model.step(model.initial_state(p), held_inputs(rows, 0.0, 0.01), 0.0, 0.01, p)
    names = [v.name for v in model.outputs]
    coarse = np.array(files.expected[max(case.steps)])
    for h in case.steps:
        fine = np.array(files.expected[h])[:: round(max(case.steps) / h)]
        for j, name in enumerate(names, start=1):
            if name not in means:
                size = max(np.max(np.abs(coarse[:, j])), 1e-300)
                assert np.max(np.abs(fine[:, j] - coarse[:, j])) <= 1e-12 * size, (key, h, name)
