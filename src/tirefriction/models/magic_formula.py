"""Magic Formula longitudinal pure-slip force (MF 5.2 / 6.x) with a relaxation-length transient.

Pure slip at the load Fz [N] (Pacejka, Tire and Vehicle Dynamics, 2006, eqs. 4.E9-4.E18, the
scaling factors folded into the coefficients by tirefriction.tools.tir), with dfz = Fz/FNOMIN - 1
and, MF 6.1's inflation pressure (eq. 4.E2b), dpi = (p - NOMPRES)/NOMPRES:
    kx  = kappa + PHX1 + PHX2*dfz
    Cx  = PCX1,   mux = (PDX1 + PDX2*dfz)*(1 + PPX3*dpi + PPX4*dpi**2),   Dx = mux*Fz
    Ex  = min((PEX1 + PEX2*dfz + PEX3*dfz**2)*(1 - PEX4*sgn(kx)), 1)
    Kx  = Fz*(PKX1 + PKX2*dfz)*exp(PKX3*dfz)*(1 + PPX1*dpi + PPX2*dpi**2),   Bx = Kx/(Cx*Dx)
    Fx  = Dx*sin(Cx*atan(Bx*kx - Ex*(Bx*kx - atan(Bx*kx)))) + Fz*(PVX1 + PVX2*dfz)
The ranges of the tire data, as MF-Tyre and MFeval apply them: the slip kappa is clamped to
[KPUMIN, KPUMAX], the pressure p = INFLPRES to [PRESMIN, PRESMAX] and the load Fz to [0, FZMAX]
(above FZMAX the force stays at its value there; FZMIN is only a warning: MFeval's Fx does not
clamp at it).
Transient (first-order relaxation length sigma [m]): the contact point deflects by u [m],
    du/dt = vr - |v|*u/sigma,   kappa' = u/sigma,   F = Fx(kappa', Fz),
so kappa' -> kappa = vr/|v| (vr = r*omega - v) at the rate a = |v|/sigma.  For held inputs it is
linear in u and is solved exactly, u(h) = u0*exp(-a*h) + vr*h*phi1(a*h); the step mean of F is a
Gauss-Legendre quadrature in time of the exact F(t).  The functions return F/Fn = (Fx/Fz)*load_share,
load_share = FZMAX/Fn above FZMAX (1 below).
"""

import itertools
import math
import sys
from typing import NamedTuple

from .kinematics import relative_velocity
from .numerics import GAUSS_LEGENDRE_12, StepWork, graded_cuts, relaxation_integrals

# The pure-slip coefficients of a .tir that the force uses, in the order of the .tir's
# [LONGITUDINAL_COEFFICIENTS] section (FNOMIN from [VERTICAL])
COEFFICIENTS = (
    "FNOMIN",
    "PCX1",
    "PDX1",
    "PDX2",
    "PEX1",
    "PEX2",
    "PEX3",
    "PEX4",
    "PKX1",
    "PKX2",
    "PKX3",
    "PHX1",
    "PHX2",
    "PVX1",
    "PVX2",
)
_XI_LIMIT = math.asinh(sys.float_info.max)  # sinh of it is finite
_XI_PIECE = 0.5  # quadrature pieces span at most this much of asinh(Bx*kx): Bernstein ellipse rho > 7


def _load_change(Fz: float, FNOMIN: float) -> float:
    return Fz / FNOMIN - 1.0


def pressure_change(INFLPRES: float, NOMPRES: float, PRESMIN: float, PRESMAX: float) -> float:
    """dpi = (p - NOMPRES)/NOMPRES [1] at the inflation pressure p = INFLPRES [Pa] clamped to [PRESMIN, PRESMAX]."""
    return (min(max(INFLPRES, PRESMIN), PRESMAX) - NOMPRES) / NOMPRES


def pressure_factors(dpi: float, PPX1: float, PPX2: float, PPX3: float, PPX4: float) -> tuple[float, float]:
    """(the factor of Kx, the factor of mux) at the pressure change dpi: 1 + PPX1*dpi + PPX2*dpi^2, 1 + PPX3*dpi + PPX4*dpi^2."""
    return 1.0 + PPX1 * dpi + PPX2 * dpi * dpi, 1.0 + PPX3 * dpi + PPX4 * dpi * dpi


def _pressure_factors(coefficients: dict) -> tuple[float, float]:
    """The pressure factors of a coefficient set; (1, 1) for one without the pressure terms (MF 5.x)."""
    if "PPX1" not in coefficients:
        return 1.0, 1.0
    dpi = pressure_change(*(coefficients[k] for k in ("INFLPRES", "NOMPRES", "PRESMIN", "PRESMAX")))
    return pressure_factors(dpi, *(coefficients[k] for k in ("PPX1", "PPX2", "PPX3", "PPX4")))


def shape_factors(
    Fz: float, *, FNOMIN: float, PCX1: float, PDX1: float, PDX2: float, PKX1: float, PKX2: float, PKX3: float, **others
) -> tuple[float, float, float]:
    """(Bx, Cx, mux) at the load Fz [N]: Bx = Kx/(Cx*Dx) does not depend on the scale of Fz."""
    dfz = _load_change(Fz, FNOMIN)
    stiffness, friction = _pressure_factors(others)
    mux = (PDX1 + PDX2 * dfz) * friction
    return (PKX1 + PKX2 * dfz) * math.exp(PKX3 * dfz) * stiffness / (PCX1 * mux), PCX1, mux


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
    KPUMIN: float
    KPUMAX: float


def _curve(
    Fz: float,
    PEX1: float,
    PEX2: float,
    PEX3: float,
    PEX4: float,
    PHX1: float,
    PHX2: float,
    PVX1: float,
    PVX2: float,
    KPUMIN: float = -math.inf,
    KPUMAX: float = math.inf,
    **coefficients,
) -> _Curve:
    dfz = _load_change(Fz, coefficients["FNOMIN"])
    B, C, mux = shape_factors(Fz, **coefficients)
    return _Curve(
        B, C, mux, PHX1, PHX2 * dfz, PEX1 + PEX2 * dfz + PEX3 * dfz * dfz, PEX4, PVX1, PVX2 * dfz, KPUMIN, KPUMAX
    )


def _mu_on(curve: _Curve, kappa: float) -> float:
    kx = min(max(kappa, curve.KPUMIN), curve.KPUMAX) + curve.PHX1 + curve.shift
    sign = 1.0 if kx > 0.0 else -1.0 if kx < 0.0 else 0.0
    E = min(curve.curvature * (1.0 - curve.PEX4 * sign), 1.0)
    Bk = curve.B * kx
    # Bk - E*(Bk - atan(Bk)), written so that it has its limit at kappa = +-inf
    inner = ((1.0 - E) * Bk if E != 1.0 else 0.0) + E * math.atan(Bk)
    return curve.mux * math.sin(curve.C * math.atan(inner)) + curve.PVX1 + curve.lift


def magic_formula_mu(kappa: float, Fz: float, **coefficients) -> float:
    """Fx/Fz [1] of the pure-slip Magic Formula at the longitudinal slip kappa and the load Fz [N] (kappa
    clamped to [KPUMIN, KPUMAX] and the pressure terms applied where the coefficients have them)."""
    return _mu_on(_curve(Fz, **coefficients), kappa)


def coefficient_load(Fn: float, FZMAX: float) -> float:
    """The load [N] the coefficients are evaluated at: Fn clamped to [0, FZMAX]."""
    return min(max(Fn, 0.0), FZMAX)


def load_share(Fn: float, FZMAX: float) -> float:
    """Fz/Fn above FZMAX (the force is the one at FZMAX, as MF-Tyre and MFeval clamp the load), else 1."""
    return FZMAX / Fn if Fn > FZMAX else 1.0


def _crossing_time(target: float, u0: float, vr: float, a: float) -> float:
    """The time the deflection u(t) reaches target, or -1 where it does not (u is monotone in t)."""
    if a == 0.0:
        return (target - u0) / vr if vr != 0.0 else -1.0
    if u0 == vr / a:
        return -1.0
    ratio = (target - vr / a) / (u0 - vr / a)  # exp(-a*t), in (0, 1) but for rounding
    return -math.log(ratio) / a if 0.0 < ratio < 1.0 else -1.0


def magic_formula_friction(
    u: float, v: float, omega: float, *, Fn: float, relaxation_length: float, FZMAX: float, r: float, **coefficients
) -> tuple[float, float]:
    """(the contact deflection u [m], F/Fn = Fx(u/sigma, Fz)/Fz*load_share) at a state u."""
    return u, magic_formula_mu(u / relaxation_length, coefficient_load(Fn, FZMAX), **coefficients) * load_share(
        Fn, FZMAX
    )


def _slip_path(u0: float, vr: float, a: float, sigma: float):
    """kappa'(t) on the step: kappa + (kappa0 - kappa)*exp(-a*t) (a > 0) or kappa0 + vr*t/sigma."""
    if a == 0.0:
        return lambda t: (u0 + vr * t) / sigma
    return lambda t: (u0 * math.exp(-a * t) + vr * relaxation_integrals(a, t)[0]) / sigma


def _slip_times(u0: float, vr: float, a: float, h: float, sigma: float, curve: _Curve) -> list:
    """The times in (0, h) where asinh(Bx*kx) passes a multiple of _XI_PIECE, kx = kappa' + SHx the
    shifted slip of the formula, and where kappa' reaches KPUMIN or KPUMAX (the kinks of the
    clamp; kappa' is monotone in time)."""
    path, shift = _slip_path(u0, vr, a, sigma), curve.PHX1 + curve.shift
    ends = [math.asinh(curve.B * (path(t) + shift)) for t in (0.0, h)]
    first, last = sorted(min(max(xi, -_XI_LIMIT), _XI_LIMIT) if xi == xi else 0.0 for xi in ends)
    targets = [
        (math.sinh(k * _XI_PIECE) / curve.B - shift) * sigma  # the deflection u at that slip
        for k in range(math.floor(first / _XI_PIECE) + 1, math.ceil(last / _XI_PIECE))
    ]
    targets += [limit * sigma for limit in (curve.KPUMIN, curve.KPUMAX) if math.isfinite(limit)]
    times = (_crossing_time(target, u0, vr, a) for target in targets)
    return [t for t in times if 0.0 < t < h]


def magic_formula_step(
    u: float,
    v: float,
    omega: float,
    h: float,
    *,
    Fn: float,
    relaxation_length: float,
    FZMAX: float,
    r: float,
    work: StepWork | None = None,
    **coefficients,
) -> tuple[float, float]:
    """Advance the deflection u [m] exactly over a step h [s] with v, omega, Fn held.

    Returns (u at the end of the step, mean of F/Fn over the step).  The mean is 12-point
    Gauss-Legendre in time on pieces that span at most 0.5 in asinh(Bx*kx), kx = kappa' + SHx (the
    analytic scale of the Magic Formula: 1/Bx near kx = 0, |kx| beyond), and that grow from 1/a by
    doubling, cut where kappa' reaches KPUMIN or KPUMAX.  work: adds the formula's evaluations (12 per
    piece)."""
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
    for left, right in itertools.pairwise(times):
        share = (right - left) / h  # of the step (a sum of shares does not overflow)
        for node, weight in zip(*GAUSS_LEGENDRE_12):
            mean += weight * share * _mu_on(curve, path(left + node * (right - left)))
    return u_end, mean * load_share(Fn, FZMAX)


def steady_slip(v: float, omega: float, r: float) -> float:
    """The Magic Formula's slip kappa = vr/|v| [1] (the limit +-inf at v = 0, vr != 0; 0 at rest)."""
    vr = relative_velocity(v, omega, r)
    return vr / abs(v) if v != 0.0 else math.copysign(math.inf, vr) if vr != 0.0 else 0.0


def magic_formula_steady_state(
    v: float, omega: float, *, Fn: float, FZMAX: float, r: float, relaxation_length: float = 1.0, **coefficients
) -> float:
    """Steady F/Fn = Fx(kappa, Fz)/Fz at kappa = steady_slip(v, omega, r)."""
    kappa = steady_slip(v, omega, r)
    return magic_formula_mu(kappa, coefficient_load(Fn, FZMAX), **coefficients) * load_share(Fn, FZMAX)
