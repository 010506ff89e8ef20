"""The vehicle braking systems against the monolithic reference of the car.

For each tire, with and without ABS: the stopping distance's relative error, max |v - v_ref| (%
of v0) and max |omega - omega_ref| (% of omega0, front and rear) of the separate-FMU system
(Vehicle, 4 Wheels, 4 tires) and of the corner-module system, for the implicit master at 10 ms
and Jacobi and Gauss-Seidel at 10 and 1 ms, with native and pythonfmu FMUs, and the wall time per
simulated second; the reference's own wall time in the same run.  Beside the errors of Jacobi and
Gauss-Seidel: the largest coupling error estimate of their monitor (default settings, recording
only) and the time it stops the run ("runs": not stopped).
Usage: python bench/vehicle_braking.py [--fmus dist] [--friction NAME ...] [--backend native python]
[--master implicit jacobi gauss-seidel] [--abs no yes]
"""

import argparse
import time
from pathlib import Path

import numpy as np
from timed_run import monitor_cell, timed_simulation, watching_monitor

from tirefriction.build import build_native_fmus, build_python_fmus, build_systems
from tirefriction.cosim.braking_numbers import stopping_point
from tirefriction.cosim.monolithic import vehicle_braking
from tirefriction.cosim.process import exit_process
from tirefriction.cosim.system import CosimulationError
from tirefriction.scenarios import OMEGA0_VEHICLE, V0_VEHICLE

ROOT = Path(__file__).resolve().parents[1]
STOP = 5.0
RUNS = (("implicit", 0.01), ("jacobi", 0.01), ("gauss-seidel", 0.01), ("jacobi", 0.001), ("gauss-seidel", 0.001))


def reference_run(friction: str, with_abs: bool, h: float = 0.001) -> tuple:
    start = time.perf_counter()
    times = np.round(np.arange(0.0, STOP + h / 2, h), 12)
    result = vehicle_braking(friction, times, abs_parameters={} if with_abs else None, rtol=1e-9)
    return result, (time.perf_counter() - start) / result["time"][-1]


def compare(result: np.ndarray, reference: dict, tire: str) -> dict:
    """Errors at the communication points (the reference's grid holds them all) up to the stop."""
    unit = "corner" if tire.endswith("Corner") else "wheel"
    index = {round(t, 9): i for i, t in enumerate(reference["time"])}
    pairs = [(k, index[round(t, 9)]) for k, t in enumerate(result["time"]) if round(t, 9) in index]
    got, want = np.array([k for k, _ in pairs]), np.array([i for _, i in pairs])
    omega_error = max(
        np.max(np.abs(result[f"{unit}_{c}.omega"][got] - reference[f"omega_{axle}"][want]))
        for c, axle in (("FL", "front"), ("RL", "rear"))
    )
    distance = stopping_point(result["time"], result["vehicle.x"], result["vehicle.v"])[0]
    expected = stopping_point(reference["time"], reference["x"], reference["v"])[0]
    return {
        "distance": (distance - expected) / expected,
        "v": np.max(np.abs(result["vehicle.v"][got] - reference["v"][want])) / V0_VEHICLE,
        "omega": omega_error / OMEGA0_VEHICLE,
    }


def run(ssp: Path, master: str, h: float, reference: dict, tire: str) -> dict:
    monitor = watching_monitor() if master != "implicit" else None
    result, wall = timed_simulation(ssp, master, h, STOP, monitor=monitor or False)
    if isinstance(result, CosimulationError):
        return {"diverged": True, "message": str(result)[:60], "wall": wall, "monitor": monitor}
    row = compare(result, reference, tire)
    row["diverged"] = not row["omega"] <= 1.0  # the distance is NaN where the car has not stopped in STOP
    return dict(row, wall=wall, monitor=monitor)


def cell(row: dict) -> str:
    if row["diverged"]:
        return f"{'diverged':>34}"
    return f"{100 * row['distance']:+10.3g}% {100 * row['v']:9.2g}% {100 * row['omega']:9.2g}%"


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--fmus", type=Path, default=ROOT / "dist")
    parser.add_argument("--friction", nargs="+", default=["LuGreLumped", "LuGreDistributed"])
    parser.add_argument("--backend", nargs="+", default=["native", "python"], choices=["native", "python"])
    parser.add_argument(
        "--master",
        nargs="+",
        default=["implicit", "jacobi", "gauss-seidel"],
        choices=["implicit", "jacobi", "gauss-seidel"],
        help="the masters to run (default: all; the monitor's verdicts need only the explicit ones)",
    )
    parser.add_argument(
        "--abs",
        nargs="+",
        default=["no", "yes"],
        choices=["no", "yes"],
        help="the cars to run: without ABS, with ABS (default: both)",
    )
    args = parser.parse_args()
    if not (args.fmus / "ssp" / "VehicleBraking-LuGreLumped-native.ssp").exists():
        build_systems(args.fmus, build_python_fmus(args.fmus))
        build_systems(args.fmus, build_native_fmus(args.fmus), "native")
    print(
        "stopping distance error, max v error (% of v0), max omega error (% of omega0); wall time [s] per "
        "simulated second"
    )
    for friction in args.friction:
        for with_abs in (answer == "yes" for answer in args.abs):
            reference, reference_wall = reference_run(friction, with_abs)
            print(
                f"\n{friction}{', ABS' if with_abs else ''}: monolithic reference {reference_wall:.3g} s per "
                f"simulated second, stops at {stopping_point(reference['time'], reference['x'], reference['v'])[0]:.3f} m"
            )
            print(
                f"{'system':<10} {'backend':<7} {'master':<13} {'step':>5} {'distance':>11} {'v err':>10} "
                f"{'omega err':>10} {'wall/s':>8} {'estimate':>7} {'monitor':>14}"
            )
            for backend in args.backend:
                for tire, kind in ((friction, "separate"), (friction + "Corner", "corner")):
                    suffix = ("-ABS" if with_abs else "") + ("-native" if backend == "native" else "")
                    ssp = args.fmus / "ssp" / f"VehicleBraking-{tire}{suffix}.ssp"
                    for master, h in (pair for pair in RUNS if pair[0] in args.master):
                        row = run(ssp, master, h, reference, tire)
                        print(
                            f"{kind:<10} {backend:<7} {master:<13} {1000 * h:>4g}ms {cell(row)} {row['wall']:8.3g} "
                            f"{monitor_cell(row['monitor'])}",
                            flush=True,
                        )


if __name__ == "__main__":
    main()
    exit_process(0)
