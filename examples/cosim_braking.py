"""One-wheel braking co-simulated with each master beside the monolithic reference (lumped LuGre)."""

import matplotlib.pyplot as plt
import numpy as np
from common import fmu_path, parse_arguments, save

from tirefriction.cosim.masters import simulate
from tirefriction.cosim.monolithic import one_wheel_braking
from tirefriction.cosim.process import exit_process
from tirefriction.cosim.system import CosimulationError, System


def main():
    args = parse_arguments(__doc__)
    fmu_path(args.fmus, "LuGreLumped")  # builds the FMUs and the SSP systems if missing
    ssp = args.fmus / "ssp" / "OneWheelBraking-LuGreLumped.ssp"
    times = np.round(np.arange(0.0, 2.0 + 5e-4, 1e-3), 12)
    reference = one_wheel_braking("LuGreLumped", 2.0, times)
    figure, (top, bottom) = plt.subplots(2, 1, figsize=(8, 7), sharex=True)
    top.plot(reference["time"], reference["v"], "k-", lw=3, alpha=0.3, label="monolithic reference")
    bottom.plot(reference["time"], reference["omega"] * 0.3, "k-", lw=3, alpha=0.3)
    for master, h, style in (("implicit", 1e-2, "o"), ("gauss-seidel", 1e-3, "-"), ("jacobi", 1e-3, "--")):
        system = System.from_ssp(ssp)
        try:
            result = simulate(system, master, h, 2.0)
        except CosimulationError as error:
            print(f"{master} at {h * 1e3:g} ms: {error}")
            continue
        finally:
            system.free()
        every = max(1, round(0.02 / h))
        label = f"{master}, h = {h * 1e3:g} ms"
        top.plot(result["time"][::every], result["wheel.v"][::every], style, markersize=3, label=label)
        bottom.plot(result["time"][::every], 0.3 * result["wheel.omega"][::every], style, markersize=3)
    top.set_ylabel("v [m/s]")
    top.set_title("OneWheelBraking-LuGreLumped: brake ramp to 1200 N*m in 0.5 s, the wheel locks")
    top.legend()
    top.grid(True)
    bottom.set_ylabel("r*omega [m/s]")
    bottom.set_xlabel("time [s]")
    bottom.set_ylim(-5, 25)
    bottom.grid(True)
    save(figure, args.out, "cosim_braking.png")


if __name__ == "__main__":
    main()
    exit_process(0)  # without pythonfmu's library destructors (see tirefriction.cosim.process)
