"""Distributed 2D LuGre friction over the contact patch with the aligning moment, normalized by the
normal load.

On the patch zeta in [0, L] (leading edge zeta = 0), both deflection fields are carried with the
belt at c = |r*omega| [m/s]:
    dz_i/dt + c*dz_i/dzeta = vr_i - C_i*z_i,   z_i(0, t) = 0,   i = x, y
with vr = (r*omega - v, -v_y) [m/s] and the decay rates C_i [1/s] of the coupled Stribeck function of
Velenis et al. (2005) (tirefriction.models.lumped2d.decay_rates).  With the pressure q (integral 1)
and x = s*(L/2 - zeta) the position along the wheel's x axis from the patch centre (s = sgn(r*omega),
+1 at omega = 0), the forces and the aligning moment, the first moment of the lateral force density:
    Fx/Fn = integral of q*(sigma0*z_x + sigma1(vr)*dz_x/dt) + sigma2*vr_x
    Fy/Fn = integral of q*(sigma0_y*z_y + sigma1_y(vr)*dz_y/dt) + sigma2_y*vr_y
    Mz/Fn = integral of q*x*(sigma0_y*z_y + sigma1_y(vr)*dz_y/dt + sigma2_y*vr_y)        [m]
For held inputs vr, hence every decay rate, is constant: each field is the 1D distributed patch
(tirefriction.models.distributed) with its own rate, on the same segments of material, so the step
is exact, and Fx, Fy, Mz are closed forms on the segments (the moment: the pressure times the
linear x, tirefriction.models.pressure.moment_pieces).

Step means: Fx and Fy as in the 1D model.  Mz for the uniform pressure from the exact moment
identity of W = integral of q*(L/2 - zeta)*z_y [m]:
    dW/dt = -C_y*W + c*z_y(L)/2 - c*I/L,   I = integral of z_y,
so C_y*h*mean(W) = h*mean(c*z_y(L))/2 - c*h*mean(I)/L - (W(h) - W(0)), with the 1D model's exact
means of c*z_y(L) and of I.  Where the division by C_y would amplify the rounding of those terms
(a few ulp of max|z_y|*(c + L/(4*h))) more than 1e3 times relative to mean(W), the step mean of
Mz, and for the other pressures every step mean, is a Gauss-Legendre quadrature in time of the
exact forces, as in the 1D model.
"""

import math
from typing import NamedTuple

from .distributed import (
    MAX_LENGTH,
    PatchState,
    _advanced,
    _ends,
    _friction,
    _held_weights,
    _lengthened,
    _merged_front,
    _pieces,
    _segment_weight,
    _weighted_integral,
    advanced_by,
    belt_rates,
    front_merges,
    patch_at_rest,
    patch_state_from_json,
    patch_state_to_json,
    patch_state_valid,
    steepest_rate,
    step_kinks,
    time_quadrature,
    uniform_mean,
    weight_total,
)
from .kinematics import bristle_damping
from .lumped2d import Forces2D, decay_rates
from .numerics import StepWork
from .pressure import UNIFORM, moment_pieces, pressure_laplace

# where mean(W) from the moment identity amplifies the rounding of its terms more than this many
# times, the step means are a quadrature in time
MOMENT_IDENTITY_LOSS = 1e3


class Patch2DState(NamedTuple):
    """The longitudinal and the lateral deflection fields, on the same segments of material."""

    x: PatchState
    y: PatchState


def patch_2d_at_rest(L: float) -> Patch2DState:
    return Patch2DState(patch_at_rest(L), patch_at_rest(L))


def patch_2d_state_to_json(state: Patch2DState) -> list:
    return [patch_state_to_json(state.x), patch_state_to_json(state.y)]


def patch_2d_state_from_json(data: list) -> Patch2DState:
    return Patch2DState(patch_state_from_json(data[0]), patch_state_from_json(data[1]))


def patch_2d_state_valid(data, parameters: dict) -> bool:
    """Two valid patch states (tirefriction.models.distributed.patch_state_valid) on the same segments."""
    if not (isinstance(data, list) and len(data) == 2):
        return False
    if not all(patch_state_valid(field, parameters) for field in data):
        return False
    return patch_state_from_json(data[0]).length == patch_state_from_json(data[1]).length


class _Rates2D(NamedTuple):
    x: tuple  # the longitudinal field's rates (tirefriction.models.distributed.belt_rates)
    y: tuple  # the lateral field's
    side: float  # s = sgn(r*omega) (+1 at omega = 0): x = s*(L/2 - zeta)
    damping_x: float  # sigma1(vr) [s/m]
    damping_y: float  # sigma1_y(vr) [s/m]


def _rates(v: float, v_y: float, omega: float, p: dict) -> _Rates2D:
    vr_x, vr_y, C_x, C_y, speed = decay_rates(v, v_y, omega, p)
    c = abs(p["r"] * omega)
    if c > 0.0 and not math.isfinite(max(C_x, C_y) / c * MAX_LENGTH):  # one belt for both fields
        c = 0.0
    return _Rates2D(
        belt_rates(vr_x, C_x, c),
        belt_rates(vr_y, C_y, c),
        -1.0 if p["r"] * omega < 0.0 else 1.0,
        bristle_damping(speed, p["sigma1"], p["v_d"]),
        bristle_damping(speed, p["sigma1_y"], p["v_d"]),
    )


class _Weights(NamedTuple):
    pressure: tuple  # pieces of q
    moment: tuple  # pieces of q*(L/2 - zeta)
    moment_total: float  # integral of q*(L/2 - zeta) [m]: L/2 - the pressure centroid


def _weights(p: dict) -> _Weights:
    pressure = _pieces(p)
    moment = moment_pieces(pressure, p["L"])
    return _Weights(pressure, moment, weight_total(moment, p["L"]))


def _moment(lateral: PatchState, q: _Rates2D, weights: _Weights, p: dict) -> float:
    """The integral of q*(L/2 - zeta)*(sigma0_y*z_y + sigma1_y*dz_y/dt + sigma2_y*vr_y) [m]: Mz/Fn but its side."""
    return _friction(
        lateral, q.y, p["L"], weights.moment, p["sigma0_y"], q.damping_y, p["sigma2_y"], weights.moment_total
    )[1]


def _forces(state: Patch2DState, q: _Rates2D, weights: _Weights, p: dict) -> Forces2D:
    L = p["L"]
    fx = _friction(state.x, q.x, L, weights.pressure, p["sigma0"], q.damping_x, p["sigma2"])[1]
    fy = _friction(state.y, q.y, L, weights.pressure, p["sigma0_y"], q.damping_y, p["sigma2_y"])[1]
    return Forces2D(fx, fy, q.side * _moment(state.y, q, weights, p))


def distributed_2d_friction(state: Patch2DState, v: float, v_y: float, omega: float, **p) -> Forces2D:
    """(Fx/Fn, Fy/Fn, Mz/Fn) at a state."""
    return _forces(state, _rates(v, v_y, omega, p), _weights(p), p)


def _moment_identity_mean(
    start: PatchState, end: PatchState, rates, h: float, L: float, moment: tuple, means: tuple
) -> float | None:
    """mean(W) over the step (uniform pressure: moment the pieces of (L/2 - zeta)/L; means: those of
    I and of c*z_y(L)) from the moment identity, or None where dividing by C_y amplifies the
    rounding of its terms more than MOMENT_IDENTITY_LOSS times (relative to mean(W)).  The terms
    round to a few ulp of size*(c + L/(4*h)), size the largest |z_y| at either end of the step:
    |I| <= size*L, |c*z_y(L)| <= c*size and |W| <= size*L/4."""
    integral, flux = means
    size = max(abs(z) for patch in (start, end) for z in patch.z_lead + patch.z_trail)
    if size == 0.0:
        return 0.0
    W0 = _weighted_integral(start, _ends(start), L, moment)
    W1 = _weighted_integral(end, _ends(end), L, moment)
    W = (0.5 * flux - rates.c * integral / L - (W1 - W0) / h) / rates.a if rates.a > 0.0 else math.inf
    return W if size * (rates.c + L / (4.0 * h)) <= MOMENT_IDENTITY_LOSS * rates.a * abs(W) else None


def distributed_2d_step(
    state: Patch2DState, v: float, v_y: float, omega: float, h: float, *, work: StepWork | None = None, **p
) -> tuple[Patch2DState, Forces2D]:
    """Advance both fields exactly over a step h [s] with v, v_y, omega held.

    Returns (state at the end of the step, the step means of (Fx/Fn, Fy/Fn, Mz/Fn)).  work: adds the
    segments visited, as in the 1D model.
    """
    L, N = p["L"], int(p["N"])
    state = Patch2DState(_lengthened(state.x, L, N), _lengthened(state.y, L, N))
    q = _rates(v, v_y, omega, p)
    weights = _weights(p)
    ends = _ends(state.x)
    held_x, held_y = _held_weights(q.x, h, L), _held_weights(q.y, h, L)
    moved = Patch2DState(_advanced(state.x, ends, q.x, h, L, *held_x), _advanced(state.y, ends, q.y, h, L, *held_y))
    sigmas_x = (p["sigma0"], q.damping_x, p["sigma2"])
    sigmas_y = (p["sigma0_y"], q.damping_y, p["sigma2_y"])
    visits = 4
    means = None
    if int(p.get("pressure", UNIFORM)) == UNIFORM:
        fx = uniform_mean(state.x, ends, q.x, h, L, held_x, sigmas_x)[2]
        integral, flux, fy = uniform_mean(state.y, ends, q.y, h, L, held_y, sigmas_y)
        W = _moment_identity_mean(state.y, moved.y, q.y, h, L, weights.moment, (integral, flux))
        if W is not None:
            # integral of q*x*dz_y/dt = s*(-C_y*W + c*z_y(L)/2 - c*I/L) (uniform: integral of q*x = 0)
            ratio = -q.y.a * W + 0.5 * flux - q.y.c * integral / L
            means = Forces2D(fx, fy, q.side * (p["sigma0_y"] * W + q.damping_y * ratio))
        else:  # only the moment by the quadrature
            (moment,), pieces = _quadrature_means(state, ends, q, h, weights, p, moment_only=True)
            means = Forces2D(fx, fy, moment)
            visits += 12 * pieces * 3
    if means is None:
        means, pieces = _quadrature_means(state, ends, q, h, weights, p)
        means = Forces2D(*means)
        visits += 12 * pieces * 3 * (2 + 2 * len(weights.pressure))
    if work is not None:
        work.done += len(ends) * visits
    if front_merges(moved.x, q.x.c * h, L, N):
        moved = Patch2DState(_merged_front(moved.x), _merged_front(moved.y))
    return moved, means


def _quadrature_means(
    state: Patch2DState, ends: list, q: _Rates2D, h: float, weights: _Weights, p: dict, moment_only: bool = False
) -> tuple[tuple, int]:
    """The step means of (Fx/Fn, Fy/Fn, Mz/Fn), or of Mz/Fn alone, by time_quadrature of the exact
    forces: (means, pieces)."""
    L = p["L"]
    pieces = weights.pressure + weights.moment
    scale = max(steepest_rate(field, ends, rates, L, pieces) for field, rates in ((state.x, q.x), (state.y, q.y)))

    def forces_at(tau: float) -> tuple:
        lateral = advanced_by(state.y, ends, q.y, tau, L)
        if moment_only:
            return (q.side * _moment(lateral, q, weights, p),)
        return _forces(Patch2DState(advanced_by(state.x, ends, q.x, tau, L), lateral), q, weights, p)

    return time_quadrature(step_kinks(state.x, ends, q.x.c, h, L, pieces), scale, forces_at)


def _steady_patch(rates, L: float) -> PatchState:
    """The steady profile z_s*(1 - exp(-lambda*zeta)), z_s = vr/C, lambda = C/c, as one segment
    (c = 0: z_s over the whole patch)."""
    _vr, a, c, exponent = rates
    z_s = rates.vr / a if a > 0.0 else 0.0
    if c == 0.0:
        return PatchState((z_s,), (z_s,), (L,), (0.0,), (0.5,))
    return PatchState((0.0,), (-z_s * math.expm1(-exponent * L),), (L,), (exponent,), (_segment_weight(exponent, L),))


def distributed_2d_steady_state(v: float, v_y: float, omega: float, **p) -> Forces2D:
    """Closed-form steady (Fx/Fn, Fy/Fn, Mz/Fn) of the continuous patch at held inputs: with
    z_i = z_s,i*(1 - exp(-lambda_i*zeta)), z_s,i = vr_i/C_i, lambda_i = C_i/c,
        F_i/Fn = sigma0_i*z_s,i*(1 - Q(lambda_i*L)) + sigma2_i*vr_i   (Q: the pressure's Laplace transform)
        Mz/Fn = s*(sigma0_y*integral of q*(L/2 - zeta)*z_y + sigma2_y*vr_y*integral of q*(L/2 - zeta)),
    the last in closed form on the steady profile (the segment integrals of the patch).  unused:
    sigma1, sigma1_y, v_d and N, which do not change the steady state."""
    q = _rates(v, v_y, omega, p)
    weights = _weights(p)
    L = p["L"]
    pressure, flat, rate = int(p.get("pressure", UNIFORM)), p.get("flat", 0.5), p.get("pressure_rate", 0.0)

    def force(rates, sigma0: float, sigma2: float) -> float:
        if rates.a == 0.0:
            return sigma2 * rates.vr
        x = rates.exponent * L if rates.c > 0.0 else math.inf
        return sigma0 * rates.vr / rates.a * (1.0 - pressure_laplace(pressure, x, flat, rate)) + sigma2 * rates.vr

    steady_y = _steady_patch(q.y, L)
    moment = p["sigma0_y"] * _weighted_integral(steady_y, _ends(steady_y), L, weights.moment)
    moment += p["sigma2_y"] * q.y.vr * weights.moment_total
    return Forces2D(force(q.x, p["sigma0"], p["sigma2"]), force(q.y, p["sigma0_y"], p["sigma2_y"]), q.side * moment)
