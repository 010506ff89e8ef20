"""Lumped LuGre model: braking force build-up at several slips, a slip ramp, and steady friction vs slip
per road; with the seed's constant bristle damping sigma1 and with sigma1*exp(-(vr/v_d)^2)."""

import math

import matplotlib.pyplot as plt
import numpy as np
from common import fmu_path, parse_arguments, save, simulate, steady_state_sweep

from tirefriction.cosim.process import exit_process
from tirefriction.fmi.interface import LUGRE_LUMPED
from tirefriction.models.kinematics import speeds_from_slip
from tirefriction.models.lumped import lumped_lugre_steady_state

SPEED = 20.0  # [m/s]
RAMP = 1.0  # [s]: the slip ramp 0 -> 1


def remedial_v_d(p: dict) -> float:
    """The largest v_d [m/s] for which the jump at a slip step from rest, F/Fn = sigma1*|vr|*exp(-(vr/v_d)^2)
    (largest sigma1*v_d/sqrt(2e) at |vr| = v_d/sqrt(2)), stays within mu_s, rounded down to 0.1 m/s."""
    return math.floor(10.0 * p["mu_s"] * math.sqrt(2.0 * math.e) / p["sigma1"]) / 10.0


def main():
    args = parse_arguments(__doc__)
    path = fmu_path(args.fmus, "LuGreLumped")
    p = LUGRE_LUMPED.default_parameters()
    v_d = remedial_v_d(p)
    figure, (left, middle, right) = plt.subplots(1, 3, figsize=(16, 4.8))

    slips = (0.02, 0.05, 0.1, 0.3)
    for slip in slips:
        v, omega = speeds_from_slip(slip, SPEED, p["r"], braking=True)
        color = f"C{slips.index(slip)}"
        for step, style in ((1e-3, "-"), (1e-2, "o")):
            result = simulate(path, 0.1, step, inputs={"v": v, "omega": omega, "Fn": 1.0})
            label = f"s = {slip:g}" if step == 1e-3 else None
            left.plot(result["time"], -result["F"], style, markersize=3, label=label, color=color)
        damped = simulate(path, 0.1, 1e-3, parameters={"v_d": v_d}, inputs={"v": v, "omega": omega, "Fn": 1.0})
        left.plot(damped["time"], -damped["F"], "--", color=color)
        print(
            f"slip step to s = {slip:g}: peak -F/Fn {-result['F'].min():.3f} (v_d = 0), "
            f"{-damped['F'].min():.3f} (v_d = {v_d:g} m/s)"
        )
    left.axhline(p["mu_s"], color="k", linewidth=0.8, linestyle=":")
    left.set_yscale("log")  # the whole curve: at t = 0, z = 0 and F/Fn = (sigma1 + sigma2)*|vr|, up to 30 here
    left.set_xlabel("time [s]")
    left.set_ylabel("-F / Fn")
    left.set_title(
        f"Slip steps from rest, v = {SPEED:g} m/s (lines h = 1 ms, dots h = 10 ms,\n"
        f"dashed v_d = {v_d:g} m/s; dotted mu_s)",
        fontsize=10,
    )
    left.legend()
    left.grid(True, which="both")

    def slip_at(t):
        return np.clip(t / RAMP, 0.0, 1.0)

    slip_grid = np.linspace(0.0, 1.0, 2001)
    v_ramp, omega_ramp = np.array([speeds_from_slip(s, SPEED, p["r"], braking=True) for s in slip_grid]).T
    steady = [-lumped_lugre_steady_state(vi, wi, **p) for vi, wi in zip(v_ramp, omega_ramp)]
    middle.plot(slip_grid, steady, "k-", linewidth=0.8, label="steady state")
    for damping, style in ((0.0, "-"), (v_d, "--")):
        result = simulate(
            path,
            RAMP,
            1e-4,
            parameters={"v_d": damping},
            inputs={"v": SPEED, "omega": lambda t: SPEED * (1.0 - slip_at(t)) / p["r"], "Fn": 1.0},
        )
        label = "sigma1 constant (v_d = 0)" if damping == 0.0 else f"v_d = {damping:g} m/s"
        middle.plot(slip_at(result["time"]), -result["F"], style, color="C0", label=label)
        peak = int(np.argmin(result["F"]))
        print(
            f"slip ramp, v_d = {damping:g} m/s: peak -F/Fn {-result['F'][peak]:.3f} at s = {slip_at(result['time'][peak]):.4f}"
        )
    middle.set_xscale("log")
    middle.set_xlim(1e-3, 1.0)
    middle.set_xlabel("braking slip s")
    middle.set_ylabel("-F / Fn")
    middle.set_title(f"Slip ramp 0 -> 1 in {RAMP:g} s, v = {SPEED:g} m/s, h = 0.1 ms", fontsize=10)
    middle.legend()
    middle.grid(True, which="both")

    slips = np.linspace(0.0, 1.0, 41)
    v, omega = np.array([speeds_from_slip(s, SPEED, p["r"], braking=True) for s in slips]).T
    for theta in (1.0, 2.0, 4.0):
        q = dict(p, theta=theta)
        closed = [-lumped_lugre_steady_state(vi, wi, **q) for vi, wi in zip(v, omega)]
        right.plot(
            slips, closed, "-", color=f"C{[1.0, 2.0, 4.0].index(theta)}", label=f"closed form, theta = {theta:g}"
        )
        right.plot(
            slips,
            -steady_state_sweep(path, v, omega, {"theta": theta}),
            "o",
            markersize=3,
            color=f"C{[1.0, 2.0, 4.0].index(theta)}",
        )
    right.set_xlabel("braking slip s")
    right.set_ylabel("-F / Fn")
    right.set_title(f"Steady state (dots: FMU), v = {SPEED:g} m/s", fontsize=10)
    right.legend()
    right.grid(True)
    save(figure, args.out, "lumped_lugre.png")


if __name__ == "__main__":
    main()
    exit_process(0)  # without pythonfmu's library destructors (see tirefriction.cosim.process)
