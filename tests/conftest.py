"""Shared fixtures: the FMUs and SSP systems are built once per test session into a temporary folder
(once for all pytest-xdist workers: the first builds, the others wait for it)."""

import os
import sys
from pathlib import Path

import pytest
from filelock import FileLock

sys.path.insert(0, str(Path(__file__).resolve().parent))  # fmu_runner, reference

from tirefriction.build import (
    BOUND_ROAD,
    build_bound_systems,
    build_native_fmus,
    build_python_fmus,
    build_systems,
    fit_road_presets,
)
from tirefriction.cosim.process import exit_process

_EXIT_STATUS = []
# modules whose tests share an expensive module or session fixture, the costliest first: each runs
# whole on one pytest-xdist worker (--dist loadgroup), so that the fixture is made once, not once
# per worker
SHARED_FIXTURES = [
    "test_install.py",  # the wheel installed in a fresh environment, which then builds everything
    "test_native.py",  # the C hosts and the FMU libraries compiled with the sanitizers
    "test_sweep.py",  # the dask LocalCluster of two worker processes
    "test_fuzz.py",  # the fuzzer of every model compiled with the sanitizers
    "test_reference_cases.py",  # the reference cases written anew
]


def _start_rank(item) -> tuple:
    """Under xdist, the shared-fixture modules first, then the slow tests, then the rest: the long
    ones start early, and the short ones fill the workers at the end."""
    name = item.path.name
    return (
        SHARED_FIXTURES.index(name) if name in SHARED_FIXTURES else len(SHARED_FIXTURES),
        item.get_closest_marker("slow") is None,
    )


def pytest_collection_modifyitems(items):
    for item in items:
        if item.path.name in SHARED_FIXTURES:
            item.add_marker(pytest.mark.xdist_group(item.path.stem))
    if "PYTEST_XDIST_WORKER" in os.environ:  # serially, the modules stay whole (module fixtures made once)
        items.sort(key=_start_rank)  # handed out in this order (--no-loadscope-reorder)


def pytest_sessionfinish(session, exitstatus):
    _EXIT_STATUS.append(int(exitstatus))


@pytest.hookimpl(trylast=True)
def pytest_unconfigure(config):
    # after every report is written: leave without the pythonfmu library destructors, which can
    # corrupt the heap at exit when several pythonfmu FMUs were loaded (see exit_process)
    if _EXIT_STATUS:
        exit_process(_EXIT_STATUS[-1])


BACKENDS = ["python", "native"]


def _build(out: Path) -> Path:
    """Every FMU of both backends, the systems and the systems with the bound road preset, in out."""
    python, native = build_python_fmus(out), build_native_fmus(out)  # no native ones without gcc: their tests skip
    build_systems(out, python)
    build_systems(out, native, "native")
    fits = fit_road_presets(roads=(BOUND_ROAD[1],), models=(BOUND_ROAD[0],))
    build_bound_systems(out, python, fits)
    build_bound_systems(out, native, fits, "native")
    return out


@pytest.fixture(scope="session")
def dist(tmp_path_factory) -> Path:
    if "PYTEST_XDIST_WORKER" not in os.environ:
        return _build(tmp_path_factory.mktemp("dist"))
    out = tmp_path_factory.getbasetemp().parent / "dist"  # the run's folder, shared by its workers
    built = out / "built"
    with FileLock(f"{out}.lock"):  # one worker builds while the others wait
        if not built.is_file():
            _build(out)
            built.touch()
    return out


@pytest.fixture(scope="session", params=BACKENDS)
def backend(request, dist) -> str:
    """Every test that uses the FMUs runs with the pythonfmu ones and with the native ones."""
    if not (dist / request.param).is_dir():
        pytest.skip(f"no {request.param} FMUs: build_fmu.py could not build them here (see its warning)")
    return request.param


@pytest.fixture(scope="session")
def fmu_paths(dist, backend) -> dict:
    return {path.stem: path for path in (dist / backend).glob("*.fmu")}


@pytest.fixture(scope="session")
def ssp_paths(dist, backend) -> dict:
    """{friction model: OneWheelBraking system} of the backend."""
    return {
        path.stem.split("-")[1]: path
        for path in (dist / "ssp").glob("OneWheelBraking-*.ssp")
        if path.stem.endswith("-native") == (backend == "native")
    }


@pytest.fixture(scope="session")
def vehicle_ssp_paths(dist, backend) -> dict:
    """{"<tire>[-ABS]": VehicleBraking system} of the backend."""
    return {
        path.stem.removeprefix("VehicleBraking-").removesuffix("-native"): path
        for path in (dist / "ssp").glob("VehicleBraking-*.ssp")
        if path.stem.endswith("-native") == (backend == "native")
    }
