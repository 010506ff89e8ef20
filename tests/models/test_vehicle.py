"""The vehicle body: exact held-force steps against an independent ODE solution, statics and load transfer."""

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from tirefriction.fmi.interface import VEHICLE
from tirefriction.models.vehicle import VehicleState, longitudinal_motion, static_loads, suspension_forces, vehicle_step

P = VEHICLE.default_parameters()


def reference(state: VehicleState, forces, h, p):
    """The equations of the module docstring by DOP853 (moving forward throughout)."""
    a, b, hc = p["a"], p["wheelbase"] - p["a"], p["h_cg"]

    def rates(t, y):
        s = VehicleState(*y)
        Fs = suspension_forces(s, p)
        front0, rear0 = static_loads(**p)
        road = sum(forces) - p["f_roll"] * p["m"] * p["g"]
        return [
            s.v,
            (road - p["c_air"] * s.v * abs(s.v)) / p["m"],
            s.heave_rate,
            s.pitch_rate,
            (sum(Fs) - 2 * front0 - 2 * rear0) / p["m"],
            (-hc * road - a * (Fs[0] + Fs[1]) + b * (Fs[2] + Fs[3])) / p["I_pitch"],
        ]

    solution = solve_ivp(rates, (0, h), list(state), method="DOP853", rtol=1e-12, atol=1e-14)
    return VehicleState(*solution.y[:, -1])


@pytest.mark.parametrize("forces", [(-3000.0, -3000.0, -1500.0, -1500.0), (500.0, 500.0, 0.0, 0.0)])
def test_held_step_is_the_exact_solution(forces):
    start = VehicleState(3.0, 25.0, 0.004, -0.003, 0.02, 0.05)
    for h in (1e-3, 0.01, 0.5):
        got, expected = vehicle_step(start, forces, h, **P), reference(start, forces, h, P)
        # both exact up to rounding and the reference's tolerance
        assert np.allclose(got, expected, rtol=1e-9, atol=1e-11)


def test_static_equilibrium_is_kept_and_loads_are_the_axle_shares():
    p = dict(P, c_air=0.0, f_roll=0.0)
    state = VehicleState(0.0, 20.0, 0.0, 0.0, 0.0, 0.0)
    after = vehicle_step(state, (0.0,) * 4, 1.0, **p)
    assert after.heave == after.pitch == after.heave_rate == after.pitch_rate == 0.0
    assert after.v == 20.0 and after.x == 20.0
    front, rear = static_loads(**p)
    assert math.isclose(2 * front + 2 * rear, p["m"] * p["g"], rel_tol=1e-15)
    assert math.isclose(front / rear, (p["wheelbase"] - p["a"]) / p["a"], rel_tol=1e-15)


def test_steady_braking_transfers_the_quasi_static_load():
    """Held braking force F: the body settles where the front axle gains m*a_x*h/l = -F*h/l."""
    p = dict(P, c_air=0.0, f_roll=0.0)
    total = -12000.0
    state = VehicleState(0.0, 1e4, 0.0, 0.0, 0.0, 0.0)  # fast enough not to stop
    state = vehicle_step(state, (total / 4,) * 4, 20.0, **p)
    front0, rear0 = static_loads(**p)
    Fs = suspension_forces(state, p)
    transfer = -total * p["h_cg"] / p["wheelbase"]
    assert math.isclose(Fs[0] + Fs[1] - 2 * front0, transfer, rel_tol=1e-9)
    assert math.isclose(Fs[2] + Fs[3] - 2 * rear0, -transfer, rel_tol=1e-9)
    assert state.pitch > 0.0  # nose down


def test_the_car_stops_and_stays_stopped_within_the_rolling_resistance():
    p = dict(P, c_air=0.4, f_roll=0.01)
    rolling = p["f_roll"] * p["m"] * p["g"]
    pieces = longitudinal_motion(1.0, -100.0, 20.0, m=p["m"], g=p["g"], f_roll=p["f_roll"], c_air=p["c_air"])
    assert pieces[-1][1] == 0.0 and len(pieces) == 2
    stop = pieces[0][0]
    # dv/dt = -(100 + rolling + c*v^2)/m: the stopping time of that Riccati equation; then held (100 < rolling)
    B, c = -(100.0 + rolling) / p["m"], p["c_air"] / p["m"]
    assert math.isclose(stop, math.atan(1.0 / math.sqrt(-B / c)) / math.sqrt(-B * c), rel_tol=1e-12)
    held = longitudinal_motion(0.0, 0.9 * rolling, 1.0, m=p["m"], g=p["g"], f_roll=p["f_roll"], c_air=p["c_air"])
    assert held == [(1.0, 0.0, 0.0, 0.0)]


def test_a_car_at_rest_without_forces_stays_at_rest():
    state = VehicleState(0.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    assert vehicle_step(state, (0.0,) * 4, 5.0, **P) == state


def test_a_car_that_stops_on_locked_wheels_is_held_for_the_rest_of_the_step():
    """The tire forces held over the step are the sliding friction of the moving car: on locked
    wheels the stop is set-valued (the car held whatever the force), with turning wheels the
    force beyond the rolling resistance reverses it."""
    p = dict(P, c_air=0.4, f_roll=0.01)
    rolling, F = p["f_roll"] * p["m"] * p["g"], -12000.0
    keywords = {"m": p["m"], "g": p["g"], "f_roll": p["f_roll"], "c_air": p["c_air"]}
    pieces = longitudinal_motion(2.0, F, 1.0, locked=True, **keywords)
    B, c = (F - rolling) / p["m"], p["c_air"] / p["m"]  # dv/dt = B - c*v^2 until the stop
    stop = math.atan(2.0 / math.sqrt(-B / c)) / math.sqrt(-B * c)
    assert len(pieces) == 2 and math.isclose(pieces[0][0], stop, rel_tol=1e-12) and pieces[0][1] == 0.0
    assert math.isclose(pieces[0][2], math.log1p(4.0 * c / -B) / (2.0 * c), rel_tol=1e-12)  # the stopping distance
    assert pieces[1] == (1.0 - stop, 0.0, 0.0, 0.0)
    turning = longitudinal_motion(2.0, F, 1.0, locked=False, **keywords)
    assert turning[0] == pieces[0] and turning[1][1] < 0.0  # the held force reverses it


def test_a_car_at_rest_on_locked_wheels_is_held_against_any_tire_force():
    state = VehicleState(7.0, 0.0, 0.0, 0.0, 0.0, 0.0)
    for forces in [(-3000.0, -3000.0, -2000.0, -2000.0), (4000.0, 0.0, 4000.0, 0.0)]:
        assert vehicle_step(state, forces, 5.0, locked=True, **P) == state
        assert vehicle_step(state, forces, 5.0, locked=False, **P).v != 0.0
