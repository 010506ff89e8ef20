"""The steady mu-slip curves of the four friction laws at three speeds, from the Python API (no FMUs)."""

import matplotlib.pyplot as plt
import numpy as np
from common import parse_arguments, save

from tirefriction.laws import LAWS

SPEEDS = (5.0, 20.0, 40.0)  # [m/s]: v braking, r*omega driving
LOAD = 4000.0  # [N]: the Magic Formula's nominal load


def main():
    args = parse_arguments(__doc__)
    slips = np.linspace(-1.0, 1.0, 201)
    figure, axes = plt.subplots(2, 2, figsize=(11, 7), sharex=True, sharey=True)
    for axis, law in zip(axes.flat, (law() for law in LAWS.values())):
        mu = law.steady_mu(slips, np.array(SPEEDS)[:, None], LOAD)  # one row per speed
        for speed, row in zip(SPEEDS, mu):
            axis.plot(slips, row, label=f"{speed:g} m/s")
        axis.set_title(f"{law!r}, the FMU's defaults")
        axis.axhline(0.0, color="0.6", linewidth=0.6)
        axis.axvline(0.0, color="0.6", linewidth=0.6)
        axis.grid(True)
    for axis in axes[1]:
        axis.set_xlabel("slip s (< 0 braking, > 0 driving)")
    for axis in axes[:, 0]:
        axis.set_ylabel(f"steady mu = F/Fn (Fn = {LOAD:g} N)")
    axes[0, 0].legend()
    save(figure, args.out, "python_api.png")


if __name__ == "__main__":
    main()
