"""Accurate elementary functions for exact steps of linear ODEs with held inputs.

phi1(x) = (1 - exp(-x)) / x and phi2(x) = (x - 1 + exp(-x)) / x**2 are the
exponential-integrator functions: for dz/dt = b - a*z held over a step h,
z(h) = z0*exp(-a*h) + b*h*phi1(a*h) and the mean of z over the step is
z0*phi1(a*h) + b*h*phi2(a*h).  Both are computed without cancellation, to a few ulp.
"""
import math

# Taylor coefficients (-1)**k / (k+2)! of phi2; 18 terms: truncation < 1e-17 for x < 1
_PHI2_SERIES = tuple((-1) ** k / math.factorial(k + 2) for k in range(18))


def phi1(x: float) -> float:
    """(1 - exp(-x)) / x for x >= 0, with phi1(0) = 1."""
    if x == 0.0:
        return 1.0
    if math.isinf(x):
        return 0.0
    return -math.expm1(-x) / x


def phi2(x: float) -> float:
    """(x - 1 + exp(-x)) / x**2 for x >= 0, with phi2(0) = 1/2."""
    if x < 1.0:
        result = 0.0
        for coefficient in reversed(_PHI2_SERIES):
            result = result * x + coefficient
        return result
    return (1.0 - phi1(x)) / x  # no cancellation: phi1(x) <= 0.64 here


def exponential_cell_weight(x: float) -> float:
    """Mean over [0, 1] of w(s) = (1 - exp(-x*s)) / (1 - exp(-x)), i.e. phi2(x)/phi1(x).

    w is the interpolant between two nodes that is exact for profiles A + B*exp(-x*s);
    the weight goes from 1/2 (linear, x = 0) to 1 (x -> infinity).
    """
    if math.isinf(x):
        return 1.0
    return phi2(x) / phi1(x)
