"""phi1, phi2 and the exponential cell weight against 40-digit evaluations of their definitions."""
import mpmath as mp
import pytest

from tirefriction.numerics import exponential_cell_weight, phi1, phi2

ARGUMENTS = [0.0, 1e-300, 1e-12, 1e-6, 1e-3, 0.05, 0.0999, 0.1, 0.1001, 0.5, 1.0, 3.0, 30.0, 1e3, 1e8, 1e300]


def reference(name, x):
    x = mp.mpf(x)
    if name == "phi1":
        return mp.mpf(1) if x == 0 else -mp.expm1(-x) / x
    if name == "phi2":
        return mp.mpf(0.5) if x == 0 else (x + mp.expm1(-x)) / x**2
    return mp.mpf(0.5) if x == 0 else -1 / mp.expm1(-x) - 1 / x


@pytest.mark.parametrize("name, function", [("phi1", phi1), ("phi2", phi2),
                                            ("weight", exponential_cell_weight)])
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
