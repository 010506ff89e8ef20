"""Distributed LuGre friction model over the contact patch, normalized by the normal load.

On the patch zeta in [0, L] (leading edge zeta = 0), with c = |r*omega| the belt speed [m/s] and
a = theta*sigma0*|vr|/g(vr) [1/s]:
    dz/dt + c*dz/dzeta = vr - a*z,   z(0, t) = 0
    F/Fn = (1/L) * integral over the patch of (sigma0*z + sigma1(vr)*dz/dt) + sigma2*vr
         = sigma0*Z + sigma1(vr)*(vr - a*Z - c*z(L)/L) + sigma2*vr,   Z = patch mean of z,
with the bristle damping sigma1(vr) = sigma1*exp(-(vr/v_d)^2) (v_d = 0: the constant sigma1).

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

A patch lengthened between steps (L raised) reaches beyond the material the state holds: that new
part holds undeflected bristles, z = 0 (material coming into contact, as at the leading edge), as one
more segment, so every bound holds there (|z| <= mu_s/(theta*sigma0)), and the next step carries their
damping transient sigma1(vr)*vr, as a start from rest does; material the last step
carried past the old trailing edge is still held and counts with the deflection it has.  A shorter
patch lets the material beyond it leave.

The leading edge is zeta = 0 for either sign of omega: the seed's |r*omega| formulation, where the
belt speed is a magnitude (a reversal of omega does not bring the trailing bristles back).
"""

import bisect
import itertools
import math
from typing import NamedTuple

from .kinematics import bristle_damping, bristle_decay_rate, relative_velocity, stribeck
from .numerics import (
    GAUSS_LEGENDRE_12,
    StepWork,
    exp_divided_difference,
    exponential_cell_weight,
    graded_cuts,
    phi1,
    phi2,
    phi3,
    power_moments,
    relaxation_integrals,
    simplex_integrals,
)
from .pressure import UNIFORM, pressure_laplace, pressure_pieces


class PatchState(NamedTuple):
    """The segments of material in the patch, from the leading edge (tuples of floats, one length).

    z_lead, z_trail: deflection at each end [m]; length [m]; exponent: kappa [1/m];
    weight: exponential_cell_weight(kappa*length), so the segment mean is
    z_lead + (z_trail - z_lead)*weight.  A step first lengthens a patch whose segments fall short
    of L (_lengthened).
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
    if (
        len(data) != 5
        or any(len(values) != count for values in state)
        or not 1 <= count <= segment_capacity(parameters["N"])
    ):
        return False
    if not all(math.isfinite(x) for values in state for x in values):
        return False
    if not (all(length > 0.0 for length in state.length) and all(k >= 0.0 for k in state.exponent)):
        return False
    return all(
        abs(w - _segment_weight(k, length)) <= 1e-12 * w
        for w, k, length in zip(state.weight, state.exponent, state.length)
    )


MAX_LENGTH = 10.0  # [m] the upper bound of L: no segment is longer, so kappa*length stays finite


class _Rates(NamedTuple):
    vr: float  # r*omega - v [m/s]
    a: float  # decay rate [1/s]
    c: float  # belt speed [m/s], 0 where the belt does not move (or a/c overflows)
    exponent: float  # a/c [1/m] of new material, 0 where c = 0


def _rates(
    v: float,
    omega: float,
    sigma0: float,
    mu_c: float,
    mu_s: float,
    v_s: float,
    alpha: float,
    theta: float,
    r: float,
    **unused,
) -> _Rates:
    vr = relative_velocity(v, omega, r)
    return belt_rates(vr, bristle_decay_rate(vr, sigma0, mu_c, mu_s, v_s, alpha, theta), abs(r * omega))


def belt_rates(vr: float, a: float, c: float) -> _Rates:
    """The rates of a patch whose bristles relax at a [1/s] under the slip vr [m/s] on a belt at c
    [m/s]; c = 0 where a/c overflows (c ~ 1e-300: the belt moves less than 1e-290 m/s)."""
    exponent = a / c if c > 0.0 else 0.0
    if not math.isfinite(exponent * MAX_LENGTH):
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


def _segment_integrals(state: PatchState, count: int) -> list:
    """The integrals of the first `count` segments [m^2]."""
    z_lead, z_trail, length, _, weight = state
    return [
        l * (a + (b - a) * w) for a, b, l, w in zip(z_lead[:count], z_trail[:count], length[:count], weight[:count])
    ]


def _ends(state: PatchState) -> list:
    """Position of each segment's trailing end [m] (of the leading end of the next one)."""
    return list(itertools.accumulate(state.length))


def _shifted(z_lead: float, slope: float, exponent: float, y: float) -> tuple[float, float]:
    """(z, dz/dy) at y into a segment: the leading end of the piece of it that starts there."""
    return z_lead + slope * y * phi1(exponent * y), slope * math.exp(-exponent * y)


def _value_at(state: PatchState, ends: list, x: float) -> float:
    """z at x [m] from the leading edge (beyond the last segment: its shape continued)."""
    j = min(bisect.bisect_left(ends, x), len(ends) - 1)
    y = x - (ends[j - 1] if j else 0.0)
    z_lead, exponent = state.z_lead[j], state.exponent[j]
    return z_lead + _slope(z_lead, state.z_trail[j], state.length[j], exponent) * y * phi1(exponent * y)


def _weighted_integral(state: PatchState, ends: list, L: float, pieces: tuple) -> float:
    """Integral over [0, L] of w(zeta)*z(zeta) [m] for a weight given by pressure pieces, in closed
    form on every overlap of a segment and a piece, in the overlap's own coordinate u:
      polynomial w = g0 + g1*u + g2*u^2 + g3*u^3:
          sum_m g_m*(z1*Y^(m+1)/(m+1) + slope1*Y^(m+2)*j_m(kappa*Y)),
          j_m(x) = integral_0^1 s^(m+1)*phi1(x*s) ds = (phi1(x) - M_(m+1)(x))/(m+1)  (j_0 = phi2, j_1 = phi2 - phi3)
      exponential w = (w0 + w1*u)*exp(-b*u), with B = b*Y, X = kappa*Y:
          w0*(z1*Y*phi1(B) + slope1*Y^2*exp[0, -B - X, -B])
          + w1*Y^2*(z1*M_1(B) + slope1*Y*(exp[0, -B, -B, -B - X] + exp[0, -B, -B - X, -B - X]))
      (the last: -d/dB of exp[0, -B, -B - X] = integral_0^1 s^2*exp(-B*s)*phi1(X*s) ds).
    """
    total, start = 0.0, 0.0
    last = len(ends) - 1
    for j, end in enumerate(ends):
        if start >= L:
            break
        end = L if j == last else min(end, L)
        z_lead, z_trail, length, exponent, weight = (
            state.z_lead[j],
            state.z_trail[j],
            state.length[j],
            state.exponent[j],
            state.weight[j],
        )
        for piece in pieces:
            left, right = max(start, piece.start), min(end, piece.end)
            if right <= left:
                continue
            constant = piece.rate == 0.0 and not (piece.a1 or piece.a2 or piece.a3)
            if constant and left == start and right - left == length:
                total += piece.a0 * (
                    length * (z_lead + (z_trail - z_lead) * weight)
                )  # a whole segment, constant weight
                continue
            slope = _slope(z_lead, z_trail, length, exponent)
            y1, Y = left - start, right - left
            (z1, slope1), x = _shifted(z_lead, slope, exponent, y1), exponent * Y
            d = left - piece.start
            if piece.rate > 0.0:
                b = piece.rate * Y
                triangle, _ = simplex_integrals(b + x, b)
                total += piece.at(left) * (z1 * Y * phi1(b) + slope1 * Y * Y * triangle)
                if piece.a1:
                    g1 = piece.a1 * math.exp(-piece.rate * d)
                    steeper = exp_divided_difference((0.0, -b, -b, -b - x)) + exp_divided_difference(
                        (0.0, -b, -b - x, -b - x)
                    )
                    total += g1 * Y * Y * (z1 * power_moments(b)[0] + slope1 * Y * steeper)
                continue
            a1, a2, a3 = piece.a1, piece.a2, piece.a3
            g = (piece.at(left), a1 + (2.0 * a2 + 3.0 * a3 * d) * d, a2 + 3.0 * a3 * d, a3)  # Taylor at left
            total += g[0] * (z1 * Y + slope1 * Y * Y * phi2(x))
            if g[1]:  # j_1 = phi2 - phi3
                total += g[1] * Y * (z1 * Y / 2.0 + slope1 * Y * Y * (phi2(x) - phi3(x)))
            if g[2] or g[3]:
                p1, moments, power = phi1(x), power_moments(x), Y * Y
                for m in (2, 3):
                    total += g[m] * power * (z1 * Y / (m + 1) + slope1 * Y * Y * (p1 - moments[m]) / (m + 1))
                    power *= Y
        start = end
    return total


def _friction(
    state: PatchState,
    rates: _Rates,
    L: float,
    pieces: tuple,
    sigma0: float,
    sigma1: float,
    sigma2: float,
    total: float = 1.0,
) -> tuple[float, float]:
    """(Z = integral of q*z [m], F/Fn = sigma0*Z + sigma1*(vr*Q - a*Z - c*(q(L)*z(L) - integral of q'*z)) + sigma2*vr*Q)
    for a weight q given by pieces of integral Q = total (the pressure: 1)."""
    vr, a, c, _ = rates
    ends = _ends(state)
    z_mean = _weighted_integral(state, ends, L, pieces)
    outflow = 0.0
    if c > 0.0:
        derivative = tuple(d for d in (piece.derivative() for piece in pieces) if not d.is_zero())
        outflow = c * (pieces[-1].at(L) * _value_at(state, ends, L) - _weighted_integral(state, ends, L, derivative))
    return z_mean, sigma0 * z_mean + sigma1 * (vr * total - a * z_mean - outflow) + sigma2 * vr * total


def weight_total(pieces: tuple, L: float) -> float:
    """The integral over [0, L] of the weight given by pieces."""
    return _weighted_integral(patch_at_rest(L)._replace(z_lead=(1.0,), z_trail=(1.0,)), [L], L, pieces)


def patch_profile(state: PatchState, zeta) -> list:
    """The deflection z [m] at positions zeta [m] from the leading edge (beyond the last segment:
    its shape continued)."""
    ends = _ends(state)
    return [_value_at(state, ends, x) for x in zeta]


def _step_means(
    state: PatchState, ends: list, rates: _Rates, h: float, L: float, weights: tuple, weights_entered: tuple
) -> tuple[float, float]:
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
    staying = _segment_integrals(state, first)  # the integrals of z0 over the material that stays
    leaving_mean = leaving_flux = 0.0
    for j in range(first, last + 1):
        start, length, exponent = (ends[j - 1] if j else 0.0), state.length[j], state.exponent[j]
        end = L - start if j == last else length  # the part of the segment inside the patch
        rest = 0.0 if j == last else L - ends[j]  # from its trailing end to the trailing edge
        leaving = min(max(travel - rest, 0.0), end)  # its part within c*h of the trailing edge
        y_stay = end - leaving
        z_lead = state.z_lead[j]
        slope = _slope(z_lead, state.z_trail[j], length, exponent)
        staying.append(_piece_integral(z_lead, slope, exponent, y_stay))
        if leaving > 0.0:  # the piece [y_stay, end] leaves: integrals in the piece's own coordinate
            z1, slope1 = _shifted(z_lead, slope, exponent, y_stay)
            mean, flux = _leaving_piece(z1, slope1, exponent, leaving, rest, lam)
            share = leaving / travel  # the time means: c times an integral over time, over c*h
            leaving_mean += mean * share
            leaving_flux += flux * share
    # summed with compensation: near steady state the sigma1 term cancels to 1e-3 of its parts
    mean = phi1(a * h) * math.fsum(staying) + vr * max(stay_end, 0.0) * weights[1] + leaving_mean
    flux = c * leaving_flux
    if travel > 0.0:
        # bristles that leave (the vr part of their mean) and those that enter, and the outflow of
        # entered bristles once the whole patch has been renewed (h > T = L/c); c*T = min(c*h, L)
        T = min(h, L / c)
        share = T / h
        _, T_phi2, T_phi3 = weights_entered
        mean += min(travel, L) * vr * (2.0 * share * T_phi3 + (1.0 - share) * T_phi2)
        flux += min(travel, L) * vr * T_phi2 / h + (1.0 - share) * vr * L * phi1(lam * L)
    return mean, flux


def uniform_mean(state: PatchState, ends: list, rates: _Rates, h: float, L: float, held: tuple, sigmas: tuple):
    """(mean of I = integral of z [m^2], mean of c*z(L) [m^2/s], mean of F/Fn) over the step, uniform
    pressure: F/Fn = sigma0*I/L + sigma1*(vr - a*I/L - c*z(L)/L) + sigma2*vr (held: _held_weights)."""
    sigma0, sigma1, sigma2 = sigmas
    integral, flux = _step_means(state, ends, rates, h, L, *held)
    z_mean = integral / L
    return integral, flux, sigma0 * z_mean + sigma1 * (rates.vr - rates.a * z_mean - flux / L) + sigma2 * rates.vr


def _leaving_piece(z1: float, slope1: float, exponent: float, Y: float, rest: float, lam: float) -> tuple[float, float]:
    """A piece of material [0, Y] (profile z1 + slope1*y*phi1(kappa*y)) whose far end is `rest` from
    the trailing edge (its leading end s1 = rest + Y), so that y leaves after (s1 - y)/c.  Returns,
    per length Y (so that nothing underflows for the shortest pieces), (c * its integral of z over
    its time in the patch [m^2], its outflow integral int z(y)*exp(-lam*(s1 - y)) dy [m]), from
      int_0^Y (s1-y)*phi1(lam*(s1-y)) dy = Y*(s1-Y)*phi1(lam*(s1-Y)) + e*Y^2*phi2(lam*Y)
      int_0^Y y*phi1(kappa*y)*(s1-y)*phi1(lam*(s1-y)) dy = Y^2*phi2(kappa*Y)*(s1-Y)*phi1(lam*(s1-Y))
                                                         + e*Y^3*exp[0, 0, -kappa*Y, -lam*Y]
      int_0^Y y*phi1(kappa*y)*exp(-lam*(s1-y)) dy = e*Y^2*exp[0, -kappa*Y, -lam*Y]
    with e = exp(-lam*(s1 - Y)) (simplex integrals: every term is positive, no cancellation).
    """
    e = math.exp(-lam * rest)
    before = rest * phi1(lam * rest)  # c times the time every bristle of the piece spends in the patch at least
    x, q = exponent * Y, lam * Y
    flat = before + e * Y * phi2(q)
    triangle, tetrahedron = simplex_integrals(x, q)
    shaped = Y * phi2(x) * before + e * Y * Y * tetrahedron
    return z1 * flat + slope1 * shaped, z1 * e * phi1(q) + slope1 * e * Y * triangle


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
    return min(x / length, 1e300 / MAX_LENGTH)  # material shorter than 1e-290 m: kappa*length finite


def _merged_front(state: PatchState) -> PatchState:
    """The two leading segments as one, with the exponent that keeps their integral (their common
    one if they have the same)."""
    length = state.length[0] + state.length[1]
    z_lead, z_trail = state.z_lead[0], state.z_trail[1]
    if state.exponent[0] == state.exponent[1]:  # held inputs: one shape across both
        exponent = state.exponent[0]
    else:
        mean = sum(_segment_integrals(state, 2)) / length
        exponent = _shape_exponent((mean - z_lead) / (z_trail - z_lead) if z_trail != z_lead else 0.5, length)
    merged = (z_lead, z_trail, length, exponent, _segment_weight(exponent, length))
    return PatchState(*((value,) + values[2:] for value, values in zip(merged, state)))


def _lengthened(state: PatchState, L: float, N: int) -> PatchState:
    """The patch over [0, L] where its segments fall short of L (L raised between steps) by more
    than the rounding of their ends: the rest as one segment of undeflected bristles (z = 0), the two
    leading segments merged if that exceeds the capacity."""
    end = _ends(state)[-1]
    if not end < L * (1.0 - 1e-12):
        return state
    rest = (0.0, 0.0, L - end, 0.0, _segment_weight(0.0, L - end))
    state = PatchState(*(values + (value,) for value, values in zip(rest, state)))
    return _merged_front(state) if len(state.length) > segment_capacity(N) else state


def _advanced(
    state: PatchState, ends: list, rates: _Rates, h: float, L: float, weights: tuple, weights_entered: tuple
) -> PatchState:
    """The patch after h with the inputs held, every bristle exactly (weights: relaxation_integrals
    of a and h; weights_entered: of a and min(h, L/c)); the material of the step as one new segment."""
    vr, a, c, lam = rates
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
    return moved


def _held_weights(rates: _Rates, h: float, L: float) -> tuple:
    """(relaxation_integrals(a, h), those of a and T = min(h, L/c), the age of the oldest bristle
    that enters in the step)."""
    weights = relaxation_integrals(rates.a, h)
    T = min(h, L / rates.c) if rates.c > 0.0 else h
    return weights, weights if T == h else relaxation_integrals(rates.a, T)


def step_kinks(state: PatchState, ends: list, c: float, h: float, L: float, pieces: tuple) -> list:
    """0, h and the moments within the step at which a segment end crosses a kink of the weight
    or leaves the patch (where the patch integrals have a kink in time), in order."""
    kinks = {0.0, h}
    if c > 0.0:
        breaks = [piece.end for piece in pieces]
        for start in [0.0] + ends[:-1]:
            kinks.update(t for t in ((b - start) / c for b in breaks if b > start) if 0.0 < t < h)
    return sorted(kinks)


def steepest_rate(state: PatchState, ends: list, rates: _Rates, L: float, pieces: tuple) -> float:
    """R = a + c*(rate + kappa_max) [1/s]: the fastest exponential of the patch integrals in time."""
    _vr, a, c, _ = rates
    steepest = max(k for k, start in zip(state.exponent, [0.0] + ends[:-1]) if start < L)
    return a + c * (max(piece.rate for piece in pieces) + steepest)


def time_quadrature(times: list, scale: float, evaluate) -> tuple[tuple, int]:
    """Means over [times[0], times[-1]] of the values evaluate(tau) -> tuple: 12-point Gauss-Legendre
    between consecutive times, where they are polynomials of degree <= 3 in t times exponentials
    of rate at most `scale` that fall away from either end, so each interval is cut into pieces
    that grow from 1/scale by doubling from both ends toward its middle.  Returns (the means, the
    number of pieces)."""
    totals, count = None, 0
    for t0, t1 in itertools.pairwise(times):
        cuts = graded_cuts(t0, t1, 1.0 / scale if scale > 0.0 else math.inf)
        count += len(cuts) - 1
        for left, right in itertools.pairwise(cuts):
            for node, weight in zip(*GAUSS_LEGENDRE_12):
                values = evaluate(left + node * (right - left))
                totals = [0.0] * len(values) if totals is None else totals
                for i, value in enumerate(values):
                    totals[i] += weight * (right - left) * value
    h = times[-1] - times[0]
    return tuple(total / h for total in totals), count


def advanced_by(state: PatchState, ends: list, rates: _Rates, tau: float, L: float) -> PatchState:
    """The patch after tau with the inputs held (_advanced with its weights)."""
    return _advanced(state, ends, rates, tau, L, *_held_weights(rates, tau, L))


def _quadrature_mean(
    state: PatchState, ends: list, rates: _Rates, h: float, L: float, pieces: tuple, sigmas: tuple
) -> tuple[float, int]:
    """Mean of F/Fn over the step for a non-uniform pressure: time_quadrature of the exact F(t)
    between step_kinks.  Returns (the mean, the number of pieces)."""
    (mean,), count = time_quadrature(
        step_kinks(state, ends, rates.c, h, L, pieces),
        steepest_rate(state, ends, rates, L, pieces),
        lambda tau: (_friction(advanced_by(state, ends, rates, tau, L), rates, L, pieces, *sigmas)[1],),
    )
    return mean, count


def _pieces(p: dict) -> tuple:
    return pressure_pieces(int(p.get("pressure", UNIFORM)), p["L"], p.get("flat", 0.5), p.get("pressure_rate", 0.0))


def distributed_lugre_step(
    state: PatchState,
    v: float,
    omega: float,
    h: float,
    *,
    N: int,
    sigma0: float,
    sigma1: float,
    sigma2: float,
    mu_c: float,
    mu_s: float,
    v_s: float,
    alpha: float,
    theta: float,
    L: float,
    r: float,
    pressure: int = UNIFORM,
    flat: float = 0.5,
    pressure_rate: float = 2.0,
    v_d: float = 0.0,
    work: StepWork | None = None,
) -> tuple[PatchState, float]:
    """Advance the patch exactly over a step h [s] with v, omega held.

    Returns (state at the end of the step, mean of F/Fn over the step): in closed form for the
    uniform pressure, by _quadrature_mean for the others.  A patch lengthened since the last step
    gets undeflected bristles where its material falls short of L (_lengthened).  work: adds the
    segments visited: once for the step, and at each quadrature node (12 per piece) once to advance
    them and once per pressure piece in each of the two weighted integrals.
    """
    state = _lengthened(state, L, N)
    rates = _rates(v, omega, sigma0, mu_c, mu_s, v_s, alpha, theta, r)
    vr, _, c, _ = rates
    ends = _ends(state)
    weights, weights_entered = _held_weights(rates, h, L)
    sigma1 = bristle_damping(vr, sigma1, v_d)  # a constant over the held step
    visits = 1
    if pressure == UNIFORM:
        mu_mean = uniform_mean(state, ends, rates, h, L, (weights, weights_entered), (sigma0, sigma1, sigma2))[2]
    else:
        pieces = pressure_pieces(pressure, L, flat, pressure_rate)
        mu_mean, quadrature_pieces = _quadrature_mean(state, ends, rates, h, L, pieces, (sigma0, sigma1, sigma2))
        visits += 12 * quadrature_pieces * (1 + 2 * len(pieces))
    if work is not None:
        work.done += len(ends) * visits
    moved = _advanced(state, ends, rates, h, L, weights, weights_entered)
    return (_merged_front(moved) if front_merges(moved, c * h, L, N) else moved), mu_mean


def front_merges(moved: PatchState, travel: float, L: float, N: int) -> bool:
    """Whether the two leading segments of a patch moved by travel [m] are merged: the new
    material is shorter than L/N together with the segment behind it, or the patch is over its
    capacity."""
    return (
        len(moved.length) > 1
        and travel > 0.0
        and (moved.length[0] + moved.length[1] <= L / N or len(moved.length) > segment_capacity(N))
    )


def distributed_lugre_friction(state: PatchState, v: float, omega: float, **parameters) -> tuple[float, float]:
    """(pressure-weighted mean deflection Z = integral of q*z [m],
    F/Fn = sigma0*Z + sigma1(vr)*(vr - a*Z - c*(q(L)*z(L) - integral of q'*z)) + sigma2*vr)."""
    p = parameters
    rates = _rates(v, omega, **p)
    sigma1 = bristle_damping(rates.vr, p["sigma1"], p.get("v_d", 0.0))
    return _friction(state, rates, p["L"], _pieces(p), p["sigma0"], sigma1, p["sigma2"])


def distributed_lugre_steady_state(
    v: float,
    omega: float,
    *,
    sigma0: float,
    sigma2: float,
    mu_c: float,
    mu_s: float,
    v_s: float,
    alpha: float,
    theta: float,
    L: float,
    r: float,
    pressure: int = UNIFORM,
    flat: float = 0.5,
    pressure_rate: float = 2.0,
    **unused,
) -> float:
    """Closed-form steady F/Fn of the continuous patch (the seed's relation with the Magic Formula):

    sgn(vr)*(g/theta)*(1 - Q(L/Z)) + sigma2*vr,  Z = |r*omega|*g/(theta*sigma0*|vr|), with Q the
    Laplace transform of the pressure (tirefriction.models.pressure); uniform: 1 - Q = 1 + (Z/L)*(exp(-L/Z) - 1).
    unused: the other model parameters (sigma1, v_d, N), which do not change the steady state.
    """
    vr = relative_velocity(v, omega, r)
    if vr == 0.0:
        return 0.0
    g = stribeck(vr, mu_c, mu_s, v_s, alpha)
    x = L * theta * sigma0 * abs(vr) / (abs(r * omega) * g) if omega != 0.0 else math.inf
    return math.copysign(g / theta, vr) * (1.0 - pressure_laplace(pressure, x, flat, pressure_rate)) + sigma2 * vr


def distributed_lugre_response_from_rest(
    t: float,
    v: float,
    omega: float,
    *,
    sigma0: float,
    sigma1: float,
    sigma2: float,
    mu_c: float,
    mu_s: float,
    v_s: float,
    alpha: float,
    theta: float,
    L: float,
    r: float,
    v_d: float = 0.0,
    **unused,
) -> tuple[float, float]:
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
    return z_mean, sigma0 * z_mean + bristle_damping(vr, sigma1, v_d) * rate_mean + sigma2 * vr
