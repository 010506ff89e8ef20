"""Scenario sweeps of an SSP system on Dask, one Parquet row per run.

A sweep spec (TOML: its format and its checks in tirefriction.tools.sweep_spec) gives the runs,
every varied name checked against the system's SSP before any run.  Each run is one Dask task; a
worker process keeps each system loaded and resets it between runs (fmi2Reset).  A run that fails becomes a row with its status (refused: an FMU
refused a step; failed: any other error of the co-simulation) and message.
"""

import atexit
import logging
import math
import os
import shutil
import signal
import threading
import time
from pathlib import Path

from .. import __version__
from ..cosim.braking_numbers import key_numbers
from ..cosim.masters import simulate
from ..cosim.system import CosimulationError, StepRefused, System
from .sweep_spec import Sweep, SweepSpecError, read_spec, run_parameters

RUN_NUMBERS = ("stopping_distance", "stopping_time", "first_lock", "max_slip", "peak_mu", "mean_deceleration")
METADATA_SPEC, METADATA_SYSTEM = b"tirefriction.spec", b"tirefriction.system"
METADATA_VERSION = b"tirefriction.version"
# The workers of the LocalCluster a sweep starts: Dask's statistical profiler samples every task's
# stack every 10 ms, which costs a co-simulation (many short Python calls) about 15 % of its time,
# and the event loop's 20 ms ticks a few % more (bench/sweep_throughput.py)
LOCAL_WORKER_CONFIG = {
    "distributed.worker.profile.enabled": False,
    "distributed.admin.tick.interval": "1s",
    "distributed.admin.system-monitor.interval": "5s",
}

_LOADED = threading.local()  # per worker thread: {(path, mtime, size): System}, loaded once, reset between runs


def _loaded() -> dict:
    if not hasattr(_LOADED, "systems"):
        _LOADED.systems = {}
        _ALL_LOADED.append(_LOADED.systems)
    return _LOADED.systems


_ALL_LOADED = []  # every thread's systems, for the clean-up at exit


@atexit.register
def _remove_extracted():
    """The extracted SSPs and FMUs of the loaded systems, without calling the FMUs (a worker exits
    with them loaded; freeing pythonfmu instances at exit is not safe, see docs/fmu-interface.md, the limits of the pythonfmu backend)."""
    for systems in _ALL_LOADED:
        for system in systems.values():
            for component in system.components.values():
                shutil.rmtree(component.unzip_directory, ignore_errors=True)
            shutil.rmtree(system.directory, ignore_errors=True)


def _key(path: Path) -> tuple:
    """The file's identity: a rewritten SSP at the same path is loaded afresh."""
    status = path.stat()
    return str(path), status.st_mtime_ns, status.st_size


def _system(path: Path, parameters: dict) -> System:
    """The system at path, initialized with parameters: loaded once per thread, then reset."""
    systems, key = _loaded(), _key(path)
    system = systems.get(key)
    if system is None:
        for stale in [k for k in systems if k[0] == key[0]]:
            systems.pop(stale).free()
        systems[key] = system = System.from_ssp(path, parameters)
        return system
    system.reset(parameters)
    return system


def _drop(path: Path):
    """Free the thread's systems of path (after a failed run: loaded afresh for the next)."""
    systems = _loaded()
    for key in [k for k in systems if k[0] == str(path)]:
        systems.pop(key).free()


def run_one(
    system: Path,
    master: str,
    step: float,
    stop: float,
    rtol: float,
    run: int,
    parameters: dict,
    trajectory: str | None = None,
) -> dict:
    """One run: its row (status, message, wall time [s] and the key numbers); the trajectory as a
    Parquet file when a path is given.  Failures are rows, not exceptions."""
    start = time.perf_counter()
    row = {"run": run, "status": "ok", "message": "", **dict.fromkeys(RUN_NUMBERS, math.nan)}
    warned = []  # an explicit master's coupling warning: the row's message
    try:
        result = simulate(_system(system, parameters), master, step, stop, rtol=rtol, on_warning=warned.append)
    except Exception as error:  # the sweep goes on; the system is loaded afresh for the next run
        _drop(system)
        return _failed(row, error, start)
    try:
        numbers = key_numbers(result)
        if trajectory is not None:
            import pyarrow as pa
            import pyarrow.parquet as pq

            pq.write_table(pa.table({name: result[name] for name in result.dtype.names}), trajectory)
    except Exception as error:
        return _failed(row, error, start)
    row.update(numbers, message=f"warning: {warned[0]}" if warned else "", wall=time.perf_counter() - start)
    return row


def _failed(row: dict, error: Exception, start: float) -> dict:
    """The row of a run that failed (refused: an FMU refused a step; failed: anything else)."""
    row["status"] = "refused" if isinstance(error, StepRefused) else "failed"
    row["message"] = " ".join(f"{type(error).__name__}: {error}".split())[:500]
    row["wall"] = time.perf_counter() - start
    return row


def _read_done(out: Path, sweep: Sweep) -> list:
    """The rows of an earlier run of the same spec in out (resume), [] if there is none."""
    import pyarrow.parquet as pq

    if not out.exists():
        return []
    try:
        table = pq.read_table(out)
    except Exception as error:
        raise SweepSpecError(f"{out}: not a results file of a sweep ({error})") from None
    metadata = table.schema.metadata or {}
    if metadata.get(METADATA_SPEC, b"").decode() != sweep.text or metadata.get(METADATA_SYSTEM, b"").decode() != str(
        sweep.system
    ):
        raise SweepSpecError(f"{out}: written by another spec or system; give another --out or remove it")
    written = metadata.get(METADATA_VERSION, b"").decode()
    if written != __version__:
        raise SweepSpecError(
            f"{out}: written by tirefriction {written}, this is {__version__}; give another --out or remove it"
        )
    return table.to_pylist()


def write_results(out: Path, rows: list, sweep: Sweep) -> None:
    """out: one row per run, in run order, with the spec and the project version in the metadata
    (written to a temporary file and moved, so that an interruption leaves the last complete file)."""
    import pyarrow as pa
    import pyarrow.parquet as pq

    columns = {"run": pa.int64()}
    columns.update({name: pa.float64() if "." in name else pa.string() for name in sweep.names})
    columns.update({"status": pa.string(), "message": pa.string(), "wall": pa.float64()})
    columns.update({name: pa.float64() for name in RUN_NUMBERS})
    schema = pa.schema(
        list(columns.items()),
        metadata={
            METADATA_SPEC: sweep.text.encode(),
            METADATA_SYSTEM: str(sweep.system).encode(),
            METADATA_VERSION: __version__.encode(),
        },
    )
    ordered = sorted(rows, key=lambda row: row["run"])
    table = pa.Table.from_pylist([{name: row.get(name) for name in columns} for row in ordered], schema=schema)
    temporary = out.with_name(out.name + ".part")
    pq.write_table(table, temporary)
    os.replace(temporary, out)


def run_sweep(
    spec,
    out,
    scheduler: str | None = None,
    workers: int | None = None,
    trajectories=None,
    progress: bool = True,
    flush_seconds: float = 10.0,
    system=None,
) -> dict:
    """Every run of the spec (on system, if given, instead of the spec's system) not yet in out,
    as Dask tasks on the cluster at the scheduler address, or on a LocalCluster of `workers`
    processes (default: one per core this process may use); out is rewritten every flush_seconds
    and at the end.  The paths (system, parameter sets, trajectories) must be the same on the
    workers: a shared file system on a remote cluster.  Returns {"runs", "skipped", "ok",
    "failed", "failure" (the first failed run's message, "" if none), "dashboard"}."""
    from dask.distributed import Client

    spec, out = Path(spec), Path(out)
    if scheduler and workers is not None:
        raise CosimulationError("--workers applies to the LocalCluster started without --scheduler")
    sweep = read_spec(spec, system)
    if not out.parent.is_dir():
        raise CosimulationError(f"--out {out}: no folder {out.parent}")
    rows = _read_done(out, sweep)
    done = {row["run"] for row in rows}
    if trajectories is not None:
        Path(trajectories).mkdir(parents=True, exist_ok=True)
    sets = {}
    tasks = [
        (k, run_parameters(sweep, sweep.runs[k], spec.parent, sets)) for k in range(len(sweep.runs)) if k not in done
    ]
    summary = {"runs": len(sweep.runs), "skipped": len(done), "ok": 0, "failed": 0, "failure": "", "dashboard": None}
    write_results(out, rows, sweep)  # the file is writable before any work is done
    if not tasks:
        return summary
    cluster = None if scheduler else _local_cluster(workers or len(os.sched_getaffinity(0)))
    try:
        with Client(scheduler or cluster) as client:
            try:
                _run_tasks(client, sweep, tasks, trajectories, rows, summary, progress, flush_seconds, out)
            finally:
                write_results(out, rows, sweep)
    finally:
        if cluster is not None:
            cluster.close()
    return summary


def _local_cluster(workers: int):
    """A LocalCluster of worker processes that ignore SIGINT (they inherit its disposition while
    they start): a Ctrl-C in a terminal, sent to every process of the group, is the sweep's to
    handle, which writes the runs done and closes the cluster.  Dask logs errors only (closing it
    under a running task logs a warning about the cancelled task; a failed run is a row anyway)."""
    import dask
    from dask.distributed import LocalCluster

    in_main_thread = threading.current_thread() is threading.main_thread()
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN) if in_main_thread else None
    try:
        with dask.config.set(LOCAL_WORKER_CONFIG):
            return LocalCluster(
                n_workers=workers,
                threads_per_worker=1,
                processes=True,
                dashboard_address=":0",
                silence_logs=logging.ERROR,
            )
    finally:
        if in_main_thread:
            signal.signal(signal.SIGINT, previous)


def _run_tasks(
    client,
    sweep: Sweep,
    tasks: list,
    trajectories,
    rows: list,
    summary: dict,
    progress: bool,
    flush_seconds: float,
    out: Path,
):
    """Submit the tasks and collect their rows as they complete (a task that did not come back,
    e.g. its worker died, is a failed row too)."""
    from dask.distributed import as_completed
    from tqdm import tqdm

    if "dashboard" in client.scheduler_info().get("services", {}):
        summary["dashboard"] = client.dashboard_link
        if progress:
            print(f"Dask dashboard: {client.dashboard_link}", flush=True)
    runs = {}
    for k, parameters in tasks:
        trajectory = None if trajectories is None else str(Path(trajectories).resolve() / f"run-{k:06d}.parquet")
        future = client.submit(
            run_one,
            sweep.system,
            sweep.master,
            sweep.step,
            sweep.stop,
            sweep.rtol,
            k,
            parameters,
            trajectory,
            pure=False,
        )
        runs[future] = k
    flushed = time.monotonic()
    with tqdm(total=len(tasks), disable=not progress, unit="run", desc="sweep") as bar:
        for future in as_completed(list(runs)):
            try:
                row = future.result()
            except Exception as error:
                row = dict(
                    _failed({"run": runs[future], **dict.fromkeys(RUN_NUMBERS, math.nan)}, error, 0.0), wall=math.nan
                )
            row.update(zip(sweep.names, sweep.runs[row["run"]]))
            rows.append(row)
            summary["ok" if row["status"] == "ok" else "failed"] += 1
            if row["status"] != "ok" and not summary["failure"]:
                summary["failure"] = f"run {row['run']}: {row['message']}"
            bar.set_postfix(failed=summary["failed"], refresh=False)
            bar.update()
            if time.monotonic() - flushed > flush_seconds:
                write_results(out, rows, sweep)
                flushed = time.monotonic()
