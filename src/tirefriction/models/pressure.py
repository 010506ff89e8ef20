"""Normal pressure over the contact patch: the weight q(zeta) [1/m] of the force integral (integral 1).

    0 uniform       q = 1/L                                       (the seed)
    1 parabolic     q = 6*zeta*(L - zeta)/L^3
    2 trapezoidal   q = H*min(zeta/r, 1, (L - zeta)/r),  r = (1 - flat)*L/2,  H = 1/(L - r)
    3 exponential   q = (beta/L)*exp(-beta*zeta/L)/(1 - exp(-beta))   (beta: pressure_rate)

With it F/Fn = integral of q*(sigma0*z + sigma1*dz/dt) dzeta + sigma2*vr.  At steady state
z = z_s*(1 - exp(-x*zeta/L)), x = L*a/|r*omega|, so
    F_ss/Fn = sgn(vr)*(g/theta)*(1 - Q(x)) + sigma2*vr,   Q(x) = integral_0^1 L*q(L*u)*exp(-x*u) du,
the Laplace transform of the pressure: Q = phi1(x) (uniform), 6*(phi2(x) - 2*phi3(x)) (parabolic),
(rho*(phi1 - phi2)(x*rho) + (1 - 2*rho)*exp(-x*rho)*phi1(x*(1 - 2*rho)) + rho*exp(-x*(1 - rho))*phi2(x*rho))/(1 - rho)
with rho = (1 - flat)/2 (trapezoidal), phi1(beta + x)/phi1(beta) (exponential).
"""

import math
from typing import NamedTuple

from .numerics import phi1, phi2, phi3

UNIFORM, PARABOLIC, TRAPEZOIDAL, EXPONENTIAL = 0, 1, 2, 3


class Piece(NamedTuple):
    """A weight on [start, end] [m]: (a0 + a1*u + a2*u^2 + a3*u^3) * exp(-rate*u), u = zeta - start
    (rate > 0 only with a2 = a3 = 0); local, so that a ramp ends at its end value whatever its width."""

    start: float
    end: float
    a0: float
    a1: float = 0.0
    a2: float = 0.0
    rate: float = 0.0
    a3: float = 0.0

    def at(self, zeta: float) -> float:
        u = zeta - self.start
        return (self.a0 + (self.a1 + (self.a2 + self.a3 * u) * u) * u) * math.exp(-self.rate * u)

    def derivative(self) -> "Piece":
        if self.rate > 0.0:
            return Piece(self.start, self.end, self.a1 - self.rate * self.a0, -self.rate * self.a1, rate=self.rate)
        return Piece(self.start, self.end, self.a1, 2.0 * self.a2, 3.0 * self.a3)

    def is_zero(self) -> bool:
        return not (self.a0 or self.a1 or self.a2 or self.a3)


def moment_pieces(pieces: tuple, L: float) -> tuple:
    """The pieces of q(zeta)*(L/2 - zeta) [1]: the weight of the first moment about the patch
    centre (zeta from the leading edge); (c - u)*q with c = L/2 - start on each piece."""
    moments = []
    for q in pieces:
        c = 0.5 * L - q.start
        if q.rate > 0.0:
            moments.append(Piece(q.start, q.end, c * q.a0, c * q.a1 - q.a0, -q.a1, rate=q.rate))
        else:
            moments.append(Piece(q.start, q.end, c * q.a0, c * q.a1 - q.a0, c * q.a2 - q.a1, a3=c * q.a3 - q.a2))
    return tuple(moments)


def pressure_pieces(pressure: int, L: float, flat: float, rate: float) -> tuple:
    """The pieces of q over [0, L], in order."""
    if pressure == PARABOLIC:
        return (Piece(0.0, L, 0.0, 6.0 / (L * L), -6.0 / (L * L * L)),)
    if pressure == TRAPEZOIDAL and flat < 1.0:
        ramp = 0.5 * (1.0 - flat) * L
        height = 1.0 / (L - ramp)
        # the falling ramp's slope from its width as stored, so that q(L) = 0 and its integral is exact
        pieces = [Piece(0.0, ramp, 0.0, height / ramp), Piece(L - ramp, L, height, -height / (L - (L - ramp)))]
        if L - 2.0 * ramp > 0.0:
            pieces.insert(1, Piece(ramp, L - ramp, height))
        return tuple(pieces)
    if pressure == EXPONENTIAL and rate > 0.0:
        return (Piece(0.0, L, 1.0 / (L * phi1(rate)), rate=rate / L),)
    return (Piece(0.0, L, 1.0 / L),)


def pressure_laplace(pressure: int, x: float, flat: float, rate: float) -> float:
    """Q(x) = integral over [0, 1] of L*q(L*u)*exp(-x*u) du for x >= 0 (Q(0) = 1, Q(inf) = 0)."""
    if pressure == PARABOLIC:
        return 6.0 * (phi2(x) - 2.0 * phi3(x))
    if pressure == TRAPEZOIDAL and flat < 1.0:
        rho = 0.5 * (1.0 - flat)
        y = x * rho
        ramps = rho * (phi1(y) - phi2(y)) + rho * math.exp(-x * (1.0 - rho)) * phi2(y)
        middle = flat * math.exp(-y) * phi1(x * flat) if flat > 0.0 else 0.0  # 1 - 2*rho = flat
        return (ramps + middle) / (1.0 - rho)
    if pressure == EXPONENTIAL and rate > 0.0:
        return phi1(rate + x) / phi1(rate)
    return phi1(x)
