"""Sweep throughput on Dask: 2 workers against 1, and Dask against a plain loop.

A 200-run sweep of OneWheelBraking-LuGreLumped-native (implicit master at 10 ms, 1 s each; a
theta x T_max x sigma0 grid).
1. Throughput: `run_sweep` on a LocalCluster of 1 worker process and on one of 2, alternately,
   --repeat times (medians): the wall time of the whole sweep, cluster start included.
2. Dask overhead per run: on one LocalCluster of 1 worker (started and warmed once, its start
   time printed), the 200 runs in chunks of 10, each chunk as a plain loop in this process (the
   same run function, FMUs loaded once and reset) and then as Dask tasks of the sweep's run
   function, gathered.  Interleaving the two this finely is what makes the comparison fair on a
   shared machine, whose speed drifts by tens of % over a minute.
Usage: python bench/sweep_throughput.py [--fmus dist] [--runs 200] [--repeat 3]
"""

import argparse
import statistics
import tempfile
import time
from pathlib import Path

import dask
from dask.distributed import Client, LocalCluster

from tirefriction.build import build_native_fmus, build_systems
from tirefriction.cosim.process import exit_process
from tirefriction.tools.sweep import LOCAL_WORKER_CONFIG, run_one, run_sweep
from tirefriction.tools.sweep_spec import read_spec, run_parameters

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
CHUNK = 10


def sweep_wall(spec: Path, workers: int, folder: Path) -> float:
    out = folder / f"sweep-{workers}-{time.perf_counter_ns()}.parquet"
    start = time.perf_counter()
    summary = run_sweep(spec, out, workers=workers, progress=False)
    wall = time.perf_counter() - start
    assert summary["failed"] == 0
    return wall


def interleaved(spec: Path) -> tuple:
    """(cluster start [s], loop [s], Dask [s]) over every run, in alternating chunks."""
    sweep = read_spec(spec)
    tasks = [
        (sweep.system, sweep.master, sweep.step, sweep.stop, sweep.rtol, k, run_parameters(sweep, values, spec.parent))
        for k, values in enumerate(sweep.runs)
    ]
    start = time.perf_counter()
    with dask.config.set(LOCAL_WORKER_CONFIG):
        cluster = LocalCluster(n_workers=1, threads_per_worker=1, processes=True, dashboard_address=":0")
    client = Client(cluster)
    try:
        client.submit(run_one, *tasks[0], pure=False).result()  # the worker loads the system
        started = time.perf_counter() - start
        run_one(*tasks[0])
        loop = on_dask = 0.0
        for first in range(0, len(tasks), CHUNK):
            chunk = tasks[first : first + CHUNK]
            begin = time.perf_counter()
            rows = [run_one(*task) for task in chunk]
            loop += time.perf_counter() - begin
            begin = time.perf_counter()
            rows += client.gather([client.submit(run_one, *task, pure=False) for task in chunk])
            on_dask += time.perf_counter() - begin
            assert all(row["status"] == "ok" for row in rows)
    finally:
        client.close()
        cluster.close()
    return started, loop, on_dask


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--fmus", type=Path, default=ROOT / "dist")
    parser.add_argument("--runs", type=int, default=200, help="a multiple of 25")
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    system = args.fmus / "ssp" / "OneWheelBraking-LuGreLumped-native.ssp"
    if not system.exists():
        build_systems(args.fmus, build_native_fmus(args.fmus), "native")
    with tempfile.TemporaryDirectory() as folder:
        spec = Path(folder) / "spec.toml"
        spec.write_text(SPEC.format(system=system.resolve().as_posix(), n=args.runs // 25))
        runs = len(read_spec(spec).runs)
        walls = {1: [], 2: []}
        for _ in range(args.repeat):
            for workers in walls:
                walls[workers].append(sweep_wall(spec, workers, Path(folder)))
        started, loop, on_dask = interleaved(spec)
    one, two = statistics.median(walls[1]), statistics.median(walls[2])
    print(f"{runs} runs of {system.name}, implicit master at 10 ms, 1 s each")
    print(f"\n1. whole sweeps (tirefriction.tools.sweep.run_sweep), medians of {args.repeat}, cluster start included")
    print(f"{'workers':<8} {'wall [s]':>9} {'per run [ms]':>13}")
    for workers, wall in ((1, one), (2, two)):
        print(f"{workers:<8} {wall:>9.2f} {1000 * wall / runs:>13.1f}")
    print(f"2 workers / 1 worker speed-up: {one / two:.2f} (target >= 1.7)")
    print(f"\n2. the same runs in chunks of {CHUNK}, a plain loop and 1 Dask worker alternately")
    print(
        f"plain loop {loop:.2f} s, Dask {on_dask:.2f} s: overhead per run {1000 * (on_dask - loop) / runs:.1f} ms "
        f"= {100 * (on_dask - loop) / loop:.1f} % of a plain run (target <= 10 %)"
    )
    print(
        f"once per sweep: the LocalCluster's start and the worker's first load of the system, {started:.2f} s "
        f"({100 * started / loop:.1f} % of the {runs} plain runs)"
    )


if __name__ == "__main__":
    main()
    exit_process(0)
