"""Dahl: exact held-input steps against a 40-digit solution (beta = 1) and a converged Radau solve."""

import numpy as np
import pytest
import reference

from tirefriction.fmi.interface import DAHL
from tirefriction.models.dahl import dahl_friction, dahl_step

DEFAULT = DAHL.default_parameters()
STEPS = [1e-6, 1e-4, 1e-3, 1e-2, 0.1, 1.0]


def held_inputs(seed, h, n=20):
    rng = np.random.default_rng(seed)
    v = rng.uniform(-5.0, 40.0, n)
    omega = (v + rng.uniform(-30.0, 30.0, n)) / DEFAULT["r"]
    return [(h, v[i], omega[i], 3000.0) for i in range(n)]


def run_model(inputs, p):
    z, rows = 0.0, []
    for h, v, omega, Fn in inputs:
        z, mu_mean = dahl_step(z, v, omega, h, **p)
        rows.append((z, Fn * dahl_friction(z, v, omega, **p)[1], Fn * mu_mean))
    return rows


@pytest.mark.parametrize("sigma0", [40.0, 181.54, 1e4])
@pytest.mark.parametrize("h", STEPS)
def test_beta1_exact_for_any_step(sigma0, h):
    p = dict(DEFAULT, sigma0=sigma0)
    inputs = held_inputs(int(h * 1e6) + int(sigma0), h)
    for got, exact in zip(run_model(inputs, p), reference.dahl_run_beta1(inputs, p)):
        floor = 1e-13 * p["mu_c"] / sigma0  # rounding of terms bounded by the saturation z
        assert got[0] == pytest.approx(exact[0], rel=1e-9, abs=floor)
        assert got[1] == pytest.approx(exact[1], rel=1e-9, abs=1e-9)
        assert got[2] == pytest.approx(exact[2], rel=1e-9, abs=1e-9)


@pytest.mark.parametrize("sigma0", [40.0, 181.54, 1e4])
@pytest.mark.parametrize("beta", [0.3, 0.5, 0.9, 1.0001, 1.5, 2.0, 3.0])
@pytest.mark.parametrize("h", [1e-5, 1e-3, 1e-2, 0.1, 1.0])
def test_any_beta_satisfies_the_implicit_solution(sigma0, beta, h):
    p = dict(DEFAULT, beta=beta, sigma0=sigma0)
    z = 0.0
    for _, v, omega, _ in held_inputs(int(h * 1e5) + int(beta * 10), h, n=4):
        z_end, mu_mean = dahl_step(z, v, omega, h, **p)
        z_ref, z_mean_ref = reference.dahl_check_step(z, z_end, h, p["r"] * omega - v, p)
        # exact to rounding; the reference solves the implicit solution by 40-digit quadrature and Newton
        assert z_end == pytest.approx(z_ref, rel=1e-9, abs=1e-15)
        assert mu_mean / p["sigma0"] == pytest.approx(z_mean_ref, rel=1e-9, abs=1e-15)
        z = z_end


@pytest.mark.parametrize("beta", [0.5, 1.0, 2.0])
def test_saturates_at_coulomb_force(beta):
    p = dict(DEFAULT, beta=beta)
    for vr_sign in (1.0, -1.0):
        z, _ = dahl_step(0.0, 10.0, (10.0 + vr_sign) / p["r"], 1e3, **p)
        assert p["sigma0"] * z == pytest.approx(vr_sign * p["mu_c"], rel=1e-12 if beta <= 1 else 2e-3)


def test_sub_saturation_rise_for_beta_below_one_reaches_coulomb_in_finite_time():
    # beta < 1: w = 1 - sigma0*z/mu_c reaches 0 at t* = |w0|**(1-beta) / ((1-beta)*k)
    p = dict(DEFAULT, beta=0.5)
    k = p["sigma0"] * 1.0 / p["mu_c"]  # vr = 1 m/s
    t_star = 1.0 / (0.5 * k)
    z, _ = dahl_step(0.0, 0.0, 1.0 / p["r"], 1.0001 * t_star, **p)
    assert z == p["mu_c"] / p["sigma0"]
    z, _ = dahl_step(0.0, 0.0, 1.0 / p["r"], 0.9999 * t_star, **p)
    assert z < p["mu_c"] / p["sigma0"]


def test_standstill_and_reversal():
    z, mu_mean = dahl_step(0.005, 0.0, 0.0, 1.0, **DEFAULT)
    assert (z, mu_mean) == (0.005, DEFAULT["sigma0"] * 0.005)
    z, _ = dahl_step(0.0125, 10.0, 0.0, 1e3, **DEFAULT)  # from +saturation to -saturation
    assert z == pytest.approx(-0.0125, rel=1e-14)


@pytest.mark.parametrize("beta", [0.4, 1.0, 2.0, 2.5])
@pytest.mark.parametrize("h", [1e300, 1.7e308])
def test_step_longer_than_overflow_saturates(beta, h):
    """k*h overflows: the limit of the exact step, z = mu_c/sigma0*sgn(vr), end value and mean."""
    p = dict(DEFAULT, beta=beta)
    z, mu_mean = dahl_step(0.0, 20.0, 50.0, h, **p)
    assert dahl_friction(z, 20.0, 50.0, **p)[1] == pytest.approx(-p["mu_c"], rel=1e-12)
    assert mu_mean == pytest.approx(-p["mu_c"], rel=1e-12)
