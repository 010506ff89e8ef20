"""Lumped 2D LuGre friction with the aligning moment, normalized by the normal load.

The relative velocity of the bristle base against the road, in the wheel frame (ISO 8855: x along
the wheel heading, y to the left), is vr = (r*omega - v, -v_y) [m/s].  The coupled Stribeck function
of Velenis, Tsiotras, Canudas de Wit & Sorine (Vehicle System Dynamics 43(1), 2005), with the
kinetic and static coefficients M_k = diag(mu_c, mu_c_y), M_s = diag(mu_s, mu_s_y):
    g(vr) = |M_k^2 vr|/|M_k vr| + (|M_s^2 vr|/|M_s vr| - |M_k^2 vr|/|M_k vr|)*exp(-(|vr|/v_s)^gamma)
gives each direction its decay rate C_i = theta*sigma0_i*|M_k^2 vr|/(g*mu_ki^2) [1/s] (isotropic:
the 1D rate theta*sigma0*|vr|/g).  With c = |r*omega| the belt speed, the states are the patch
means of the deflections, z_x and z_y [m], and the first moment of the lateral deflection about
the patch centre along the wheel's x axis, z_m = (1/L)*integral x*z_y dx [m^2]:
    dz_x/dt = vr_x - a_x*z_x,   a_x = C_x + kappa*c          (the 1D lumped model)
    dz_y/dt = vr_y - a_y*z_y,   a_y = C_y + kappa_y*c
    dz_m/dt = -b*z_m - r*omega*z_y,   b = C_y + 6*c/L
The last is the exact moment equation of the uniform patch, -C_y*z_m - c*z_y + (c/2)*z_y(L) in the
coordinate zeta = L/2 - x*sgn(r*omega) from the leading edge, closed with the trailing-edge
deflection of the quadratic profile through z_y(0) = 0 with these z_y and z_m, z_y(L) = -12*z_m/L,
and written in the wheel's x (the factor sgn(r*omega)), so that a wheel turned round,
(v, v_y, omega) -> -(v, v_y, omega), has the same Mz: at small slip it gives the brush model's
pneumatic trail L/6 exactly.
    Fx/Fn = sigma0*z_x + sigma1(vr)*dz_x/dt + sigma2*vr_x
    Fy/Fn = sigma0_y*z_y + sigma1_y(vr)*dz_y/dt + sigma2_y*vr_y
    Mz/Fn = sigma0_y*z_m + sigma1_y(vr)*dz_m/dt                               [m]
with sigma1_i(vr) = sigma1_i*exp(-(|vr|/v_d)^2) (v_d = 0: constant).  Fy opposes the lateral
sliding and Mz = -t*Fy is self-aligning, t the pneumatic trail.  For held inputs the system is
linear with constant rates, so lumped_2d_step solves it exactly (divided differences of exp).
"""

import math
from typing import NamedTuple

from .kinematics import bristle_damping
from .numerics import held_relaxation, phi1, relaxation_integrals, simplex_integrals


class Lumped2DState(NamedTuple):
    z_x: float = 0.0  # mean longitudinal deflection [m]
    z_y: float = 0.0  # mean lateral deflection [m]
    z_m: float = 0.0  # first moment of the lateral deflection about the patch centre [m^2]


class Forces2D(NamedTuple):
    """Normalized forces Fx/Fn, Fy/Fn [1] and moment Mz/Fn [m]."""

    x: float
    y: float
    m: float


def _norm(x: float, y: float) -> float:
    """sqrt(x^2 + y^2), by hypot only where the squares would underflow or overflow."""
    square = x * x + y * y
    return math.sqrt(square) if 1e-290 < square < 1e290 else math.hypot(x, y)


def relative_velocity_2d(v: float, v_y: float, omega: float, r: float) -> tuple[float, float]:
    """vr = (r*omega - v, -v_y) [m/s]."""
    return r * omega - v, -v_y


def slip_angle(v: float, v_y: float) -> float:
    """alpha = atan2(-v_y, |v|) [rad] (ISO 8855, TNO MF-Tyre: Fy > 0 for alpha > 0); 0 at rest."""
    return math.atan2(-v_y, abs(v))


def _metric_ratio(m_x: float, m_y: float, u_x: float, u_y: float) -> float:
    """|M^2 u|/|M u| for M = diag(m_x, m_y) and the unit vector u of vr (no underflow of M*vr)."""
    return _norm(m_x * m_x * u_x, m_y * m_y * u_y) / _norm(m_x * u_x, m_y * u_y)


def _stribeck_of(speed, kinetic, u_x, u_y, mu_s, mu_s_y, v_s, gamma) -> float:
    static = _metric_ratio(mu_s, mu_s_y, u_x, u_y)
    return kinetic + (static - kinetic) * math.exp(-((speed / v_s) ** gamma))


class Rates2D(NamedTuple):
    vr_x: float  # [m/s]
    vr_y: float  # [m/s]
    a_x: float  # decay of z_x [1/s]
    a_y: float  # decay of z_y [1/s]
    b: float  # decay of z_m [1/s]
    c: float  # belt speed |r*omega| [m/s]
    w: float  # r*omega [m/s]: the leading edge ahead of the patch centre (w > 0) or behind it
    damping_x: float  # sigma1(vr) [s/m]
    damping_y: float  # sigma1_y(vr) [s/m]


class DecayRates(NamedTuple):
    vr_x: float  # [m/s]
    vr_y: float  # [m/s]
    C_x: float  # theta*sigma0*|M_k^2 vr|/(g*mu_c^2) [1/s]
    C_y: float  # theta*sigma0_y*|M_k^2 vr|/(g*mu_c_y^2) [1/s]
    speed: float  # |vr| [m/s]


def decay_rates(v: float, v_y: float, omega: float, p: dict) -> DecayRates:
    """The relative velocity and the bristle decay rates C_x, C_y of the coupled Stribeck function
    (p: the model parameters)."""
    vr_x, vr_y = relative_velocity_2d(v, v_y, omega, p["r"])
    mu_c, mu_c_y = p["mu_c"], p["mu_c_y"]
    speed = _norm(vr_x, vr_y)
    if speed > 0.0:
        u_x, u_y = vr_x / speed, vr_y / speed
        kinetic_norm = _norm(mu_c * mu_c * u_x, mu_c_y * mu_c_y * u_y)  # |M_k^2 u|, u = vr/|vr|
        kinetic = kinetic_norm / _norm(mu_c * u_x, mu_c_y * u_y)
        g = _stribeck_of(speed, kinetic, u_x, u_y, p["mu_s"], p["mu_s_y"], p["v_s"], p["gamma"])
        lam = p["theta"] * speed * kinetic_norm / g
        return DecayRates(vr_x, vr_y, lam * p["sigma0"] / (mu_c * mu_c), lam * p["sigma0_y"] / (mu_c_y * mu_c_y), speed)
    return DecayRates(vr_x, vr_y, 0.0, 0.0, speed)


def rates_2d(v: float, v_y: float, omega: float, p: dict) -> Rates2D:
    """The constant rates of held inputs (p: the model parameters)."""
    vr_x, vr_y, C_x, C_y, speed = decay_rates(v, v_y, omega, p)
    c = abs(p["r"] * omega)
    v_d = p["v_d"]
    return Rates2D(
        vr_x,
        vr_y,
        C_x + p["kappa"] * c,
        C_y + p["kappa_y"] * c,
        C_y + 6.0 * c / p["L"],
        c,
        p["r"] * omega,
        bristle_damping(speed, p["sigma1"], v_d),
        bristle_damping(speed, p["sigma1_y"], v_d),
    )


def _forces(z_x: float, z_y: float, z_m: float, q: Rates2D, p: dict) -> Forces2D:
    """The normalized forces at the states (or at their step means: the forces are affine in them)."""
    return Forces2D(
        p["sigma0"] * z_x + q.damping_x * (q.vr_x - q.a_x * z_x) + p["sigma2"] * q.vr_x,
        p["sigma0_y"] * z_y + q.damping_y * (q.vr_y - q.a_y * z_y) + p["sigma2_y"] * q.vr_y,
        p["sigma0_y"] * z_m + q.damping_y * (-q.b * z_m - q.w * z_y),
    )


def lumped_2d_friction(state: Lumped2DState, v: float, v_y: float, omega: float, **p) -> Forces2D:
    """(Fx/Fn, Fy/Fn, Mz/Fn) at a state."""
    return _forces(*state, rates_2d(v, v_y, omega, p), p)


def lumped_2d_step(state: Lumped2DState, v: float, v_y: float, omega: float, h: float, **p):
    """Advance the states exactly over h [s] with v, v_y, omega held.

    Returns (state at the end of the step, the step means of (Fx/Fn, Fy/Fn, Mz/Fn)).  z_x and z_y
    relax as in the 1D model.  z_m, driven by z_y, is written with the weights T_k = h*E[-b*h,
    -a_y*h, 0 (k - 2 times)] (E the divided differences of exp: integrals of exponentials over
    simplices, _moment_weights):
        a_y*h < 1:  z_m(h) = z_m0*exp(-b*h) - w*(z_y0*T_2 + vr_y*h*T_3),
                    mean    z_m0*phi1(b*h) - w*(z_y0*T_3 + vr_y*h*T_4)
        a_y*h >= 1: with z_y = z_s + d*exp(-a_y*t), z_s = vr_y/a_y,
                    z_m(h) = z_m0*exp(-b*h) - w*(z_s*h*phi1(b*h) + d*T_2),
                    mean    z_m0*phi1(b*h) - w*(z_s*h*phi2(b*h) + d*T_3)
    (w = r*omega; the first has no cancellation where z_s is large, the second no product of large
    h and small rates); every product stays finite for any h.  Where a_y*h overflows, the lateral states are at
    their steady values.
    """
    q = rates_2d(v, v_y, omega, p)
    z_x, z_y, z_m = state
    x_end, x_mean = held_relaxation(z_x, q.vr_x, q.a_x, h)
    if math.isinf(q.a_y * h):
        steady = _steady_states(q)
        return Lumped2DState(x_end, *steady[1:]), _forces(x_mean, *steady[1:], q, p)
    y_end, y_mean = held_relaxation(z_y, q.vr_y, q.a_y, h)
    T2, T3, T4 = _moment_weights(q.a_y, q.b, h)
    if q.a_y * h < 1.0:
        m_end = z_m * math.exp(-q.b * h) - q.w * (z_y * T2 + (q.vr_y * h) * T3)
        m_mean = z_m * phi1(q.b * h) - q.w * (z_y * T3 + (q.vr_y * h) * T4)
    else:
        z_s = q.vr_y / q.a_y
        d = z_y - z_s
        W1, W2, _ = relaxation_integrals(q.b, h)
        m_end = z_m * math.exp(-q.b * h) - q.w * (z_s * W1 + d * T2)
        m_mean = z_m * phi1(q.b * h) - q.w * (z_s * W2 + d * T3)
    return Lumped2DState(x_end, y_end, m_end), _forces(x_mean, y_mean, m_mean, q, p)


def _moment_weights(a: float, b: float, h: float) -> tuple[float, float, float]:
    """(T_2, T_3, T_4) = h*E[-b*h, -a*h, 0 (k - 2 times)] for rates a, b >= 0 with a*h finite:
    T_2 = exp(-m*h)*h*phi1(|b - a|*h), m = min(a, b); with the larger rate R and the other one q,
    where R*h >= 1 the recursion of divided differences (cancelling a factor of at most 4),
    T_3 = (h*phi1(q*h) - T_2)/(R*h), T_4 = (h*phi2(q*h) - T_3)/(R*h) (relaxation_integrals: 1/q
    where q*h overflows; divided by R and then by h where R*h overflows); else every point is
    within 1 of 0, where simplex_integrals sums the Taylor series of T_3 and T_4 in one loop."""
    low, high = min(a, b), max(a, b)
    spread = (high - low) * h
    T2 = math.exp(-low * h) * (h * phi1(spread) if not math.isinf(spread) else 1.0 / (high - low))
    if high * h < 1.0:
        triangle, tetrahedron = simplex_integrals(b * h, a * h)
        return T2, h * triangle, h * tetrahedron
    first, second, _ = relaxation_integrals(low, h)
    scale = high * h
    if math.isinf(scale):  # divided by R, then by h
        T3 = (first - T2) / high / h
        return T2, T3, (second - T3) / high / h
    T3 = (first - T2) / scale
    return T2, T3, (second - T3) / scale


def _steady_states(q: Rates2D) -> tuple[float, float, float]:
    """(z_x, z_y, z_m) at steady state (0 where a rate is 0: no deflection builds up at rest)."""
    z_x = q.vr_x / q.a_x if q.a_x > 0.0 else 0.0
    z_y = q.vr_y / q.a_y if q.a_y > 0.0 else 0.0
    z_m = -q.w * z_y / q.b if q.b > 0.0 else 0.0
    return z_x, z_y, z_m


def lumped_2d_steady_state(v: float, v_y: float, omega: float, **p) -> Forces2D:
    """Steady (Fx/Fn, Fy/Fn, Mz/Fn): sigma0_i*vr_i/a_i + sigma2_i*vr_i and
    Mz/Fn = -sigma0_y*r*omega*z_y/b; the pneumatic trail -Mz/Fy = r*omega/(C_y + 6*c/L) (without
    sigma2_y) goes from L/6 at small slip (rolling forward) to 0 in full sliding.  The damping terms
    vanish with the rates."""
    q = rates_2d(v, v_y, omega, p)
    z_x, z_y, z_m = _steady_states(q)
    return Forces2D(
        p["sigma0"] * z_x + p["sigma2"] * q.vr_x, p["sigma0_y"] * z_y + p["sigma2_y"] * q.vr_y, p["sigma0_y"] * z_m
    )
