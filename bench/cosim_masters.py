"""Co-simulation masters on OneWheelBraking against the monolithic reference.

For each friction model and parameter set: max |v - v_ref| (as % of v0) and max |omega - omega_ref|
(as % of omega0) over 2 s, for Jacobi and Gauss-Seidel at 0.1 .. 10 ms and the implicit master at
10 and 1 ms, with the wall time per simulated second; and the monolithic solve_ivp reference's
wall time (on the 0.1 ms output grid), all in the same run.  "diverged": the run failed or |omega error| exceeded omega0.
Beside the true errors of Jacobi and Gauss-Seidel: the largest coupling error estimate of their
monitor (tirefriction.cosim.masters.CouplingMonitor, default settings) and the time it stops
the run ("runs": not stopped); the errors are those of the whole run, the monitor only recording.
Usage: python bench/cosim_masters.py [--fmus dist] [--friction NAME ...] (builds the FMUs and SSPs if missing)
"""

import argparse
import time
from pathlib import Path

import numpy as np
from timed_run import monitor_cell, timed_simulation, watching_monitor

from tirefriction.build import build_native_fmus, build_python_fmus, build_systems
from tirefriction.cosim.monolithic import one_wheel_braking
from tirefriction.cosim.process import exit_process
from tirefriction.cosim.system import CosimulationError
from tirefriction.fmi.interface import FRICTION_MODELS
from tirefriction.scenarios import STIFF_TIRE

ROOT = Path(__file__).resolve().parents[1]

STOP, V0, OMEGA0 = 2.0, 20.0, 20.0 / 0.3
PARAMETER_SETS = {"default": {}, "stiff": STIFF_TIRE}
EXPLICIT_STEPS = (1e-4, 5e-4, 1e-3, 2e-3, 5e-3, 1e-2)
IMPLICIT_STEPS = (1e-2, 1e-3)


def reference_run(friction: str, parameters: dict) -> tuple:
    """The monolithic reference on the finest communication grid, and its wall time per second."""
    h = min(EXPLICIT_STEPS)
    start = time.perf_counter()
    reference = one_wheel_braking(friction, STOP, np.round(np.arange(0.0, STOP + h / 2, h), 12), parameters)
    return reference, (time.perf_counter() - start) / STOP


def run(ssp: Path, parameters: dict, reference: dict, master: str, h: float) -> dict:
    every = round(h / min(EXPLICIT_STEPS))
    reference = {k: v[::every] for k, v in reference.items()}
    monitor = watching_monitor() if master != "implicit" else None
    result, wall = timed_simulation(
        ssp, master, h, STOP, {f"tire.{k}": v for k, v in parameters.items()}, monitor or False
    )
    if isinstance(result, CosimulationError):
        return {"v": np.nan, "omega": np.nan, "diverged": True, "wall": wall, "monitor": monitor}
    v_error = np.max(np.abs(result["wheel.v"] - reference["v"])) / V0
    omega_error = np.max(np.abs(result["wheel.omega"] - reference["omega"])) / OMEGA0
    return {"v": v_error, "omega": omega_error, "diverged": not omega_error <= 1.0, "wall": wall, "monitor": monitor}


def cell(row: dict) -> str:
    if row["diverged"]:
        return f"{'diverged':>22}"
    return f"{100 * row['v']:9.2g}% {100 * row['omega']:9.2g}%  "


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--fmus", type=Path, default=ROOT / "dist")
    parser.add_argument(
        "--backend", choices=["python", "native"], default="python", help="the FMUs: pythonfmu (default) or native"
    )
    parser.add_argument(
        "--friction",
        nargs="+",
        choices=list(FRICTION_MODELS),
        default=list(FRICTION_MODELS),
        help="the friction models to run (default: all)",
    )
    args = parser.parse_args()
    suffix = "-native" if args.backend == "native" else ""
    if not (args.fmus / "ssp" / f"OneWheelBraking-Dahl{suffix}.ssp").is_file():
        build_systems(args.fmus, build_native_fmus(args.fmus) if suffix else build_python_fmus(args.fmus), suffix[1:])
    for friction in args.friction:
        ssp = args.fmus / "ssp" / f"OneWheelBraking-{friction}{suffix}.ssp"
        for set_name, parameters in PARAMETER_SETS.items():
            p = FRICTION_MODELS[friction].own_parameters(parameters)
            if parameters and not p:
                continue  # the set has no parameter of this model (the Magic Formula)
            print(
                f"\n{friction}, {set_name} parameters: max error of v, omega (% of v0, omega0); "
                "wall time [s] per simulated second"
            )
            print(
                f"{'master':<13} {'step [ms]':>9} {'v err':>10} {'omega err':>10}  {'wall/s':>8} "
                f"{'estimate':>7} {'monitor':>14}"
            )
            reference, reference_wall = reference_run(friction, p)
            for master, steps in (
                ("jacobi", EXPLICIT_STEPS),
                ("gauss-seidel", EXPLICIT_STEPS),
                ("implicit", IMPLICIT_STEPS),
            ):
                for h in steps:
                    row = run(ssp, p, reference, master, h)
                    print(
                        f"{master:<13} {h * 1e3:9.1f} {cell(row)}{row['wall']:8.3f} {monitor_cell(row['monitor'])}",
                        flush=True,
                    )
            print(f"{'monolithic':<13} {'Radau':>9} {'(reference)':>22}{reference_wall:8.3f}")


if __name__ == "__main__":
    main()
    exit_process(0)  # without pythonfmu's library destructors (see tirefriction.cosim.system)
