"""The implicit master's speed against the monolithic reference, same run.

OneWheelBraking (2 s) with native FMUs, implicit master at 10 ms, beside the monolithic solve_ivp
reference (Radau, rtol 1e-10, on the 1 ms grid, as in bench/native_fmus.py): wall time per
simulated second (medians of --repeat alternating runs), their ratio, and the master's max errors
of v and omega (% of v0 and omega0) against the reference on the 10 ms points.
Usage: python bench/implicit_master.py [--fmus dist] [--repeat 5] [--friction NAME ...]
"""

import argparse
import statistics
import time
from pathlib import Path

import numpy as np

from tirefriction.build import build_native_fmus, build_systems
from tirefriction.cosim.masters import simulate
from tirefriction.cosim.monolithic import one_wheel_braking
from tirefriction.cosim.process import exit_process
from tirefriction.cosim.system import System

ROOT = Path(__file__).resolve().parents[1]
STOP, STEP, V0, OMEGA0 = 2.0, 0.01, 20.0, 20.0 / 0.3
TARGETS = {"LuGreLumped": 1.0, "LuGreDistributed": 0.2}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--fmus", type=Path, default=ROOT / "dist")
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--friction", nargs="+", default=list(TARGETS))
    args = parser.parse_args()
    if not (args.fmus / "ssp" / "OneWheelBraking-LuGreLumped-native.ssp").exists():
        build_systems(args.fmus, build_native_fmus(args.fmus), "native")
    grid = np.round(np.arange(0.0, STOP + 5e-4, 1e-3), 12)
    print(f"OneWheelBraking, {STOP:g} s, native FMUs: wall time [s] per simulated second, medians of {args.repeat}")
    print(
        f"{'friction':<18} {'implicit 10 ms':>14} {'monolithic':>11} {'ratio':>6} {'target':>7} {'v err':>9} "
        f"{'omega err':>10}"
    )
    for friction in args.friction:
        system = System.from_ssp(args.fmus / "ssp" / f"OneWheelBraking-{friction}-native.ssp")
        master, reference = [], []
        try:
            for _ in range(args.repeat):
                start = time.perf_counter()
                expected = one_wheel_braking(friction, STOP, grid)
                reference.append((time.perf_counter() - start) / STOP)
                system.reset()
                start = time.perf_counter()
                result = simulate(system, "implicit", STEP, STOP)
                master.append((time.perf_counter() - start) / STOP)
        finally:
            system.free()
        every = round(STEP / 1e-3)
        v_error = np.max(np.abs(result["wheel.v"] - expected["v"][::every])) / V0
        omega_error = np.max(np.abs(result["wheel.omega"] - expected["omega"][::every])) / OMEGA0
        implicit, monolithic = statistics.median(master), statistics.median(reference)
        print(
            f"{friction:<18} {implicit:14.3f} {monolithic:11.3f} {implicit / monolithic:6.2f} "
            f"{TARGETS.get(friction, float('nan')):7.2f} {100 * v_error:8.2g}% {100 * omega_error:9.2g}%",
            flush=True,
        )


if __name__ == "__main__":
    main()
    exit_process(0)
