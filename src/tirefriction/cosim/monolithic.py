"""Monolithic reference of the one-wheel braking system: the coupled ODE solved by scipy.

States: v, omega and the bristle state: z for Dahl and lumped LuGre; for the distributed patch
(the continuous PDE, no grid) four states from which the whole patch follows by characteristics:
with A(t) = integral of a, S(t) = integral of c = |r*omega| (the belt travel),
    Phi' = vr - a*Phi   (the deflection of a bristle at rest at t = 0: the patch bristles at rest
                         at the start, and z(t; s) = Phi(t) - Phi(s)*exp(-(A(t) - A(s))) for the
                         bristle that entered at s)
    Psi' = Phi*c - a*Psi  (Psi(t) = integral over s < t of Phi(s)*c(s)*exp(-(A(t) - A(s))))
so that, with s_L the time the bristle now at the trailing edge entered (S(s_L) = S(t) - L),
    L*Z = L*Phi - Psi + Psi(s_L)*exp(-(A - A(s_L))),   z(L) = Phi - Phi(s_L)*exp(-(A - A(s_L)))
(the s_L terms vanish while S < L).  The delayed values come from the dense output of the
solution so far: it is solved in windows shorter than the time a bristle takes to cross the patch.
The Coulomb brake is handled exactly with events: the wheel locks when omega reaches 0 while
|T_drive - r*F| <= T_brake and unlocks when the torque exceeds the brake.  Used by the tests and
the benchmarks.
"""

import bisect
import math
from collections.abc import Callable
from typing import NamedTuple

import numpy as np
from scipy.integrate import solve_ivp
from scipy.optimize import brentq

from ..errors import TirefrictionError
from ..fmi.interface import ABS, BRAKE_TORQUE, FRICTION_MODELS, ONE_WHEEL, VEHICLE, WHEEL
from ..models.abs_control import BUILD, HOLD, RELEASE, WheelMemory, decide_wheel
from ..models.dahl import dahl_friction, dahl_rate
from ..models.kinematics import bristle_damping, bristle_decay_rate, relative_velocity
from ..models.lumped import lumped_lugre_friction, lumped_lugre_rate
from ..models.magic_formula import magic_formula_friction
from ..models.vehicle import VehicleState, body_matrix, suspension_forces
from ..models.wheel import brake_ramp, initial_wheel_speed
from ..scenarios import BRAKE_RAMP, FRONT_SHARE, T_PEDAL


class _WindowTooLong(TirefrictionError, RuntimeError):
    """The bristle at the trailing edge entered during the window being solved."""


class _BeltHistory:
    """The solution so far of the distributed reference, for the delayed values at s_L."""

    def __init__(self, offset: int):
        self.windows = []  # (t0, t1, S at t0, dense output), in time order
        self.patch = slice(offset, offset + 4)  # [Phi, Psi, S, A] in the solution vector
        self.travel = offset + 2

    def record(self, t0: float, t1: float, solution) -> None:
        if t1 > t0:
            self.windows.append((t0, t1, float(solution(t0)[self.travel]), solution))

    def delayed(self, travel: float, now: float) -> np.ndarray:
        """[Phi, Psi, S, A] at the latest recorded time s with S(s) = travel (now: for the message)."""
        starts = [w[2] for w in self.windows]
        index = bisect.bisect_right(starts, travel) - 1
        if index < 0:  # the first window: the bristle at the trailing edge entered in it
            raise _WindowTooLong(
                f"monolithic reference at t = {now}: the solve window is longer than the patch crossing time"
            )
        t0, t1, _, solution = self.windows[index]
        if solution(t1)[self.travel] <= travel:
            if index == len(self.windows) - 1 and solution(t1)[self.travel] < travel:
                raise _WindowTooLong(
                    f"monolithic reference at t = {now}: the solve window is longer than the patch crossing time"
                )
            return solution(t1)[self.patch]
        s = brentq(lambda s: solution(s)[self.travel] - travel, t0, t1, xtol=1e-15, rtol=4 * np.finfo(float).eps)
        return solution(s)[self.patch]


def _radau_window(
    derivatives,
    t: float,
    end: float,
    y: np.ndarray,
    shrink: float,
    fastest: float,
    histories: list,
    patch_length: float,
    name: str,
    **options,
):
    """Radau from t towards end [s]; with delayed patch values (histories), in windows shorter than
    half the patch crossing time patch_length/fastest, times shrink (quartered whenever a window turns
    out too long).  Returns the solution and the shrink factor for the next window."""
    while True:
        until = min(end, t + shrink * 0.5 * patch_length / fastest) if histories else end
        try:
            solution = solve_ivp(derivatives, (t, until), y, method="Radau", dense_output=True, **options)
        except _WindowTooLong:
            shrink /= 4.0  # the wheel speeds up within the window: solve it in shorter ones
            if shrink < 1e-6:
                raise
            continue
        if solution.status < 0:
            raise RuntimeError(f"{name} failed at t = {t}: {solution.message}")
        for history in histories:
            history.record(t, solution.t[-1], solution.sol)
        return solution, min(1.0, 2.0 * shrink)


class _Bristles(NamedTuple):
    rate: Callable  # rate(t, z, v, omega) -> dz/dt of the bristle states
    force: Callable  # force(t, z, v, omega, Fn) -> F/Fn
    atol: tuple  # absolute tolerance of each bristle state
    history: _BeltHistory | None = None  # the distributed patch's delayed values


def _bristles(friction: str, parameters: dict, offset: int) -> _Bristles:
    """The friction model's states (from index `offset` of the solution vector) and force."""
    p = parameters
    if friction == "Dahl":
        return _Bristles(
            lambda t, z, v, w: [dahl_rate(z[0], v, w, **p)],
            lambda t, z, v, w, Fn: dahl_friction(z[0], v, w, **p)[1],
            (1e-15,),
        )
    if friction == "LuGreLumped":
        return _Bristles(
            lambda t, z, v, w: [lumped_lugre_rate(z[0], v, w, **p)],
            lambda t, z, v, w, Fn: lumped_lugre_friction(z[0], v, w, **p)[1],
            (1e-15,),
        )
    if friction == "MagicFormula":  # du/dt = vr - |v|*u/sigma
        return _Bristles(
            lambda t, z, v, w: [relative_velocity(v, w, p["r"]) - abs(v) * z[0] / p["relaxation_length"]],
            lambda t, z, v, w, Fn: magic_formula_friction(z[0], v, w, Fn=Fn, **p)[1],
            (1e-15,),
        )
    if friction != "LuGreDistributed":
        raise ValueError(f"the monolithic reference has no equations of the friction law {friction!r}")
    if p.get("pressure", 0) != 0:
        raise ValueError(f"the monolithic reference solves the uniform pressure only, not pressure = {p['pressure']}")
    history, L = _BeltHistory(offset), p["L"]

    def speeds(v, w):
        vr = relative_velocity(v, w, p["r"])
        return (
            vr,
            bristle_decay_rate(vr, p["sigma0"], p["mu_c"], p["mu_s"], p["v_s"], p["alpha"], p["theta"]),
            abs(p["r"] * w),
        )

    def rate(t, z, v, w):
        vr, a, c = speeds(v, w)
        phi, psi = z[0], z[1]
        return [vr - a * phi, phi * c - a * psi, c, a]

    def force(t, z, v, w, Fn):
        vr, a, c = speeds(v, w)
        phi, psi, travel, decay = z
        delayed_phi = delayed_psi = 0.0
        if travel >= L:
            phi_L, psi_L, _, decay_L = history.delayed(travel - L, now=t)
            fading = math.exp(-(decay - decay_L))
            delayed_phi, delayed_psi = phi_L * fading, psi_L * fading
        z_mean = phi - (psi - delayed_psi) / L
        z_exit = phi - delayed_phi
        sigma1 = bristle_damping(vr, p["sigma1"], p.get("v_d", 0.0))
        return p["sigma0"] * z_mean + sigma1 * (vr - a * z_mean - c * z_exit / L) + p["sigma2"] * vr

    return _Bristles(rate, force, (1e-15, 1e-15, 1e-12, 1e-9), history)


def one_wheel_braking(
    friction: str,
    stop_time: float,
    times: np.ndarray,
    friction_parameters: dict | None = None,
    wheel_parameters: dict | None = None,
    brake_parameters: dict | None = None,
    T_drive: float = 0.0,
    rtol: float = 1e-10,
) -> dict:
    """v, omega [arrays at `times`] and F of the braking wheel, by Radau with lock/unlock events."""
    p = dict(FRICTION_MODELS[friction].default_parameters(), **(friction_parameters or {}))
    wheel = dict(ONE_WHEEL.default_parameters(), **(wheel_parameters or {}))
    brake = dict(BRAKE_TORQUE.default_parameters(), **(brake_parameters or {}))
    m, J, r, Fn = wheel["m"], wheel["J"], wheel["r"], wheel["m"] * wheel["g"]
    bristles = _bristles(friction, p, 2)
    rate, history = bristles.rate, bristles.history

    def force(t, z, v, w):
        return bristles.force(t, z, v, w, Fn)

    def torque(t):
        return brake_ramp(t, **brake)

    def derivatives(t, y, direction):
        v, w, z = y[0], y[1], y[2:]
        F = Fn * force(t, z, v, w)
        dw = 0.0 if direction == 0 else (T_drive - r * F - direction * torque(t)) / J
        return np.concatenate(([F / m, dw], rate(t, z, v, w)))

    def stops(t, y, direction):  # omega comes back to 0 against the direction of motion
        return y[1] * direction

    stops.terminal = True
    stops.direction = -1

    def breaks_free(t, y, direction):
        return abs(T_drive - r * Fn * force(t, y[2:], y[0], y[1])) - torque(t)

    breaks_free.terminal = True
    breaks_free.direction = 1

    def direction_at(t, y, stalled):
        """+1/-1: turning; 0: locked.  stalled: the locked phase ended at once (the torque is at
        the brake limit), so the wheel turns with the excess torque."""
        if y[1] != 0.0:
            return math.copysign(1.0, y[1])
        excess = T_drive - r * Fn * force(t, y[2:], y[0], 0.0)
        return 0.0 if abs(excess) <= torque(t) and not stalled else math.copysign(1.0, excess)

    y = np.concatenate(
        ([wheel["v0"], initial_wheel_speed(wheel["v0"], wheel["slip0"], r)], np.zeros(len(bristles.atol)))
    )
    t = 0.0
    breakpoints = sorted(
        {b for b in (brake["t_start"], brake["t_start"] + brake["t_ramp"], stop_time) if 0.0 < b <= stop_time}
    )
    out_t, out_y = [], []
    atol = np.concatenate(([1e-10, 1e-10], bristles.atol))
    stalled, segments, shrink = False, 0, 1.0
    for end in breakpoints:
        while t < end:
            segments += 1
            if segments > 100000:
                raise RuntimeError(f"monolithic reference: lock/unlock chatter at t = {t}")
            direction = direction_at(t, y, stalled)
            event = stops if direction != 0 else breaks_free
            solution, shrink = _radau_window(
                derivatives,
                t,
                end,
                y,
                shrink,
                max(abs(r * y[1]), abs(y[0]), 1e-3),
                [history] if history is not None else [],
                p.get("L", 0.0),
                "monolithic reference",
                rtol=rtol,
                atol=atol,
                args=(direction,),
                events=event,
            )
            t_next = solution.t[-1]
            inside = times[(times >= t) & (times <= t_next)]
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
    F = np.array([Fn * force(time, s[2:], s[0], s[1]) for time, s in zip(all_t, all_y)])
    return {"time": all_t, "v": all_y[:, 0], "omega": all_y[:, 1], "F": F}


AXLES = ("front", "rear")


def vehicle_braking(
    friction: str,
    times: np.ndarray,
    friction_parameters: dict | None = None,
    vehicle_parameters: dict | None = None,
    wheel_parameters: dict | None = None,
    abs_parameters: dict | None = None,
    T_pedal: float = T_PEDAL,
    front_share: float = FRONT_SHARE,
    t_ramp: float = BRAKE_RAMP,
    rtol: float = 1e-10,
) -> dict:
    """The VehicleBraking system as one ODE (Radau with lock/unlock events) until the car stops
    (v = 0) or times[-1]: the car of the Vehicle FMU, left and right alike (one wheel and tire per
    axle stand for both), each wheel braked by its share of the pedal torque ramp, through the
    ABS controller when abs_parameters is given ({} for its defaults): its modulators are states,
    its decisions taken at the sample instants k*T_s from the period means of omega and v (the
    integrals of omega and v over the period are states).  Returns arrays at the times reached:
    time, x, v, pitch and per axle omega_<axle>, Fn_<axle>, F_<axle> (one tire), T_<axle>."""
    p = dict(FRICTION_MODELS[friction].default_parameters(), **(friction_parameters or {}))
    car = dict(VEHICLE.default_parameters(), **(vehicle_parameters or {}))
    wheel = dict(WHEEL.default_parameters(), **(wheel_parameters or {}))
    control = None if abs_parameters is None else dict(ABS.default_parameters(), **abs_parameters)
    J, r, m, g = wheel["J"], p["r"], car["m"], car["g"]
    shares = {"front": front_share / 2, "rear": (1.0 - front_share) / 2}
    body = body_matrix(car)
    bristle_size = len(_bristles(friction, p, 0).atol)
    wheels = [8 + i * (1 + bristle_size) for i in range(2)]  # index of each axle's omega, its bristles follow
    tires = [_bristles(friction, p, i + 1) for i in wheels]
    modulators = 8 + 2 * (1 + bristle_size)  # T_front, T_rear, angle_front, angle_rear, distance
    size = modulators + (5 if control else 0)

    def demand(t, axle):
        return shares[AXLES[axle]] * brake_ramp(t, t_start=0.0, t_ramp=t_ramp, T_max=T_pedal)

    def brake(t, y, axle):
        return y[modulators + axle] if control else demand(t, axle)

    def loads(y):
        forces = suspension_forces(VehicleState(*y[:6]), car)
        return max(forces[0], 0.0), max(forces[2], 0.0)

    def tire_force(t, y, axle, omega=None):
        Fn = loads(y)[axle]
        w, tire = wheels[axle], tires[axle]
        return Fn * tire.force(t, y[w + 1 : w + 1 + bristle_size], y[1], y[w] if omega is None else omega, Fn)

    def derivatives(t, y, directions, phases):
        dy = np.zeros(size)
        forces = [tire_force(t, y, axle) for axle in range(2)]
        road = 2.0 * sum(forces) - (math.copysign(car["f_roll"] * m * g, y[1]) if y[1] != 0.0 else 0.0)
        dy[0], dy[1] = y[1], (road - car["c_air"] * y[1] * abs(y[1])) / m
        dy[2:6] = body @ y[2:6] + np.array([0.0, 0.0, 0.0, -car["h_cg"] * road / car["I_pitch"]])
        for axle, (w, tire) in enumerate(zip(wheels, tires)):
            if directions[axle] != 0:
                dy[w] = (-r * forces[axle] - directions[axle] * brake(t, y, axle)) / J
            dy[w + 1 : w + 1 + bristle_size] = tire.rate(t, y[w + 1 : w + 1 + bristle_size], y[1], y[w])
            if control:
                T, phase = y[modulators + axle], phases[axle]
                target = demand(t, axle) if phase == BUILD else 0.0 if phase == RELEASE else T
                rate = (target - T) / control["tau"] if control["tau"] > 0.0 else 0.0
                dy[modulators + axle] = (
                    min(max(rate, -control["rate_release"]), control["rate_build"]) if phase != HOLD else 0.0
                )
                dy[modulators + 2 + axle] = y[w]
        if control:
            dy[modulators + 4] = y[1]
        return dy

    def events(directions):
        found = []
        for axle, w in enumerate(wheels):
            if directions[axle] != 0:

                def stops(t, y, *args, w=w, d=directions[axle]):
                    return y[w] * d

                stops.direction = -1
            else:

                def stops(t, y, *args, axle=axle):
                    return abs(tire_force(t, y, axle)) * r - brake(t, y, axle)

                stops.direction = 1
            stops.terminal = True
            found.append(stops)

        def car_stops(t, y, *args):
            return y[1]

        car_stops.terminal, car_stops.direction = True, -1
        return found + [car_stops]

    def direction_of(t, y, axle, stalled=False):
        """+1/-1: turning; 0: locked.  stalled: the locked phase ended at once (the torque is at the
        brake limit), so the wheel turns with the excess torque."""
        w = wheels[axle]
        if y[w] != 0.0:
            return math.copysign(1.0, y[w])
        excess = -r * tire_force(t, y, axle, omega=0.0)
        return 0.0 if abs(excess) <= brake(t, y, axle) and not stalled else math.copysign(1.0, excess)

    y = np.zeros(size)
    y[1] = car["v0"]
    y[wheels[0]] = y[wheels[1]] = initial_wheel_speed(car["v0"], wheel["slip0"], r)  # the system's one v0
    stop_time = float(times[-1])
    breakpoints = {t_ramp, stop_time}
    if control:
        breakpoints.update(control["T_s"] * np.arange(1, int(stop_time / control["T_s"] + 1e-9) + 1))
    breakpoints = sorted(b for b in breakpoints if 0.0 < b <= stop_time)
    phases, previous, sample, memory = [BUILD, BUILD], [0.0, 0.0], 0, [WheelMemory(), WheelMemory()]
    atol = np.concatenate(([1e-10] * 8, *([1e-10] + list(t.atol) for t in tires), [1e-8] * (size - modulators)))
    out_t, out_y, t, stopped, shrink, segments = [], [], 0.0, False, 1.0, 0
    directions = [direction_of(0.0, y, 0), direction_of(0.0, y, 1)]
    for end in breakpoints:
        while t < end and not stopped:
            solution, shrink = _radau_window(
                derivatives,
                t,
                end,
                y,
                shrink,
                max(abs(y[1]), *(abs(r * y[w]) for w in wheels), 1e-3),
                [tire.history for tire in tires if tire.history is not None],
                p.get("L", 0.0),
                "monolithic vehicle reference",
                rtol=rtol,
                atol=atol,
                args=(directions, phases),
                events=events(directions),
            )
            t_next = solution.t[-1]
            inside = times[(times >= t) & (times <= t_next)]
            out_t.append(inside)
            out_y.append(solution.sol(inside).T if inside.size else np.zeros((0, size)))
            y = solution.y[:, -1].copy()
            fired = [i for i, e in enumerate(solution.t_events) if e.size] if solution.status == 1 else []
            if 2 in fired:
                stopped = True
                out_t.append(np.array([t_next]))
                out_y.append(y[None, :])
            for axle in (0, 1):
                if axle in fired and directions[axle] != 0:
                    y[wheels[axle]] = 0.0  # stopped exactly
            segments += 1
            if segments > 1000000:
                raise RuntimeError(f"monolithic vehicle reference: lock/unlock chatter at t = {t}")
            directions = [
                direction_of(t_next, y, axle, stalled=axle in fired and directions[axle] == 0 and t_next <= t)
                for axle in (0, 1)
            ]
            t = t_next
        if control and not stopped and t >= end and _on_grid(end, control["T_s"]):  # a sample instant
            period = control["T_s"]
            v_mean = y[modulators + 4] / period
            for axle in (0, 1):
                omega_mean = y[modulators + 2 + axle] / period
                phases[axle], memory[axle] = decide_wheel(
                    phases[axle],
                    memory[axle],
                    v_mean,
                    omega_mean,
                    previous[axle],
                    y[modulators + axle],
                    sample > 0,
                    control,
                )
                previous[axle] = omega_mean
            sample += 1
            y[modulators + 2 : modulators + 5] = 0.0
    all_t, all_y = np.concatenate(out_t), np.concatenate(out_y)
    _, unique = np.unique(all_t, return_index=True)
    all_t, all_y = all_t[unique], all_y[unique]
    result = {"time": all_t, "x": all_y[:, 0], "v": all_y[:, 1], "pitch": all_y[:, 3]}
    for axle, name in enumerate(AXLES):
        result[f"omega_{name}"] = all_y[:, wheels[axle]]
        result[f"Fn_{name}"] = np.array([loads(state)[axle] for state in all_y])
        result[f"F_{name}"] = np.array([tire_force(time, state, axle) for time, state in zip(all_t, all_y)])
        result[f"T_{name}"] = np.array([brake(time, state, axle) for time, state in zip(all_t, all_y)])
    return result


def _on_grid(t: float, period: float) -> bool:
    return abs(t / period - round(t / period)) < 1e-9
