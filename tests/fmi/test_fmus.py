"""The three pythonfmu FMUs through fmpy: exact held-input responses, FMI behaviour, bad input."""

import math
import xml.etree.ElementTree as ET
import zipfile

import numpy as np
import pytest
import reference
from fmpy import simulate_fmu
from fmpy.fmi1 import FMICallException
from fmpy.validation import validate_fmu
from fmu_runner import FMUInstance

from tirefriction.fmi.interface import FRICTION_MODELS, MODELS
from tirefriction.models.kinematics import speeds_from_slip
from tirefriction.scenarios import STIFF_TIRE

NAMES = list(FRICTION_MODELS)
BRISTLES = ["Dahl", "LuGreLumped", "LuGreDistributed"]  # the tests of bristle physics
STIFF = STIFF_TIRE
# The status of a call with an illegal argument: fmi2Error, which pythonfmu cannot return
ILLEGAL_ARGUMENT = {"python": "DISCARD", "native": "ERROR"}


def held_inputs(seed, steps, n=30):
    """Held inputs (h, v, omega, Fn) with braking, driving, sign reversals; h drawn from steps."""
    rng = np.random.default_rng(seed)
    rows = []
    for _ in range(n):
        v = rng.uniform(-5.0, 40.0)
        rows.append((float(rng.choice(steps)), v, (v + rng.uniform(-30.0, 30.0)) / 0.3, rng.uniform(100.0, 6000.0)))
    return rows


def run(instance, inputs):
    return [instance.step(h, v=v, omega=omega, Fn=Fn) for h, v, omega, Fn in inputs]


@pytest.mark.parametrize("name", NAMES)
def test_validation_and_interface(fmu_paths, name):
    assert validate_fmu(str(fmu_paths[name])) == []
    with zipfile.ZipFile(fmu_paths[name]) as archive:
        root = ET.fromstring(archive.read("modelDescription.xml"))
    cosimulation = root.find("CoSimulation").attrib
    assert cosimulation["canGetAndSetFMUstate"] == "true"
    assert cosimulation["canSerializeFMUstate"] == "true"
    declared = {v.name: v for v in MODELS[name].variables}
    for scalar in root.iter("ScalarVariable"):
        spec = declared.pop(scalar.get("name"))
        typed = scalar[0]
        assert scalar.get("description")
        assert typed.get("unit") == (None if spec.unit == "1" else spec.unit)
        if spec.causality == "parameter":
            assert typed.get("min") is not None and typed.get("max") is not None
    assert not declared  # every declared variable is in the model description


@pytest.mark.parametrize("parameters", [{}, STIFF], ids=["default", "stiff"])
def test_lumped_exact_zoh(fmu_paths, parameters):
    p = dict(MODELS["LuGreLumped"].default_parameters(), **parameters, kappa=2.0)
    inputs = held_inputs(11, [1e-6, 1e-3, 1e-2, 0.1, 1.0])
    fmu = FMUInstance(fmu_paths["LuGreLumped"], parameters=dict(parameters, kappa=2.0))
    for got, (z, F, F_mean) in zip(run(fmu, inputs), reference.lumped_run(inputs, p)):
        # exact step: rounding only (see test_lumped); absolute floor 1e-13 of the force scale
        assert got["z"] == pytest.approx(z, rel=1e-9, abs=1e-15)
        assert got["F"] == pytest.approx(F, rel=1e-9, abs=1e-9)
        assert got["F_mean"] == pytest.approx(F_mean, rel=1e-9, abs=1e-9)
    for got, (_h, _v, _omega, Fn) in zip(run(fmu, inputs[:3]), inputs[:3]):
        assert got["mu"] == pytest.approx(got["F"] / Fn, rel=1e-15)
    fmu.free()


def test_dahl_exact_zoh(fmu_paths):
    p = MODELS["Dahl"].default_parameters()
    inputs = held_inputs(12, [1e-6, 1e-3, 1e-2, 0.1, 1.0])
    fmu = FMUInstance(fmu_paths["Dahl"])
    for got, (z, F, F_mean) in zip(run(fmu, inputs), reference.dahl_run_beta1(inputs, p)):
        assert got["z"] == pytest.approx(z, rel=1e-9, abs=1e-15)
        assert got["F"] == pytest.approx(F, rel=1e-9, abs=1e-9)
        assert got["F_mean"] == pytest.approx(F_mean, rel=1e-9, abs=1e-9)
    fmu.free()


def test_dahl_normalized_response_saturates(fmu_paths):
    fmu = FMUInstance(fmu_paths["Dahl"], parameters={"beta": 2.0})
    out = [fmu.step(0.01, v=10.0, omega=11.0 / 0.3, Fn=1000.0) for _ in range(300)]
    F = np.array([o["F"] for o in out])
    assert np.all(np.diff(F) > 0)  # monotone rise towards the Coulomb force
    assert F[-1] == pytest.approx(0.5 * 1000.0, rel=1e-2)
    fmu.free()


@pytest.mark.parametrize("braking", [True, False])
def test_distributed_steady_state_curve(fmu_paths, braking):
    p = MODELS["LuGreDistributed"].default_parameters()
    fmu = FMUInstance(fmu_paths["LuGreDistributed"])
    for speed in (1.0, 20.0, 40.0):
        for slip in (-0.9, -0.3, -0.05, 0.01, 0.1, 0.5, 0.9):
            v, omega = speeds_from_slip(slip, speed, p["r"], braking)
            out = fmu.step(100.0, v=v, omega=omega, Fn=3000.0)
            # target 0.1 %; the scheme's steady state is exact to rounding
            assert out["F"] == pytest.approx(3000.0 * reference.distributed_steady_state(v, omega, p), rel=1e-9)
    fmu.free()


def test_distributed_step_response_is_exact_at_any_N(fmu_paths):
    # held inputs from rest, through the FMU: F equals the solution of the PDE by characteristics
    # at every step, before and after the loading front leaves the patch (t = L/(r*omega) = 12.5 ms)
    p = MODELS["LuGreDistributed"].default_parameters()
    exact = np.array([reference.distributed_from_rest(k * 1e-3, 20.0, 60.0, p) for k in range(1, 31)])
    for N in (1, 10, 100):
        fmu = FMUInstance(fmu_paths["LuGreDistributed"], parameters={"N": N}, instance_name=f"N{N}")
        F = np.array([fmu.step(1e-3, v=20.0, omega=60.0, Fn=1.0)["F"] for _ in exact])
        np.testing.assert_allclose(F, exact, rtol=1e-11, atol=1e-14)  # the reference's quadrature: 1e-12
        fmu.free()


@pytest.mark.parametrize("name", BRISTLES)
def test_large_steps_stiff_parameters_finite_and_bounded(fmu_paths, name):
    parameters = MODELS[name].own_parameters(STIFF)
    z_max = (0.8 if name == "Dahl" else 1.55) / 181.54  # mu_c/sigma0, mu_s/(theta*sigma0)
    fmu = FMUInstance(fmu_paths[name], parameters=parameters)
    for h, v, omega, Fn in held_inputs(5, [1e-6, 1.0, 10.0]):
        out = fmu.step(h, v=v, omega=omega, Fn=Fn)
        assert all(math.isfinite(x) for x in out.values())
        assert abs(out["z"]) <= z_max * (1 + 1e-12)
    fmu.free()


@pytest.mark.parametrize("name", BRISTLES)
@pytest.mark.parametrize("omega", [1e-2, 1e-6, 1e-300, -1e-3])
def test_nearly_locked_wheel(fmu_paths, name, omega):
    p = MODELS[name].default_parameters()
    fmu = FMUInstance(fmu_paths[name])
    for h in (1e-3, 1.0):
        out = fmu.step(h, v=20.0, omega=omega, Fn=3000.0)
        assert all(math.isfinite(x) for x in out.values())
    vr = p["r"] * omega - 20.0
    if name == "Dahl":
        steady = -p["mu_c"]
    elif name == "LuGreLumped":  # kappa = 0: F/Fn -> -g(vr) + sigma2*vr
        steady = -reference.stribeck(vr, p) + p["sigma2"] * vr
    else:
        steady = reference.distributed_steady_state(20.0, omega, p)
    assert out["F"] == pytest.approx(3000.0 * steady, rel=1e-6)
    fmu.free()


@pytest.mark.parametrize("name", NAMES)
def test_standstill_and_sign_reversal(fmu_paths, name):
    fmu = FMUInstance(fmu_paths[name])
    loaded = fmu.step(0.05, v=10.0, omega=40.0, Fn=3000.0)
    assert loaded["z"] != 0.0 and loaded["F"] != 0.0
    still = fmu.step(0.5, v=0.0, omega=0.0, Fn=3000.0)
    # at rest (the car stopped on a locked wheel) the contact sticks: the deflection is released, F = 0
    assert still["z"] == still["F"] == still["F_mean"] == still["mu"] == 0.0
    assert still["slip"] == 0.0 and still["vr"] == 0.0
    reversed_ = fmu.step(0.5, v=10.0, omega=20.0, Fn=3000.0)
    assert reversed_["F"] < 0.0 < loaded["F"]
    fmu.free()


@pytest.mark.parametrize("name", NAMES)
@pytest.mark.parametrize("variable", ["v", "omega", "Fn"])
@pytest.mark.parametrize("value", [float("nan"), float("inf"), -float("inf")])
def test_non_finite_input_refused_state_unchanged(fmu_paths, name, variable, value):
    fmu = FMUInstance(fmu_paths[name], instance_name="bad")
    good = {"v": 20.0, "omega": 60.0, "Fn": 3000.0}
    fmu.step(0.01, **good)
    before, saved = fmu.outputs(), fmu.slave.getFMUstate()
    assert fmu.step_status(0.01, **dict(good, **{variable: value})) == "DISCARD"
    assert fmu.outputs() == before
    assert any(status == "DISCARD" and f"input {variable} =" in message for status, _, message in fmu.log)
    fmu.slave.setFMUstate(saved)  # after fmi2Discard FMI 2.0 allows a restore (or a reset), not a step
    fmu.slave.freeFMUstate(saved)
    after = fmu.step(0.01, **good)

    clean = FMUInstance(fmu_paths[name], instance_name="clean")
    clean.step(0.01, **good)
    assert after == clean.step(0.01, **good)
    fmu.free()
    clean.free()


@pytest.mark.parametrize("name", NAMES)
def test_negative_normal_load(fmu_paths, name):
    fmu = FMUInstance(fmu_paths[name])
    out = fmu.step(0.01, v=20.0, omega=60.0, Fn=-100.0)
    assert out["F"] == 0.0 and out["F_mean"] == 0.0 and out["mu"] == 0.0
    assert any(status == "WARNING" and "Fn" in message for status, _, message in fmu.log)
    assert fmu.step(0.01, v=20.0, omega=60.0, Fn=3000.0)["F"] != 0.0
    fmu.free()


# the values below the smallest physical ones include those that broke the arithmetic while
# they were allowed (a fuzzer found F = -inf at sigma0 = 1e-310, NaN at mu_c = 1e-305, L or
# theta = 5e-324)
INVALID = [
    ("sigma0", 0.0, ">= 0.001"),
    ("sigma0", -40.0, ">= 0.001"),
    ("sigma0", 1e-310, ">= 0.001"),
    ("mu_c", 0.0, ">= 0.001"),
    ("mu_c", 1e-305, ">= 0.001"),
    ("mu_s", 0.4, ">= mu_c"),
    ("v_s", 0.0, ">= 0.001"),
    ("alpha", 0.0, ">= 0.01"),
    ("L", 5e-324, ">= 0.001"),
    ("N", 0, ">= 1"),
    ("theta", 5e-324, ">= 0.001"),
    ("r", 0.0, ">= 0.01"),
    ("beta", 0.0, ">= 0.01"),
    ("sigma1", -1.0, ">= 0"),
    ("sigma0", float("nan"), "finite"),
]


@pytest.mark.parametrize("parameter, value, bound", INVALID)
def test_invalid_parameter_fails_initialization(fmu_paths, parameter, value, bound):
    for name in NAMES:
        if parameter not in {p.name for p in MODELS[name].parameters}:
            continue
        fmu = FMUInstance(fmu_paths[name], initialize=False)
        with pytest.raises(FMICallException):
            fmu.initialize({parameter: value}, {})
        assert any(parameter in message and bound in message for _, _, message in fmu.log), fmu.log
        # pythonfmu can only report this as fmi2Fatal, after which FMI 2.0 allows no further call
        # on the instance (pythonfmu 0.7 would crash in fmi2FreeInstance): it is left as it is


@pytest.mark.parametrize("name", BRISTLES)
def test_invalid_tunable_parameter_refuses_step(fmu_paths, name):
    fmu = FMUInstance(fmu_paths[name])
    fmu.step(0.01, v=20.0, omega=60.0, Fn=3000.0)
    before = fmu.outputs()
    fmu.set(sigma0=-1.0)
    assert fmu.step_status(0.01) == "DISCARD"
    assert fmu.outputs() == before
    assert any("sigma0" in message for _, _, message in fmu.log)
    fmu.free()


@pytest.mark.parametrize("name", NAMES)
@pytest.mark.parametrize("variable, value", [("v", 2e3), ("omega", -2e4), ("Fn", 1e8)])
def test_input_out_of_range_refused(fmu_paths, name, variable, value):
    fmu = FMUInstance(fmu_paths[name])
    good = {"v": 20.0, "omega": 60.0, "Fn": 3000.0}
    fmu.step(0.01, **good)
    before = fmu.outputs()
    assert fmu.step_status(0.01, **dict(good, **{variable: value})) == "DISCARD"
    assert fmu.outputs() == before
    assert any(f"input {variable} = " in message and "must be" in message for _, _, message in fmu.log)
    fmu.free()


@pytest.mark.parametrize("name", NAMES)
def test_non_finite_input_at_initialization_fails(fmu_paths, name):
    fmu = FMUInstance(fmu_paths[name], initialize=False)
    with pytest.raises(FMICallException):
        fmu.initialize({}, {"v": float("nan")})
    assert any("input v = nan" in message for _, _, message in fmu.log)


def test_step_past_stop_time_refused(fmu_paths, backend):
    fmu = FMUInstance(fmu_paths["LuGreLumped"], initialize=False)
    fmu.slave.setupExperiment(startTime=0.0, stopTime=0.01)
    fmu.slave.enterInitializationMode()
    fmu.slave.exitInitializationMode()
    assert fmu.step_status(0.01, v=20.0, omega=60.0, Fn=3000.0) == "OK"
    assert fmu.step_status(0.01) == ILLEGAL_ARGUMENT[backend]
    assert any("stop time" in message for _, _, message in fmu.log)
    fmu.free()


@pytest.mark.parametrize("name", NAMES)
@pytest.mark.parametrize("h", [1e-3, 1e-2])
def test_host_time_arithmetic_and_a_sliver_step_to_the_stop_time(fmu_paths, name, h):
    """Hosts that add the step to a running time (ecos, OMSimulator): 2000 steps of 1 ms end
    1.1e-13 s before 2 s, and the host takes a last sliver step to the stop time; 200 steps of
    10 ms end 1.3e-15 s after it.  Every communication point is accepted.  F_mean over the
    sliver (here with new inputs: omega jumps) is exact for its held inputs, so it is the force
    at that instant with those inputs: it differs from F at the sliver's end by at most
    |dF/dt|*h (about 4e6 N/s * 1.1e-13 s = 4e-7 N here) plus rounding."""
    fmu = FMUInstance(fmu_paths[name], initialize=False)
    stop = 2.0
    fmu.slave.setupExperiment(startTime=0.0, stopTime=stop)
    fmu.slave.enterInitializationMode()
    fmu.slave.exitInitializationMode()
    for k in range(round(stop / h)):
        fmu.step(h, v=20.0, omega=60.0 + 4.0 * math.sin(k * h * 2.0), Fn=3000.0)
    assert abs(fmu.time - stop) < 1e-12
    if fmu.time < stop:
        sliver = fmu.step(stop - fmu.time, omega=50.0)
        assert abs(sliver["F_mean"] - sliver["F"]) <= 1e-6 + 1e-12 * abs(sliver["F"])
    fmu.free()


@pytest.mark.parametrize("h", [0.0, -1e-3, float("nan")])
def test_bad_step_size_refused(fmu_paths, backend, h):
    fmu = FMUInstance(fmu_paths["LuGreLumped"])
    assert fmu.step_status(h, v=20.0, omega=60.0, Fn=3000.0) == ILLEGAL_ARGUMENT[backend]
    assert any("step size" in message for _, _, message in fmu.log)
    fmu.free()


@pytest.mark.parametrize("name", NAMES)
def test_state_round_trip_and_serialization(fmu_paths, name):
    inputs = held_inputs(21, [1e-3, 5e-3], n=40)
    fmu = FMUInstance(fmu_paths[name], instance_name="first")
    run(fmu, inputs[:10])
    state = fmu.slave.getFMUstate()
    serialized = fmu.slave.serializeFMUstate(state)
    time = fmu.time
    first = run(fmu, inputs[10:])
    fmu.slave.setFMUstate(state)
    fmu.time = time
    assert run(fmu, inputs[10:]) == first  # rolled back: identical outputs
    fmu.slave.freeFMUstate(state)

    other = FMUInstance(fmu_paths[name], instance_name="second")
    restored = other.slave.deSerializeFMUstate(serialized)
    other.slave.setFMUstate(restored)
    other.time = time
    assert run(other, inputs[10:]) == first
    other.slave.freeFMUstate(restored)
    fmu.free()
    other.free()


@pytest.mark.parametrize("name", NAMES)
def test_reset_gives_fresh_instance(fmu_paths, name):
    inputs = held_inputs(22, [1e-3], n=10)
    fmu = FMUInstance(fmu_paths[name], instance_name="used")
    fresh = run(fmu, inputs)
    fmu.slave.reset()
    fmu.time = 0.0
    fmu.initialize({}, {})
    assert run(fmu, inputs) == fresh
    fmu.free()


def test_many_instances_of_all_fmus_in_one_process(fmu_paths):
    inputs = held_inputs(23, [1e-3, 1e-2], n=20)
    alone = {}
    for name in NAMES:
        fmu = FMUInstance(fmu_paths[name], instance_name=f"{name}-alone")
        alone[name] = run(fmu, inputs)
        fmu.free()
    instances = [(name, FMUInstance(fmu_paths[name], instance_name=f"{name}-{k}")) for k in range(3) for name in NAMES]
    together = {id(i): [] for _, i in instances}
    for h, v, omega, Fn in inputs:  # interleaved
        for _, fmu in instances:
            together[id(fmu)].append(fmu.step(h, v=v, omega=omega, Fn=Fn))
    for name, fmu in instances:
        assert together[id(fmu)] == alone[name]
        fmu.free()


@pytest.mark.parametrize("name", NAMES)
def test_simulate_fmu(fmu_paths, name):
    result = simulate_fmu(
        str(fmu_paths[name]), stop_time=0.5, output_interval=1e-3, start_values={"v": 20.0, "omega": 60.0, "Fn": 3000.0}
    )
    assert len(result) == 501
    model = MODELS[name]
    steady = model.steady_state(20.0, 60.0, 3000.0, model.default_parameters())
    assert result["F"][-1] == pytest.approx(3000.0 * steady, rel=1e-6)


def test_the_abs_takes_a_short_step_after_its_sample_period_changes(fmu_paths):
    """Defaults, 2 s in one step, then T_s = 1e-4: a step of 1 ms (10 new periods) is taken, and the
    steps after it (the sampling laid anew from the last instant at 2 s; the instants counted with
    the old T_s would lie 1.98 s back, 19800 periods, and the step was refused)."""
    fmu = FMUInstance(fmu_paths["ABS"])
    inputs = {
        "omega_FL": 0.0,
        "omega_FR": 0.0,
        "omega_RL": 80.0,
        "omega_RR": 80.0,
        "v": 25.0,
        "T_front": 1000.0,
        "T_rear": 1000.0,
    }
    assert fmu.step_status(2.0, **inputs) == "OK"
    fmu.set(T_s=1e-4)
    assert fmu.step_status(1e-3) == "OK"
    assert fmu.step_status(1e-4) == "OK" and fmu.step_status(0.05) == "OK"
    fmu.free()
