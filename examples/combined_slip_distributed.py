"""The distributed 2D LuGre FMU: lateral force and aligning moment over the slip angle for the four
pressure distributions, their pneumatic trails with the brush model's small-slip values, and the
response to a slip-angle step beside the lumped 2D model."""

import matplotlib.pyplot as plt
import numpy as np
from common import fmu_path, held_sweep, parse_arguments, save, simulate
from scipy.integrate import quad

from tirefriction.fmi.interface import LUGRE_DISTRIBUTED_2D
from tirefriction.laws import LuGreLumped2D
from tirefriction.models.distributed2d import distributed_2d_steady_state
from tirefriction.models.pressure import pressure_pieces

SPEED, LOAD = 20.0, 4000.0  # [m/s], [N]
PRESSURES = {0: "uniform", 1: "parabolic", 2: "trapezoidal", 3: "exponential"}


def brush_trail(p: dict) -> float:
    """The small-slip trail [m]: integral of q*zeta*(zeta - L/2) over integral of q*zeta (z linear in zeta)."""
    pieces = pressure_pieces(p["pressure"], p["L"], p["flat"], p["pressure_rate"])

    def q(zeta):
        return sum(piece.at(zeta) for piece in pieces if piece.start <= zeta < piece.end)

    top = quad(lambda s: q(s) * s * (s - p["L"] / 2), 0.0, p["L"], limit=200)[0]
    return top / quad(lambda s: q(s) * s, 0.0, p["L"], limit=200)[0]


def main():
    args = parse_arguments(__doc__)
    path = fmu_path(args.fmus, "LuGreDistributed2D")
    base = LUGRE_DISTRIBUTED_2D.default_parameters()
    free = SPEED / base["r"]
    angles = np.radians(np.linspace(-15.0, 15.0, 61))
    v, v_y = SPEED * np.cos(angles), -SPEED * np.sin(angles)
    figure, axes = plt.subplots(2, 2, figsize=(11, 8))
    force, moment, trail, step = axes.flat
    for (pressure, label), color in zip(PRESSURES.items(), ("C0", "C1", "C2", "C3")):
        p = dict(base, pressure=pressure)
        steady = [distributed_2d_steady_state(a, b, free * np.cos(x), **p) for a, b, x in zip(v, v_y, angles)]
        force.plot(np.degrees(angles), [LOAD * f.y for f in steady], "-", color=color, label=label)
        moment.plot(np.degrees(angles), [LOAD * f.m for f in steady], "-", color=color, label=label)
        positive = angles > 0
        trails = [-1000.0 * f.m / f.y for f, up in zip(steady, positive) if up]
        trail.plot(np.degrees(angles[positive]), trails, "-", color=color, label=label)
        trail.plot([0.0], [1000.0 * brush_trail(p)], "o", color=color)
    coarse = np.radians(np.linspace(-15.0, 15.0, 11))
    fmu = held_sweep(
        path, {"v": SPEED * np.cos(coarse), "v_y": -SPEED * np.sin(coarse), "omega": free * np.cos(coarse), "Fn": LOAD}
    )
    force.plot(np.degrees(coarse), fmu["Fy"], "ko", markersize=4, label="FMU (uniform)")
    moment.plot(np.degrees(coarse), fmu["Mz"], "ko", markersize=4, label="FMU (uniform)")
    # a slip-angle step from free rolling to 3 deg at t = 10 ms, h = 1 ms, the velocity-dependent
    # bristle damping v_d = 0.1 m/s (the seed's constant sigma1 overshoots at every step)
    angle = np.radians(3.0)

    def lateral(t):
        return np.where(t < 0.01, 0.0, -SPEED * np.sin(angle))

    def along(t):
        return np.where(t < 0.01, SPEED, SPEED * np.cos(angle))

    damped = {"v_d": 0.1}
    inputs = {"v": along, "v_y": lateral, "omega": free, "Fn": LOAD}
    distributed = simulate(path, 0.06, 1e-3, damped, inputs)
    times = distributed["time"]
    lumped = LuGreLumped2D(**damped).simulate(times, along(times), lateral(times), free, LOAD)
    closed = distributed_2d_steady_state(SPEED * np.cos(angle), -SPEED * np.sin(angle), free, **dict(base, **damped))
    ms = 1000.0 * times
    step.plot(ms, distributed["Fy"], "-", color="C0", label="Fy distributed")
    step.plot(ms, lumped.Fy, "--", color="C0", label="Fy lumped")
    step.plot(ms, 10.0 * distributed["Mz"], "-", color="C1", label="10*Mz distributed")
    step.plot(ms, 10.0 * lumped.Mz, "--", color="C1", label="10*Mz lumped")
    step.axhline(LOAD * closed.y, color="gray", linestyle=":", label="steady (distributed)")
    step.axvline(10.0 + 1000.0 * base["L"] / SPEED, color="gray", linestyle="--", linewidth=0.8)
    force.set(xlabel="slip angle alpha [deg]", ylabel="Fy [N]", title=f"Lateral force at {LOAD:g} N, {SPEED:g} m/s")
    moment.set(xlabel="slip angle alpha [deg]", ylabel="Mz [N m]", title="Aligning moment")
    trail.set(
        xlabel="slip angle alpha [deg]",
        ylabel="pneumatic trail -Mz/Fy [mm]",
        title="Pneumatic trail (dots: the brush model's small-slip value)",
    )
    step.set(
        xlabel="t [ms]",
        ylabel="force [N], moment [N m]",
        title="Slip-angle step to 3 deg (dashed line: one patch transit L/c)",
    )
    for axis in axes.flat:
        axis.grid(True, alpha=0.3)
        axis.legend(fontsize=7)
    save(figure, args.out, "combined_slip_distributed.png")


if __name__ == "__main__":
    main()
