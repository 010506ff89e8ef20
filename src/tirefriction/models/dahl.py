"""Dahl friction model, normalized by the normal load.

With u = sigma0*z/mu_c and vr = r*omega - v [m/s]:
    du/dt = (sigma0/mu_c) * vr * |1 - u*sgn(vr)|**beta * sgn(1 - u*sgn(vr)),
    F/Fn  = sigma0 * z.
For beta = 1: dz/dt = vr - sigma0*|vr|*z/mu_c.

For an input held over a step the equation has a closed-form solution for every beta:
with w = 1 - u*sgn(vr) and k = sigma0*|vr|/mu_c [1/s], dw/dt = -k*|w|**beta*sgn(w), so
    beta = 1:  w(t) = w0 * exp(-k*t)
    beta != 1: w(t) = w0 * (1 + c*t/h)**(-1/(beta-1)),  c = (beta-1)*k*h*|w0|**(beta-1)
(for beta < 1, w reaches 0 in finite time and stays there).  dahl_step uses it, so it is
exact (to rounding) for any step size and any stiffness; no implicit scheme is needed.
"""

import math

import numpy as np

from .kinematics import relative_velocity
from .numerics import phi2

# Gauss-Legendre rule on [0, 1] for the step mean when the step is short (see _mean_decay_deficit).
_GL_NODES, _GL_WEIGHTS = np.polynomial.legendre.leggauss(20)
_GL_NODES = 0.5 * (_GL_NODES + 1.0)
_GL_WEIGHTS = 0.5 * _GL_WEIGHTS


def _decay_deficit(y: float, beta: float) -> float:
    """1 - D(1), where D(tau) = w(tau*h)/w0 and y = k*h*|w0|**(beta-1)."""
    if math.isinf(y):  # a step long beyond overflow: w has reached 0
        return 1.0
    if beta == 1.0:
        return -math.expm1(-y)
    c = (beta - 1.0) * y
    if c <= -1.0:  # beta < 1: w reached 0 within the step
        return 1.0
    return -math.expm1(-math.log1p(c) / (beta - 1.0))


def _mean_decay_deficit(y: float, beta: float) -> float:
    """1 - mean over the step of D(tau) (see _decay_deficit)."""
    if math.isinf(y):
        return 1.0
    if beta == 1.0:
        return y * phi2(y)
    c = (beta - 1.0) * y
    if y < 0.1 and abs(c) < 0.5:
        # closed form below loses digits (1 - M ~ y/2); the integrand is analytic here
        # (nearest singularity at tau = -1/c, |1/c| > 2) so 20 Gauss points are exact to rounding
        m = -1.0 / (beta - 1.0)
        return float(np.dot(_GL_WEIGHTS, -np.expm1(m * np.log1p(c * _GL_NODES))))
    exponent = (beta - 2.0) / (beta - 1.0)  # 1 + m
    if c <= -1.0:  # beta < 1: D = (1 - |c|*tau)**m until tau = 1/|c|, then 0
        return 1.0 - 1.0 / (abs(c) * exponent)
    if exponent == 0.0:  # beta = 2
        return 1.0 - math.log1p(c) / c
    return 1.0 - math.expm1(exponent * math.log1p(c)) / (exponent * c)


def dahl_step(
    z: float, v: float, omega: float, h: float, *, sigma0: float, mu_c: float, beta: float, r: float
) -> tuple[float, float]:
    """Advance the bristle deflection z [m] over a step h [s] with v, omega held.

    Returns (z at the end of the step, mean of F/Fn over the step).
    """
    vr = relative_velocity(v, omega, r)
    if vr == 0.0:
        return z, sigma0 * z
    z_ss = math.copysign(mu_c / sigma0, vr)  # steady deflection for this sign of vr
    w0 = 1.0 - z / z_ss
    if w0 == 0.0:
        return z, sigma0 * z
    y = sigma0 * abs(vr) / mu_c * h * abs(w0) ** (beta - 1.0)
    z_end = z + (z_ss - z) * _decay_deficit(y, beta)
    z_mean = z + (z_ss - z) * _mean_decay_deficit(y, beta)
    return z_end, sigma0 * z_mean


def dahl_rate(z: float, v: float, omega: float, *, sigma0: float, mu_c: float, beta: float, r: float) -> float:
    """dz/dt = vr*|w|**beta*sgn(w), w = 1 - sigma0*z*sgn(vr)/mu_c [m/s]."""
    vr = relative_velocity(v, omega, r)
    w = 1.0 - sigma0 * z * math.copysign(1.0, vr) / mu_c
    return vr * math.copysign(abs(w) ** beta, w)


def dahl_friction(
    z: float, v: float, omega: float, *, sigma0: float, mu_c: float, beta: float, r: float
) -> tuple[float, float]:
    """(mean bristle deflection z [m], F/Fn = sigma0*z) at a state z."""
    return z, sigma0 * z


def dahl_steady_state(v: float, omega: float, *, sigma0: float, mu_c: float, beta: float, r: float) -> float:
    """Steady F/Fn = mu_c*sgn(vr): Coulomb friction, whatever sigma0 and beta (0 at vr = 0)."""
    vr = relative_velocity(v, omega, r)
    return math.copysign(mu_c, vr) if vr != 0.0 else 0.0
