"""The key numbers of a braking run from its trajectories (co-simulation results and references alike):
the stopping point, the first lock, the peak friction and the braking bound."""

import math

import numpy as np

STOPPED = 0.1  # [m/s] a car slower than this has stopped


def stopping_point(time: np.ndarray, x: np.ndarray, v: np.ndarray, threshold: float = STOPPED) -> tuple:
    """(distance [m], time [s]) where v first falls below threshold, interpolated linearly in v
    between the samples around it; (nan, nan) if it never does."""
    below = np.flatnonzero(np.asarray(v) < threshold)
    if below.size == 0:
        return math.nan, math.nan
    i = int(below[0])
    if i == 0:
        return float(x[0]), float(time[0])
    share = (v[i - 1] - threshold) / (v[i - 1] - v[i])
    return float(x[i - 1] + share * (x[i] - x[i - 1])), float(time[i - 1] + share * (time[i] - time[i - 1]))


def first_lock(time: np.ndarray, omega: np.ndarray) -> float:
    """The first time [s] a wheel speed is 0 (locked) or below; nan if never."""
    locked = np.flatnonzero(np.asarray(omega) <= 0.0)
    return float(time[locked[0]]) if locked.size else math.nan


BRAKING_SLIPS = tuple(np.linspace(0.0, 1.0, 401))  # the slips peak_friction searches by default


def peak_friction(model, parameters: dict, speeds, loads=(4000.0,), slips=BRAKING_SLIPS) -> float:
    """The largest steady braking |F/Fn| of a friction model over the given speeds [m/s], loads [N]
    and braking slips: model.steady_state at v and omega = (1 - slip)*v/r."""
    p = dict(model.default_parameters(), **parameters)
    return max(
        abs(model.steady_state(v, (1.0 - slip) * v / p["r"], Fn, p)) for v in speeds for Fn in loads for slip in slips
    )


def braking_bound(v0: float, mu_peak: float, g: float = 9.81) -> float:
    """v0^2/(2*g*mu_peak) [m]: no car stops in less on a tire whose grip never exceeds mu_peak."""
    return v0 * v0 / (2.0 * g * mu_peak)


def key_numbers(result: np.ndarray) -> dict:
    """The key numbers of a braking co-simulation result (fields "time" and "<component>.<output>"):
    stopping distance [m] and time [s] (v below STOPPED, v the vehicle's speed, or the wheel's in
    the one-wheel system; NaN without either, whose distance is the trapezoidal integral of v over the communication
    points), the first time any wheel locks [s], max |slip|, max |F|/Fn (the outputs mu) and the
    mean deceleration (v0 - v_end)/t_end [m/s^2] up to the stop (or the end)."""
    names = result.dtype.names
    t = result["time"]
    speed = next((name for name in ("vehicle.v", "wheel.v") if name in names), None)
    v = result[speed] if speed else np.full(t.size, math.nan)  # no vehicle speed: no stop to find
    if "vehicle.x" in names:
        x = result["vehicle.x"]
    else:
        x = np.concatenate(([0.0], np.cumsum(0.5 * (v[1:] + v[:-1]) * np.diff(t))))
    distance, time = stopping_point(t, x, v)
    if math.isnan(time):
        end_speed, duration = float(v[-1]), float(t[-1] - t[0])
    else:
        end_speed, duration = STOPPED, time - float(t[0])
    locks = [first_lock(t, result[n]) for n in names if n.endswith(".omega")]
    slips = [n for n in names if n.endswith(".slip")]
    mus = [n for n in names if n.endswith(".mu")]
    return {
        "stopping_distance": distance,
        "stopping_time": time,
        "first_lock": min((lock for lock in locks if not math.isnan(lock)), default=math.nan),
        "max_slip": float(max(np.max(np.abs(result[n])) for n in slips)) if slips else math.nan,
        "peak_mu": float(max(np.max(np.abs(result[n])) for n in mus)) if mus else math.nan,
        "mean_deceleration": (float(v[0]) - end_speed) / duration if duration > 0.0 else math.nan,
    }
