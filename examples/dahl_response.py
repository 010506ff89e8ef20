"""Dahl model: normalized friction force F/Fc versus time for a harmonic relative velocity."""

import matplotlib.pyplot as plt
import numpy as np
from common import fmu_path, parse_arguments, save, simulate

from tirefriction.cosim.process import exit_process


def main():
    args = parse_arguments(__doc__)
    path = fmu_path(args.fmus, "Dahl")
    v, r = 10.0, 0.3

    def omega(t):  # vr = r*omega - v = 0.05*sin(2*pi*t) m/s
        return (v + 0.05 * np.sin(2 * np.pi * t)) / r

    figure, (top, bottom) = plt.subplots(2, 1, figsize=(7, 6), sharex=True)
    for beta in (0.5, 1.0, 2.0):
        result = simulate(path, 2.0, 1e-3, {"beta": beta}, {"v": v, "omega": omega, "Fn": 1.0})
        top.plot(result["time"], result["F"] / 0.5, label=f"beta = {beta:g}")
    top.set_ylabel("F / Fc")
    top.set_title("Dahl model: normalized friction force (FMU via fmpy, h = 1 ms)")
    top.legend()
    top.grid(True)
    t = result["time"]
    bottom.plot(t, r * omega(t) - v, color="k")
    bottom.set_ylabel("vr [m/s]")
    bottom.set_xlabel("time [s]")
    bottom.grid(True)
    save(figure, args.out, "dahl_normalized_force.png")


if __name__ == "__main__":
    main()
    exit_process(0)  # without pythonfmu's library destructors (see tirefriction.cosim.process)
