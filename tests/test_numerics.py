"""phi1, phi2, the exponential cell weight and the Poisson probability against 40-digit evaluations of their definitions."""
import mpmath as mp
import numpy as np
import pytest

from tirefriction.numerics import exponential_cell_weight, phi1, phi2, poisson_pmf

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


@pytest.mark.parametrize("x", [1e-5, 0.3, 7.5, 99.9, 1e3, 9999.5])
def test_poisson_pmf_against_mpmath(x):
    """Loader's form: relative error of a few ulp of the deviance terms k*|ln(k/x)| + x + k
    (rounding of the exponent), about 1e-16 near the mode."""
    k = np.unique(np.concatenate([np.arange(60), np.linspace(0, 3 * x + 100, 200).astype(int)]))
    got = poisson_pmf(k, x)
    for kk, value in zip(k, got):
        exact = mp.exp(int(kk) * mp.log(x) - x - mp.loggamma(int(kk) + 1))
        if exact < 1e-300:
            assert value < 1e-290
            continue
        terms = int(kk) * abs(np.log(kk / x)) + x + kk if kk > 0 else x
        tolerance = 1e-15 + 4 * 2.2e-16 * terms
        assert abs(value - float(exact)) <= tolerance * float(exact), (kk, value, exact)
