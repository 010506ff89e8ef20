"""Corner module: the rotation of one wheel and its tire solved together, lock included.

    J*domega/dt = T_drive - T_brake*sgn(omega) - r*F,   F = Fn*mu(bristle state, v, omega)

The stiff tire/wheel loop is closed inside, on substeps delta: the bristle state is advanced over
a substep by the friction law's exact step at the substep's midpoint wheel speed
omega* = (omega0 + omega1)/2, and omega1 solves the momentum balance over the substep,
    J*(omega1 - omega0)/delta = T_drive - T_brake*sgn(omega1) - r*Fn*mean_mu(omega*)
(the implicit midpoint rule: second order, A-stable; the impulse passed on is exactly the one that
turned the wheel), with sgn set-valued at 0: the wheel is locked at the end of the substep when
|J*(0 - omega0)/delta - T_drive + r*Fn*mean_mu(omega0/2)| <= T_brake.  The scalar equation is solved by
the Illinois method on a bracket.  Error control by step doubling: one substep against two
halves (the halves kept), error = r*|domega| / (rtol*max(|v|, |r*omega|, 1 m/s)) (by the momentum
balance this also bounds the impulse: J*|domega|/r), next substep delta*min(4, max(0.1, 0.9/error^(1/3))).
A half whose relative velocity r*omega - v changes sign after its midpoint ran its law at the
wrong sign up to its end (unseen by the doubling where the law is flat: a saturated Dahl tire):
the substep is tried again shorter (error at least SIGN_CHANGE_ERROR), until the change falls
before a midpoint.
The work of a step is bounded: the law steps report theirs (numerics.StepWork), and a law step that
would take the step's sum past MAX_STEP_WORK (judged by the work of the law step before it) refuses
the step before it is taken.
"""

import math
from collections.abc import Callable
from typing import NamedTuple

from .numerics import StepNotTaken, StepWork

SMALLEST_SUBSTEP = 1e-9  # [s] below it the tolerance is out of reach: the step fails
MAX_SUBSTEPS = 10_000  # substeps tried per step; beyond, the step fails (a step far too long for its dynamics)
MAX_ITERATIONS = 200
# the law work one step may take (numerics.StepWork units: 1 per law step, plus the segments visited
# of the distributed patch and the evaluations of the Magic Formula); beyond, the step fails
MAX_STEP_WORK = 2_000_000
# a substep within this fraction of the rest of the step ends the step (no sliver substep after it)
LAST_SUBSTEP_SLACK = 1e-9
# the error given to a substep whose relative velocity changes sign late in a half: the next try is
# 0.9/SIGN_CHANGE_ERROR^(1/3) = 0.45 as long
SIGN_CHANGE_ERROR = 8.0


class CornerError(StepNotTaken):
    """The substep control cannot meet the tolerance (or the wheel equation has no bracket)."""


def changes_sign_late(v: float, r: float, omega0: float, omega1: float) -> bool:
    """Whether r*omega - v has strictly opposite signs at the midpoint and at the end of a substep
    from omega0 to omega1 [rad/s]."""
    middle, end = r * 0.5 * (omega0 + omega1) - v, r * omega1 - v
    return (middle > 0.0 and end < 0.0) or (middle < 0.0 and end > 0.0)


class CornerState(NamedTuple):
    law: object  # the friction law's state
    omega: float  # [rad/s]
    substep: float  # the next substep the control proposes [s] (0: the whole first step)


def _midpoint_substep(
    advance: Callable, law, omega0: float, delta: float, load: float, T_drive: float, T_brake: float, J: float, r: float
) -> tuple:
    """(omega1, law state, mean F [N]) of one implicit midpoint substep delta [s]."""

    def residual(omega):  # the wheel equation without the brake
        state, mu = advance(law, 0.5 * (omega0 + omega), delta)
        force = load * mu
        return J * (omega - omega0) / delta - T_drive + r * force, state, force

    q0, state0, force0 = residual(0.0)
    if abs(q0) <= T_brake:
        return 0.0, state0, force0
    direction = 1.0 if q0 < -T_brake else -1.0  # f(omega) = q(omega) + direction*T_brake has its root there
    offset = direction * T_brake
    a, fa = 0.0, q0 + offset
    b = omega0 if omega0 * direction > 0.0 else direction * 1e-3
    fb, state_b, force_b = residual(b)
    fb += offset
    for _ in range(MAX_ITERATIONS):
        if (fb > 0.0) != (fa > 0.0) or fb == 0.0:
            break
        a, fa = b, fb
        b *= 2.0
        fb, state_b, force_b = residual(b)
        fb += offset
    else:
        raise CornerError(f"the wheel equation has no root up to omega = {b!r} rad/s")
    # Illinois: regula falsi that halves the weight of an end kept twice (b is the newest point)
    for _ in range(MAX_ITERATIONS):
        if fb == 0.0 or abs(b - a) <= 4e-16 * max(abs(a), abs(b)):
            return b, state_b, force_b
        c = (a * fb - b * fa) / (fb - fa)
        if not (min(a, b) < c < max(a, b)):
            c = 0.5 * (a + b)
        fc, state_c, force_c = residual(c)
        fc += offset
        if (fc > 0.0) != (fb > 0.0):
            a, fa = b, fb
        else:
            fa *= 0.5
        if abs(c - b) <= 1e-14 * max(abs(c), 1e-3):
            return c, state_c, force_c
        b, fb, state_b, force_b = c, fc, state_c, force_c
    raise CornerError("the wheel equation did not converge")


def corner_step(
    advance: Callable,
    state: CornerState,
    v: float,
    load: float,
    T_drive: float,
    T_brake: float,
    h: float,
    *,
    J: float,
    r: float,
    rtol: float,
) -> tuple[CornerState, float]:
    """(state at t + h, mean force over the step [N]) with v [m/s], the load [N] >= 0 and the
    torques [N*m] held; advance(law state, omega, delta, work) -> (law state, mean F/Fn) is the
    friction law's exact step at held v, omega, adding its work to the StepWork `work`."""
    work, latest = StepWork(), 0

    def metered(law_state, omega, delta):
        nonlocal latest
        if work.done + latest > MAX_STEP_WORK:
            raise CornerError(
                f"the step of {h!r} s needs more than {MAX_STEP_WORK:g} units of the friction law's "
                "work: a shorter communication step is needed"
            )
        before = work.done
        result = advance(law_state, omega, delta, work)
        latest = work.done - before
        return result

    law, omega, t, impulse = state.law, state.omega, 0.0, 0.0
    delta = state.substep if state.substep > 0.0 else h
    for _ in range(MAX_SUBSTEPS):
        if t >= h:
            break
        last = delta >= (h - t) * (1.0 - LAST_SUBSTEP_SLACK)
        if last:
            delta = h - t
        coarse_omega = _midpoint_substep(metered, law, omega, delta, load, T_drive, T_brake, J, r)[0]
        half_omega, half_law, half_force = _midpoint_substep(
            metered, law, omega, delta / 2, load, T_drive, T_brake, J, r
        )
        fine_omega, fine_law, fine_force = _midpoint_substep(
            metered, half_law, half_omega, delta / 2, load, T_drive, T_brake, J, r
        )
        fine_impulse = 0.5 * delta * (half_force + fine_force)
        error = r * abs(coarse_omega - fine_omega) / (rtol * max(abs(v), abs(r * fine_omega), 1.0))
        if changes_sign_late(v, r, omega, half_omega) or changes_sign_late(v, r, half_omega, fine_omega):
            error = max(error, SIGN_CHANGE_ERROR)
        if not math.isfinite(error):
            raise CornerError(f"non-finite wheel state at substep {delta!r} s")
        if error <= 1.0:
            law, omega, t, impulse = fine_law, fine_omega, h if last else t + delta, impulse + fine_impulse
        elif delta <= SMALLEST_SUBSTEP:
            raise CornerError(f"the substep control needs steps below {SMALLEST_SUBSTEP:g} s for rtol = {rtol!r}")
        delta *= min(4.0, max(0.1, 0.9 / max(error, 1e-16) ** (1.0 / 3.0)))
    if t < h:
        raise CornerError(
            f"more than {MAX_SUBSTEPS} substeps in a step of {h!r} s: a shorter communication step is needed"
        )
    return CornerState(law, omega, min(delta, h)), impulse / h
