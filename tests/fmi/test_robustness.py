"""Never a silent wrong number: the cases an independent FMI fuzzer found, through both backends.

Times of any sign and magnitude, step ends that overflow, steps whose outputs would not be
finite, and serialized states with a poisoned value.  A refused step leaves the state as it was.
"""

import json
import math
import struct
import time
import zlib

import pytest
from fmpy.fmi1 import FMICallException
from fmu_runner import FMUInstance

from tirefriction.fmi.interface import FRICTION_MODELS, MODELS
from tirefriction.models.corner import MAX_STEP_WORK
from tirefriction.models.wheel import one_wheel_step

FRICTIONS = list(FRICTION_MODELS)
# a refused step: pythonfmu can only return fmi2Discard where FMI asks for fmi2Error
ILLEGAL_ARGUMENT = {"python": "DISCARD", "native": "ERROR"}
BRAKING = {"v": 20.0, "omega": 60.0, "Fn": 3000.0}


def inputs_of(name):
    return BRAKING if name in FRICTION_MODELS else {}


def started(path, start: float, stop: float | None = None) -> FMUInstance:
    fmu = FMUInstance(path, initialize=False)
    if stop is None:
        fmu.slave.setupExperiment(startTime=start)
    else:
        fmu.slave.setupExperiment(startTime=start, stopTime=stop)
    fmu.slave.enterInitializationMode()
    fmu.slave.exitInitializationMode()
    fmu.time = start
    return fmu


@pytest.mark.parametrize("name", MODELS)
def test_negative_stop_times(fmu_paths, name):
    """The stop-time tolerance is relative to |stop|: it never becomes negative."""
    fmu = started(fmu_paths[name], -3.0, -2.0)
    assert fmu.step_status(1.0, **inputs_of(name)) in ("OK", "WARNING")
    fmu.free()
    fmu = started(fmu_paths[name], -1e6, -999999.0)
    assert fmu.step_status(1.0 - 1e-7, **inputs_of(name)) in ("OK", "WARNING")
    fmu.free()


@pytest.mark.parametrize("name", MODELS)
@pytest.mark.parametrize("start, h", [(0.0, 1.797e308), (1e308, 1e308)])
def test_a_step_that_would_end_at_an_infinite_time_is_refused(fmu_paths, backend, name, start, h):
    fmu = started(fmu_paths[name], start)
    before = fmu.outputs()
    if start == 0.0:  # the first step is legal (time 1.797e308), the second would overflow
        first = fmu.step_status(h, **inputs_of(name))
        assert first in ("OK", "WARNING", "DISCARD")
        if first == "DISCARD":  # a model that cannot take a step that long (the vehicle's body, the ABS)
            assert fmu.outputs() == before and fmu.time == 0.0  # the case start = 1e308 covers the overflow
            fmu.free()
            return
        before = fmu.outputs()
    assert fmu.step_status(h, **inputs_of(name)) == ILLEGAL_ARGUMENT[backend]
    assert any("not a finite time" in message for _, _, message in fmu.log)
    assert fmu.outputs() == before
    fmu.free()


def test_a_step_whose_outputs_would_not_be_finite_is_refused_with_the_state_unchanged(fmu_paths):
    """F = 1e7 N on a 350 kg wheel for 1e308 s: v would be infinite."""
    wheel = started(fmu_paths["OneWheel"], 0.0)
    wheel.step(1e-3, F=-2000.0, T_brake=100.0)
    before = wheel.outputs()
    assert wheel.step_status(1e308, F=1e7) == "DISCARD"
    assert wheel.outputs() == before
    assert any("the outputs v = inf" in message and "not finite" in message for _, _, message in wheel.log)
    wheel.free()


def test_a_nearly_stopped_wheel_without_torque_keeps_its_speed():
    """|omega| below 1.5e-162 made omega*omega_end underflow to 0, then 0*inf = NaN."""
    for omega in (1e-170, -1e-170, 5e-324):
        assert one_wheel_step(20.0, omega, 0.0, 0.0, 0.0, 1e-3, m=350.0, J=1.0, r=0.3) == (20.0, omega)


def test_the_wheel_fmu_with_a_tiny_initial_speed(fmu_paths):
    wheel = FMUInstance(fmu_paths["OneWheel"], parameters={"v0": 3e-171})  # omega0 = v0/r, about 1e-170
    omega0 = wheel.outputs()["omega"]
    assert 0.0 < omega0 < 1e-169 and wheel.step(1e-3)["omega"] == omega0
    wheel.free()


def serialized_state(fmu: FMUInstance) -> bytes:
    """The instance's current state as fmi2SerializeFMUstate gives it."""
    state = fmu.slave.getFMUstate()
    serialized = bytes(fmu.slave.serializeFMUstate(state))
    fmu.slave.freeFMUstate(state)
    return serialized


def native_with_checksum(data: bytes, guid: str) -> bytes:
    """Native serialized bytes with their checksum recomputed (zlib's CRC-32, as the FMUs compute it
    over the block with the checksum field, after the token and the size, counted as 0)."""
    block, field = bytearray(data), (len(guid) + 1 + 7) // 8 * 8 + 8
    block[field : field + 4] = bytes(4)
    block[field : field + 4] = struct.pack("I", zlib.crc32(bytes(block)))
    return bytes(block)


def python_with_checksum(state: dict) -> bytes:
    """A pythonfmu state dict as serialized bytes, with its checksum recomputed."""
    state["checksum"] = zlib.crc32(
        json.dumps({k: v for k, v in state.items() if k != "checksum"}, sort_keys=True).encode()
    )
    return json.dumps(state).encode()


def poisoned(serialized: bytes, backend: str, guid: str, with_checksum: bool) -> bytes:
    """The serialized state with its last model number replaced by NaN (sizes and GUID intact),
    its checksum left as it was or recomputed."""
    if backend == "native":  # the model state is the last block of doubles
        data = serialized[:-8] + struct.pack("d", math.nan)
        return native_with_checksum(data, guid) if with_checksum else data
    state = json.loads(serialized.decode())
    if isinstance(state["state"], list):  # a patch's segments [[z_lead...], ..., [weight...]] or (v, omega)
        target = state["state"][0] if isinstance(state["state"][0], list) else state["state"]
        target[-1] = math.nan
    else:
        state["state"] = math.nan
    return python_with_checksum(state) if with_checksum else json.dumps(state).encode()


@pytest.mark.parametrize("name", ["Dahl", "LuGreDistributed", "OneWheel"])
@pytest.mark.parametrize("with_checksum", [False, True], ids=["bytes-changed", "checksum-recomputed"])
def test_a_poisoned_serialized_state_is_refused(fmu_paths, backend, name, with_checksum):
    """Caught by the checksum; where someone recomputed it, by the finiteness check."""
    fmu = started(fmu_paths[name], 0.0)
    for _ in range(5):
        fmu.step(1e-3, **(inputs_of(name) or {"F": -2000.0, "T_brake": 100.0}))
    bad = poisoned(serialized_state(fmu), backend, fmu.description.guid, with_checksum)
    expected = {
        ("native", False): "bytes were changed (checksum)",
        ("native", True): "model state is not",
        ("python", True): "non-finite values",
    }
    before = fmu.outputs()
    if backend == "native":  # fmi2Error at fmi2DeSerializeFMUstate, the instance goes on
        with pytest.raises(FMICallException) as refused:
            fmu.slave.deSerializeFMUstate(bad)
        assert refused.value.status == 3
        assert fmu.outputs() == before
        assert fmu.step_status(1e-3, **inputs_of(name)) in ("OK", "WARNING")
    elif not with_checksum:  # pythonfmu: fmi2Fatal at fmi2DeSerializeFMUstate (it logs no message of ours)
        with pytest.raises(FMICallException) as refused:
            fmu.slave.deSerializeFMUstate(bad)
        assert refused.value.status == 4
        return
    else:  # pythonfmu restores in fmi2SetFMUstate, where an exception can only be fmi2Fatal
        restored = fmu.slave.deSerializeFMUstate(bad)
        with pytest.raises(FMICallException) as refused:
            fmu.slave.setFMUstate(restored)
        assert refused.value.status == 4
    assert any(expected[backend, with_checksum] in message for _, _, message in fmu.log), fmu.log


@pytest.mark.parametrize("omega", [1.2598673968951787e-321, 1e-310, 5e-324])
def test_the_patch_at_a_subnormal_wheel_speed(fmu_paths, omega):
    """Found by the project's fuzzer: a0*cell/c underflowed to lam = 0, then b = a0/0 = inf and
    the force inf*0 = NaN.  lam is a0/c*cell now, and takes the upwind limit where it underflows."""
    model = MODELS["LuGreDistributed"]
    p = dict(model.default_parameters(), N=9999)
    held = {"v": 0.0, "omega": omega, "Fn": 3000.0}
    fmu = FMUInstance(fmu_paths["LuGreDistributed"], initialize=False)
    fmu.slave.setupExperiment(startTime=0.0)
    fmu.slave.enterInitializationMode()
    fmu.set(N=9999, **held)
    assert fmu.outputs() == pytest.approx(model.evaluate(model.initial_state(p), held, 0.0, p), rel=1e-12, abs=0)
    fmu.slave.exitInitializationMode()
    state, means = model.step(model.initial_state(p), held, 0.0, 1e-3, p)
    expected = dict(model.evaluate(state, held, 1e-3, p), **means)
    assert all(math.isfinite(x) for x in expected.values())
    assert fmu.step(1e-3, **held) == pytest.approx(expected, rel=1e-12, abs=0)
    fmu.free()


def test_a_stop_time_that_is_not_a_number(fmu_paths, backend):
    """Native: refused by fmi2SetupExperiment; pythonfmu (which cannot refuse it there): no step
    is taken past it, since no time compares as before NaN."""
    fmu = FMUInstance(fmu_paths["LuGreLumped"], initialize=False)
    if backend == "native":
        with pytest.raises(FMICallException):
            fmu.slave.setupExperiment(startTime=0.0, stopTime=math.nan)
        assert any("stopTime = nan finite" in message for _, _, message in fmu.log)
    else:
        fmu.slave.setupExperiment(startTime=0.0, stopTime=math.nan)
        fmu.slave.enterInitializationMode()
        fmu.slave.exitInitializationMode()
        assert fmu.step_status(10.0, **BRAKING) == "DISCARD"


def test_a_restored_patch_of_another_length_is_refused(fmu_paths, backend):
    fmu = started(fmu_paths["LuGreDistributed"], 0.0)
    fmu.step(1e-3, **BRAKING)
    serialized = serialized_state(fmu)
    if backend == "native":  # a byte count that is no state of this FMU
        with pytest.raises(FMICallException):
            fmu.slave.deSerializeFMUstate(serialized[:-8])
        fmu.free()
        return
    data = json.loads(serialized.decode())
    data["state"][0] = data["state"][0][:1]  # one deflection for N = 100, with a valid checksum
    restored = fmu.slave.deSerializeFMUstate(python_with_checksum(data))
    with pytest.raises(FMICallException):
        fmu.slave.setFMUstate(restored)
    assert any("non-finite values" in message for _, _, message in fmu.log)


def test_a_restored_state_with_a_fractional_cell_count(fmu_paths, backend):
    """N = 100.5 in the bytes, with a valid checksum: native refuses the state, pythonfmu the next step."""
    fmu = started(fmu_paths["LuGreDistributed"], 0.0)
    fmu.step(1e-3, **BRAKING)
    serialized = serialized_state(fmu)
    if backend == "native":
        assert serialized.count(struct.pack("d", 100.0)) == 1  # N, the only double equal to 100
        with pytest.raises(FMICallException):
            fmu.slave.deSerializeFMUstate(
                native_with_checksum(
                    serialized.replace(struct.pack("d", 100.0), struct.pack("d", 100.5)), fmu.description.guid
                )
            )
        assert any("not a 32-bit integer" in message for _, _, message in fmu.log)
        assert fmu.step_status(1e-3, **BRAKING) == "OK"
    else:
        data = json.loads(serialized.decode())
        data["N"] = 100.5
        fmu.slave.setFMUstate(fmu.slave.deSerializeFMUstate(python_with_checksum(data)))
        assert fmu.step_status(1e-3, **BRAKING) == "DISCARD"
    fmu.free()


@pytest.mark.parametrize("name, variable", [("LuGreDistributed", "N"), ("LuGreDistributedCorner", "pressure")])
def test_a_saved_state_with_the_smallest_integer_restores(fmu_paths, backend, name, variable):
    """fmi2SetFMUstate restores the copied state (FMI 2.0), whatever fmi2SetInteger took, -2**31 too:
    the native layer refused its own state ("not a 32-bit integer"); the value is refused where it
    is used, at the end of initialization, naming its bound."""
    fmu = FMUInstance(fmu_paths[name], initialize=False)
    fmu.set(**{variable: -(2**31)})
    state = fmu.slave.getFMUstate()
    fmu.slave.setFMUstate(state)
    copy = fmu.slave.deSerializeFMUstate(fmu.slave.serializeFMUstate(state))
    fmu.slave.setFMUstate(copy)
    fmu.slave.freeFMUstate(state)
    fmu.slave.freeFMUstate(copy)
    fmu.slave.setupExperiment(startTime=0.0)
    fmu.slave.enterInitializationMode()
    assert fmu.get(variable) == [-(2**31)]
    with pytest.raises(FMICallException):
        fmu.slave.exitInitializationMode()
    assert any(f"{variable} = -2147483648" in message and "must be >=" in message for _, _, message in fmu.log)
    if backend == "native":  # pythonfmu reports fmi2Fatal, after which FMI 2.0 allows no further call
        fmu.slave.freeInstance()


def test_a_lengthened_patch_keeps_the_bristle_bound(fmu_paths, backend):
    """The patch renewed on L = 1 mm, then L = 0.8 m: the new part of the patch was the last
    segment's shape continued (z = 0.835 m, F = -2.18e7 N with fmi2OK; the bound is
    mu_s/(theta*sigma0) = 0.0225 m); now it holds undeflected bristles, as the Python model."""
    model = MODELS["LuGreDistributed"]
    p = model.default_parameters()
    fmu = FMUInstance(fmu_paths["LuGreDistributed"], parameters={"L": 0.001})
    rows = [
        (1e-3, {"v": -20.0, "omega": 50.0, "Fn": 1000.0}, dict(p, L=0.001)),
        (1e-6, {"v": -10.0, "omega": 200.0, "Fn": 1000.0}, dict(p, L=0.8)),
    ]
    state, t = model.initial_state(rows[0][2]), 0.0
    for h, inputs, parameters in rows:
        fmu.set(L=parameters["L"])
        outputs = fmu.step(h, **inputs)
        state, means = model.step(state, inputs, t, h, parameters)
        t += h
        assert outputs == pytest.approx(dict(model.evaluate(state, inputs, t, parameters), **means), rel=1e-12, abs=0)
    assert abs(outputs["z"]) <= p["mu_s"] / (p["theta"] * p["sigma0"])
    fmu.free()


# the slowest corner steps measured (a step refused at MAX_STEP_WORK, docs/fmu-interface.md, "The work of one step"),
# with room for a loaded machine
WORST_CORNER_STEP = {"native": 5.0, "python": 60.0}  # [s]


@pytest.mark.parametrize(
    "name, parameters, h, inputs",
    [
        ("LuGreDistributedCorner", {"pressure": 2}, 0.13, {"v": 20.0, "Fn": 3000.0, "T_brake": 500.0}),
        ("MagicFormulaCorner", {}, 1.79e308, {"v": 20.0, "Fn": 3000.0}),
    ],
)
def test_a_step_past_the_work_budget_is_refused_with_the_state_unchanged(
    fmu_paths, backend, name, parameters, h, inputs
):
    """The slow steps an FMI fuzzer found (a braking step of 0.13 s on the trapezoidal pressure took
    2.6 to 5.8 s; h = 1.79e308 on the Magic Formula 10 to 16 s before it was refused) are refused once
    their friction law's work would pass MAX_STEP_WORK, within the worst case stated, with the state
    unchanged: the outputs are those before, and the next 1 ms step is the Python model's from the
    state before the refused step (the native layer, stopped by the refusal as FMI 2.0 asks, takes
    it from the state saved before)."""
    model = MODELS[name]
    p = dict(model.default_parameters(), **parameters)
    held = dict({v.name: v.start for v in model.inputs}, **inputs)
    fmu = FMUInstance(fmu_paths[name], parameters=parameters)
    fmu.step(1e-3, **inputs)
    before, saved = fmu.outputs(), fmu.slave.getFMUstate()
    start = time.perf_counter()
    assert fmu.step_status(h, **inputs) == "DISCARD"
    assert time.perf_counter() - start < WORST_CORNER_STEP[backend]
    assert any(
        f"needs more than {MAX_STEP_WORK:g} units of the friction law's work: a shorter communication step "
        "is needed" in message
        for _, _, message in fmu.log
    )
    assert fmu.outputs() == before
    if backend == "native":
        fmu.slave.setFMUstate(saved)
    fmu.slave.freeFMUstate(saved)
    state, t = model.initial_state(p), 0.0
    for _ in range(2):
        state, means = model.step(state, held, t, 1e-3, p)
        t += 1e-3
    expected = dict(model.evaluate(state, held, t, p), **means)
    assert fmu.step(1e-3, **inputs) == pytest.approx(expected, rel=1e-12 if backend == "native" else 0.0, abs=0.0)
    fmu.free()
