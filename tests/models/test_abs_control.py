"""The ABS controller: the modulator's exact solution, the rules and the sampling."""
import math

import pytest
from scipy.integrate import solve_ivp

from tirefriction.fmi.interface import ABS
from tirefriction.models.abs_control import (BUILD, HOLD, RELEASE, controller_at_rest, controller_step, modulate,
                                             next_phase)

P = ABS.default_parameters()


@pytest.mark.parametrize("T, target", [(0.0, 2000.0), (1500.0, 1400.0), (2000.0, 0.0), (100.0, 0.0)])
def test_the_modulator_is_the_exact_solution_of_the_rate_limited_lag(T, target):
    rates = dict(tau=P["tau"], rate_build=P["rate_build"], rate_release=P["rate_release"])

    def rate(t, y):
        return [min(max((target - y[0]) / rates["tau"], -rates["rate_release"]), rates["rate_build"])]
    for t in (0.003, 0.05, 0.4):
        expected = solve_ivp(rate, (0, t), [T], rtol=1e-12, atol=1e-10, max_step=1e-4).y[0, -1]
        assert math.isclose(modulate(T, target, t, **rates), expected, rel_tol=1e-8, abs_tol=1e-7)


def test_the_rules():
    thresholds = dict(slip_release=0.15, slip_reapply=0.08, decel_hold=15.0)
    assert next_phase(BUILD, 0.2, 0.0, **thresholds) == RELEASE
    assert next_phase(BUILD, 0.05, -20.0, **thresholds) == HOLD
    assert next_phase(BUILD, 0.05, -5.0, **thresholds) == BUILD
    assert next_phase(HOLD, 0.05, -5.0, **thresholds) == BUILD
    assert next_phase(HOLD, 0.1, -5.0, **thresholds) == HOLD
    assert next_phase(RELEASE, 0.3, -5.0, **thresholds) == RELEASE
    assert next_phase(RELEASE, 0.3, 5.0, **thresholds) == HOLD


def test_decisions_come_at_sample_instants_from_the_period_means_whatever_the_steps():
    """A wheel locked at 20 m/s: slip 1 in the first period, so the brake is released from T_s on;
    steps of T_s/4 and one step of 3*T_s give the same decisions and torques."""
    omegas, v, demands = (0.0, 0.0, 60.0, 60.0), 20.0, (2000.0,) * 4
    fine = controller_at_rest()
    for k in range(12):
        fine = controller_step(fine, omegas, v, demands, k * P["T_s"] / 4, P["T_s"] / 4, **P)
    coarse = controller_step(controller_at_rest(), omegas, v, demands, 0.0, 3 * P["T_s"], **P)
    assert fine.sample == coarse.sample == 3
    assert fine.phase == coarse.phase == (RELEASE, RELEASE, BUILD, BUILD)
    for a, b in zip(fine.torque, coarse.torque):
        assert math.isclose(a, b, rel_tol=1e-12)
    # the locked wheels: built over the first period, released over two
    built = modulate(0.0, 2000.0, P["T_s"], tau=P["tau"], rate_build=P["rate_build"], rate_release=P["rate_release"])
    released = modulate(built, 0.0, 2 * P["T_s"], tau=P["tau"], rate_build=P["rate_build"],
                        rate_release=P["rate_release"])
    assert math.isclose(coarse.torque[0], released, rel_tol=1e-12)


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
