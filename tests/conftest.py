"""Shared fixtures: the FMUs and SSP systems are built once per test session into a temporary folder."""
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))  # fmu_runner, reference

from tirefriction.build import (BOUND_ROAD, build_bound_systems, build_native_fmus, build_python_fmus,  # noqa: E402
                                build_systems, fit_road_presets)
from tirefriction.cosim.system import exit_process  # noqa: E402

_EXIT_STATUS = []


def pytest_sessionfinish(session, exitstatus):
    _EXIT_STATUS.append(int(exitstatus))


@pytest.hookimpl(trylast=True)
def pytest_unconfigure(config):
    # after every report is written: leave without the pythonfmu library destructors, which can
    # corrupt the heap at exit when several pythonfmu FMUs were loaded (see exit_process)
    if _EXIT_STATUS:
        exit_process(_EXIT_STATUS[-1])


BACKENDS = ["python", "native"]


@pytest.fixture(scope="session")
def dist(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("dist")
    python, native = build_python_fmus(out), build_native_fmus(out)  # no native ones without gcc: their tests skip
    build_systems(out, python)
    build_systems(out, native, "native")
    fits = fit_road_presets(roads=(BOUND_ROAD[1],), models=(BOUND_ROAD[0],))
    build_bound_systems(out, python, fits)
    build_bound_systems(out, native, fits, "native")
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
    return {path.stem.split("-")[1]: path for path in (dist / "ssp").glob("OneWheelBraking-*.ssp")
            if path.stem.endswith("-native") == (backend == "native")}


@pytest.fixture(scope="session")
def vehicle_ssp_paths(dist, backend) -> dict:
    """{"<tire>[-ABS]": VehicleBraking system} of the backend."""
    return {path.stem.removeprefix("VehicleBraking-").removesuffix("-native"): path
            for path in (dist / "ssp").glob("VehicleBraking-*.ssp")
            if path.stem.endswith("-native") == (backend == "native")}
