"""Native FMUs against their floor, fmpy and pythonfmu, all in the same run.

1. ns per step of each native friction FMU from a C host (fmi2SetReal of v, omega, Fn,
   fmi2DoStep, fmi2GetReal of F) beside the floor: the same model code called directly, no FMI
   layer (bench/native_step.c, built with the FMU's own sources).  Medians of alternating runs;
   with valgrind installed also the instructions per step (callgrind), which do not depend on
   the load of the machine.
2. us per step of the same loop through fmpy (FMU2Slave) for the native and the pythonfmu FMUs.
3. Co-simulation wall time per simulated second of OneWheelBraking (2 s) with native and with
   pythonfmu FMUs, beside the monolithic solve_ivp reference (Radau, rtol 1e-10).
Usage: python bench/native_fmus.py [--fmus dist] (builds the FMUs and SSPs if missing)
"""

import argparse
import math
import re
import shutil
import subprocess
import tempfile
import time
import zipfile
from pathlib import Path

import numpy as np

from tirefriction.build import build_native_fmus, build_python_fmus, build_systems
from tirefriction.cosim.masters import simulate
from tirefriction.cosim.monolithic import one_wheel_braking
from tirefriction.cosim.process import CALLBACKS, exit_process
from tirefriction.cosim.system import System
from tirefriction.fmi.interface import FRICTION_MODELS
from tirefriction.fmi.native import RELEASE_FLAGS, fmi_headers_directory

ROOT = Path(__file__).resolve().parents[1]

FRICTION = tuple(FRICTION_MODELS)
CASES = (
    ("Dahl", None),
    ("LuGreLumped", None),
    ("LuGreLumped2D", None),
    ("LuGreDistributed", 10),
    ("LuGreDistributed", 100),
    ("LuGreDistributed", 1000),
    ("LuGreDistributed", 10000),
    ("LuGreDistributed2D", 100),
    ("LuGreDistributed2D", 1000),
)
STOP = 2.0


def c_host_timing(fmu: Path, cells, build: Path) -> tuple:
    """(floor ns, FMU ns, floor instructions, FMU instructions) per step from bench/native_step.c
    (instructions nan without valgrind)."""
    from fmpy import read_model_description

    unpacked = build / f"{fmu.stem}-unpacked"
    with zipfile.ZipFile(fmu) as archive:
        archive.extractall(unpacked)
    sources = unpacked / "sources"
    program = build / f"native_step_{fmu.stem}"
    model_sources = [str(p) for p in sorted(sources.glob("*.c")) if p.name != "fmi2_layer.c"]
    subprocess.run(
        [
            "gcc",
            *RELEASE_FLAGS,
            "-I",
            str(sources),
            "-I",
            str(fmi_headers_directory()),
            str(ROOT / "bench" / "native_step.c"),
            *model_sources,
            "-o",
            str(program),
            "-ldl",
            "-lm",
        ],
        check=True,
    )
    guid = read_model_description(str(fmu)).guid
    steps = 20_000 if cells and cells >= 100 else 400_000
    result = subprocess.run(
        [
            str(program),
            str(unpacked / "binaries" / "linux64" / f"{fmu.stem}.so"),
            guid,
            str(steps),
            "15",
            str(cells or 0),
        ],
        check=True,
        capture_output=True,
        text=True,
    )
    floor, native = map(float, result.stdout.split())
    library = unpacked / "binaries" / "linux64" / f"{fmu.stem}.so"
    return (floor, native, *(instructions_per_step(program, library, guid, cells, mode) for mode in ("floor", "fmu")))


def instructions_per_step(program: Path, library: Path, guid: str, cells, mode: str) -> float:
    """Instructions per step of one loop of native_step: the difference of two callgrind counts."""
    if not shutil.which("valgrind"):
        return math.nan
    counts = []
    for steps in (2000, 4000):
        result = subprocess.run(
            [
                "valgrind",
                "--tool=callgrind",
                "--callgrind-out-file=/dev/null",
                str(program),
                str(library),
                guid,
                str(steps),
                "1",
                str(cells or 0),
                mode,
            ],
            check=True,
            capture_output=True,
            text=True,
        )
        counts.append(int(re.search(r"Collected : (\d+)", result.stderr).group(1)))
    return (counts[1] - counts[0]) / 2000


def fmpy_timing(fmu: Path, cells, steps: int) -> float:
    """us per step through fmpy's FMU2Slave (median of 5 runs)."""
    from fmpy import extract, read_model_description
    from fmpy.fmi2 import FMU2Slave

    description = read_model_description(str(fmu))
    references = {v.name: v.valueReference for v in description.modelVariables}
    slave = FMU2Slave(
        guid=description.guid,
        unzipDirectory=extract(str(fmu)),
        modelIdentifier=description.coSimulation.modelIdentifier,
        instanceName=f"bench-{fmu.parent.name}",
    )
    slave.instantiate(callbacks=CALLBACKS)
    slave.setupExperiment(startTime=0.0)
    slave.enterInitializationMode()
    if cells:
        slave.setInteger([references["N"]], [cells])
    slave.exitInitializationMode()
    lateral = "v_y" in references  # a combined-slip FMU: a lateral speed too, its longitudinal force is Fx
    inputs = [references["v"], references["omega"], references["Fn"]] + ([references["v_y"]] if lateral else [])
    force = [references["Fx" if lateral else "F"]]
    t, h, runs = 0.0, 1e-3, []
    for _ in range(5):
        start = time.perf_counter()
        for k in range(steps):
            values = [20.0 + 0.01 * (k % 7), (20.0 - 0.2 * (k % 11)) / 0.3, 3000.0 + k % 13, 0.5 + 0.01 * (k % 5)]
            slave.setReal(inputs, values[: len(inputs)])
            slave.doStep(currentCommunicationPoint=t, communicationStepSize=h)
            slave.getReal(force)
            t += h
        runs.append((time.perf_counter() - start) / steps * 1e6)
    slave.terminate()
    slave.freeInstance()
    return float(np.median(runs))


def cosim_wall(ssp: Path, master: str, h: float) -> float:
    system = System.from_ssp(ssp)
    try:
        start = time.perf_counter()
        simulate(system, master, h, STOP)
        return (time.perf_counter() - start) / STOP
    finally:
        system.free()


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--fmus", type=Path, default=ROOT / "dist")
    args = parser.parse_args()
    if not (args.fmus / "native").is_dir() or not (args.fmus / "python").is_dir():
        build_systems(args.fmus, build_python_fmus(args.fmus))
        build_systems(args.fmus, build_native_fmus(args.fmus), "native")

    print("ns per step (set v, omega, Fn, and v_y if any; doStep; get F or Fx), h = 1 ms, braking inputs; medians")
    print(
        f"{'FMU':<22} {'floor [ns]':>10} {'C host [ns]':>11} {'ratio':>6} {'floor [instr]':>13} "
        f"{'C host [instr]':>14} {'ratio':>6} {'fmpy native [us]':>16} {'fmpy pythonfmu [us]':>19} "
        f"{'pythonfmu/native':>16}"
    )
    instructions = {}
    with tempfile.TemporaryDirectory() as build:
        for name, cells in CASES:
            label = name + (f" N={cells}" if cells else "")
            floor, native, floor_count, native_count = c_host_timing(
                args.fmus / "native" / f"{name}.fmu", cells, Path(build)
            )
            steps = 300 if cells and cells >= 100 else 3000
            via_fmpy = fmpy_timing(args.fmus / "native" / f"{name}.fmu", cells, steps)
            via_pythonfmu = fmpy_timing(args.fmus / "python" / f"{name}.fmu", cells, steps)
            print(
                f"{label:<22} {floor:10.0f} {native:11.0f} {native / floor:6.2f} {floor_count:13.0f} "
                f"{native_count:14.0f} {native_count / floor_count:6.2f} {via_fmpy:16.2f} "
                f"{via_pythonfmu:19.1f} {via_pythonfmu / via_fmpy:16.0f}",
                flush=True,
            )
            instructions[label] = (floor_count, native_count)
    floor_2d, host_2d = instructions["LuGreLumped2D"]
    floor_1d, host_1d = instructions["LuGreLumped"]
    print(
        f"LuGreLumped2D against LuGreLumped (target: at most 2): {floor_2d / floor_1d:.2f} times the floor's "
        f"instructions, {host_2d / host_1d:.2f} times the C host's"
    )

    print(f"\nOneWheelBraking, {STOP:g} s: wall time [s] per simulated second")
    print(f"{'friction':<18} {'master':<20} {'native':>8} {'pythonfmu':>10} {'monolithic':>11}")
    for friction in FRICTION:
        start = time.perf_counter()
        one_wheel_braking(friction, STOP, np.round(np.arange(0.0, STOP + 5e-4, 1e-3), 12))
        monolithic = (time.perf_counter() - start) / STOP
        for master, h in (("implicit", 1e-2), ("gauss-seidel", 5e-4)):
            native = cosim_wall(args.fmus / "ssp" / f"OneWheelBraking-{friction}-native.ssp", master, h)
            python = cosim_wall(args.fmus / "ssp" / f"OneWheelBraking-{friction}.ssp", master, h)
            print(
                f"{friction:<18} {master + f' {h * 1e3:g} ms':<20} {native:8.3f} {python:10.3f} {monolithic:11.3f}",
                flush=True,
            )


if __name__ == "__main__":
    main()
    exit_process(0)  # without pythonfmu's library destructors (see tirefriction.cosim.system)
