"""Distributed LuGre friction model over the contact patch, normalized by the normal load.

On the patch zeta in [0, L] with uniform normal load, c = |r*omega| the belt speed [m/s] and
a0 = theta*sigma0*|vr|/g(vr) [1/s]:
    dz/dt(zeta, t) = vr - a0*z - c*dz/dzeta,   z(0, t) = 0
    F/Fn = (1/L) * integral over the patch of (sigma0*z + sigma1*dz/dt + sigma2*vr)

Discretization (method of lines, exponentially fitted upwind): nodes zeta_j = j*L/N, j = 1..N,
    dz_j/dt = vr - a0*z_j - b*(z_j - z_{j-1}),   z_0 = 0,   b = a0/(exp(lam) - 1),  lam = a0*L/(N*c)
(b -> c*N/L, plain upwind, as lam -> 0).  The fitted b makes the nodal steady state the exact one,
z_j = z_s*(1 - exp(-j*lam)), z_s = vr/a0, and the patch mean is taken with the cell rule that
is exact for that profile, so the steady force equals the closed form at every N.  The
transient converges to the exact solution at first order in N.

For held inputs the system is linear with a constant lower-bidiagonal Toeplitz matrix; its
exponential is a convolution with Poisson weights, so distributed_lugre_step is exact in time
and unconditionally stable (the step map is a contraction in the max norm).
"""
import math
from typing import NamedTuple

import numpy as np
from scipy.special import gammainc

from .kinematics import bristle_decay_rate, relative_velocity, stribeck
from .numerics import exponential_cell_weight, phi1, phi2, poisson_pmf


class PatchState(NamedTuple):
    """Nodal deflections z_1..z_N [m] and the cell shape lam of the step that produced them.

    lam selects the cell rule of the patch mean (exact for that step's steady profile), so the
    reported mean deflection changes only when the profile does.
    """
    z: np.ndarray
    lam: float = 0.0


def patch_at_rest(N: int) -> PatchState:
    return PatchState(np.zeros(N))


def patch_state_to_json(state: PatchState) -> list:
    return [state.z.tolist(), state.lam]


def patch_state_from_json(data: list) -> PatchState:
    return PatchState(np.array(data[0], dtype=float), float(data[1]))


def patch_state_valid(data, parameters: dict) -> bool:
    """A restored state (JSON form): N finite deflections and a cell shape lam >= 0 (infinite for
    a locked wheel)."""
    try:
        z, lam, cells = np.array(data[0], dtype=float), float(data[1]), int(parameters["N"])
    except (TypeError, ValueError, IndexError, OverflowError):
        return False
    return z.shape == (cells,) and bool(np.all(np.isfinite(z))) and lam >= 0.0


def _patch_rates(v: float, omega: float, N: int, sigma0: float, mu_c: float, mu_s: float,
                 v_s: float, alpha: float, theta: float, L: float, r: float):
    """(vr, a0, b, lam) of the semi-discrete system for held inputs."""
    vr = relative_velocity(v, omega, r)
    a0 = bristle_decay_rate(vr, sigma0, mu_c, mu_s, v_s, alpha, theta)
    c = abs(r * omega)
    cell = L / N
    if a0 == 0.0:
        return vr, a0, c / cell, 0.0
    lam = a0 / c * cell if c > 0.0 else math.inf  # a0/c first: both may be subnormal
    if lam == 0.0:  # lam underflowed: b takes its limit, the plain upwind c/cell
        return vr, a0, c / cell, 0.0
    # b = a0/(exp(lam) - 1), written so that it underflows to 0 instead of overflowing
    return vr, a0, a0 * math.exp(-lam) / -math.expm1(-lam), lam


def _patch_mean(z: np.ndarray, lam: float) -> float:
    """Mean of the profile over the patch, exact for z = A + B*exp(-lam*zeta/cell) in each cell."""
    return (z[:-1].sum() + exponential_cell_weight(lam) * z[-1]) / z.size


def distributed_lugre_steady_profile(v: float, omega: float, *, N: int, sigma0: float,
                                     mu_c: float, mu_s: float, v_s: float, alpha: float,
                                     theta: float, L: float, r: float) -> np.ndarray:
    """Nodal steady profile z_j = (vr/a0)*(1 - exp(-j*lam)) [m], j = 1..N."""
    vr, a0, _, lam = _patch_rates(v, omega, N, sigma0, mu_c, mu_s, v_s, alpha, theta, L, r)
    if a0 == 0.0:
        return np.zeros(N)
    return (vr / a0) * -np.expm1(-lam * np.arange(1, N + 1))


def distributed_lugre_step(state: PatchState, v: float, omega: float, h: float, *, N: int,
                           sigma0: float, sigma1: float, sigma2: float, mu_c: float,
                           mu_s: float, v_s: float, alpha: float, theta: float, L: float,
                           r: float) -> tuple[PatchState, float]:
    """Advance the patch exactly over a step h [s] with v, omega held.

    Returns (state at the end of the step, mean of F/Fn over the step).
    """
    vr, a0, b, lam = _patch_rates(v, omega, N, sigma0, mu_c, mu_s, v_s, alpha, theta, L, r)
    z = state.z
    if a0 == 0.0 and b == 0.0:  # standstill: nothing moves
        return state, sigma0 * _patch_mean(z, state.lam)
    z_ss = distributed_lugre_steady_profile(v, omega, N=N, sigma0=sigma0, mu_c=mu_c, mu_s=mu_s,
                                            v_s=v_s, alpha=alpha, theta=theta, L=L, r=r)
    k = np.arange(N)
    decay = a0 + b
    if b * h > 0.0:
        # exp(A*h) = exp(-a0*h) * sum_k Poisson(k; b*h) * shift^k, and its mean over the step
        end_weights = math.exp(-a0 * h) * poisson_pmf(k, b * h)
        mean_weights = np.exp(k * math.log(b / decay)) * gammainc(k + 1, decay * h) / (decay * h)
        mean_weights[0] = phi1(decay * h)  # = gammainc(1, x)/x, which scipy gives as 0 for a subnormal x
    else:  # (nearly) locked wheel: no transport, every node relaxes on its own
        end_weights = np.zeros(N)
        mean_weights = np.zeros(N)
        end_weights[0] = math.exp(-decay * h)
        mean_weights[0] = phi1(decay * h)
    deviation = z - z_ss
    z_end = z_ss + np.convolve(end_weights, deviation)[:N]
    z_mean = z_ss + np.convolve(mean_weights, deviation)[:N]
    # F/Fn is affine in the profile for held inputs: its step mean is its value at the mean profile
    _, mu_mean = distributed_lugre_friction(PatchState(z_mean, lam), v, omega, N=N, sigma0=sigma0,
                                            sigma1=sigma1, sigma2=sigma2, mu_c=mu_c, mu_s=mu_s,
                                            v_s=v_s, alpha=alpha, theta=theta, L=L, r=r)
    return PatchState(z_end, lam), mu_mean


def distributed_lugre_rate(z: np.ndarray, v: float, omega: float, *, N: int, sigma0: float,
                           mu_c: float, mu_s: float, v_s: float, alpha: float, theta: float,
                           L: float, r: float, **unused) -> tuple[np.ndarray, float]:
    """(dz_j/dt of the semi-discrete patch [m/s], the cell shape lam of these inputs)."""
    vr, a0, b, lam = _patch_rates(v, omega, N, sigma0, mu_c, mu_s, v_s, alpha, theta, L, r)
    upstream = np.concatenate(([0.0], z[:-1]))
    return vr - a0 * z - b * (z - upstream), lam


def distributed_lugre_friction(state: PatchState, v: float, omega: float, **parameters) -> tuple[float, float]:
    """(patch-mean deflection [m], F/Fn) at a patch state with v, omega applied."""
    p = parameters
    rate, _ = distributed_lugre_rate(state.z, v, omega, **p)
    z_mean = _patch_mean(state.z, state.lam)
    vr = relative_velocity(v, omega, p["r"])
    return z_mean, p["sigma0"] * z_mean + p["sigma1"] * _patch_mean(rate, state.lam) + p["sigma2"] * vr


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
