"""Wheel rotation, one-wheel (quarter-car longitudinal) dynamics and the brake-torque ramp.

    m*dv/dt     = F
    J*domega/dt = T_drive - T_brake*sgn(omega) - r*F

The brake is a Coulomb torque: it opposes rotation and holds a stopped wheel while
|T_drive - r*F| <= T_brake.  For inputs held over a step the motion is piecewise linear, so
one_wheel_step is exact, including locking and unlocking within the step (no chatter).
"""

import math


def initial_wheel_speed(v0: float, slip0: float, r: float) -> float:
    """omega0 = v0*(1 - slip0)/r [rad/s]: the wheel at the initial braking slip slip0 = (v0 - r*omega0)/v0
    of a hub at v0 [m/s] (slip0 = 0: rolling freely, 1: locked)."""
    return v0 * (1.0 - slip0) / r


def wheel_step(omega: float, F: float, T_drive: float, T_brake: float, h: float, *, J: float, r: float) -> float:
    """omega [rad/s] at the end of a step h [s] with F, T_drive, T_brake held: exact, the brake
    locking (and releasing) the wheel within the step."""
    free_torque = T_drive - r * F  # torque on the wheel without the brake [N*m]
    if omega != 0.0:
        alpha = (free_torque - math.copysign(T_brake, omega)) / J
        omega_end = omega + alpha * h
        if omega_end != 0.0 and (omega_end > 0.0) == (omega > 0.0):  # no sign change (a product underflows)
            return omega_end
        h_stopped = h + omega / alpha  # the wheel reaches omega = 0 at h + omega/alpha > 0
    else:
        h_stopped = h
    # stopped: the brake holds the wheel while it can, else it turns with the excess torque
    excess = math.copysign(max(abs(free_torque) - T_brake, 0.0), free_torque)
    return excess / J * h_stopped


def one_wheel_step(
    v: float, omega: float, F: float, T_drive: float, T_brake: float, h: float, *, m: float, J: float, r: float
) -> tuple[float, float]:
    """(v [m/s], omega [rad/s]) at the end of a step h [s] with F, T_drive, T_brake held.  A quarter
    car at rest, or reaching v = 0 within the step, on a wheel locked at the end of the step is held
    at v = 0 (a set-valued stop, as the Vehicle's): the force held over the step was the sliding
    friction of the moving car, which cannot reverse it."""
    v_end, omega_end = v + F * h / m, wheel_step(omega, F, T_drive, T_brake, h, J=J, r=r)
    if omega_end == 0.0 and (v == 0.0 or (v > 0.0) != (v_end > 0.0)):
        v_end = 0.0
    return v_end, omega_end


def brake_ramp(t: float, *, t_start: float, t_ramp: float, T_max: float) -> float:
    """Brake torque [N*m]: 0 before t_start, linear to T_max at t_start + t_ramp, then held."""
    if t <= t_start:
        return 0.0
    if t >= t_start + t_ramp:
        return T_max
    return T_max * (t - t_start) / t_ramp
