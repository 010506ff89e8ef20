"""The FMUs and SSP systems in third-party FMI tools, unchanged: libcosim (libcosimpy), ecos (ecospy)
and fmu-manipulation-toolbox (fmutool -check, fmucontainer).

libcosim, ecos and fmucontainer's container all step the FMUs in parallel with the outputs of
the previous communication point (Jacobi), as the project's jacobi master does, so at the same
step they must give the same trajectories.  What may differ is the time the hosts pass: libcosim
counts integer nanoseconds, ecos adds the step to a running time (1.99999999999980 at 2 s), the
project uses t0 + k*h.  Those differences (<= 2e-13 s) move the brake ramp by <= 5e-10 N*m, so a
tolerance of 1e-9 of each signal's largest magnitude is wide enough and still catches any real
difference in initialization or coupling.
"""

import functools
import os
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu
from fmu_runner import cosimulate

from tirefriction.build import BOUND_ROAD
from tirefriction.cosim.ssv import ssv_bytes
from tirefriction.cosim.systems import BRAKE_SET, one_wheel_braking
from tirefriction.fmi.interface import FRICTION_MODELS, MODELS, VEHICLE
from tirefriction.models.vehicle import CORNERS

HOSTS_SCRIPT = Path(__file__).parents[1] / "hosts" / "third_party.py"
FRICTIONS = list(FRICTION_MODELS)
BOUND = "-".join(BOUND_ROAD)  # the system with a road preset bound to the tire (ParameterBindings, .ssv)
STEP, STOP = 1e-4, 2.0
SIGNALS = ["brake.T_brake", "wheel.v", "wheel.omega", "tire.F", "tire.F_mean", "tire.z"]
RTOL = 1e-9


@functools.cache
def host_missing(module: str) -> str:
    """'' if module imports in a fresh interpreter, else why not (the last line of the error)."""
    done = subprocess.run([sys.executable, "-c", f"import {module}"], capture_output=True, text=True)
    return "" if done.returncode == 0 else (done.stderr.strip().splitlines() or ["failed"])[-1]


def require(module: str, package: str):
    problem = host_missing(module)
    if problem:
        pytest.skip(f"{package} not usable here ({problem}); install the test extra (and Debian's libtbb12 for ecospy)")


def toolbox_command(name: str) -> str:
    """The path of a fmu-manipulation-toolbox command (fmutool, fmucontainer), or a skip."""
    require("fmu_manipulation_toolbox", "fmu-manipulation-toolbox")
    path = shutil.which(name, path=f"{Path(sys.executable).parent}{os.pathsep}{os.environ.get('PATH', '')}")
    if path is None:
        pytest.skip(f"fmu-manipulation-toolbox's {name} command is not on the PATH")
    return path


@pytest.fixture(scope="module")
def native_ssp(dist):
    if not (dist / "native").is_dir():
        pytest.skip("no native FMUs: build_fmu.py could not build them here")
    systems = {friction: dist / "ssp" / f"OneWheelBraking-{friction}-native.ssp" for friction in FRICTIONS}
    return dict(systems, **{BOUND: dist / "ssp" / "roads" / f"OneWheelBraking-{BOUND}-native.ssp"})


@pytest.fixture(scope="module")
def jacobi(native_ssp):
    """The project's jacobi master on each native system, computed once."""
    results = {}

    def result(friction):
        if friction not in results:
            results[friction] = cosimulate(native_ssp[friction], "jacobi", STEP, STOP, progress=False)
        return results[friction]

    return result


def assert_same_trajectories(got: np.ndarray, ours: np.ndarray, names: list):
    """got[:, 0] the host's time after each step, got[:, 1:] the names; ours: the master's result
    (row 0 is the start)."""
    assert got.shape == (ours.size - 1, len(names) + 1)
    assert np.max(np.abs(got[:, 0] - ours["time"][1:])) <= 1e-12 * STOP
    for column, name in enumerate(names, start=1):
        expected = ours[name][1:]
        error = np.max(np.abs(got[:, column] - expected))
        assert error <= RTOL * np.max(np.abs(expected)), f"{name}: max difference {error:.3g}"


@pytest.mark.parametrize(
    "host, module, package", [("libcosim", "libcosimpy", "libcosimpy"), ("ecos", "ecospy", "ecospy")]
)
@pytest.mark.parametrize("friction", FRICTIONS + [BOUND])
def test_ssp_runs_unchanged_in_the_host_and_matches_the_jacobi_master(
    native_ssp, jacobi, tmp_path, host, module, package, friction
):
    require(module, package)
    out = tmp_path / f"{host}.npy"
    # ecos applies a bound parameter set when it is selected by name (libcosim applies it by itself)
    selected = ["--parameter-set", f"{BOUND_ROAD[1]}-{BOUND_ROAD[0]}"] if friction == BOUND and host == "ecos" else []
    done = subprocess.run(
        [
            sys.executable,
            str(HOSTS_SCRIPT),
            host,
            str(native_ssp[friction]),
            repr(STEP),
            repr(STOP),
            str(out),
            *selected,
            *SIGNALS,
        ],
        capture_output=True,
        text=True,
    )
    assert done.returncode == 0, done.stderr[-2000:]
    got = np.load(out)
    assert_same_trajectories(got, jacobi(friction), SIGNALS)
    assert got[-1, SIGNALS.index("wheel.omega") + 1] < 0.5 * got[0, SIGNALS.index("wheel.omega") + 1]


@pytest.mark.parametrize("name", MODELS)
def test_fmu_manipulation_toolbox_checker_passes(fmu_paths, name):
    done = subprocess.run(
        [toolbox_command("fmutool"), "-input", str(fmu_paths[name]), "-check"], capture_output=True, text=True
    )
    log = done.stdout + done.stderr
    assert done.returncode == 0, log
    assert "This FMU seems to be compliant with FMI-2.0." in log
    assert "No semantic error against the FMI-2 standard." in log
    assert "WARNING" not in log and "ERROR" not in log, log


@pytest.mark.parametrize("variant", ["python", "native"])
@pytest.mark.parametrize("friction", FRICTIONS)
def test_fmucontainer_builds_from_the_ssp_and_its_container_matches_the_jacobi_master(
    dist, request, tmp_path, friction, variant
):
    """Built from every SSP file (renamed OneWheelBraking.ssp: the container's model identifier is
    the file name, and FMI wants a C identifier), run by fmpy, against the Jacobi master on the
    same SSP."""
    fmucontainer = toolbox_command("fmucontainer")
    source = (
        request.getfixturevalue("native_ssp")[friction]
        if variant == "native"
        else dist / "ssp" / f"OneWheelBraking-{friction}.ssp"
    )
    ssp = tmp_path / "OneWheelBraking.ssp"
    ssp.write_bytes(source.read_bytes())
    done = subprocess.run(
        [fmucontainer, "-container", f"{ssp.name}:{STEP!r}"], cwd=tmp_path, capture_output=True, text=True
    )
    log = done.stdout + done.stderr
    container = tmp_path / "OneWheelBraking.fmu"
    assert done.returncode == 0 and container.is_file(), log
    # fmucontainer 2.0 warns about every loop of links between FMUs whatever their ModelStructure
    # says (the wheel's initial outputs depend on no input); the only error is the wheel's
    # unconnected T_drive (it keeps its start value 0)
    assert [line for line in log.splitlines() if line.startswith("ERROR")] == [
        "ERROR    | Input 'Port OneWheel.fmu/T_drive' is not connected"
    ]
    assert validate_fmu(str(container)) == []
    # the container exposes the links as locals named after the embedded FMUs; its default stop
    # time comes from the first FMU (BrakeTorque: 1 s), not from the SSP (2 s)
    first = read_model_description(str(dist / variant / "BrakeTorque.fmu")).defaultExperiment.stopTime
    stop_time = read_model_description(str(container)).defaultExperiment.stopTime
    assert float(stop_time) == float(first) != one_wheel_braking(friction).stop_time
    tire = friction.lower()
    names = {
        "brake.T_brake": "braketorque.T_brake",
        "wheel.v": "onewheel.v",
        "wheel.omega": "onewheel.omega",
        "tire.F_mean": f"{tire}.F_mean",
    }
    if variant == "native":
        stop, ours = STOP, request.getfixturevalue("jacobi")(friction)
    else:  # pythonfmu steps cost ~50 us: a shorter run
        stop = 0.5
        ours = cosimulate(source, "jacobi", STEP, stop, progress=False)
    result = simulate_fmu(str(container), stop_time=stop, output_interval=STEP, output=list(names.values()))
    got = np.column_stack([result["time"][1:]] + [result[n][1:] for n in names.values()])
    assert_same_trajectories(got, ours, list(names))


VEHICLE_SIGNALS = [
    "vehicle.v",
    "vehicle.x",
    "vehicle.Fn_FL",
    "corner_FL.omega",
    "corner_RL.omega",
    "abs.T_FL",
    "abs.T_RL",
]


@pytest.mark.parametrize(
    "host, module, package", [("libcosim", "libcosimpy", "libcosimpy"), ("ecos", "ecospy", "ecospy")]
)
def test_the_car_on_corner_modules_runs_in_the_host_at_10_ms_as_in_the_jacobi_master(
    dist, tmp_path, host, module, package
):
    """What third-party tools run: a fixed-step explicit master at 10 ms, here on the car with ABS
    and corner modules; ecos applies the brakes' sets when their shared name is selected."""
    require(module, package)
    if not (dist / "native").is_dir():
        pytest.skip("no native FMUs: build_fmu.py could not build them here")
    ssp, step, stop = dist / "ssp" / "VehicleBraking-LuGreLumpedCorner-ABS-native.ssp", 0.01, 2.0
    out = tmp_path / f"{host}.npy"
    selected = ["--parameter-set", BRAKE_SET] if host == "ecos" else []
    done = subprocess.run(
        [
            sys.executable,
            str(HOSTS_SCRIPT),
            host,
            str(ssp),
            repr(step),
            repr(stop),
            str(out),
            *selected,
            *VEHICLE_SIGNALS,
        ],
        capture_output=True,
        text=True,
    )
    assert done.returncode == 0, done.stderr[-2000:]
    got, ours = np.load(out), cosimulate(ssp, "jacobi", step, stop, progress=False)
    assert got.shape == (ours.size - 1, len(VEHICLE_SIGNALS) + 1)
    for column, name in enumerate(VEHICLE_SIGNALS, start=1):
        expected = ours[name][1:]
        assert np.max(np.abs(got[:, column] - expected)) <= RTOL * np.max(np.abs(expected)), name
    assert got[-1, 1] < 0.6 * got[0, 1]  # braking hard


def with_start_speed(ssp: Path, out: Path, v0: float) -> Path:
    """A copy of a car's SSP whose start .ssv (the one file of the system's initial speed, bound to
    the system, the body and every wheel) says v0."""
    variables = {"v0": next(v for v in VEHICLE.parameters if v.name == "v0")}
    with zipfile.ZipFile(ssp) as source, zipfile.ZipFile(out, "w", zipfile.ZIP_DEFLATED) as copy:
        starts = [name for name in source.namelist() if name.endswith("-start.ssv")]
        assert len(starts) == 1
        for item in source.infolist():
            data = source.read(item.filename)
            copy.writestr(item, ssv_bytes(BRAKE_SET, {"v0": v0}, variables) if item.filename == starts[0] else data)
    return out


@pytest.mark.parametrize(
    "host, module, package", [("libcosim", "libcosimpy", "libcosimpy"), ("ecos", "ecospy", "ecospy")]
)
def test_the_car_starts_consistently_at_the_speed_of_its_start_file_in_the_host(dist, tmp_path, host, module, package):
    """The system's v0 changed where a third-party user changes it, in its one .ssv: the host
    starts the body and every corner at it, rolling freely, as the Jacobi master does with
    --set system.v0 on the unchanged file (ecos: with the car's set name selected)."""
    require(module, package)
    if not (dist / "native").is_dir():
        pytest.skip("no native FMUs: build_fmu.py could not build them here")
    ssp, step, stop, v0 = dist / "ssp" / "VehicleBraking-LuGreLumpedCorner-ABS-native.ssp", 0.01, 0.5, 20.0
    changed, out = with_start_speed(ssp, tmp_path / ssp.name, v0), tmp_path / f"{host}.npy"
    names = VEHICLE_SIGNALS + [f"corner_{c}.F" for c in CORNERS]
    selected = ["--parameter-set", BRAKE_SET] if host == "ecos" else []
    done = subprocess.run(
        [sys.executable, str(HOSTS_SCRIPT), host, str(changed), repr(step), repr(stop), str(out), *selected, *names],
        capture_output=True,
        text=True,
        check=False,
    )
    assert done.returncode == 0, done.stderr[-2000:]
    got, ours = np.load(out), cosimulate(ssp, "jacobi", step, stop, {"system.v0": v0}, progress=False)
    assert ours["vehicle.v"][0] == v0 and ours["corner_FL.omega"][0] == pytest.approx(v0 / 0.3, rel=1e-15)
    assert got.shape == (ours.size - 1, len(names) + 1)
    for column, name in enumerate(names, start=1):
        expected = ours[name][1:]
        assert np.max(np.abs(got[:, column] - expected)) <= RTOL * np.max(np.abs(expected)), name
    # after the first step, with the brake torque still 0: rolling freely, the tire's zero-slip force
    assert all(abs(got[0, names.index(f"corner_{c}.F") + 1]) <= 5e-15 * v0 * 4000.0 for c in CORNERS)


def test_ecos_applies_no_bound_set_unless_its_name_is_selected(dist, tmp_path):
    """What the ecos row of docs/other-tools.md says first: without init(parameter_set=...) ecos keeps the FMUs'
    own start values, so the car's brakes ramp to BrakeTorque's default 1200 N m over 0.5 s instead
    of the bound 2800 N m over 0.2 s (if this fails, ecos applies bound sets now: update that page)."""
    require("ecospy", "ecospy")
    if not (dist / "native").is_dir():
        pytest.skip("no native FMUs: build_fmu.py could not build them here")
    ssp, out = dist / "ssp" / "VehicleBraking-LuGreLumpedCorner-native.ssp", tmp_path / "ecos.npy"
    changed = with_start_speed(ssp, tmp_path / ssp.name, 20.0)
    done = subprocess.run(
        [
            sys.executable,
            str(HOSTS_SCRIPT),
            "ecos",
            str(changed),
            "0.01",
            "0.05",
            str(out),
            "brake_front.T_brake",
            "vehicle.v",
        ],
        capture_output=True,
        text=True,
        check=False,
    )
    assert done.returncode == 0, done.stderr[-2000:]
    got = np.load(out)
    brake = MODELS["BrakeTorque"].default_parameters()
    assert got[:, 1] == pytest.approx(brake["T_max"] * got[:, 0] / brake["t_ramp"], rel=1e-9)
    assert got[0, 2] > 27.0  # the Vehicle's own v0 (100 km/h), not the 20 m/s of the start file
