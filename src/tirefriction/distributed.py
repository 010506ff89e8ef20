"""Distributed LuGre friction model over the contact patch, normalized by the normal load.

On the patch zeta in [0, L] (leading edge zeta = 0), with c = |r*omega| the belt speed [m/s] and
a = theta*sigma0*|vr|/g(vr) [1/s]:
    dz/dt + c*dz/dzeta = vr - a*z,   z(0, t) = 0
    F/Fn = (1/L) * integral over the patch of (sigma0*z + sigma1*dz/dt) + sigma2*vr
         = sigma0*Z + sigma1*(vr - a*Z - c*z(L)/L) + sigma2*vr,   Z = patch mean of z.

Scheme: bristles carried with the belt.  For held inputs every bristle obeys dz/dt = vr - a*z while
the belt carries it at c, so it is advanced exactly by z -> z*exp(-a*h) + vr*h*phi1(a*h), and the
material that enters during a step has the exact profile vr*(y/c)*phi1(a*y/c) at distance y from
the leading edge.  The patch is a list of segments of material, from the leading edge; each holds
what entered in one held step, whose profile
    z(y) = z_lead + slope * y*phi1(kappa*y),   y = distance behind the segment's leading end,
    kappa = a/c of that step [1/m]
keeps its form under the affine maps of later steps (z_lead and slope change, kappa does not).  The
patch integral, the outflow z(L) and the integrals over a step (the mean of Z and of the outflow,
which give F_mean) are closed forms on that shape: integrals of exponentials over simplices, i.e.
divided differences of exp.  So F and F_mean are exact for held inputs (from any state made of
such segments), and the steady state is the closed form.  Work per step: O(number of segments).

Resolution: where the material of a step is shorter than L/N, it is merged with the segment behind
it while the two together stay within L/N, with the exponent that keeps the segment's integral.
This is the one approximation; it bounds the segments to 2*N + 3 whatever the step size.

The leading edge is zeta = 0 for either sign of omega: the seed's |r*omega| formulation, where the
belt speed is a magnitude (a reversal of omega does not bring the trailing bristles back).
"""
import bisect
import itertools
import math
from typing import NamedTuple

from .kinematics import bristle_decay_rate, relative_velocity, stribeck
from .numerics import exponential_cell_weight, phi1, phi2, relaxation_integrals, simplex_integrals


class PatchState(NamedTuple):
    """The segments of material in the patch, from the leading edge (tuples of floats, one length).

    z_lead, z_trail: deflection at each end [m]; length [m]; exponent: kappa [1/m];
    weight: exponential_cell_weight(kappa*length), so the segment mean is
    z_lead + (z_trail - z_lead)*weight.  The last segment is continued (its shape extended) to L if
    the segments fall short of it.
    """
    z_lead: tuple
    z_trail: tuple
    length: tuple
    exponent: tuple
    weight: tuple


def segment_capacity(N: int) -> int:
    """Most segments a patch of resolution N holds: two neighbours are together longer than L/N."""
    return 2 * int(N) + 3


def patch_at_rest(L: float) -> PatchState:
    """Bristles at rest: one segment over the patch, z = 0."""
    return PatchState((0.0,), (0.0,), (float(L),), (0.0,), (0.5,))


def patch_state_to_json(state: PatchState) -> list:
    return [list(values) for values in state]


def patch_state_from_json(data: list) -> PatchState:
    return PatchState(*(tuple(float(x) for x in values) for values in data))


def patch_state_valid(data, parameters: dict) -> bool:
    """A restored state (JSON form): 1..2N+3 segments with finite deflections, positive lengths,
    exponents >= 0 and the cell weights of their shapes."""
    try:
        state = patch_state_from_json(data)
    except (TypeError, ValueError, IndexError, OverflowError):
        return False
    count = len(state.length)
    if len(data) != 5 or any(len(values) != count for values in state) \
            or not 1 <= count <= segment_capacity(parameters["N"]):
        return False
    if not all(math.isfinite(x) for values in state for x in values):
        return False
    if not (all(length > 0.0 for length in state.length) and all(k >= 0.0 for k in state.exponent)):
        return False
    return all(abs(w - _segment_weight(k, length)) <= 1e-12 * w
               for w, k, length in zip(state.weight, state.exponent, state.length))


class _Rates(NamedTuple):
    vr: float  # r*omega - v [m/s]
    a: float  # decay rate [1/s]
    c: float  # belt speed [m/s], 0 where the belt does not move (or a/c overflows)
    exponent: float  # a/c [1/m] of new material, 0 where c = 0


def _rates(v: float, omega: float, sigma0: float, mu_c: float, mu_s: float, v_s: float,
           alpha: float, theta: float, r: float, **unused) -> _Rates:
    vr = relative_velocity(v, omega, r)
    a = bristle_decay_rate(vr, sigma0, mu_c, mu_s, v_s, alpha, theta)
    c = abs(r * omega)
    exponent = a / c if c > 0.0 else 0.0
    if not math.isfinite(exponent):  # c subnormal: the belt moves less than 1e-300 m per second
        c, exponent = 0.0, 0.0
    return _Rates(vr, a, c, exponent)


def _segment_weight(exponent: float, length: float) -> float:
    """The segment mean is z_lead + (z_trail - z_lead) * this weight (1/2 flat ... 1 steep)."""
    return exponential_cell_weight(exponent * length)


def _slope(z_lead: float, z_trail: float, length: float, exponent: float) -> float:
    """dz/dy at the leading end of a segment [1]."""
    return (z_trail - z_lead) / (length * phi1(exponent * length))


def _piece_integral(z_lead: float, slope: float, exponent: float, y: float) -> float:
    """Integral of the segment profile over [0, y] [m^2]: z_lead*y + slope*y^2*phi2(kappa*y)."""
    return z_lead * y + slope * y * y * phi2(exponent * y)


def _segment_integrals(state: PatchState, count: int) -> float:
    """Sum of the integrals of the first `count` segments [m^2]."""
    z_lead, z_trail, length, _, weight = state
    return sum(l * (a + (b - a) * w) for a, b, l, w in zip(z_lead[:count], z_trail[:count], length[:count], weight[:count]))


def _ends(state: PatchState) -> list:
    """Position of each segment's trailing end [m] (of the leading end of the next one)."""
    return list(itertools.accumulate(state.length))


def _patch_profile(state: PatchState, L: float) -> tuple[float, float]:
    """(integral of z over [0, L] [m^2], z(L) [m])."""
    ends = _ends(state)
    last = min(bisect.bisect_left(ends, L), len(ends) - 1)  # the segment that holds zeta = L
    integral = _segment_integrals(state, last)
    start = ends[last - 1] if last else 0.0
    z_lead, exponent, y = state.z_lead[last], state.exponent[last], L - start
    slope = _slope(z_lead, state.z_trail[last], state.length[last], exponent)
    integral += _piece_integral(z_lead, slope, exponent, y)
    return integral, z_lead + slope * y * phi1(exponent * y)


def patch_profile(state: PatchState, zeta) -> list:
    """The deflection z [m] at positions zeta [m] from the leading edge (beyond the last segment:
    its shape continued)."""
    ends = _ends(state)
    profile = []
    for x in zeta:
        j = min(bisect.bisect_left(ends, x), len(ends) - 1)
        y = x - (ends[j - 1] if j else 0.0)
        z_lead, exponent = state.z_lead[j], state.exponent[j]
        slope = _slope(z_lead, state.z_trail[j], state.length[j], exponent)
        profile.append(z_lead + slope * y * phi1(exponent * y))
    return profile


def _step_means(state: PatchState, ends: list, rates: _Rates, h: float, L: float, weights: tuple,
                weights_entered: tuple) -> tuple[float, float]:
    """(mean over the step of the patch integral of z [m^2], mean over the step of the outflow
    c*z(L, t) [m^2/s]) for the inputs held over h from `state` (ends: _ends(state); weights:
    relaxation_integrals(a, h), weights_entered: of a and T = min(h, L/c), the age of the oldest
    bristle that entered in the step).

    Material at distance s <= c*h from the trailing edge leaves after s/c; the rest stays all step,
    and where it stays, every bristle's mean is z0*phi1(a*h) + vr*h*phi2(a*h).
    """
    vr, a, c, lam = rates
    travel = c * h
    last = min(bisect.bisect_left(ends, L), len(ends) - 1)
    stay_end = L - travel  # material behind this position at the start leaves during the step
    first = min(bisect.bisect_right(ends, stay_end), last)  # the first segment that is not all staying
    staying = _segment_integrals(state, first)  # integral of z0 over the material that stays
    leaving_mean = leaving_flux = 0.0
    for j in range(first, last + 1):
        start, length, exponent = (ends[j - 1] if j else 0.0), state.length[j], state.exponent[j]
        end = L - start if j == last else length  # the part of the segment inside the patch
        z_lead = state.z_lead[j]
        slope = _slope(z_lead, state.z_trail[j], length, exponent)
        y_stay = min(max(stay_end - start, 0.0), end)
        staying += _piece_integral(z_lead, slope, exponent, y_stay)
        if end > y_stay:  # the piece [y_stay, end] leaves: integrals in the piece's own coordinate
            z1 = z_lead + slope * y_stay * phi1(exponent * y_stay)
            slope1 = slope * math.exp(-exponent * y_stay)
            mean, flux = _leaving_piece(z1, slope1, exponent, end - y_stay, L - start - y_stay, lam)
            leaving_mean += mean / c
            leaving_flux += flux
    mean = phi1(a * h) * staying + leaving_mean / h + vr * max(stay_end, 0.0) * weights[1]
    flux = leaving_flux / h
    if travel > 0.0:
        # bristles that leave (the vr part of their mean) and those that enter, and the outflow of
        # entered bristles once the whole patch has been renewed (h > T = L/c); c*T = min(c*h, L)
        T = min(h, L / c)
        share = T / h
        _, T_phi2, T_phi3 = weights_entered
        mean += min(travel, L) * vr * (2.0 * share * T_phi3 + (1.0 - share) * T_phi2)
        flux += min(travel, L) * vr * T_phi2 / h + (1.0 - share) * vr * L * phi1(lam * L)
    return mean, flux


def _leaving_piece(z1: float, slope1: float, exponent: float, Y: float, s1: float,
                   lam: float) -> tuple[float, float]:
    """A piece of material [0, Y] (profile z1 + slope1*y*phi1(kappa*y)) whose leading end is s1 from
    the trailing edge, so that y leaves after (s1 - y)/c.  Returns
    (c * its integral of z over its time in the patch [m^3], its outflow integral
    int z(y)*exp(-lam*(s1 - y)) dy [m^2]), from
      int_0^Y (s1-y)*phi1(lam*(s1-y)) dy = Y*(s1-Y)*phi1(lam*(s1-Y)) + e*Y^2*phi2(lam*Y)
      int_0^Y y*phi1(kappa*y)*(s1-y)*phi1(lam*(s1-y)) dy = Y^2*phi2(kappa*Y)*(s1-Y)*phi1(lam*(s1-Y))
                                                         + e*Y^3*exp[0, 0, -kappa*Y, -lam*Y]
      int_0^Y y*phi1(kappa*y)*exp(-lam*(s1-y)) dy = e*Y^2*exp[0, -kappa*Y, -lam*Y]
    with e = exp(-lam*(s1 - Y)) (simplex integrals: every term is positive, no cancellation).
    """
    rest = s1 - Y  # distance of the piece's far end from the trailing edge (>= 0)
    e = math.exp(-lam * rest)
    before = rest * phi1(lam * rest)  # c times the time every bristle of the piece spends in the patch at least
    x, q = exponent * Y, lam * Y
    flat = Y * before + e * Y * Y * phi2(q)
    triangle, tetrahedron = simplex_integrals(x, q)
    shaped = Y * Y * phi2(x) * before + e * Y**3 * tetrahedron
    mean = z1 * flat + slope1 * shaped
    flux = z1 * e * Y * phi1(q) + slope1 * e * Y * Y * triangle
    return mean, flux


def _shape_exponent(target_weight: float, length: float) -> float:
    """kappa >= 0 with exponential_cell_weight(kappa*length) = target_weight (Newton on x = kappa*length);
    0 for a weight <= 1/2 (the flattest shape of the family)."""
    if not target_weight > 0.5:
        return 0.0
    target = min(target_weight, 1.0 - 1e-15)
    x = 12.0 * (target - 0.5) if target < 0.75 else 1.0 / (1.0 - target)
    for _ in range(30):
        p1, p2 = phi1(x), phi2(x)
        derivative_p1 = p2 - p1  # phi1' = phi2 - phi1, phi2' = (phi1 - 2*phi2)/x = -1/6 + x/12 near 0
        derivative_p2 = (p1 - 2.0 * p2) / x if x > 1e-3 else -1.0 / 6.0 + x / 12.0
        slope = (derivative_p2 * p1 - p2 * derivative_p1) / (p1 * p1)
        step = (p2 / p1 - target) / slope
        x = max(x - step, 0.5 * x)
        if abs(step) <= 1e-15 * x:
            break
    return x / length


def _merged_front(state: PatchState) -> PatchState:
    """The two leading segments as one, with the exponent that keeps their integral (their common
    one if they have the same)."""
    length = state.length[0] + state.length[1]
    z_lead, z_trail = state.z_lead[0], state.z_trail[1]
    if state.exponent[0] == state.exponent[1]:  # held inputs: one shape across both
        exponent = state.exponent[0]
    else:
        mean = _segment_integrals(state, 2) / length
        exponent = _shape_exponent((mean - z_lead) / (z_trail - z_lead) if z_trail != z_lead else 0.5, length)
    merged = (z_lead, z_trail, length, exponent, _segment_weight(exponent, length))
    return PatchState(*((value,) + values[2:] for value, values in zip(merged, state)))


def distributed_lugre_step(state: PatchState, v: float, omega: float, h: float, *, N: int,
                           sigma0: float, sigma1: float, sigma2: float, mu_c: float,
                           mu_s: float, v_s: float, alpha: float, theta: float, L: float,
                           r: float) -> tuple[PatchState, float]:
    """Advance the patch exactly over a step h [s] with v, omega held.

    Returns (state at the end of the step, mean of F/Fn over the step).
    """
    rates = _rates(v, omega, sigma0, mu_c, mu_s, v_s, alpha, theta, r)
    vr, a, c, lam = rates
    ends = _ends(state)
    weights = relaxation_integrals(a, h)
    T = min(h, L / c) if c > 0.0 else h  # the age of the oldest bristle that enters in the step
    weights_entered = weights if T == h else relaxation_integrals(a, T)
    integral, flux = _step_means(state, ends, rates, h, L, weights, weights_entered)
    z_mean = integral / L
    mu_mean = sigma0 * z_mean + sigma1 * (vr - a * z_mean - flux / L) + sigma2 * vr
    decay, gain = math.exp(-a * h), vr * weights[0]
    z_lead = tuple([z * decay + gain for z in state.z_lead])
    z_trail = tuple([z * decay + gain for z in state.z_trail])
    moved = PatchState(z_lead, z_trail, state.length, state.exponent, state.weight)
    travel = c * h
    if travel > 0.0:
        # the segments whose leading end is still in the patch after the step
        kept = 1 + bisect.bisect_left(ends, L - travel) if travel < L else 0
        length = min(travel, L)
        new = (0.0, vr * weights_entered[0], length, lam, _segment_weight(lam, length))
        moved = PatchState(*((value,) + values[:kept] for value, values in zip(new, moved)))
        if len(moved.length) > 1 and (moved.length[0] + moved.length[1] <= L / N
                                      or len(moved.length) > segment_capacity(N)):
            moved = _merged_front(moved)
    return moved, mu_mean


def distributed_lugre_friction(state: PatchState, v: float, omega: float, **parameters) -> tuple[float, float]:
    """(patch-mean deflection Z [m], F/Fn = sigma0*Z + sigma1*(vr - a*Z - c*z(L)/L) + sigma2*vr)."""
    p = parameters
    vr, a, c, _ = _rates(v, omega, **p)
    integral, z_exit = _patch_profile(state, p["L"])
    z_mean = integral / p["L"]
    return z_mean, p["sigma0"] * z_mean + p["sigma1"] * (vr - a * z_mean - c * z_exit / p["L"]) + p["sigma2"] * vr


def distributed_lugre_steady_state(v: float, omega: float, *, sigma0: float, sigma2: float,
                                   mu_c: float, mu_s: float, v_s: float, alpha: float,
                                   theta: float, L: float, r: float, **unused) -> float:
    """Closed-form steady F/Fn of the continuous patch (the seed's relation with the Magic Formula):

    sgn(vr)*(g/theta)*(1 + (Z/L)*(exp(-L/Z) - 1)) + sigma2*vr,  Z = |r*omega|*g/(theta*sigma0*|vr|).
    unused: the other model parameters (sigma1, N), which do not change the steady state.
    """
    vr = relative_velocity(v, omega, r)
    if vr == 0.0:
        return 0.0
    g = stribeck(vr, mu_c, mu_s, v_s, alpha)
    x = L * theta * sigma0 * abs(vr) / (abs(r * omega) * g) if omega != 0.0 else math.inf
    # 1 + (Z/L)*(exp(-L/Z) - 1) = 1 - phi1(L/Z)
    return math.copysign(g / theta, vr) * (1.0 - phi1(x)) + sigma2 * vr


def distributed_lugre_response_from_rest(t: float, v: float, omega: float, *, sigma0: float,
                                         sigma1: float, sigma2: float, mu_c: float, mu_s: float,
                                         v_s: float, alpha: float, theta: float, L: float,
                                         r: float, **unused) -> tuple[float, float]:
    """Exact (z_mean [m], F/Fn) of the continuous patch at time t [s] after inputs are applied to z = 0.

    unused: the other model parameters (N), which the continuous patch does not have.

    By characteristics, a bristle at zeta has been loaded for tau = min(t, zeta/c), so
    z(zeta, t) = vr*tau*phi1(a0*tau); the patch mean and the outflow z(L, t) follow in closed form,
    and mean(dz/dt) = vr - a0*z_mean - c*z(L, t)/L.
    """
    vr = relative_velocity(v, omega, r)
    a0 = bristle_decay_rate(vr, sigma0, mu_c, mu_s, v_s, alpha, theta)
    c = abs(r * omega)
    swept = min(c * t, L)  # part of the patch that entered after the start
    # integral over the swept part of vr*(zeta/c)*phi1(a0*zeta/c) d zeta = vr*swept**2/c * phi2(a0*swept/c)
    swept_integral = vr * swept * swept / c * phi2(a0 * swept / c) if swept > 0.0 else 0.0
    resident_integral = (L - swept) * vr * t * phi1(a0 * t)
    z_mean = (swept_integral + resident_integral) / L
    tau_exit = min(t, L / c) if c > 0.0 else t
    z_exit = vr * tau_exit * phi1(a0 * tau_exit)
    rate_mean = vr - a0 * z_mean - c * z_exit / L
    return z_mean, sigma0 * z_mean + sigma1 * rate_mean + sigma2 * vr
