"""Distributed LuGre: the force building up from rest (FMU at N = 10 and 100 beside the exact
solution of the PDE), the bristle profile over the patch while the loading front crosses it, and
the steady state under the four normal pressure distributions."""

import matplotlib.pyplot as plt
import numpy as np
from common import fmu_path, parse_arguments, save, simulate, steady_state_sweep

from tirefriction.cosim.process import exit_process
from tirefriction.fmi.interface import LUGRE_DISTRIBUTED
from tirefriction.models.distributed import (
    distributed_lugre_response_from_rest,
    distributed_lugre_steady_state,
    distributed_lugre_step,
    patch_at_rest,
    patch_profile,
)
from tirefriction.models.kinematics import speeds_from_slip


def main():
    args = parse_arguments(__doc__)
    path = fmu_path(args.fmus, "LuGreDistributed")
    p = LUGRE_DISTRIBUTED.default_parameters()
    figure, (left, middle, right) = plt.subplots(1, 3, figsize=(16, 4.5))

    Fn, speed, stop = 3000.0, 25.0, 0.03
    for index, slip in enumerate((0.02, 0.1)):
        v, omega = speeds_from_slip(slip, speed, p["r"], braking=True)
        t = np.linspace(1e-5, stop, 600)
        exact = [-Fn * distributed_lugre_response_from_rest(s, v, omega, **p)[1] for s in t]
        left.plot(t * 1e3, exact, "-", color=f"C{index}", label=f"exact, s = {slip:g}")
        for N, step, marker in ((10, 1e-3, "o"), (100, 2.5e-3, "x")):
            result = simulate(path, stop, step, {"N": N}, {"v": v, "omega": omega, "Fn": Fn})
            left.plot(
                result["time"][1:] * 1e3,
                -result["F"][1:],
                marker,
                markersize=4,
                color=f"C{index}",
                label=f"FMU, N = {N}, h = {step * 1e3:g} ms",
            )
        front = p["L"] / abs(p["r"] * omega) * 1e3
        left.axvline(front, color=f"C{index}", linestyle=":", linewidth=1)
    left.set_xlabel("time [ms]")
    left.set_ylabel("-F [N]")
    left.set_ylim(0.0, 3000.0)  # at t = 0, F = Fn*(sigma1 + sigma2)*vr: up to 3.7e4 N here
    left.set_title(f"Braking from rest, v = {speed:g} m/s (dotted: the front leaves the patch)", fontsize=10)
    left.legend(fontsize=8)
    left.grid(True)

    v, omega = speeds_from_slip(0.1, speed, p["r"], braking=True)
    state, zeta = patch_at_rest(p["L"]), np.linspace(0.0, p["L"], 400)
    for k in range(1, 13):
        state, _ = distributed_lugre_step(state, v, omega, 1e-3, **p)
        if k in (2, 5, 8, 12):
            ends = np.concatenate(([0.0], np.cumsum(state.length)))
            ends = ends[ends <= p["L"]]
            middle.plot(zeta * 1e3, np.array(patch_profile(state, zeta)) * -1e3, "-", label=f"t = {k} ms")
            middle.plot(ends * 1e3, np.array(patch_profile(state, ends)) * -1e3, "k.", markersize=4)
    middle.set_xlabel("zeta [mm] (leading edge at 0)")
    middle.set_ylabel("-z [mm]")
    middle.set_title("Bristle profile, slip 0.1 (dots: segment ends, one per 1 ms step)", fontsize=10)
    middle.legend(fontsize=8)
    middle.grid(True)

    slips = np.linspace(0.0, 1.0, 41)
    v, omega = np.array([speeds_from_slip(s, 20.0, p["r"], braking=True) for s in slips]).T
    few = slice(2, None, 4)
    pressures = (
        ("uniform", {}),
        ("parabolic", {"pressure": 1}),
        ("trapezoidal, flat 0.4", {"pressure": 2, "flat": 0.4}),
        ("exponential, rate 4", {"pressure": 3, "pressure_rate": 4.0}),
    )
    for index, (label, extra) in enumerate(pressures):
        q = dict(p, **extra)
        closed = [-distributed_lugre_steady_state(vi, wi, **q) for vi, wi in zip(v, omega)]
        right.plot(slips, closed, "-", color=f"C{index}", label=f"{label} (closed form)")
        right.plot(
            slips[few], -steady_state_sweep(path, v[few], omega[few], extra), "o", markersize=3, color=f"C{index}"
        )
    right.set_xlabel("braking slip s")
    right.set_ylabel("-F / Fn")
    right.set_title("Steady state per normal pressure, v = 20 m/s (dots: FMU)", fontsize=10)
    right.legend(fontsize=8)
    right.grid(True)
    save(figure, args.out, "distributed_transient.png")


if __name__ == "__main__":
    main()
    exit_process(0)  # without pythonfmu's library destructors (see tirefriction.cosim.process)
