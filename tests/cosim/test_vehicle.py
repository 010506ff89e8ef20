"""The vehicle braking systems against the monolithic reference of the car, and physical sanity."""
import functools

import numpy as np
import pytest

from tirefriction.cosim.braking_figures import braking_bound, first_lock, peak_friction, stopping_point
from tirefriction.cosim.masters import simulate
from tirefriction.cosim.monolithic import vehicle_braking
from tirefriction.cosim.ssp import FRONT_SHARE
from tirefriction.cosim.system import System
from tirefriction.fmi.interface import FRICTION_MODELS, OMEGA0_VEHICLE, V0_VEHICLE
from tirefriction.models.vehicle import CORNERS

STEP = 0.01
TIMES = np.round(np.arange(0, 501) * STEP, 10)
NO_RESISTANCE = {"vehicle.c_air": 0.0, "vehicle.f_roll": 0.0}


@pytest.fixture(scope="module")
def native(dist):
    if not (dist / "native").is_dir():
        pytest.skip("no native FMUs: build_fmu.py could not build them here")
    return lambda name: dist / "ssp" / f"VehicleBraking-{name}-native.ssp"


@functools.lru_cache(maxsize=None)
def reference(friction: str, with_abs: bool = False, resistance: bool = True, T_pedal: float = None) -> dict:
    car = {} if resistance else {"c_air": 0.0, "f_roll": 0.0}
    pedal = {} if T_pedal is None else {"T_pedal": T_pedal}
    return vehicle_braking(friction, TIMES, vehicle_parameters=car, abs_parameters={} if with_abs else None,
                           rtol=1e-9, **pedal)


def run(path, master="implicit", parameters=None, stop=5.0) -> np.ndarray:
    system = System.from_ssp(path, parameters)
    try:
        return simulate(system, master, STEP, stop)
    finally:
        system.free()


def wheel_speeds(result, tire: str) -> dict:
    unit = "corner" if tire.endswith("Corner") else "wheel"
    return {axle: result[f"{unit}_{corner}.omega"] for axle, corner in (("front", "FL"), ("rear", "RL"))}


@pytest.mark.slow
@pytest.mark.parametrize("tire", ["LuGreLumped", "LuGreLumpedCorner", "MagicFormulaCorner"])
def test_implicit_master_at_10_ms_meets_the_targets_of_the_monolithic_car(native, tire):
    """Stopping distance within 0.05 % of the reference, v within 0.1 % of v0, each omega within 1 %
    of omega0 (the issue's targets; the implicit master's local error tolerance is 1e-4)."""
    friction = tire.removesuffix("Corner")
    expected = reference(friction)
    result = run(native(tire))
    got, want = stopping_point(result["time"], result["vehicle.x"], result["vehicle.v"]), \
        stopping_point(expected["time"], expected["x"], expected["v"])
    assert got[0] == pytest.approx(want[0], rel=5e-4)
    n = expected["time"].size  # the reference ends where the car stops
    assert np.max(np.abs(result["vehicle.v"][:n] - expected["v"])) <= 1e-3 * V0_VEHICLE
    for axle, omega in wheel_speeds(result, tire).items():
        assert np.max(np.abs(omega[:n] - expected[f"omega_{axle}"])) <= 1e-2 * OMEGA0_VEHICLE
    # left and right alike
    assert np.array_equal(result["vehicle.Fn_FL"], result["vehicle.Fn_FR"])


@pytest.mark.slow
@pytest.mark.parametrize("friction", ["Dahl", "LuGreLumped", "MagicFormula"])
@pytest.mark.parametrize("with_abs", [False, True])
def test_no_car_stops_shorter_than_its_grip_allows_and_abs_stops_within_1_2_times(friction, with_abs):
    """Without drag and rolling resistance no stop is shorter than 0.98*v0^2/(2*g*mu_peak), mu_peak
    the peak of the tire's steady-state curve over the speeds passed and the loads met; with ABS
    the stop is at most 1.2 times that."""
    result = reference(friction, with_abs, resistance=False)
    model = FRICTION_MODELS[friction]
    loads = np.linspace(result["Fn_rear"].min(), result["Fn_front"].max(), 5)
    mu_peak = peak_friction(model, {}, speeds=np.linspace(0.2, V0_VEHICLE, 15), loads=loads)
    distance = stopping_point(result["time"], result["x"], result["v"])[0]
    bound = braking_bound(V0_VEHICLE, mu_peak)
    assert distance >= 0.98 * bound
    if with_abs:
        assert distance <= 1.2 * bound


def test_the_corner_module_system_obeys_the_friction_bound_too(native):
    result = run(native("LuGreLumpedCorner-ABS"), parameters=NO_RESISTANCE)
    mu_peak = peak_friction(FRICTION_MODELS["LuGreLumped"], {}, speeds=np.linspace(0.2, V0_VEHICLE, 15))
    distance = stopping_point(result["time"], result["vehicle.x"], result["vehicle.v"])[0]
    assert 0.98 * braking_bound(V0_VEHICLE, mu_peak) <= distance <= 1.2 * braking_bound(V0_VEHICLE, mu_peak)


@pytest.mark.parametrize("friction", ["LuGreLumped", "MagicFormula"])
def test_without_abs_the_rear_wheels_lock_before_the_front(friction, native):
    """The 70/30 split brakes the rear harder than its share of the load at high deceleration (the
    ideal front share is (b + z*h)/l, 74 % at z = 0.9): at a pedal torque that brings the rear
    past its peak while the front has grip left, the rear locks first.  At a panic pedal both axles
    are far past their peaks and the front, with 2.3 times the torque, decelerates its wheel faster."""
    pedal = 4500.0
    expected = reference(friction, T_pedal=pedal)
    assert first_lock(expected["time"], expected["omega_rear"]) < first_lock(expected["time"], expected["omega_front"])
    share = {"brake_front.T_max": FRONT_SHARE / 2 * pedal, "brake_rear.T_max": (1 - FRONT_SHARE) / 2 * pedal}
    result = run(native(friction + "Corner"), "jacobi", share, stop=3.0)
    rear, front = first_lock(result["time"], result["corner_RL.omega"]), first_lock(result["time"], result["corner_FL.omega"])
    assert rear < front or np.isnan(front)


@pytest.mark.parametrize("tire", ["LuGreDistributedCorner", "LuGreDistributed"])
def test_a_car_at_rest_stays_at_rest_with_zero_force(native, tire):
    at_rest = {"vehicle.v0": 0.0, "brake_front.T_max": 0.0, "brake_rear.T_max": 0.0}
    unit = "corner" if tire.endswith("Corner") else "wheel"
    at_rest.update({f"{unit}_{c}.omega0": 0.0 for c in CORNERS})
    result = run(native(tire), "jacobi", at_rest, stop=1.0)
    assert np.all(result["vehicle.x"] == 0.0) and np.all(result["vehicle.v"] == 0.0)
    forces = [result[f"{'corner' if unit == 'corner' else 'tire'}_{c}.F_mean"] for c in CORNERS]
    assert all(np.all(f == 0.0) for f in forces)
    assert np.all(result["vehicle.pitch"] == 0.0)
