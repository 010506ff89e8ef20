"""Distributed LuGre: steady state, transient convergence and time-exactness of the patch scheme."""
import math

import numpy as np
import pytest
import reference
from scipy.linalg import expm

from tirefriction.distributed import (PatchState, distributed_lugre_friction,
                                      distributed_lugre_response_from_rest, distributed_lugre_steady_state,
                                      distributed_lugre_step, patch_at_rest)
from tirefriction.interface import LUGRE_DISTRIBUTED, STIFF_TIRE
from tirefriction.kinematics import speeds_from_slip, stribeck

DEFAULT = LUGRE_DISTRIBUTED.default_parameters()
STIFF = dict(DEFAULT, **STIFF_TIRE)
SLIPS = [s for s in np.round(np.linspace(-0.9, 0.9, 19), 12) if s != 0.0]


def friction_after(steps, p, state=None):
    """F/Fn at the end of held steps [(h, v, omega), ...] from rest (or from a patch state)."""
    state = patch_at_rest(p["N"]) if state is None else state
    for h, v, omega in steps:
        state, _ = distributed_lugre_step(state, v, omega, h, **p)
    return distributed_lugre_friction(state, v, omega, **p)[1], state


@pytest.mark.parametrize("p", [DEFAULT, STIFF], ids=["default", "stiff"])
@pytest.mark.parametrize("braking", [True, False], ids=["braking-formula", "driving-formula"])
@pytest.mark.parametrize("speed", [1.0, 5.0, 20.0, 40.0])
def test_steady_state_matches_closed_form(p, braking, speed):
    for slip in SLIPS:
        v, omega = speeds_from_slip(slip, speed, p["r"], braking)
        mu, _ = friction_after([(1e3, v, omega)], p)
        # target: 0.1 %; the fitted scheme's nodal steady state and cell rule are exact, so the
        # only error is rounding (N terms of size <= mu_s)
        assert mu == pytest.approx(reference.distributed_steady_state(v, omega, p), rel=1e-10, abs=1e-13)
        assert distributed_lugre_steady_state(v, omega, **p) == pytest.approx(mu, rel=1e-10, abs=1e-13)


def test_response_from_rest_closed_form_against_quadrature():
    for v, omega in [(20.0, 60.0), (20.0, 70.0), (5.0, 0.0), (30.0, 40.0)]:
        for t in [1e-4, 2e-3, 0.01, 0.02, 0.5]:
            exact = reference.distributed_from_rest(t, v, omega, DEFAULT)
            closed = distributed_lugre_response_from_rest(t, v, omega, **DEFAULT)[1]
            assert closed == pytest.approx(exact, rel=1e-11, abs=1e-13)


def convergence(v, omega, t, p, cells=(50, 100, 200, 400, 800)):
    exact = distributed_lugre_response_from_rest(t, v, omega, **p)[1]
    errors = [abs(friction_after([(t, v, omega)], dict(p, N=n))[0] - exact) for n in cells]
    orders = [math.log2(errors[i] / errors[i + 1]) for i in range(len(errors) - 1)]
    return errors, orders


@pytest.mark.parametrize("v, omega, t", [(20.0, 60.0, 0.002), (20.0, 60.0, 0.005),
                                         (18.0, 70.0, 0.004), (30.0, 50.0, 0.003)])
def test_transient_converges_at_first_order(v, omega, t):
    # the transient has a kink at the front zeta = c*t; exponentially fitted upwind is first order
    errors, orders = convergence(v, omega, t, DEFAULT)
    assert all(e1 < e0 for e0, e1 in zip(errors, errors[1:]))
    assert min(orders[1:]) > 0.9
    assert errors[1] < 0.01 * abs(distributed_lugre_response_from_rest(t, v, omega, **DEFAULT)[1])


def test_step_is_exact_in_time():
    # exp(A*h) of the semi-discrete system: one step of H equals m steps of H/m and equals the
    # dense matrix exponential (scipy.linalg.expm) of the bidiagonal system
    p = dict(STIFF, N=12)
    v, omega, H = 20.0, 55.0, 0.004
    z0 = np.linspace(-1e-3, 2e-3, 12)
    one, _ = distributed_lugre_step(PatchState(z0), v, omega, H, **p)
    many = PatchState(z0)
    for _ in range(16):
        many, _ = distributed_lugre_step(many, v, omega, H / 16, **p)
    np.testing.assert_allclose(many.z, one.z, rtol=1e-12, atol=1e-17)

    vr = p["r"] * omega - v
    a0 = p["theta"] * p["sigma0"] * abs(vr) / stribeck(vr, p["mu_c"], p["mu_s"], p["v_s"], p["alpha"])
    lam = a0 * (p["L"] / 12) / abs(p["r"] * omega)
    b = a0 / math.expm1(lam)
    A = np.diag(np.full(12, -(a0 + b))) + np.diag(np.full(11, b), -1)
    augmented = np.zeros((13, 13))
    augmented[:12, :12] = A * H
    augmented[:12, 12] = vr * H
    dense = (expm(augmented) @ np.append(z0, 1.0))[:12]
    np.testing.assert_allclose(one.z, dense, rtol=1e-11, atol=1e-17)


@pytest.mark.parametrize("p", [DEFAULT, STIFF], ids=["default", "stiff"])
@pytest.mark.parametrize("H", [1e-8, 1e-4, 0.01])
def test_step_mean_is_the_exact_impulse(p, H):
    # a profile loaded under other inputs, then one held step: the step mean equals the mean of
    # the force over 2000 exact sub-steps (midpoint rule on the sub-step means is exact per sub-step)
    z0 = friction_after([(0.003, 20.0, 62.0)], p)[1]
    v, omega, m = 18.0, 20.0, 2000
    _, mean_one = distributed_lugre_step(z0, v, omega, H, **p)
    state, means = z0, []
    for _ in range(m):
        state, mean = distributed_lugre_step(state, v, omega, H / m, **p)
        means.append(mean)
    assert np.mean(means) == pytest.approx(mean_one, rel=1e-10)
    # and the mean lies between the forces at the start and at the end of the step (the force is
    # monotone in time here)
    start = distributed_lugre_friction(PatchState(z0.z, state.lam), v, omega, **p)[1]
    end = distributed_lugre_friction(state, v, omega, **p)[1]
    assert min(start, end) - 1e-12 <= mean_one <= max(start, end) + 1e-12


def test_nearly_locked_wheel_is_finite():
    for omega in (1e-2, 1e-5, 1e-300):
        mu, state = friction_after([(1e-3, 20.0, omega), (1.0, 20.0, omega)], STIFF)
        assert np.all(np.isfinite(state.z))
        assert mu == pytest.approx(reference.distributed_steady_state(20.0, omega, STIFF), rel=1e-9)


def test_unconditionally_stable_maximum_principle():
    # stiff parameters, huge N and steps: the profile never leaves the envelope of the steady
    # deflections |vr/a0| of the inputs applied (the step map is a max-norm contraction)
    rng = np.random.default_rng(3)
    p = dict(STIFF, N=1000)
    state = patch_at_rest(p["N"])
    bound = 0.0
    for h in rng.choice([1e-6, 1e-3, 0.1, 1.0, 10.0], 30):
        v = rng.uniform(0.0, 40.0)
        omega = (v + rng.uniform(-30.0, 30.0)) / p["r"]
        vr = p["r"] * omega - v
        bound = max(bound, stribeck(vr, p["mu_c"], p["mu_s"], p["v_s"], p["alpha"]) / (p["theta"] * p["sigma0"]))
        state, mu_mean = distributed_lugre_step(state, v, omega, h, **p)
        assert np.all(np.isfinite(state.z)) and math.isfinite(mu_mean)
        assert np.max(np.abs(state.z)) <= bound * (1 + 1e-12)


def test_standstill_and_locked_wheel():
    moving = friction_after([(0.004, 20.0, 60.0)], DEFAULT)[1]
    held, mu_mean = distributed_lugre_step(moving, 0.0, 0.0, 1.0, **DEFAULT)
    assert held is moving
    assert mu_mean == distributed_lugre_friction(moving, 0.0, 0.0, **DEFAULT)[1]
    # locked wheel sliding: no transport, every node relaxes like a lumped bristle
    mu, _ = friction_after([(10.0, 10.0, 0.0)], DEFAULT)
    assert mu == pytest.approx(reference.distributed_steady_state(10.0, 1e-300, DEFAULT), rel=1e-12)


def test_single_cell():
    p = dict(DEFAULT, N=1)
    mu, _ = friction_after([(10.0, 20.0, 60.0)], p)
    assert mu == pytest.approx(distributed_lugre_steady_state(20.0, 60.0, **p), rel=1e-12)


@pytest.mark.parametrize("h", [1e300, 1.7e308])
def test_step_longer_than_overflow_reaches_steady_state(h):
    """b*h and a0*h overflow: the Poisson weights vanish and the patch takes its steady profile."""
    state, mu_mean = distributed_lugre_step(patch_at_rest(DEFAULT["N"]), 20.0, 50.0, h, **DEFAULT)
    steady = distributed_lugre_steady_state(20.0, 50.0, **DEFAULT)
    assert distributed_lugre_friction(state, 20.0, 50.0, **DEFAULT)[1] == pytest.approx(steady, rel=1e-12)
    assert mu_mean == pytest.approx(steady, rel=1e-12)
