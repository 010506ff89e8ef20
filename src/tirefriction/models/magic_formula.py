"""Magic Formula longitudinal pure-slip force (MF 5.2 / 6.x) with a relaxation-length transient.

Pure slip at the load Fz [N] (Pacejka, Tire and Vehicle Dynamics, 2006, eqs. 4.E9-4.E18, the
scaling factors folded into the coefficients by tirefriction.tools.tir), with dfz = Fz/FNOMIN - 1:
    kx  = kappa + PHX1 + PHX2*dfz
    Cx  = PCX1,   mux = PDX1 + PDX2*dfz,   Dx = mux*Fz
    Ex  = min((PEX1 + PEX2*dfz + PEX3*dfz**2)*(1 - PEX4*sgn(kx)), 1)
    Kx  = Fz*(PKX1 + PKX2*dfz)*exp(PKX3*dfz),   Bx = Kx/(Cx*Dx)
    Fx  = Dx*sin(Cx*atan(Bx*kx - Ex*(Bx*kx - atan(Bx*kx)))) + Fz*(PVX1 + PVX2*dfz)
Transient (first-order relaxation length sigma [m]): the contact point deflects by u [m],
    du/dt = vr - |v|*u/sigma,   kappa' = u/sigma,   F = Fx(kappa', Fz),
so kappa' -> kappa = vr/|v| (vr = r*omega - v) at the rate a = |v|/sigma.  For held inputs it is
linear in u and is solved exactly, u(h) = u0*exp(-a*h) + vr*h*phi1(a*h); the step mean of F is a
Gauss-Legendre quadrature in time of the exact F(t).  The coefficients are evaluated at the load
clamped to [0, FZMAX] (the .tir's load range), the force is Fn times F/Fz there.
"""
import math
import sys
from typing import NamedTuple, Optional

from .kinematics import relative_velocity
from .numerics import GAUSS_LEGENDRE_12, StepWork, graded_cuts, relaxation_integrals

# The pure-slip coefficients of a .tir that the force uses, in the order of the .tir's
# [LONGITUDINAL_COEFFICIENTS] section (FNOMIN from [VERTICAL])
COEFFICIENTS = ("FNOMIN", "PCX1", "PDX1", "PDX2", "PEX1", "PEX2", "PEX3", "PEX4", "PKX1", "PKX2", "PKX3",
                "PHX1", "PHX2", "PVX1", "PVX2")
_XI_LIMIT = math.asinh(sys.float_info.max)  # sinh of it is finite
_XI_PIECE = 0.5  # quadrature pieces span at most this much of asinh(Bx*kx): Bernstein ellipse rho > 7


def _load_change(Fz: float, FNOMIN: float) -> float:
    return Fz / FNOMIN - 1.0


def shape_factors(Fz: float, *, FNOMIN: float, PCX1: float, PDX1: float, PDX2: float, PKX1: float,
                  PKX2: float, PKX3: float, **unused) -> tuple[float, float, float]:
    """(Bx, Cx, mux) at the load Fz [N]: Bx = Kx/(Cx*Dx) does not depend on the scale of Fz."""
    dfz = _load_change(Fz, FNOMIN)
    mux = PDX1 + PDX2 * dfz
    return (PKX1 + PKX2 * dfz) * math.exp(PKX3 * dfz) / (PCX1 * mux), PCX1, mux


class _Curve(NamedTuple):
    """The load-dependent factors of the formula at one load (kept as the formula groups them)."""
    B: float
    C: float
    mux: float
    PHX1: float
    shift: float  # PHX2*dfz
    curvature: float  # PEX1 + PEX2*dfz + PEX3*dfz^2
    PEX4: float
    PVX1: float
    lift: float  # PVX2*dfz


def _curve(Fz: float, PEX1: float, PEX2: float, PEX3: float, PEX4: float, PHX1: float, PHX2: float,
           PVX1: float, PVX2: float, **coefficients) -> _Curve:
    dfz = _load_change(Fz, coefficients["FNOMIN"])
    B, C, mux = shape_factors(Fz, **coefficients)
    return _Curve(B, C, mux, PHX1, PHX2 * dfz, PEX1 + PEX2 * dfz + PEX3 * dfz * dfz, PEX4, PVX1, PVX2 * dfz)


def _mu_on(curve: _Curve, kappa: float) -> float:
    kx = kappa + curve.PHX1 + curve.shift
    sign = 1.0 if kx > 0.0 else -1.0 if kx < 0.0 else 0.0
    E = min(curve.curvature * (1.0 - curve.PEX4 * sign), 1.0)
    Bk = curve.B * kx
    # Bk - E*(Bk - atan(Bk)), written so that it has its limit at kappa = +-inf
    inner = ((1.0 - E) * Bk if E != 1.0 else 0.0) + E * math.atan(Bk)
    return curve.mux * math.sin(curve.C * math.atan(inner)) + curve.PVX1 + curve.lift


def magic_formula_mu(kappa: float, Fz: float, **coefficients) -> float:
    """Fx/Fz [1] of the pure-slip Magic Formula at the longitudinal slip kappa and the load Fz [N]."""
    return _mu_on(_curve(Fz, **coefficients), kappa)


def coefficient_load(Fn: float, FZMAX: float) -> float:
    """The load [N] the coefficients are evaluated at: Fn clamped to [0, FZMAX]."""
    return min(max(Fn, 0.0), FZMAX)


def magic_formula_friction(u: float, v: float, omega: float, *, Fn: float, relaxation_length: float,
                           FZMAX: float, r: float, **coefficients) -> tuple[float, float]:
    """(the contact deflection u [m], F/Fn = Fx(u/sigma, Fz)/Fz) at a state u."""
    return u, magic_formula_mu(u / relaxation_length, coefficient_load(Fn, FZMAX), **coefficients)


def _slip_path(u0: float, vr: float, a: float, sigma: float):
    """kappa'(t) on the step: kappa + (kappa0 - kappa)*exp(-a*t) (a > 0) or kappa0 + vr*t/sigma."""
    if a == 0.0:
        return lambda t: (u0 + vr * t) / sigma
    return lambda t: (u0 * math.exp(-a * t) + vr * relaxation_integrals(a, t)[0]) / sigma


def _slip_times(u0: float, vr: float, a: float, h: float, sigma: float, curve: _Curve) -> list:
    """The times in (0, h) where asinh(Bx*kx) passes a multiple of _XI_PIECE, kx = kappa' + SHx the
    shifted slip of the formula (kappa' is monotone in time)."""
    path, shift = _slip_path(u0, vr, a, sigma), curve.PHX1 + curve.shift
    ends = [math.asinh(curve.B * (path(t) + shift)) for t in (0.0, h)]
    first, last = sorted(min(max(xi, -_XI_LIMIT), _XI_LIMIT) if xi == xi else 0.0 for xi in ends)
    times = []
    for k in range(math.floor(first / _XI_PIECE) + 1, math.ceil(last / _XI_PIECE)):
        target = (math.sinh(k * _XI_PIECE) / curve.B - shift) * sigma  # the deflection u at that slip
        if a == 0.0:
            times.append((target - u0) / vr)
        elif u0 != vr / a:
            ratio = (target - vr / a) / (u0 - vr / a)  # exp(-a*t), in (0, 1) but for rounding
            if 0.0 < ratio < 1.0:
                times.append(-math.log(ratio) / a)
    return [t for t in times if 0.0 < t < h]


def magic_formula_step(u: float, v: float, omega: float, h: float, *, Fn: float, relaxation_length: float,
                       FZMAX: float, r: float, work: Optional[StepWork] = None, **coefficients) -> tuple[float, float]:
    """Advance the deflection u [m] exactly over a step h [s] with v, omega, Fn held.

    Returns (u at the end of the step, mean of F/Fn over the step).  The mean is 12-point
    Gauss-Legendre in time on pieces that span at most 0.5 in asinh(Bx*kx), kx = kappa' + SHx (the
    analytic scale of the Magic Formula: 1/Bx near kx = 0, |kx| beyond), and that grow from 1/a by
    doubling.  work: adds the formula's evaluations (12 per piece)."""
    sigma, Fz = relaxation_length, coefficient_load(Fn, FZMAX)
    vr, a = relative_velocity(v, omega, r), abs(v) / relaxation_length
    end_weight = relaxation_integrals(a, h)[0]
    u_end = u * math.exp(-a * h) + vr * end_weight
    curve = _curve(Fz, **coefficients)
    cuts = set(graded_cuts(0.0, h, 1.0 / a)[:-1]) if a > 0.0 else {0.0}
    if vr != 0.0 or (a > 0.0 and u != 0.0):
        cuts.update(_slip_times(u, vr, a, h, sigma, curve))
    times = sorted(cuts) + [h]
    path = _slip_path(u, vr, a, sigma)
    if work is not None:
        work.done += 12 * (len(times) - 1)
    mean = 0.0
    for left, right in zip(times[:-1], times[1:]):
        share = (right - left) / h  # of the step (a sum of shares does not overflow)
        for node, weight in zip(*GAUSS_LEGENDRE_12):
            mean += weight * share * _mu_on(curve, path(left + node * (right - left)))
    return u_end, mean


def magic_formula_steady_state(v: float, omega: float, *, Fn: float, FZMAX: float, r: float,
                               relaxation_length: float = 1.0, **coefficients) -> float:
    """Steady F/Fn = Fx(kappa, Fz)/Fz at kappa = vr/|v| (the limit kappa -> +-inf at v = 0, vr != 0)."""
    vr = relative_velocity(v, omega, r)
    kappa = vr / abs(v) if v != 0.0 else math.copysign(math.inf, vr) if vr != 0.0 else 0.0
    return magic_formula_mu(kappa, coefficient_load(Fn, FZMAX), **coefficients)
