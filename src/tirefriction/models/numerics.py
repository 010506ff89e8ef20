"""Accurate elementary functions for exact steps of linear ODEs with held inputs.

phi1(x) = (1 - exp(-x)) / x, phi2(x) = (x - 1 + exp(-x)) / x**2 and phi3(x) = (1/2 - phi2(x)) / x
are the exponential-integrator functions: for dz/dt = b - a*z held over a step h,
z(h) = z0*exp(-a*h) + b*h*phi1(a*h) and the mean of z over the step is
z0*phi1(a*h) + b*h*phi2(a*h).  The divided differences of exp generalize them (phi_k(x) is the
one at 0 (k times) and -x); they are the integrals of exponentials over simplices that the
distributed patch's step means reduce to.  All are computed without cancellation, to a few ulp.
"""

import math

import numpy as np

from ..errors import TirefrictionError

# Taylor coefficients (-1)**k / (k+2)! of phi2; 18 terms: truncation < 1e-17 for x < 1
_PHI2_SERIES = tuple((-1) ** k / math.factorial(k + 2) for k in range(18))
_PHI3_SERIES = tuple((-1) ** k / math.factorial(k + 3) for k in range(18))
_PHI2_HORNER = {terms: _PHI2_SERIES[terms - 1 :: -1] for terms in (7, 10, 18)}  # highest power first
_PHI3_HORNER = {terms: _PHI3_SERIES[terms - 1 :: -1] for terms in (7, 10, 18)}
_DD_TERMS = 17
_INVERSE_FACTORIALS = tuple(1.0 / math.factorial(k) for k in range(_DD_TERMS + 6))


def _taylor_terms(half_spread: float) -> int:
    """Terms of the midpoint Taylor series of a divided difference of exp: h_k/(n + k)! <=
    (half spread)^k/(n!*k!), and the first omitted term is below 1e-17 (with a margin of 8)."""
    bound, k = 8.0, 0
    while bound >= 1e-17 and k < _DD_TERMS:
        k += 1
        bound *= half_spread / k
    return max(k, 1)


def phi1(x: float) -> float:
    """(1 - exp(-x)) / x for x >= 0, with phi1(0) = 1."""
    if x == 0.0:
        return 1.0
    if math.isinf(x):
        return 0.0
    return -math.expm1(-x) / x


def _series(horner: dict, x: float) -> float:
    """Horner sum of a phi-function's Taylor series at 0 <= x < 1, with the terms that reach 1e-17:
    7 for x < 0.01, 10 for x < 0.1, else 18 (the first omitted one, x^k/(k + 2)!, is below 1e-17)."""
    result = 0.0
    for coefficient in horner[7 if x < 0.01 else 10 if x < 0.1 else 18]:
        result = result * x + coefficient
    return result


def phi2(x: float) -> float:
    """(x - 1 + exp(-x)) / x**2 for x >= 0, with phi2(0) = 1/2."""
    if x < 1.0:
        return _series(_PHI2_HORNER, x)
    return (1.0 - phi1(x)) / x  # no cancellation: phi1(x) <= 0.64 here


def phi3(x: float) -> float:
    """(1/2 - phi2(x)) / x = (x**2/2 - x + 1 - exp(-x)) / x**3 for x >= 0, with phi3(0) = 1/6."""
    if x < 1.0:
        return _series(_PHI3_HORNER, x)
    return (0.5 - phi2(x)) / x  # cancellation at most a factor 4 (phi2(1) = 0.37)


def exp_divided_difference(points: tuple) -> float:
    """The divided difference exp[x_0, ..., x_n] of exp at finite points (n <= 3, repeats allowed):
    the integral of exp(s_1*x_1 + ... + s_n*x_n) * exp(s_0*x_0) over the simplex s_i >= 0, sum = 1
    (Hermite-Genocchi), e.g. exp[0, -x] = phi1(x), exp[0, 0, -x] = phi2(x).

    Points within 1 of each other: the Taylor series at their midpoint, e^m * sum_k h_k(x - m)/(n + k)!
    with h_k the complete homogeneous symmetric polynomials (|x_i - m| <= 1/2: 17 terms reach
    1e-19); else the recursion (f[x_1..x_n] - f[x_0..x_n-1]) / (x_n - x_0) on the sorted points,
    which loses at most a factor 3 per level where x_n - x_0 >= 1 (McCurdy, Ng & Parlett 1984).
    """
    return _sorted_divided_difference(tuple(sorted(points)), {})


def _sorted_divided_difference(xs: tuple, known: dict) -> float:
    """exp[xs] for sorted points, each divided difference of a run of them computed once (known)."""
    if xs in known:
        return known[xs]
    low, high = xs[0], xs[-1]
    n = len(xs) - 1
    if n == 0:
        value = math.exp(low)
    elif high - low > 1.0:
        value = (_sorted_divided_difference(xs[1:], known) - _sorted_divided_difference(xs[:-1], known)) / (high - low)
    else:
        middle = 0.5 * (low + high)
        offsets = [x - middle for x in xs]
        terms = _taylor_terms(0.5 * (high - low))
        h = [1.0] + [0.0] * (terms - 1)
        for d in offsets:
            for k in range(1, terms):
                h[k] += d * h[k - 1]
        value = math.exp(middle) * sum(hk * _INVERSE_FACTORIALS[n + k] for k, hk in enumerate(h))
    known[xs] = value
    return value


def simplex_integrals(x: float, q: float) -> tuple[float, float]:
    """(exp[0, -x, -q], exp[0, 0, -x, -q]) for x, q >= 0: the integrals of exp(-x*s - q*t) over
    the triangle s, t >= 0, s + t <= 1 and over the tetrahedron with one more coordinate of rate 0.

    For x, q <= 1 the Taylor series at 0, sum_k h_k(-x, -q)/(k + 2)! and /(k + 3)!, with
    h_k(p, q) = p*h_(k-1) + q^k (one loop for both, terms until they are below 1e-17 of the sum);
    else exp_divided_difference.
    """
    if x > 1.0 or q > 1.0:
        return exp_divided_difference((0.0, -x, -q)), exp_divided_difference((0.0, 0.0, -x, -q))
    p, q = -x, -q
    h = power = 1.0
    triangle, tetrahedron = 0.5, 1.0 / 6.0
    for k in range(1, _DD_TERMS + 2):
        power *= q
        h = p * h + power
        term = h * _INVERSE_FACTORIALS[k + 2]
        triangle += term
        tetrahedron += h * _INVERSE_FACTORIALS[k + 3]
        if abs(term) < 1e-17 * triangle:
            break
    return triangle, tetrahedron


def power_moments(x: float) -> tuple[float, float, float, float]:
    """(M_1, M_2, M_3, M_4)(x), M_k = integral over [0, 1] of v^k*exp(-x*v) dv, for x >= 0: the
    series sum_i (-x)^i/(i!*(k + i + 1)) below 1, else the recursion M_k = (k*M_(k-1) - exp(-x))/x
    from M_0 = phi1(x) (it loses at most a factor k/x <= 4 per order)."""
    if x < 1.0:  # terms (-x)^i/i! up to the first below 1e-18 (M_4 >= 0.07 here)
        term, m1, m2, m3, m4 = 1.0, 0.5, 1.0 / 3.0, 0.25, 0.2
        for i in range(1, 8 if x < 0.01 else 12 if x < 0.1 else 20):
            term *= -x / i
            m1, m2, m3, m4 = m1 + term / (i + 2), m2 + term / (i + 3), m3 + term / (i + 4), m4 + term / (i + 5)
        return m1, m2, m3, m4
    decay, moment, moments = math.exp(-x), phi1(x), []
    for k in (1, 2, 3, 4):
        moment = (k * moment - decay) / x
        moments.append(moment)
    return tuple(moments)


def relaxation_integrals(a: float, h: float) -> tuple[float, float, float]:
    """(h*phi1(a*h), h*phi2(a*h), h*phi3(a*h)) [s] for a >= 0: the weights of b in the end value
    and the mean of dz/dt = b - a*z over a step h, and of the mean of that mean; (1/a, 1/a, 1/(2a))
    in the limit a*h -> infinity, where a*h overflows."""
    if math.isinf(a * h):
        return 1.0 / a, 1.0 / a, 0.5 / a
    return h * phi1(a * h), h * phi2(a * h), h * phi3(a * h)


def held_relaxation(z: float, b: float, a: float, h: float) -> tuple[float, float]:
    """(z(h), mean of z over the step) of dz/dt = b - a*z held from z, exactly:
    z*exp(-a*h) + b*h*phi1(a*h) and z*phi1(a*h) + b*h*phi2(a*h)."""
    end_weight, mean_weight, _ = relaxation_integrals(a, h)
    return z * math.exp(-a * h) + b * end_weight, z * phi1(a * h) + b * mean_weight


def exponential_cell_weight(x: float) -> float:
    """Mean over [0, 1] of w(s) = (1 - exp(-x*s)) / (1 - exp(-x)), i.e. phi2(x)/phi1(x).

    w is the interpolant between two nodes that is exact for profiles A + B*exp(-x*s);
    the weight goes from 1/2 (linear, x = 0) to 1 (x -> infinity).
    """
    if math.isinf(x):
        return 1.0
    return phi2(x) / phi1(x)


# the 12-point Gauss-Legendre rule on [0, 1]: (nodes, weights)
_NODES, _WEIGHTS = np.polynomial.legendre.leggauss(12)
GAUSS_LEGENDRE_12 = (tuple(float(x) for x in 0.5 * (1.0 + _NODES)), tuple(float(w) for w in 0.5 * _WEIGHTS))


def graded_cuts(t0: float, t1: float, width: float) -> list:
    """Cuts of [t0, t1] for a quadrature of exponentials of rate 1/width falling away from either end:
    t0 + width*(2^i - 1) and t1 - width*(2^i - 1) up to the middle."""
    middle, near, far = 0.5 * (t0 + t1), [t0], [t1]
    offset = width
    while t0 + offset < middle:
        near.append(t0 + offset)
        far.append(t1 - offset)
        offset = 2.0 * offset + width
    return near + [middle] + far[::-1] if len(near) > 1 else [t0, t1]


class StepNotTaken(TirefrictionError, ArithmeticError):
    """A model that cannot take a step (a solver that cannot meet its tolerance, a step too long for
    it): the FMU refuses the step with its state unchanged."""


class StepWork:
    """The work of friction-law steps, in units that track their cost: each law step adds what it
    did (the corner module's budget of one step, tirefriction.models.corner)."""

    def __init__(self) -> None:
        self.done = 0
