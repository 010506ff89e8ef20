"""Accurate elementary functions for exact steps of linear ODEs with held inputs.

phi1(x) = (1 - exp(-x)) / x and phi2(x) = (x - 1 + exp(-x)) / x**2 are the
exponential-integrator functions: for dz/dt = b - a*z held over a step h,
z(h) = z0*exp(-a*h) + b*h*phi1(a*h) and the mean of z over the step is
z0*phi1(a*h) + b*h*phi2(a*h).  Both are computed without cancellation, to a few ulp, as is the
Poisson probability of the distributed patch's exact step.
"""
import math
import sys

import numpy as np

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


def relaxation_integrals(a: float, h: float) -> tuple[float, float]:
    """(h*phi1(a*h), h*phi2(a*h)) [s] for a >= 0: the weights of b in the end value and the mean of
    dz/dt = b - a*z over a step h; (1/a, 1/a) in the limit a*h -> infinity, where a*h overflows."""
    if math.isinf(a * h):
        return 1.0 / a, 1.0 / a
    return h * phi1(a * h), h * phi2(a * h)


def exponential_cell_weight(x: float) -> float:
    """Mean over [0, 1] of w(s) = (1 - exp(-x*s)) / (1 - exp(-x)), i.e. phi2(x)/phi1(x).

    w is the interpolant between two nodes that is exact for profiles A + B*exp(-x*s);
    the weight goes from 1/2 (linear, x = 0) to 1 (x -> infinity).
    """
    if math.isinf(x):
        return 1.0
    return phi2(x) / phi1(x)


# Stirling-formula error ln(n!) - ((n + 1/2)*ln(n) - n + ln(sqrt(2*pi))) for n = 1..15 (40-digit mpmath)
_STIRLING_ERRORS = (0.08106146679532726, 0.0413406959554093, 0.02767792568499834, 0.020790672103765093,
                    0.016644691189821193, 0.013876128823070748, 0.01189670994589177, 0.010411265261972096,
                    0.009255462182712733, 0.00833056343336287, 0.007573675487951841, 0.00694284010720953,
                    0.006408994188004207, 0.0059513701127588475, 0.005554733551962801)
_STIRLING_SERIES = (1.0 / 12.0, 1.0 / 360.0, 1.0 / 1260.0, 1.0 / 1680.0, 1.0 / 1188.0)


def _stirling_error(n: np.ndarray) -> np.ndarray:
    """ln(n!) - ((n + 1/2)*ln(n) - n + ln(sqrt(2*pi))) for integers n >= 0: the table up to 15, then
    five terms of the asymptotic series (the next one is below 1e-16 of the sum from n = 16 on)."""
    s0, s1, s2, s3, s4 = _STIRLING_SERIES
    large = np.maximum(n, 16.0)
    nn = large * large
    series = (s0 - (s1 - (s2 - (s3 - s4 / nn) / nn) / nn) / nn) / large
    return np.where(n <= 15, np.array((0.0,) + _STIRLING_ERRORS)[np.minimum(n, 15).astype(int)], series)


def _deviance_near(k: float, x: float) -> float:
    """k*ln(k/x) + x - k for |k - x| < 0.1*(k + x), as the series of Loader's bd0 in
    v = (k - x)/(k + x): (k - x)*v + 2*k*sum_j v**(2j+1)/(2j+1), no cancellation."""
    v = (k - x) / (k + x)
    s = (k - x) * v
    term = 2.0 * k * v
    for j in range(1, 16):  # |v| < 0.1: the terms fall by 100 per iteration, below rounding after 9
        term = term * v * v
        following = s + term / (2 * j + 1)
        if following == s:
            break
        s = following
    return s


def _deviance(k: np.ndarray, x: float) -> np.ndarray:
    """k*ln(k/x) + x - k for k >= 1, without cancellation near k = x (Loader's bd0)."""
    with np.errstate(divide="ignore"):  # log of 0 where k/x underflows: a zero probability
        logarithm = np.where(k < 0.5 * x, np.log(k / x), np.log1p((k - x) / x))  # ln(k/x), accurately
    result = k * logarithm + (x - k)
    near = np.flatnonzero(np.abs(k - x) < 0.1 * (k + x))
    result[near] = [_deviance_near(float(k[i]), x) for i in near]
    return result


def poisson_pmf(k: np.ndarray, x: float) -> np.ndarray:
    """x**k*exp(-x)/k! for integers k >= 0 and x > 0 (Loader 2000, "Fast and accurate computation
    of binomial probabilities"): relative error a few ulp near the mode, about |k - x| ulp in the
    tails; the direct exp(k*ln(x) - x - ln(k!)) loses |k*ln(x)| ulp, about 1e-11 at k = 1e4."""
    k = np.asarray(k, dtype=float)
    result = np.zeros(k.shape)
    if math.isinf(x):
        return result
    result[k == 0] = math.exp(-x)
    if x < sys.float_info.min:  # x^k/k! underflows for k >= 2, but x*exp(-x) = x
        result[k == 1] = x
    positive = (k > 0) & (x >= k * sys.float_info.min)
    kp = k[positive]
    result[positive] = np.exp(-_stirling_error(kp) - _deviance(kp, x)) / np.sqrt(2.0 * np.pi * kp)
    return result
