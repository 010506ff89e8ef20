"""Lumped LuGre friction model with the Stribeck effect, normalized by the normal load.

With vr = r*omega - v [m/s] and g(vr) the Stribeck function:
    dz/dt = vr - a*z,   a = theta*sigma0*|vr|/g(vr) + kappa*|r*omega|   [1/s]
    F/Fn  = sigma0*z + sigma1(vr)*dz/dt + sigma2*vr,   sigma1(vr) = sigma1*exp(-(vr/v_d)^2)
(v_d = 0: the constant sigma1).  For inputs held over a step, a and sigma1(vr) are constant and
the equation is linear, so lumped_lugre_step solves it exactly: z(h) = z0*exp(-a*h) + vr*h*phi1(a*h).
"""

from .kinematics import bristle_damping, bristle_decay_rate, relative_velocity
from .numerics import held_relaxation


def lumped_decay_rate(
    v: float,
    omega: float,
    *,
    sigma0: float,
    mu_c: float,
    mu_s: float,
    v_s: float,
    alpha: float,
    theta: float,
    kappa: float,
    r: float,
) -> float:
    """a = theta*sigma0*|vr|/g(vr) + kappa*|r*omega| [1/s]."""
    vr = relative_velocity(v, omega, r)
    return bristle_decay_rate(vr, sigma0, mu_c, mu_s, v_s, alpha, theta) + kappa * abs(r * omega)


def lumped_lugre_step(
    z: float,
    v: float,
    omega: float,
    h: float,
    *,
    sigma0: float,
    sigma1: float,
    sigma2: float,
    mu_c: float,
    mu_s: float,
    v_s: float,
    alpha: float,
    theta: float,
    kappa: float,
    r: float,
    v_d: float = 0.0,
) -> tuple[float, float]:
    """Advance z [m] exactly over a step h [s] with v, omega held.

    Returns (z at the end of the step, mean of F/Fn over the step).
    """
    vr = relative_velocity(v, omega, r)
    a = lumped_decay_rate(
        v, omega, sigma0=sigma0, mu_c=mu_c, mu_s=mu_s, v_s=v_s, alpha=alpha, theta=theta, kappa=kappa, r=r
    )
    z_end, z_mean = held_relaxation(z, vr, a, h)
    # F/Fn is affine in z for held inputs, so its step mean is its value at the mean of z
    return z_end, sigma0 * z_mean + bristle_damping(vr, sigma1, v_d) * (vr - a * z_mean) + sigma2 * vr


def lumped_lugre_rate(
    z: float,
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
    kappa: float,
    r: float,
    v_d: float = 0.0,
) -> float:
    """dz/dt = vr - a*z [m/s]."""
    return relative_velocity(v, omega, r) - z * lumped_decay_rate(
        v, omega, sigma0=sigma0, mu_c=mu_c, mu_s=mu_s, v_s=v_s, alpha=alpha, theta=theta, kappa=kappa, r=r
    )


def lumped_lugre_friction(z: float, v: float, omega: float, **parameters) -> tuple[float, float]:
    """(z [m], F/Fn = sigma0*z + sigma1(vr)*dz/dt + sigma2*vr) at a state z."""
    p = parameters
    vr = relative_velocity(v, omega, p["r"])
    sigma1 = bristle_damping(vr, p["sigma1"], p.get("v_d", 0.0))
    return z, p["sigma0"] * z + sigma1 * lumped_lugre_rate(z, v, omega, **p) + p["sigma2"] * vr


def lumped_lugre_steady_state(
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
    kappa: float,
    r: float,
    v_d: float = 0.0,
) -> float:
    """Steady F/Fn = sigma0*z_ss + sigma2*vr with z_ss = vr/a (0 where a = 0); the damping term
    (sigma1, v_d) vanishes with dz/dt = 0."""
    vr = relative_velocity(v, omega, r)
    a = lumped_decay_rate(
        v, omega, sigma0=sigma0, mu_c=mu_c, mu_s=mu_s, v_s=v_s, alpha=alpha, theta=theta, kappa=kappa, r=r
    )
    z_ss = vr / a if a > 0.0 else 0.0
    return sigma0 * z_ss + sigma2 * vr
