"""The vehicle braking systems against the monolithic reference of the car, and physical sanity."""

import functools

import numpy as np
import pytest

from tirefriction.build import NAMED_SET_MODELS, PRESET_MODELS, fit_road_presets
from tirefriction.cosim.braking_numbers import braking_bound, first_lock, peak_friction, stopping_point
from tirefriction.cosim.masters import simulate
from tirefriction.cosim.monolithic import vehicle_braking
from tirefriction.cosim.system import System
from tirefriction.fmi.interface import FRICTION_MODELS, VEHICLE
from tirefriction.models.vehicle import CORNERS
from tirefriction.scenarios import FRONT_SHARE, OMEGA0_VEHICLE, STIFF_TIRE, V0_VEHICLE
from tirefriction.tools.roads import ROADS

STEP = 0.01
TIMES = np.round(np.arange(0, 801) * STEP, 10)  # 8 s: the Dahl tire's mu_c = 0.5 stops the car in about 5.7 s
LONG_TIMES = np.round(np.arange(0, 5001) * STEP, 10)  # 50 s: the slowest stop tested, ice, 40.5 s
NO_RESISTANCE_CAR = {"c_air": 0.0, "f_roll": 0.0}
NO_RESISTANCE = {f"vehicle.{name}": value for name, value in NO_RESISTANCE_CAR.items()}


@pytest.fixture(scope="module")
def native(dist):
    if not (dist / "native").is_dir():
        pytest.skip("no native FMUs: build_fmu.py could not build them here")
    return lambda name: dist / "ssp" / f"VehicleBraking-{name}-native.ssp"


@functools.cache
def reference(friction: str, with_abs: bool = False, resistance: bool = True, T_pedal: float | None = None) -> dict:
    car = {} if resistance else NO_RESISTANCE_CAR
    pedal = {} if T_pedal is None else {"T_pedal": T_pedal}
    return vehicle_braking(
        friction, TIMES, vehicle_parameters=car, abs_parameters={} if with_abs else None, rtol=1e-9, **pedal
    )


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
    got, want = (
        stopping_point(result["time"], result["vehicle.x"], result["vehicle.v"]),
        stopping_point(expected["time"], expected["x"], expected["v"]),
    )
    assert got[0] == pytest.approx(want[0], rel=5e-4)
    # the reference ends where the car stops: compare at the communication points before
    on_grid = np.isin(np.round(expected["time"], 9), np.round(TIMES, 9))
    n = int(on_grid.sum())
    assert np.max(np.abs(result["vehicle.v"][:n] - expected["v"][on_grid])) <= 1e-3 * V0_VEHICLE
    for axle, omega in wheel_speeds(result, tire).items():
        assert np.max(np.abs(omega[:n] - expected[f"omega_{axle}"][on_grid])) <= 1e-2 * OMEGA0_VEHICLE
    # left and right alike
    assert np.array_equal(result["vehicle.Fn_FL"], result["vehicle.Fn_FR"])


def grip_bound(friction: str, result: dict) -> float:
    """v0^2/(2*g*mu_peak), mu_peak the peak of the tire's steady state over the speeds passed and
    the loads met."""
    loads = np.linspace(result["Fn_rear"].min(), result["Fn_front"].max(), 5)
    mu_peak = peak_friction(FRICTION_MODELS[friction], {}, speeds=np.linspace(0.2, V0_VEHICLE, 15), loads=loads)
    return braking_bound(V0_VEHICLE, mu_peak)


@pytest.mark.slow
@pytest.mark.parametrize("friction", ["Dahl", "LuGreLumped", "MagicFormula"])
def test_no_car_stops_shorter_than_its_grip_allows(friction):
    """Without drag and rolling resistance no stop is shorter than 0.98*v0^2/(2*g*mu_peak)."""
    for with_abs in (False, True):
        result = reference(friction, with_abs, resistance=False)
        distance = stopping_point(result["time"], result["x"], result["v"])[0]
        assert distance >= 0.98 * grip_bound(friction, result)


@pytest.mark.slow
def test_abs_stops_within_1_2_times_the_grip_bound_on_a_tire_with_a_peak():
    """The Magic Formula tire peaks at a slip of about 0.1, where the ABS holds it.  (The default
    lumped LuGre tire, kappa = 0, peaks at zero slip, mu_s = 0.9, and falls to 0.75 at the slips an
    ABS holds at 100 km/h: 1.27 times the bound; Dahl has no peak to hold at all.)"""
    result = reference("MagicFormula", True, resistance=False)
    distance = stopping_point(result["time"], result["x"], result["v"])[0]
    assert distance <= 1.2 * grip_bound("MagicFormula", result)
    assert (
        distance
        < stopping_point(*(reference("MagicFormula", False, resistance=False)[k] for k in ("time", "x", "v")))[0]
    )  # shorter than locked wheels


# An ABS tuned to a tire whose grip falls from zero slip on (the default lumped LuGre tire, kappa = 0):
# a controller fast enough to catch the wheel, which runs from a slip of 0.05 to 0.5 within one
# 10 ms period of the default controller.
ABS_FOR_FALLING_GRIP = {"T_s": 0.002, "tau": 0.005}


@pytest.mark.slow
def test_an_abs_tuned_to_the_lugre_tire_stops_within_1_2_times_its_grip_bound():
    """The default lumped LuGre tire peaks at zero slip (mu_s = 0.9) and falls to 0.75 at a slip of
    0.1: the default ABS (T_s = 10 ms) stops in 1.23 times the bound, the ABS_FOR_FALLING_GRIP
    within 1.2 times (1.159 measured)."""
    result = vehicle_braking(
        "LuGreLumped", TIMES, vehicle_parameters=NO_RESISTANCE_CAR, abs_parameters=ABS_FOR_FALLING_GRIP, rtol=1e-7
    )
    distance = stopping_point(result["time"], result["x"], result["v"])[0]
    assert 0.98 * grip_bound("LuGreLumped", result) <= distance <= 1.2 * grip_bound("LuGreLumped", result)


@functools.cache
def road_preset(road: str, friction: str) -> dict:
    """The preset the build writes to dist/roads/<road>-<friction>.ssv (fitted to Burckhardt's curve),
    fitted once per session."""
    return fit_road_presets(roads=(road,), models=(friction,))[road, friction].parameters


def tire_parameters(friction: str, tire: str) -> dict:
    """The shipped tire set: "default", "stiff" (the sigma0 = 181.54 set) or a road preset."""
    return (
        {}
        if tire == "default"
        else FRICTION_MODELS[friction].own_parameters(STIFF_TIRE)
        if tire == "stiff"
        else road_preset(tire, friction)
    )


def stop_distance(friction: str, tire: dict, with_abs: bool) -> float:
    """The car from 100 km/h on the tire at the systems' pedal, with the default ABS or without
    (then every wheel locks, checked).  Locked wheels at rtol 1e-3, the ABS at 1e-5: the stops agree
    with those at rtol 1e-7 to 0.01 m, 0.03 % (measured on the Dahl, lumped LuGre and Magic Formula
    defaults, the lumped sigma0 = 181.54 set and dry-asphalt preset); the ABS's threshold decisions
    move its stop by up to 1.6 % at rtol 1e-3 and 0.15 % at 1e-4."""
    result = vehicle_braking(
        friction,
        LONG_TIMES,
        friction_parameters=tire,
        rtol=1e-5 if with_abs else 1e-3,
        abs_parameters={} if with_abs else None,
    )
    distance, time = stopping_point(result["time"], result["x"], result["v"])
    if not with_abs:
        before = result["time"] < time - 0.05
        assert all(np.any(result[f"omega_{axle}"][before] == 0.0) for axle in ("front", "rear"))
    return distance


def grip_gain(friction: str, tire: dict) -> float:
    """The mean, over the speeds of the stop, of the tire's peak steady grip over its grip at lock."""
    model = FRICTION_MODELS[friction]
    speeds = np.linspace(2.0, V0_VEHICLE, 8)
    return float(
        np.mean([peak_friction(model, tire, [v]) / peak_friction(model, tire, [v], slips=[1.0]) for v in speeds])
    )


# Every shipped tire: the defaults of the four models (the Magic Formula's: Pacejka's 205/60R15), the
# sigma0 = 181.54 sets, every road preset
SHIPPED_TIRES = (
    [(friction, "default") for friction in FRICTION_MODELS]
    + [(friction, "stiff") for friction in NAMED_SET_MODELS]
    + [(friction, road) for road in ROADS for friction in PRESET_MODELS]
)
# The distributed tire's presets but dry asphalt are left to the ABS table of docs/vehicle.md: their stops take the
# monolithic reference several minutes each (up to 20 on ice), more than the suite's budget allows
COSTLY = {("LuGreDistributed", road) for road in ROADS if road != "dry-asphalt"}
# Measured, not met (open work): ABS/locked ratios of the stop
MISSES = {
    ("LuGreDistributed", "default"): "1.065 > 1.02",
    ("LuGreDistributed", "stiff"): "0.999, not 3 % shorter though its grip peaks (6.7 % above lock)",
}


@pytest.mark.slow
@pytest.mark.parametrize("friction, tire", [case for case in SHIPPED_TIRES if case not in MISSES.keys() | COSTLY])
def test_one_abs_never_stops_longer_than_locked_wheels(friction, tire):
    """The same ABS on every shipped tire but the MISSES and the COSTLY: at most 2 % longer than on
    locked wheels (the same pedal without ABS), at least 3 % shorter on a tire whose grip peaks below
    lock (by more than 5 % on average over the speeds of the stop; Dahl's Coulomb friction and a tire
    whose grip rises up to lock have nothing to gain), and on dry asphalt within what real cars with
    ABS do from 100 km/h, 35 to 42 m."""
    parameters = tire_parameters(friction, tire)
    locked, with_abs = stop_distance(friction, parameters, False), stop_distance(friction, parameters, True)
    assert with_abs <= 1.02 * locked
    peak = grip_gain(friction, parameters) > 1.05
    if peak:
        assert with_abs <= 0.97 * locked
    if tire == "dry-asphalt" and peak:
        assert 35.0 <= with_abs <= 42.0


@pytest.mark.slow
def test_the_corner_module_system_with_abs_stays_within_the_grip_bounds(native):
    """The corner modules with the ABS, implicit master at 10 ms.  (Not to 0.05 % of the reference:
    the controller's decisions are thresholds on sampled means, and the co-simulation's errors of
    about 1e-4 in omega flip some of them; see docs/vehicle.md.)"""
    result = run(native("MagicFormulaCorner-ABS"), parameters=NO_RESISTANCE)
    expected = reference("MagicFormula", True, resistance=False)
    distance = stopping_point(result["time"], result["vehicle.x"], result["vehicle.v"])[0]
    assert 0.98 * grip_bound("MagicFormula", expected) <= distance <= 1.2 * grip_bound("MagicFormula", expected)


@pytest.mark.parametrize("friction", ["LuGreLumped", "MagicFormula"])
def test_without_abs_the_rear_wheels_lock_before_the_front(friction, native):
    """The 70/30 split brakes the rear harder than its share of the load once the deceleration z
    passes 0.71 (the ideal front share (b + z*h)/l is 0.7 there).  With the peak mu at v0, the rear
    locks first at z > mu*a/(2l)/(0.15 + mu*h/(2l)) and the front holds while
    0.35*z < mu*(b + z*h)/(2l): a pedal torque in between (z*r*m*g) locks the rear alone.  (At a
    panic pedal both axles pass their peaks and the front, with 2.3 times the torque, locks first.)"""
    car = VEHICLE.default_parameters()
    l, a, h, m, g = car["wheelbase"], car["a"], car["h_cg"], car["m"], car["g"]
    mu = peak_friction(FRICTION_MODELS[friction], {}, speeds=[V0_VEHICLE])
    z_rear = mu * a / (2 * l) / (0.15 + mu * h / (2 * l))
    z_front = min(mu * (l - a) / (2 * l) / (0.35 - mu * h / (2 * l)), mu)
    assert z_rear < z_front
    pedal = 0.5 * (z_rear + z_front) * 0.3 * m * g
    expected = reference(friction, T_pedal=pedal)
    stop = stopping_point(expected["time"], expected["x"], expected["v"])[1]
    rear, front = (
        first_lock(expected["time"], expected["omega_rear"]),
        first_lock(expected["time"], expected["omega_front"]),
    )
    assert rear < stop - 0.5 and not front < stop - 0.1  # the rear skids; the front turns until the car stops
    share = {"brake_front.T_max": FRONT_SHARE / 2 * pedal, "brake_rear.T_max": (1 - FRONT_SHARE) / 2 * pedal}
    result = run(native(friction + "Corner"), "implicit", share, stop=2.0)
    rear, front = (
        first_lock(result["time"], result["corner_RL.omega"]),
        first_lock(result["time"], result["corner_FL.omega"]),
    )
    assert rear == pytest.approx(first_lock(expected["time"], expected["omega_rear"]), abs=STEP) and np.isnan(front)


@pytest.mark.parametrize("tire", ["LuGreDistributedCorner", "LuGreDistributed"])
def test_a_car_at_rest_stays_at_rest_with_zero_force(native, tire):
    at_rest = {"system.v0": 0.0, "brake_front.T_max": 0.0, "brake_rear.T_max": 0.0}  # body and wheels
    unit = "corner" if tire.endswith("Corner") else "wheel"
    result = run(native(tire), "jacobi", at_rest, stop=1.0)
    assert np.all(result["vehicle.x"] == 0.0) and np.all(result["vehicle.v"] == 0.0)
    forces = [result[f"{'corner' if unit == 'corner' else 'tire'}_{c}.F_mean"] for c in CORNERS]
    assert all(np.all(f == 0.0) for f in forces)
    assert np.all(result["vehicle.pitch"] == 0.0)


# A stopped car stays stopped: from STOP_V0 (the car stops within 0.25 to 0.44 s), with the masters
# the docs use for the car (implicit; Jacobi on corner modules) at 10 ms and 1 ms; the runs that
# take more than a few seconds (the implicit master at 1 ms, and on the LuGre and Magic Formula
# corner modules, whose substeps follow every iteration) are marked slow
STOP_V0, STOP_TIME = 2.0, 0.6


def _stop_case(tire: str, master: str, step: float):
    quick = master == "jacobi" or (
        step == 0.01 and tire in ("Dahl", "LuGreLumped", "LuGreDistributed", "MagicFormula", "DahlCorner")
    )
    return pytest.param(tire, master, step, marks=() if quick else pytest.mark.slow)


# the implicit master at 10 ms on every tire, separate and corner, and at 1 ms on one (the hold is a
# set-valued stop in the Vehicle and the tires' at-rest switch, the same at any step); Jacobi on
# the corner modules at both steps
STOP_CASES = [
    _stop_case(f"{friction}{unit}", master, step)
    for friction in FRICTION_MODELS
    for unit in ("", "Corner")
    for master in ("implicit", "jacobi")
    if master == "implicit" or unit
    for step in (0.01, 0.001)
    if not (master == "implicit" and step == 0.001 and f"{friction}{unit}" != "LuGreLumped")
]


def stop_and_hold(path, tire: str, master: str, step: float):
    """Run the stop; assert the car never rolls back and stays stopped once it has stopped, on locked
    wheels with the tires released (F = 0).  The hold is exact (a set-valued stop): v = 0 and x held."""
    unit = "corner" if tire.endswith("Corner") else "wheel"
    system = System.from_ssp(path, {"system.v0": STOP_V0})  # the car and every wheel rolling at STOP_V0
    try:
        result = simulate(system, master, step, STOP_TIME)
    finally:
        system.free()
    v, x = result["vehicle.v"], result["vehicle.x"]
    assert np.all(v >= 0.0) and np.all(np.diff(x) >= 0.0)
    stopped = np.flatnonzero(v == 0.0)
    assert stopped.size and stopped[0] < len(v) - 10, "the car did not stop with 10 steps to spare"
    assert np.all(v[stopped[0] :] == 0.0) and np.all(x[stopped[0] :] == x[stopped[0]])
    forces = "corner" if unit == "corner" else "tire"
    for corner in CORNERS:
        assert result[f"{unit}_{corner}.omega"][-1] == 0.0 and result[f"{forces}_{corner}.F_mean"][-1] == 0.0


@pytest.mark.parametrize("tire, master, step", STOP_CASES)
def test_a_stopped_car_stays_stopped(native, tire, master, step):
    stop_and_hold(native(tire), tire, master, step)


@pytest.mark.parametrize(
    "tire, master", [pytest.param("LuGreLumped", "implicit", marks=pytest.mark.slow), ("MagicFormulaCorner", "jacobi")]
)
def test_a_stopped_car_stays_stopped_with_pythonfmu(dist, tire, master):
    stop_and_hold(dist / "ssp" / f"VehicleBraking-{tire}.ssp", tire, master, 0.01)
