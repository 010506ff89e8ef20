"""An ABS for four wheels that releases each brake where its tire's force passes its peak, whatever
the tire, with a hydraulic modulator per wheel.

Sensing: every sample period T_s the controller takes the mean of each wheel speed and of the
vehicle speed over the period (a tooth-counting wheel-speed sensor measures exactly that),
    slip lambda = (v_m - r*omega_m)/v_m,   wheel acceleration alpha = (omega_m - omega_m,prev)/T_s
and estimates the torque of the tire on the wheel from the wheel's equation of motion, J the
wheel's inertia and T the torque its own modulator applied, at the previous sample instant, where
alpha is centred:
    M = T(t_prev) + J*alpha  [N*m],  at the slip lambda_c = (lambda_prev + lambda)/2
(the friction estimate of the extremum-seeking ABS of Dincmen, Guvenc & Acarman, IEEE Trans.
Control Syst. Technol. 22(1), 2014, without the division by the load, which the controller does
not know).  Over each build phase it keeps the largest estimate M_peak and its slip lambda_peak
(not while the wheel spins up, alpha > 0).  The peak counts as passed (the sign test of the slope
dM/dlambda of optimum-seeking ABS: Drakunov, Ozguner, Dix & Ashrafi, IEEE Trans. Control Syst.
Technol. 3(1), 1995) when the slip rises, lambda_c > max(lambda_peak, slip_min) and the estimate
has fallen, fall = 1 - M/M_peak, by more than peak_drop and more than peak_slope*(lambda_c -
lambda_peak) (a load shifting between the axles changes M slowly with the slip; a tire past its
peak loses force quickly); the next build phase then seeks its own peak.  The rules, decided at
each sample instant and applied until the next (the build/hold/release cycle of Bosch's ABS:
Burckhardt, Fahrwerktechnik: Radschlupf-Regelsysteme, 1993; Kiencke & Nielsen, Automotive Control
Systems, 2005, with the fixed release threshold replaced by the peak test), with the wheel
decelerating when r*alpha < -decel_hold and lambda_c > slip_hold_min (up to that slip a
deceleration is the brake's first bite on a rolling tire, not a sign of the peak):
    build   -> release  past the peak;  -> hold if decelerating
    hold    -> release  past the peak;  -> build if not decelerating and (lambda < lambda_reapply,
                                                   or no peak passed yet in this stop)
    release -> hold     if alpha > 0 or lambda < slip_reapply
The reapply threshold follows the tire, lambda_reapply = max(slip_reapply, reapply_fraction *
lambda_passed), lambda_passed the slip of the last peak passed: on a tire whose peak lies at a
large slip the brake is not held off until the slip falls to slip_reapply, far below the slip
where the tire grips best.  Both rules and their values (reapply_fraction = 0.5, slip_hold_min =
0.01) were chosen on the stops of the car against locked wheels on every tire the project ships
(docs/vehicle.md).
A tire whose force rises up to lock has no peak to pass: its wheel locks, which brakes best on it.
Below v_min (and at rest) the controller is off (build: the brake follows the demand; no peak
kept).
Modulator: the brake torque T follows the phase's target (build: the demand; release: 0; hold: T
itself) as a first-order lag with rate limits, dT/dt = clip((target - T)/tau, -rate_release,
rate_build), solved exactly.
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
    memory: tuple = ((0.0,) * 6,) * 4  # per wheel WheelMemory at the last sample instant
    period: float = 0.0  # [s] the T_s the instants origin + k*T_s are laid with (0 before the first step)


class WheelMemory(NamedTuple):
    """What the controller keeps of one wheel from the last sample instant."""

    torque: float = 0.0  # modulator torque at the last sample instant [N*m]
    slip: float = 0.0  # slip of the last period [1]
    peak: float = 0.0  # largest tire torque estimate M of the build phase [N*m]
    peak_slip: float = 0.0  # the slip lambda_c of that estimate [1]
    passed: float = 0.0  # 1 once a peak was passed in this stop (0: none yet)
    passed_slip: float = 0.0  # the slip lambda_peak of the last peak passed [1]


def controller_at_rest() -> ControllerState:
    nothing = (0.0,) * WHEELS
    return ControllerState((BUILD,) * WHEELS, nothing, nothing, 0.0, 0.0, nothing, 0, memory=(WheelMemory(),) * WHEELS)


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


def decide_wheel(
    phase: int,
    memory: WheelMemory,
    v_mean: float,
    omega_mean: float,
    omega_before: float,
    torque: float,
    measured: bool,
    p: dict,
) -> tuple[int, WheelMemory]:
    """One wheel's phase for the next sample period and its memory, from the period means v_mean
    [m/s] and omega_mean [rad/s], the mean of the period before omega_before, and the modulator's
    torque now [N*m]; measured: there was a period before (the rules of the module docstring)."""
    if v_mean < p["v_min"] or v_mean <= 0.0:  # off (no slip at rest)
        return BUILD, WheelMemory(torque)
    slip = (v_mean - p["r"] * omega_mean) / v_mean
    if not measured:
        return phase, WheelMemory(torque, slip)
    alpha = (omega_mean - omega_before) / p["T_s"]
    estimate, slip_c = memory.torque + p["J"] * alpha, 0.5 * (memory.slip + slip)
    peak, peak_slip, passed, passed_slip = memory.peak, memory.peak_slip, memory.passed, memory.passed_slip
    if phase != RELEASE and alpha <= 0.0 and estimate > peak:  # not while the wheel spins up
        peak, peak_slip = estimate, slip_c
    fall = 1.0 - estimate / peak if peak > 0.0 else 0.0
    past_peak = (
        slip_c > max(peak_slip, p["slip_min"])
        and slip > memory.slip
        and fall > p["peak_drop"]
        and fall > p["peak_slope"] * (slip_c - peak_slip)
    )
    decelerating = p["r"] * alpha < -p["decel_hold"] and slip_c > p["slip_hold_min"]
    if phase != RELEASE and past_peak:  # the next build phase seeks its own peak
        following, passed, peak, passed_slip = RELEASE, 1.0, 0.0, peak_slip
    elif phase == BUILD:
        following = HOLD if decelerating else BUILD
    elif phase == HOLD:
        reapply = max(p["slip_reapply"], p["reapply_fraction"] * passed_slip)
        following = BUILD if (slip < reapply or not passed) and not decelerating else HOLD
    else:
        following = HOLD if alpha > 0.0 or slip < p["slip_reapply"] else RELEASE
    return following, WheelMemory(torque, slip, peak, peak_slip, passed, passed_slip)


def _decide(state: ControllerState, p: dict) -> ControllerState:
    """At a sample instant: the period's mean speeds decide the phases of the next period."""
    period = state.elapsed
    if not period > 0.0:  # no measurement in the period
        return state._replace(sample=state.sample + 1)
    v_mean = state.distance / period
    decided = [
        decide_wheel(phase, memory, v_mean, angle / period, before, torque, state.sample > 0, p)
        for phase, memory, angle, before, torque in zip(
            state.phase, state.memory, state.angle, state.previous, state.torque
        )
    ]
    nothing = (0.0,) * WHEELS
    return state._replace(
        phase=tuple(d[0] for d in decided),
        memory=tuple(d[1] for d in decided),
        angle=nothing,
        distance=0.0,
        elapsed=0.0,
        previous=tuple(a / period for a in state.angle),
        sample=state.sample + 1,
    )


def _advance(state: ControllerState, omegas: tuple, v: float, demands: tuple, t: float, p: dict) -> ControllerState:
    """t [s] within one sample period: measurements accumulate, the modulators follow their targets."""
    torques = []
    for phase, T, demand in zip(state.phase, state.torque, demands):
        target = demand if phase == BUILD else 0.0 if phase == RELEASE else T
        torques.append(modulate(T, target, t, tau=p["tau"], rate_build=p["rate_build"], rate_release=p["rate_release"]))
    return state._replace(
        torque=tuple(torques),
        angle=tuple(a + w * t for a, w in zip(state.angle, omegas)),
        distance=state.distance + v * t,
        elapsed=state.elapsed + t,
    )


def reanchored(state: ControllerState, t: float, T_s: float) -> ControllerState:
    """The sampling after T_s [s] was changed before the step at t [s]: the period under way ends
    T_s after the last sample instant origin + k*period, or at t if that has passed; the instants
    go on every T_s from there (origin moved so that they are origin + k*T_s)."""
    anchor = max(state.origin + state.sample * state.period, t - T_s)  # the new last instant
    return state._replace(origin=anchor - state.sample * T_s, period=T_s)


def controller_step(
    state: ControllerState, omegas: tuple, v: float, demands: tuple, t: float, h: float, **p
) -> ControllerState:
    """The controller from t to t + h [s] with the wheel speeds (FL, FR, RL, RR) [rad/s], v [m/s]
    and the brake demands per wheel [N*m] held; decides at every sample instant origin + k*T_s in
    (t, t + h], origin the time of the first step (instants within 1e-9*T_s of the step's end count
    as its end); after a change of T_s the instants are laid anew (reanchored)."""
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
