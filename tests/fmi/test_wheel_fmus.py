"""OneWheel and BrakeTorque FMUs through fmpy: validation, behaviour, bad input, state."""

import pytest
from fmpy.validation import validate_fmu
from fmu_runner import FMUInstance


@pytest.mark.parametrize("name", ["OneWheel", "BrakeTorque"])
def test_valid(fmu_paths, name):
    assert validate_fmu(str(fmu_paths[name])) == []


def test_one_wheel_initial_outputs_and_braking(fmu_paths):
    wheel = FMUInstance(fmu_paths["OneWheel"])
    assert wheel.outputs() == pytest.approx({"v": 20.0, "omega": 20.0 / 0.3, "Fn": 350.0 * 9.81})
    out = wheel.step(0.01, F=-2000.0, T_drive=0.0, T_brake=900.0)
    assert out["v"] == pytest.approx(20.0 - 2000.0 * 0.01 / 350.0, rel=1e-15)
    assert out["omega"] == pytest.approx(20.0 / 0.3 - (900.0 - 600.0) * 0.01, rel=1e-15)
    wheel.free()


def test_one_wheel_refuses_negative_brake_torque(fmu_paths):
    wheel = FMUInstance(fmu_paths["OneWheel"])
    before = wheel.outputs()
    assert wheel.step_status(0.01, F=0.0, T_brake=-1.0) == "DISCARD"
    assert wheel.outputs() == before
    assert any("input T_brake = -1.0 must be >= 0" in message for _, _, message in wheel.log)
    wheel.free()


def test_one_wheel_state_round_trip(fmu_paths):
    wheel = FMUInstance(fmu_paths["OneWheel"])
    wheel.step(0.01, F=-1000.0, T_brake=500.0)
    state, time = wheel.slave.getFMUstate(), wheel.time
    first = [wheel.step(0.01, F=-1000.0 - k, T_brake=500.0) for k in range(5)]
    wheel.slave.setFMUstate(state)
    wheel.time = time  # the FMU is back at the saved time
    assert [wheel.step(0.01, F=-1000.0 - k, T_brake=500.0) for k in range(5)] == first
    wheel.slave.freeFMUstate(state)
    wheel.free()


def test_brake_torque_ramp_and_state(fmu_paths):
    brake = FMUInstance(fmu_paths["BrakeTorque"])
    values = [brake.step(0.1)["T_brake"] for _ in range(8)]
    assert values == pytest.approx([240.0, 480.0, 720.0, 960.0, 1200.0, 1200.0, 1200.0, 1200.0])
    brake.free()


@pytest.mark.parametrize(
    "parameter, value, bound",
    [
        ("m", 0.0, ">= 0.1"),
        ("m", 5e-324, ">= 0.1"),
        ("J", -1.0, ">= 0.001"),
        ("J", 1e-310, ">= 0.001"),
        ("g", 0.0, ">= 0.1"),
    ],
)
def test_one_wheel_invalid_parameter(fmu_paths, parameter, value, bound):
    """Below the smallest physical values, including those a fuzzer found to give v or omega = inf."""
    from fmpy.fmi1 import FMICallException

    wheel = FMUInstance(fmu_paths["OneWheel"], initialize=False)
    with pytest.raises(FMICallException):
        wheel.initialize({parameter: value}, {})
    assert any(f"{parameter} = " in message and f"must be {bound}" in message for _, _, message in wheel.log)


def test_outputs_in_initialization_mode_are_those_of_the_initial_state(fmu_paths):
    wheel = FMUInstance(fmu_paths["OneWheel"], initialize=False)
    wheel.slave.setupExperiment(startTime=0.0)
    wheel.slave.enterInitializationMode()
    wheel.set(v0=12.0, slip0=0.5)  # omega0 = v0*(1 - slip0)/r = 20 rad/s
    assert wheel.get("v", "omega", "Fn") == pytest.approx([12.0, 20.0, 350.0 * 9.81], rel=1e-15)
    wheel.slave.exitInitializationMode()
    wheel.free()
    tire = FMUInstance(fmu_paths["LuGreLumped"], initialize=False)
    tire.slave.setupExperiment(startTime=0.0)
    tire.slave.enterInitializationMode()
    tire.set(v=20.0, omega=60.0, Fn=3000.0, sigma1=2.0)
    # bristles at rest: F = Fn*(sigma1*dz/dt + sigma2*vr), dz/dt = vr = 0.3*60 - 20
    assert tire.get("F", "vr")[0] == pytest.approx(3000.0 * (2.0 + 0.0018) * -2.0, rel=1e-14)
    tire.set(sigma0=-1.0)  # out of its bounds: the outputs' start values
    assert tire.get("F", "vr") == [0.0, 0.0]
    tire.set(sigma0=40.0)
    tire.slave.exitInitializationMode()
    tire.free()
