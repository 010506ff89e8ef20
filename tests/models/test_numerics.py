"""phi1, phi2, phi3, the exponential cell weight and the divided differences of exp against
high-precision evaluations of their definitions."""

import mpmath as mp
import numpy as np
import pytest

from tirefriction.models.numerics import (
    exp_divided_difference,
    exponential_cell_weight,
    phi1,
    phi2,
    phi3,
    power_moments,
    relaxation_integrals,
    simplex_integrals,
)

ARGUMENTS = [0.0, 1e-300, 1e-12, 1e-6, 1e-3, 0.05, 0.0999, 0.1, 0.1001, 0.5, 1.0, 3.0, 30.0, 1e3, 1e8, 1e300]


def reference(name, x):
    x = mp.mpf(x)
    if name == "phi1":
        return mp.mpf(1) if x == 0 else -mp.expm1(-x) / x
    if name == "phi2":
        return mp.mpf(0.5) if x == 0 else (x + mp.expm1(-x)) / x**2
    return mp.mpf(0.5) if x == 0 else -1 / mp.expm1(-x) - 1 / x


@pytest.mark.parametrize("name, function", [("phi1", phi1), ("phi2", phi2), ("weight", exponential_cell_weight)])
@pytest.mark.parametrize("x", ARGUMENTS)
def test_accurate_to_a_few_ulp(name, function, x):
    with mp.workdps(700):  # enough digits for the cancellation in the definitions at x = 1e-300
        exact = reference(name, x)
    # all three are smooth, positive and free of cancellation as implemented: 4 ulp
    assert abs(function(x) - float(exact)) <= 4 * 2.2e-16 * float(exact)


def test_limits_at_infinity():
    assert phi1(float("inf")) == 0.0
    assert phi2(float("inf")) == 0.0
    assert exponential_cell_weight(float("inf")) == 1.0


def simplex_reference(points):
    """exp[x_0, ..., x_n] by its definition (recursive divided differences) at 160 digits, with
    repeated points separated by 1e-35 (which moves the value by ~1e-35)."""
    with mp.workdps(160):
        xs = [mp.mpf(x) + mp.mpf(10) ** -35 * i for i, x in enumerate(points)]

        def dd(xs):
            return mp.exp(xs[0]) if len(xs) == 1 else (dd(xs[1:]) - dd(xs[:-1])) / (xs[-1] - xs[0])

        return dd(xs)


@pytest.mark.parametrize("x", ARGUMENTS[:-1])
def test_phi3_and_its_limits(x):
    with mp.workdps(700):
        X = mp.mpf(x)
        exact = mp.mpf(1) / 6 if x == 0 else (X**2 / 2 - X - mp.expm1(-X)) / X**3
    assert abs(phi3(x) - float(exact)) <= 8 * 2.2e-16 * float(exact)
    assert relaxation_integrals(float("inf"), 1.0) == (0.0, 0.0, 0.0)
    assert relaxation_integrals(1e300, 1e300) == (1e-300, 1e-300, 0.5e-300)


def test_divided_differences_of_exp():
    # random point sets (repeats, zeros, spreads from 1e-8 to 1e3): a few ulp times the recursion's
    # loss, a factor <= 3 per level where the points are more than 1 apart
    rng = np.random.default_rng(5)
    for _ in range(400):
        n = int(rng.integers(1, 4))
        points = list(-rng.random(n + 1) * 10.0 ** rng.uniform(-8, 3))
        if rng.random() < 0.4:
            points[0] = 0.0
        if rng.random() < 0.3:
            points[-1] = points[-2]
        exact = simplex_reference(points)
        assert abs(exp_divided_difference(tuple(points)) - float(exact)) <= 1e-14 * float(exact)
    assert exp_divided_difference((0.0, -0.3)) == pytest.approx(phi1(0.3), rel=1e-15)
    assert exp_divided_difference((0.0, 0.0, 0.0, -2.0)) == pytest.approx(phi3(2.0), rel=1e-15)


@pytest.mark.parametrize(
    "x, q",
    [(0.0, 0.0), (1e-9, 0.5), (0.3, 0.3), (0.999, 0.01), (1.0, 1.0), (1.01, 0.2), (5.0, 5.0), (40.0, 1e-3), (1e4, 3e4)],
)
def test_simplex_integrals(x, q):
    triangle, tetrahedron = simplex_integrals(x, q)
    assert triangle == pytest.approx(float(simplex_reference([0.0, -x, -q])), rel=4e-15)
    assert tetrahedron == pytest.approx(float(simplex_reference([0.0, 0.0, -x, -q])), rel=4e-15)


@pytest.mark.parametrize("x", [0.0, 1e-9, 1e-3, 0.0099, 0.01, 0.0999, 0.1, 0.5, 0.999, 1.0, 2.9, 3.0, 30.0, 1e4])
def test_power_moments(x):
    # M_k(x) = integral over [0, 1] of v^k*exp(-x*v) dv, by 30-digit quadrature (split where the
    # integrand falls steeply)
    with mp.workdps(30):
        cuts = [0, min(1, mp.mpf(10) / x), 1] if x > 10 else [0, 1]
        exact = [mp.quad(lambda v, k=k: v**k * mp.exp(-x * v), cuts) for k in (1, 2, 3, 4)]
    for got, value in zip(power_moments(x), exact):
        assert got == pytest.approx(float(value), rel=8e-15)
