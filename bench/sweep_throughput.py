"""Sweep throughput on Dask (issue 13 targets): 2 workers against 1, and Dask against a plain loop.

A 200-run sweep of OneWheelBraking-LuGreLumped-native (implicit master at 10 ms, 1 s each; theta x
T_max x sigma0 grid) three ways in one run: a plain loop over the runs in this process (the same
run function, the FMUs loaded once and reset between runs), a LocalCluster of 1 worker process and
one of 2.  Prints the wall times, the speed-up of 2 workers over 1 and the Dask overhead per run
((1-worker wall - loop wall) / runs, against the loop's time per run).  Medians of --repeat runs.
Usage: python bench/sweep_throughput.py [--fmus dist] [--runs 200] [--repeat 1]
"""
import argparse
import statistics
import tempfile
import time
from pathlib import Path

from tirefriction.build import build_native_fmus, build_systems
from tirefriction.cosim.system import exit_process
from tirefriction.tools.sweep import read_spec, run_one, run_parameters, run_sweep

ROOT = Path(__file__).resolve().parents[1]
SPEC = """system = "{system}"
master = "implicit"
step = 0.01
stop = 1.0
[grid]
"tire.theta" = {{start = 0.8, stop = 2.0, num = 5}}
"brake.T_max" = {{start = 600.0, stop = 1400.0, num = 5}}
"tire.sigma0" = {{start = 20.0, stop = 400.0, num = {n}, log = true}}
"""


def plain_loop(spec: Path) -> float:
    sweep = read_spec(spec)
    start = time.perf_counter()
    for k, values in enumerate(sweep.runs):
        row = run_one(sweep.system, sweep.master, sweep.step, sweep.stop, sweep.rtol, k,
                      run_parameters(sweep, values, spec.parent))
        assert row["status"] == "ok", row["message"]
    return time.perf_counter() - start


def on_dask(spec: Path, workers: int, folder: Path) -> float:
    out = folder / f"sweep-{workers}-{time.perf_counter_ns()}.parquet"
    start = time.perf_counter()
    summary = run_sweep(spec, out, workers=workers, progress=False)
    wall = time.perf_counter() - start
    assert summary["failed"] == 0
    return wall


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--fmus", type=Path, default=ROOT / "dist")
    parser.add_argument("--runs", type=int, default=200, help="a multiple of 25")
    parser.add_argument("--repeat", type=int, default=1)
    args = parser.parse_args()
    system = args.fmus / "ssp" / "OneWheelBraking-LuGreLumped-native.ssp"
    if not system.exists():
        build_systems(args.fmus, build_native_fmus(args.fmus), "native")
    with tempfile.TemporaryDirectory() as folder:
        spec = Path(folder) / "spec.toml"
        spec.write_text(SPEC.format(system=system.resolve().as_posix(), n=args.runs // 25))
        runs = len(read_spec(spec).runs)
        walls = {"loop": [], 1: [], 2: []}
        for _ in range(args.repeat):  # side by side in each repetition
            walls["loop"].append(plain_loop(spec))
            walls[1].append(on_dask(spec, 1, Path(folder)))
            walls[2].append(on_dask(spec, 2, Path(folder)))
    loop, one, two = (statistics.median(walls[k]) for k in ("loop", 1, 2))
    print(f"{runs} runs of {system.name}, implicit master at 10 ms, 1 s each (medians of {args.repeat})")
    print(f"{'how':<24} {'wall [s]':>9} {'per run [ms]':>13}")
    for label, wall in (("plain loop, 1 process", loop), ("Dask, 1 worker", one), ("Dask, 2 workers", two)):
        print(f"{label:<24} {wall:>9.2f} {1000 * wall / runs:>13.1f}")
    print(f"2 workers / 1 worker speed-up: {one / two:.2f} (target >= 1.7)")
    print(f"Dask overhead per run: {1000 * (one - loop) / runs:.1f} ms = {100 * (one - loop) / loop:.1f} % of a "
          f"plain run (target <= 10 %)")


if __name__ == "__main__":
    main()
    exit_process(0)
