"""A rule-based ABS controller for four wheels with a hydraulic modulator per wheel.

Sensing: every sample period T_s the controller takes the mean of each wheel speed and of the
vehicle speed over the period (a tooth-counting wheel-speed sensor measures exactly that),
    slip lambda = (v_m - r*omega_m)/v_m,   wheel acceleration a_w = r*(omega_m - omega_m,prev)/T_s
(0 after the first period).
Rules (the build/hold/release cycle of Bosch's ABS: Burckhardt, Fahrwerktechnik: Radschlupf-
Regelsysteme, 1993; Kiencke & Nielsen, Automotive Control Systems, 2005), decided at each sample
instant and applied until the next:
    build   -> release  if lambda > slip_release;  -> hold if a_w < -decel_hold
    hold    -> release  if lambda > slip_release;  -> build if lambda < slip_reapply and a_w > -decel_hold
    release -> hold     if a_w > 0 or lambda < slip_reapply
Below v_min the controller is off (build: the brake follows the demand).  Modulator: the brake
torque T follows the phase's target (build: the demand; release: 0; hold: T itself) as a first-order
lag with rate limits, dT/dt = clip((target - T)/tau, -rate_release, rate_build), solved exactly.
"""
import math
from typing import NamedTuple

from .numerics import StepNotTaken

BUILD, HOLD, RELEASE = 0, 1, 2
WHEELS = 4
MAX_PERIODS = 10_000  # sample periods in one step; beyond, the step is refused


class ControllerError(StepNotTaken):
    """A step spanning more sample periods than MAX_PERIODS."""


class ControllerState(NamedTuple):
    phase: tuple  # per wheel, BUILD, HOLD or RELEASE
    torque: tuple  # per wheel modulator torque [N*m]
    angle: tuple  # per wheel integral of omega over the current sample period [rad]
    distance: float  # integral of v over the current sample period [m]
    elapsed: float  # time into the current sample period [s]
    previous: tuple  # per wheel mean omega of the last complete period [rad/s] (0 before one)
    sample: int  # index of the current sample period (0: no period complete)
    origin: float = 0.0  # [s] the time of the first step: the sample instants are origin + k*T_s
    started: int = 0  # 1 once a step was taken
    period: float = 0.0  # [s] the T_s the instants origin + k*T_s are laid with (0 before the first step)


def controller_at_rest() -> ControllerState:
    nothing = (0.0,) * WHEELS
    return ControllerState((BUILD,) * WHEELS, nothing, nothing, 0.0, 0.0, nothing, 0)


def modulate(T: float, target: float, t: float, *, tau: float, rate_build: float, rate_release: float) -> float:
    """T [N*m] after t [s] of dT/dt = clip((target - T)/tau, -rate_release, rate_build)."""
    error = target - T
    if error == 0.0 or t <= 0.0:
        return T
    rate = rate_build if error > 0.0 else rate_release
    limited = abs(error) - tau * rate  # the part of the error closed at the rate limit
    if limited > 0.0:
        t_limited = limited / rate
        if t < t_limited:
            return T + math.copysign(rate * t, error)
        T, t = target - math.copysign(tau * rate, error), t - t_limited
    return target - (target - T) * math.exp(-t / tau) if tau > 0.0 else target


def next_phase(phase: int, slip: float, acceleration: float, *, slip_release: float, slip_reapply: float,
               decel_hold: float) -> int:
    """The phase of one wheel for the next sample period (the rules of the module docstring)."""
    if phase != RELEASE and slip > slip_release:
        return RELEASE
    if phase == BUILD:
        return HOLD if acceleration < -decel_hold else BUILD
    if phase == HOLD:
        return BUILD if slip < slip_reapply and acceleration > -decel_hold else HOLD
    return HOLD if acceleration > 0.0 or slip < slip_reapply else RELEASE


def _decide(state: ControllerState, p: dict) -> ControllerState:
    """At a sample instant: the period's mean speeds decide the phases of the next period."""
    period = state.elapsed
    if not period > 0.0:  # no measurement in the period
        return state._replace(sample=state.sample + 1)
    v_mean = state.distance / period
    phases, previous = [], []
    for phase, angle, before in zip(state.phase, state.angle, state.previous):
        omega_mean = angle / period
        if v_mean < p["v_min"]:
            phases.append(BUILD)
        else:
            slip = (v_mean - p["r"] * omega_mean) / v_mean
            acceleration = p["r"] * (omega_mean - before) / period if state.sample > 0 else 0.0
            phases.append(next_phase(phase, slip, acceleration, slip_release=p["slip_release"],
                                     slip_reapply=p["slip_reapply"], decel_hold=p["decel_hold"]))
        previous.append(omega_mean)
    nothing = (0.0,) * WHEELS
    return state._replace(phase=tuple(phases), angle=nothing, distance=0.0, elapsed=0.0,
                          previous=tuple(previous), sample=state.sample + 1)


def _advance(state: ControllerState, omegas: tuple, v: float, demands: tuple, t: float, p: dict) -> ControllerState:
    """t [s] within one sample period: measurements accumulate, the modulators follow their targets."""
    torques = []
    for phase, T, demand in zip(state.phase, state.torque, demands):
        target = demand if phase == BUILD else 0.0 if phase == RELEASE else T
        torques.append(modulate(T, target, t, tau=p["tau"], rate_build=p["rate_build"],
                                rate_release=p["rate_release"]))
    return state._replace(torque=tuple(torques), angle=tuple(a + w * t for a, w in zip(state.angle, omegas)),
                          distance=state.distance + v * t, elapsed=state.elapsed + t)


def reanchored(state: ControllerState, t: float, T_s: float) -> ControllerState:
    """The sampling after T_s [s] was changed before the step at t [s]: the period under way ends
    T_s after the last sample instant origin + k*period, or at t if that has passed; the instants
    go on every T_s from there (origin moved so that they are origin + k*T_s)."""
    anchor = max(state.origin + state.sample * state.period, t - T_s)  # the new last instant
    return state._replace(origin=anchor - state.sample * T_s, period=T_s)


def controller_step(state: ControllerState, omegas: tuple, v: float, demands: tuple, t: float, h: float,
                    **p) -> ControllerState:
    """The controller from t to t + h [s] with the wheel speeds (FL, FR, RL, RR) [rad/s], v [m/s]
    and the brake demands per wheel [N*m] held; decides at every sample instant origin + k*T_s in
    (t, t + h], origin the time of the first step (instants within 1e-9*T_s of the step's end count
    as its end); after a change of the tunable T_s the instants are laid anew (reanchored)."""
    end = t + h
    if not h <= MAX_PERIODS * p["T_s"]:
        raise ControllerError(f"h = {h!r} spans more than {MAX_PERIODS} sample periods T_s = {p['T_s']!r}")
    if not state.started:
        state = state._replace(origin=t, started=1, period=p["T_s"])
    elif state.period != p["T_s"]:
        state = reanchored(state, t, p["T_s"])
    for _ in range(MAX_PERIODS + 2):
        instant = state.origin + (state.sample + 1) * p["T_s"]
        if instant > end + 1e-9 * p["T_s"]:
            return _advance(state, omegas, v, demands, end - t, p)
        piece = max(min(instant, end) - t, 0.0)
        state = _decide(_advance(state, omegas, v, demands, piece, p), p)
        t += piece
        if t >= end:
            return state
    raise ControllerError(f"the sample instants of T_s = {p['T_s']!r} cannot be told apart at t = {t!r}")
