"""Key figures of a braking run from its trajectories (co-simulation results and references alike)."""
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


def peak_friction(model, parameters: dict, speeds, loads=(4000.0,), slips=np.linspace(0.0, 1.0, 401)) -> float:
    """The largest steady braking |F/Fn| of a friction model over the given speeds [m/s], loads [N]
    and braking slips: model.steady_state at v and omega = (1 - slip)*v/r."""
    p = dict(model.default_parameters(), **parameters)
    return max(abs(model.steady_state(v, (1.0 - slip) * v / p["r"], Fn, p))
               for v in speeds for Fn in loads for slip in slips)


def braking_bound(v0: float, mu_peak: float, g: float = 9.81) -> float:
    """v0^2/(2*g*mu_peak) [m]: no car stops in less on a tire whose grip never exceeds mu_peak."""
    return v0 * v0 / (2.0 * g * mu_peak)
