"""Monolithic reference of the one-wheel braking system: the coupled ODE solved by scipy.

States: v, omega and the bristle state (z, or the N nodal deflections of the distributed patch
with the same semi-discretization as the FMU: the method of lines).  The Coulomb brake is handled
exactly with events: the wheel locks when omega reaches 0 while |T_drive - r*F| <= T_brake and
unlocks when the torque exceeds the brake.  Used by the tests and the benchmarks.
"""
import math

import numpy as np
from scipy.integrate import solve_ivp

from .dahl import dahl_friction, dahl_rate
from .distributed import PatchState, distributed_lugre_friction, distributed_lugre_rate
from .interface import BRAKE_TORQUE, FRICTION_MODELS, ONE_WHEEL
from .lumped import lumped_lugre_friction, lumped_lugre_rate
from .wheel import brake_ramp


def _bristles(friction: str, parameters: dict):
    """(number of bristle states, rate(z, v, omega), force(z, v, omega) -> F/Fn)."""
    p = parameters
    if friction == "Dahl":
        return 1, lambda z, v, w: [dahl_rate(z[0], v, w, **p)], lambda z, v, w: dahl_friction(z[0], v, w, **p)[1]
    if friction == "LuGreLumped":
        return (1, lambda z, v, w: [lumped_lugre_rate(z[0], v, w, **p)],
                lambda z, v, w: lumped_lugre_friction(z[0], v, w, **p)[1])

    def force(z, v, w):
        _, lam = distributed_lugre_rate(z, v, w, **p)
        return distributed_lugre_friction(PatchState(z, lam), v, w, **p)[1]
    return int(p["N"]), lambda z, v, w: distributed_lugre_rate(z, v, w, **p)[0], force


def one_wheel_braking(friction: str, stop_time: float, times: np.ndarray, friction_parameters: dict = None,
                      wheel_parameters: dict = None, brake_parameters: dict = None,
                      T_drive: float = 0.0, rtol: float = 1e-10) -> dict:
    """v, omega [arrays at `times`] and F of the braking wheel, by Radau with lock/unlock events."""
    p = dict(FRICTION_MODELS[friction].default_parameters(), **(friction_parameters or {}))
    wheel = dict(ONE_WHEEL.default_parameters(), **(wheel_parameters or {}))
    brake = dict(BRAKE_TORQUE.default_parameters(), **(brake_parameters or {}))
    m, J, r, Fn = wheel["m"], wheel["J"], wheel["r"], wheel["m"] * wheel["g"]
    n, rate, force = _bristles(friction, p)

    def torque(t):
        return brake_ramp(t, **brake)

    def derivatives(t, y, direction):
        v, w, z = y[0], y[1], y[2:]
        F = Fn * force(z, v, w)
        dw = 0.0 if direction == 0 else (T_drive - r * F - direction * torque(t)) / J
        return np.concatenate(([F / m, dw], rate(z, v, w)))

    def stops(t, y, direction):  # omega comes back to 0 against the direction of motion
        return y[1] * direction
    stops.terminal = True
    stops.direction = -1

    def breaks_free(t, y, direction):
        return abs(T_drive - r * Fn * force(y[2:], y[0], y[1])) - torque(t)
    breaks_free.terminal = True
    breaks_free.direction = 1

    def direction_at(t, y, stalled):
        """+1/-1: turning; 0: locked.  stalled: the locked phase ended at once (the torque is at
        the brake limit), so the wheel turns with the excess torque."""
        if y[1] != 0.0:
            return math.copysign(1.0, y[1])
        excess = T_drive - r * Fn * force(y[2:], y[0], 0.0)
        return 0.0 if abs(excess) <= torque(t) and not stalled else math.copysign(1.0, excess)

    y = np.concatenate(([wheel["v0"], wheel["omega0"]], np.zeros(n)))
    t = 0.0
    breakpoints = sorted({b for b in (brake["t_start"], brake["t_start"] + brake["t_ramp"], stop_time)
                          if 0.0 < b <= stop_time})
    out_t, out_y = [], []
    atol = np.concatenate(([1e-10, 1e-10], np.full(n, 1e-15)))
    stalled, segments = False, 0
    for end in breakpoints:
        while t < end:
            segments += 1
            if segments > 100000:
                raise RuntimeError(f"monolithic reference: lock/unlock chatter at t = {t}")
            direction = direction_at(t, y, stalled)
            event = stops if direction != 0 else breaks_free
            window = times[(times >= t) & (times <= end)]
            solution = solve_ivp(derivatives, (t, end), y, method="Radau", rtol=rtol, atol=atol,
                                 args=(direction,), events=event, dense_output=True)
            if solution.status < 0:
                raise RuntimeError(f"monolithic reference failed at t = {t}: {solution.message}")
            t_next = solution.t[-1]
            inside = window[window <= t_next]
            out_t.append(inside)
            out_y.append(solution.sol(inside).T if inside.size else np.zeros((0, y.size)))
            y = solution.y[:, -1].copy()
            if solution.status == 1 and direction != 0:
                y[1] = 0.0  # stopped exactly
            stalled = t_next <= t
            if stalled and direction != 0:
                raise RuntimeError(f"monolithic reference stalled at t = {t}")
            t = t_next
    all_t = np.concatenate(out_t)
    all_y = np.concatenate(out_y)
    _, unique = np.unique(all_t, return_index=True)
    all_t, all_y = all_t[unique], all_y[unique]
    F = np.array([Fn * force(s[2:], s[0], s[1]) for s in all_y])
    return {"time": all_t, "v": all_y[:, 0], "omega": all_y[:, 1], "F": F}
