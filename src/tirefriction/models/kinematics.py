"""Contact kinematics shared by all friction models."""

import math

# [m/s, and rad/s for a wheel: 3 um/s at the tread of a 0.3 m wheel] speeds up to it count as at rest:
# far below any motion of the car, above the implicit master's interface tolerance (an iterate
# of an input that is 0 may be off by 1e-7 at its default rtol) and its difference quotients
REST_SPEED = 1e-5


def relative_velocity(v: float, omega: float, r: float) -> float:
    """Slip velocity of the bristle base against the road, vr = r*omega - v [m/s]."""
    return r * omega - v


def at_rest(v: float, omega: float) -> bool:
    """The contact at rest, the car stopped on a locked wheel: |v|, |omega| <= REST_SPEED.

    The contact sticks there: it carries the reaction the car needs, which on a level road is 0
    (the wheel's torque goes into its brake), so every friction law's stored deflection (bristles,
    the Magic Formula's relaxation state) is released, F = 0, and does not push the car back (the
    rigid-contact limit of the few millimetres a real tire rebounds).
    """
    return abs(v) <= REST_SPEED and abs(omega) <= REST_SPEED


def slip_ratio(v: float, omega: float, r: float) -> float:
    """Longitudinal slip [1] as defined in the seed.

    Braking (|r*omega| <= |v|): s = (v - r*omega) / v; driving: s = (r*omega - v) / (r*omega).
    Both are >= 0 in forward motion; the sign of vr tells the two apart.  0 at standstill.
    """
    wheel_speed = r * omega
    if v == 0.0 and wheel_speed == 0.0:
        return 0.0
    if abs(wheel_speed) <= abs(v):
        return (v - wheel_speed) / v
    return (wheel_speed - v) / wheel_speed


def stribeck(vr: float, mu_c: float, mu_s: float, v_s: float, alpha: float) -> float:
    """Stribeck sliding friction g(vr) = mu_c + (mu_s - mu_c)*exp(-|vr/v_s|**alpha) [1]."""
    return mu_c + (mu_s - mu_c) * math.exp(-(abs(vr / v_s) ** alpha))


def bristle_decay_rate(
    vr: float, sigma0: float, mu_c: float, mu_s: float, v_s: float, alpha: float, theta: float
) -> float:
    """LuGre relaxation rate of the bristle deflection, theta*sigma0*|vr|/g(vr) [1/s]."""
    return theta * sigma0 * abs(vr) / stribeck(vr, mu_c, mu_s, v_s, alpha)


def bristle_damping(vr: float, sigma1: float, v_d: float) -> float:
    """Bristle damping sigma1*exp(-(vr/v_d)^2) [s/m] (Olsson et al. 1998); v_d = 0: sigma1."""
    if v_d <= 0.0:
        return sigma1
    x = vr / v_d
    return sigma1 * math.exp(-x * x)


def speeds_from_slip(slip: float, speed: float, r: float, braking: bool) -> tuple[float, float]:
    """(v, omega) for a slip in the seed's definition at a given speed [m/s].

    Braking: v = speed, r*omega = v*(1 - slip).  Driving: r*omega = speed, v = r*omega*(1 - slip).
    """
    if braking:
        return speed, speed * (1.0 - slip) / r
    return speed * (1.0 - slip), speed / r
