"""The ABS controller: the modulator's exact solution, the rules and the sampling."""

import math

import pytest
from scipy.integrate import solve_ivp

from tirefriction.fmi.interface import ABS
from tirefriction.models.abs_control import (
    BUILD,
    HOLD,
    RELEASE,
    WheelMemory,
    controller_at_rest,
    controller_step,
    decide_wheel,
    modulate,
)

P = ABS.default_parameters()


@pytest.mark.parametrize("T, target", [(0.0, 2000.0), (1500.0, 1400.0), (2000.0, 0.0), (100.0, 0.0)])
def test_the_modulator_is_the_exact_solution_of_the_rate_limited_lag(T, target):
    rates = {"tau": P["tau"], "rate_build": P["rate_build"], "rate_release": P["rate_release"]}

    def rate(t, y):
        return [min(max((target - y[0]) / rates["tau"], -rates["rate_release"]), rates["rate_build"])]

    for t in (0.003, 0.05, 0.4):
        expected = solve_ivp(rate, (0, t), [T], rtol=1e-12, atol=1e-10, max_step=1e-4).y[0, -1]
        assert math.isclose(modulate(T, target, t, **rates), expected, rel_tol=1e-8, abs_tol=1e-7)


def wheel_at(slip: float, v: float = 20.0) -> float:
    return v * (1.0 - slip) / P["r"]


def decide(phase: int, memory: WheelMemory, slip: float, estimate: float, v: float = 20.0):
    """decide_wheel with the period's slip and the tire torque estimate M = memory.torque + J*alpha."""
    alpha = (estimate - memory.torque) / P["J"]
    omega = wheel_at(slip, v)
    return decide_wheel(phase, memory, v, omega, omega - alpha * P["T_s"], 999.0, True, P)


def test_the_tire_torque_estimate_is_the_wheels_equation_of_motion():
    """M = T(t_prev) + J*alpha at the mean slip of the two periods: a wheel whose mean speed falls
    by 1 rad/s over T_s under 1000 N m feels 1000 - J/T_s of tire torque."""
    omega = wheel_at(0.05)
    _, memory = decide_wheel(BUILD, WheelMemory(torque=1000.0, slip=0.04), 20.0, omega, omega + 1.0, 1200.0, True, P)
    assert memory.peak == pytest.approx(1000.0 - P["J"] / P["T_s"])
    assert memory.peak_slip == pytest.approx(0.045)
    assert memory.torque == 1200.0 and memory.slip == pytest.approx(0.05)


def test_the_rules():
    """Release where the estimate has fallen past its peak, fast in the slip; not where it falls
    slowly (a load moving to the other axle) or rises (a tire whose grip rises up to lock: it locks);
    hold on a fast wheel deceleration above slip_hold_min; once a peak was passed, apply again below
    max(slip_reapply, reapply_fraction * the slip of that peak)."""
    built = WheelMemory(torque=1500.0, slip=0.12, peak=1500.0, peak_slip=0.1)
    phase, memory = decide(BUILD, built, 0.2, 1500.0 * 0.85)
    assert phase == RELEASE and memory.passed == 1.0 and memory.peak == 0.0 and memory.passed_slip == 0.1
    assert decide(BUILD, built, 0.2, 1500.0 * (1.0 - 0.6 * P["peak_drop"]))[0] == BUILD  # within peak_drop
    slow = built._replace(slip=0.85)  # 8 % down over 0.78 of slip: slower than peak_slope
    assert decide(BUILD, slow, 0.9, 1500.0 * 0.92)[0] == HOLD  # r*alpha = -30 m/s2: hold, no release
    phase, memory = decide(BUILD, built._replace(torque=1800.0), 0.15, 1600.0)
    assert phase == HOLD and memory.peak == pytest.approx(1600.0) and memory.peak_slip == pytest.approx(0.135)
    assert decide(BUILD, built._replace(torque=1800.0), 0.15, 1790.0)[0] == BUILD  # a slow deceleration
    # the same deceleration at a mean slip up to slip_hold_min: the brake's first bite, no hold
    rolling = WheelMemory(torque=1800.0, slip=0.0)
    assert decide(BUILD, rolling, 2.0 * P["slip_hold_min"], 1600.0)[0] == BUILD
    assert decide(BUILD, rolling, 2.2 * P["slip_hold_min"], 1600.0)[0] == HOLD
    # spinning up, the estimate is no peak
    assert decide(BUILD, built._replace(torque=1000.0), 0.05, 1700.0)[1].peak == 1500.0
    released = WheelMemory(torque=500.0, slip=0.4, passed=1.0)
    assert decide(RELEASE, released, 0.35, 600.0)[0] == HOLD  # the wheel spins up
    assert decide(RELEASE, released, 0.45, 400.0)[0] == RELEASE
    assert decide(RELEASE, released, 0.5 * P["slip_reapply"], 400.0)[0] == HOLD
    held = released._replace(slip=0.12)
    assert decide(HOLD, held, 0.9 * P["slip_reapply"], 500.0)[0] == BUILD
    assert decide(HOLD, held, 1.1 * P["slip_reapply"], 500.0)[0] == HOLD  # not below slip_reapply
    assert decide(HOLD, held._replace(passed=0.0), 0.15, 500.0)[0] == BUILD  # no peak passed yet
    far = held._replace(passed_slip=0.3)  # a peak passed at a slip of 0.3: apply again below 0.15
    assert P["reapply_fraction"] * 0.3 > P["slip_reapply"]
    assert decide(HOLD, far, 0.99 * P["reapply_fraction"] * 0.3, 500.0)[0] == BUILD
    assert decide(HOLD, far, 1.01 * P["reapply_fraction"] * 0.3, 500.0)[0] == HOLD
    assert decide(HOLD, held._replace(passed_slip=0.1), 1.1 * P["slip_reapply"], 500.0)[0] == HOLD  # slip_reapply
    assert decide(HOLD, held, 0.02, 500.0 - 2.0 * P["decel_hold"] * P["J"] / P["r"])[0] == HOLD  # decelerating
    # below v_min: off, nothing kept
    phase, memory = decide(RELEASE, released, 0.5, 400.0, v=0.5 * P["v_min"])
    assert phase == BUILD and memory == WheelMemory(999.0)
    omega = wheel_at(0.5)  # at rest with v_min = 0: off, nothing but finite numbers kept
    assert decide_wheel(HOLD, released, 0.0, omega, omega, 999.0, True, dict(P, v_min=0.0)) == (
        BUILD,
        WheelMemory(999.0),
    )


def test_decisions_come_at_sample_instants_from_the_period_means_whatever_the_steps():
    """Wheels locked at 20 m/s from the start (no peak passed: the brakes build on); steps of T_s/4
    and one step of 3*T_s give the same decisions and torques."""
    omegas, v, demands = (0.0, 0.0, 60.0, 60.0), 20.0, (2000.0,) * 4
    fine = controller_at_rest()
    for k in range(12):
        fine = controller_step(fine, omegas, v, demands, k * P["T_s"] / 4, P["T_s"] / 4, **P)
    coarse = controller_step(controller_at_rest(), omegas, v, demands, 0.0, 3 * P["T_s"], **P)
    assert fine.sample == coarse.sample == 3
    assert fine.phase == coarse.phase == (BUILD,) * 4
    for a, b in zip(fine.torque, coarse.torque):
        assert math.isclose(a, b, rel_tol=1e-12)
    for a, b in zip(fine.memory, coarse.memory):
        assert all(math.isclose(x, y, rel_tol=1e-12, abs_tol=1e-12) for x, y in zip(a, b))
    built = modulate(
        0.0, 2000.0, 3 * P["T_s"], tau=P["tau"], rate_build=P["rate_build"], rate_release=P["rate_release"]
    )
    assert math.isclose(coarse.torque[0], built, rel_tol=1e-12)


def test_a_change_of_the_sample_period_lays_the_instants_anew():
    """Defaults for 2 s (200 periods), then T_s = 1e-4: the next 1 ms is 10 periods of the new T_s
    from the last instant at 2 s, where the instants of the old count would lie 1.98 s back."""
    omegas, v, demands = (80.0,) * 4, 25.0, (1000.0,) * 4
    state = controller_step(controller_at_rest(), omegas, v, demands, 0.0, 2.0, **P)
    assert state.sample == 200 and state.period == P["T_s"]
    fine = dict(P, T_s=1e-4)
    state = controller_step(state, omegas, v, demands, 2.0, 1e-3, **fine)
    assert state.sample == 210 and state.period == 1e-4 and state.elapsed == pytest.approx(0.0, abs=1e-12)
    assert state.origin + state.sample * 1e-4 == pytest.approx(2.001, rel=1e-12)
    # a period under way longer than the new T_s ends at the step's start
    state = controller_step(controller_at_rest(), omegas, v, demands, 0.0, 0.005, **P)
    state = controller_step(state, omegas, v, demands, 0.005, 1e-3, **fine)
    assert state.sample == 11 and state.origin + state.sample * 1e-4 == pytest.approx(0.006, rel=1e-12)
