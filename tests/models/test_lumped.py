"""Lumped LuGre: the exact held-input step against a 40-digit exact solution."""

import math

import numpy as np
import pytest
import reference

from tirefriction.fmi.interface import LUGRE_LUMPED
from tirefriction.models.lumped import (
    lumped_lugre_friction,
    lumped_lugre_rate,
    lumped_lugre_steady_state,
    lumped_lugre_step,
)
from tirefriction.scenarios import STIFF_TIRE

DEFAULT = LUGRE_LUMPED.default_parameters()
STIFF = dict(DEFAULT, **STIFF_TIRE, kappa=3.0)
DAMPED = dict(DEFAULT, v_d=2.0)  # sigma1*exp(-(vr/v_d)^2): from sigma1 to 0 over the inputs' |vr| <= 30 m/s
STEPS = [1e-6, 1e-4, 1e-3, 1e-2, 0.1, 1.0]


def held_inputs(seed, h, n=25):
    """Random held inputs with braking, driving, sign reversals and |vr| up to 30 m/s."""
    rng = np.random.default_rng(seed)
    v = rng.uniform(-5.0, 40.0, n)
    omega = (v + rng.uniform(-30.0, 30.0, n)) / 0.3
    return [(h, v[i], omega[i], rng.uniform(100.0, 6000.0)) for i in range(n)]


def run_model(inputs, p):
    z, rows = 0.0, []
    for h, v, omega, Fn in inputs:
        z_start = z
        z, mu_mean = lumped_lugre_step(z_start, v, omega, h, **p)
        rows.append((z, Fn * lumped_lugre_friction(z, v, omega, **p)[1], Fn * mu_mean))
    return rows


@pytest.mark.parametrize("p", [DEFAULT, STIFF, DAMPED], ids=["default", "stiff", "damped"])
@pytest.mark.parametrize("h", STEPS)
def test_exact_for_any_step(p, h):
    inputs = held_inputs(seed=int(h * 1e6) + 7, h=h)
    for got, exact in zip(run_model(inputs, p), reference.lumped_run(inputs, p)):
        # z = z0*exp(-ah) + vr*h*phi1(ah): a few roundings of terms bounded by the force scale
        # (sigma0*|z| <= mu_s/theta ~ 2), so 1e-9 relative with an absolute floor of 1e-13 on F/Fn
        z_scale = 2.0 / p["sigma0"]
        assert got[0] == pytest.approx(exact[0], rel=1e-9, abs=1e-13 * z_scale)
        assert got[1] == pytest.approx(exact[1], rel=1e-9, abs=1e-10)
        assert got[2] == pytest.approx(exact[2], rel=1e-9, abs=1e-10)


@pytest.mark.parametrize("h", [1e-8, 1e-6, 1e-4])
def test_step_mean_has_no_cancellation_near_steady_state(h):
    # z0 within 0.1 % of the steady state, sigma1 at the top of its range: the sigma1 term of the
    # mean must not come from (z_end - z0)/h
    p = dict(DEFAULT, sigma1=1e5)
    z_ss = lumped_lugre_steady_state(20.0, 60.0, **dict(p, sigma2=0.0)) / p["sigma0"]
    inputs = [(1.0, 20.0, 60.0, 1.0), (h, 20.0, 60.0, 1.0)]
    exact = reference.lumped_run(inputs, p)
    z1, _ = lumped_lugre_step(0.0, 20.0, 60.0, 1.0, **p)
    assert z1 == pytest.approx(z_ss, rel=1e-3)
    _, mu_mean = lumped_lugre_step(z1, 20.0, 60.0, h, **p)
    assert mu_mean == pytest.approx(exact[1][2], rel=1e-9)


def test_stiffest_decay_is_stable():
    # a = theta*sigma0*|vr|/g ~ 181.54*30/0.8 ~ 7e3 1/s: a*h = 7e3 at h = 1 s
    z, _ = lumped_lugre_step(0.0, 30.0, 0.0, 1.0, **STIFF)
    vr = -30.0
    assert z == pytest.approx(
        lumped_lugre_steady_state(30.0, 0.0, **dict(STIFF, sigma2=0.0)) / STIFF["sigma0"], rel=1e-14
    )
    assert abs(z) < abs(vr)


def test_standstill_holds_state():
    z, mu_mean = lumped_lugre_step(1e-3, 0.0, 0.0, 0.5, **DEFAULT)
    assert z == 1e-3
    assert mu_mean == DEFAULT["sigma0"] * 1e-3


@pytest.mark.parametrize("p", [STIFF, dict(STIFF, v_d=0.3)], ids=["stiff", "damped"])
def test_steady_state_closed_form(p):
    # the end of a long held step is the steady state F/Fn = sigma0*vr/a + sigma2*vr (dz/dt = 0:
    # no damping term, whatever v_d)
    for v, omega in [(20.0, 60.0), (20.0, 70.0), (1.0, 0.0), (0.0, 5.0)]:
        z, _ = lumped_lugre_step(0.0, v, omega, 100.0, **p)
        assert lumped_lugre_friction(z, v, omega, **p)[1] == pytest.approx(
            lumped_lugre_steady_state(v, omega, **p), rel=1e-12
        )


def test_damped_force_of_a_held_step_closed_form():
    # z(t) = z_ss + (z0 - z_ss)*exp(-a*t), dz/dt = vr - a*z,
    # F/Fn = sigma0*z + sigma1*exp(-(vr/v_d)^2)*dz/dt + sigma2*vr
    p = DAMPED
    for v, omega, z0, t in [(20.0, 60.0, 0.0, 1e-3), (20.0, 66.0, 0.01, 5e-3), (10.0, 40.0, -0.005, 0.02)]:
        vr = p["r"] * omega - v
        g = p["mu_c"] + (p["mu_s"] - p["mu_c"]) * math.exp(-(abs(vr / p["v_s"]) ** p["alpha"]))
        a = p["theta"] * p["sigma0"] * abs(vr) / g
        z = vr / a + (z0 - vr / a) * math.exp(-a * t)
        expected = p["sigma0"] * z + p["sigma1"] * math.exp(-((vr / p["v_d"]) ** 2)) * (vr - a * z) + p["sigma2"] * vr
        z_end, _ = lumped_lugre_step(z0, v, omega, t, **p)
        # terms of size <= sigma1*|vr| ~ 10, each to a few roundings
        assert lumped_lugre_friction(z_end, v, omega, **p)[1] == pytest.approx(expected, rel=1e-12, abs=1e-13)


def test_zero_v_d_is_the_constant_damping_bit_for_bit():
    # v_d = 0: the seed's F/Fn = sigma0*z + sigma1*dz/dt + sigma2*vr, and the same numbers as the
    # limit v_d -> inf (where (vr/v_d)^2 underflows to 0 and the factor is exp(0) = 1)
    far = dict(DEFAULT, v_d=1e200)
    for h, v, omega, _ in held_inputs(seed=3, h=1e-3):
        z = 1e-3
        vr = DEFAULT["r"] * omega - v
        seed = (
            DEFAULT["sigma0"] * z
            + DEFAULT["sigma1"] * lumped_lugre_rate(z, v, omega, **DEFAULT)
            + DEFAULT["sigma2"] * vr
        )
        assert lumped_lugre_friction(z, v, omega, **DEFAULT)[1] == seed
        assert lumped_lugre_friction(z, v, omega, **far) == lumped_lugre_friction(z, v, omega, **DEFAULT)
        assert lumped_lugre_step(z, v, omega, h, **far) == lumped_lugre_step(z, v, omega, h, **DEFAULT)


@pytest.mark.parametrize("h", [1e300, 1e306, 1.7e308])
def test_step_longer_than_overflow_reaches_steady_state(h):
    """a*h overflows: the limit of the exact step, z = vr/a, for the end value and the mean."""
    v, omega = 20.0, 50.0
    z, mu_mean = lumped_lugre_step(0.0, v, omega, h, **DEFAULT)
    steady = lumped_lugre_steady_state(v, omega, **DEFAULT)
    assert lumped_lugre_friction(z, v, omega, **DEFAULT)[1] == pytest.approx(steady, rel=1e-12)
    assert mu_mean == pytest.approx(steady, rel=1e-12)
