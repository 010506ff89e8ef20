"""Distributed LuGre steady-state force-slip curves, driving and braking, beside the lumped model."""

import matplotlib.pyplot as plt
import numpy as np
from common import fmu_path, parse_arguments, save, steady_state_sweep

from tirefriction.cosim.process import exit_process
from tirefriction.fmi.interface import LUGRE_DISTRIBUTED
from tirefriction.models.distributed import distributed_lugre_steady_state
from tirefriction.models.kinematics import speeds_from_slip


def main():
    args = parse_arguments(__doc__)
    distributed = fmu_path(args.fmus, "LuGreDistributed")
    lumped = fmu_path(args.fmus, "LuGreLumped")
    p = LUGRE_DISTRIBUTED.default_parameters()
    slips = np.linspace(0.0, 1.0, 41)
    figure, axes = plt.subplots(1, 2, figsize=(11, 4.5), sharey=True)
    for axis, braking in zip(axes, (False, True)):
        v, omega = np.array([speeds_from_slip(s, 20.0, p["r"], braking) for s in slips]).T
        sign = -1.0 if braking else 1.0
        for speed_label, scale in (("20 m/s", 1.0), ("5 m/s", 0.25)):
            closed = [sign * distributed_lugre_steady_state(vi, wi, **p) for vi, wi in zip(scale * v, scale * omega)]
            color = "C0" if scale == 1.0 else "C1"
            axis.plot(slips, closed, "-", color=color, label=f"distributed, closed form, {speed_label}")
            axis.plot(
                slips,
                sign * steady_state_sweep(distributed, scale * v, scale * omega),
                "o",
                markersize=3,
                color=color,
                label=f"distributed FMU (N = {p['N']}), {speed_label}",
            )
        for kappa, color in ((0.0, "C2"), (6.0, "C3")):
            axis.plot(
                slips,
                sign * steady_state_sweep(lumped, v, omega, {"kappa": kappa}),
                "--",
                color=color,
                label=f"lumped FMU, kappa = {kappa:g} 1/m, 20 m/s",
            )
        axis.set_xlabel(("braking" if braking else "driving") + " slip s")
        axis.set_title(("Braking" if braking else "Driving") + ": steady state")
        axis.grid(True)
    axes[0].set_ylabel("|F| / Fn")
    axes[1].legend(fontsize=8)
    save(figure, args.out, "steady_state_curves.png")


if __name__ == "__main__":
    main()
    exit_process(0)  # without pythonfmu's library destructors (see tirefriction.cosim.process)
