"""Convergence in N of the distributed LuGre patch scheme against the exact solution by characteristics.

Braking from rest at v = 20 m/s, r*omega = 18 m/s (slip 0.1), default parameters, held inputs,
communication step 1 ms, 40 ms (the loading front crosses the patch at t = L/(r*omega) = 13.9 ms).
Prints the max and the time-mean of |F/Fn - exact| and the observed orders.
"""
import math

import numpy as np

from tirefriction.distributed import (distributed_lugre_friction, distributed_lugre_response_from_rest,
                                      distributed_lugre_step, patch_at_rest)
from tirefriction.interface import LUGRE_DISTRIBUTED


def errors(N: int, v: float = 20.0, omega: float = 60.0, h: float = 1e-3, steps: int = 40):
    p = dict(LUGRE_DISTRIBUTED.default_parameters(), N=N)
    state, deviations = patch_at_rest(N), []
    for k in range(1, steps + 1):
        state, _ = distributed_lugre_step(state, v, omega, h, **p)
        exact = distributed_lugre_response_from_rest(k * h, v, omega, **p)[1]
        deviations.append(abs(distributed_lugre_friction(state, v, omega, **p)[1] - exact))
    return max(deviations), float(np.mean(deviations))


def main():
    print(f"{'N':>6} {'max |err|':>12} {'order':>6} {'mean |err|':>12} {'order':>6}")
    previous = None
    for N in (25, 50, 100, 200, 400, 800, 1600):
        worst, mean = errors(N)
        orders = ("", "") if previous is None else (
            f"{math.log2(previous[0] / worst):.2f}", f"{math.log2(previous[1] / mean):.2f}")
        print(f"{N:>6} {worst:>12.3e} {orders[0]:>6} {mean:>12.3e} {orders[1]:>6}")
        previous = (worst, mean)


if __name__ == "__main__":
    main()
