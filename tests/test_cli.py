"""The tirefriction command line: a co-simulation to CSV, a container FMU, one-line errors, Ctrl-C."""

import os
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.validation import validate_fmu
from interrupting import interrupted

from tirefriction.build import PYTHON_FMU_SCRIPTS
from tirefriction.cosim.masters import simulate
from tirefriction.cosim.system import System
from tirefriction.cosim.systems import one_wheel_braking
from tirefriction.fmi.interface import MODELS
from tirefriction.models.vehicle import CORNERS


def tirefriction(*args, **options):
    return subprocess.run(
        [sys.executable, "-m", "tirefriction.cli", *map(str, args)],
        capture_output=True,
        text=True,
        cwd=Path(__file__).parent,
        **options,
    )


def test_cosim_writes_every_output(ssp_paths, tmp_path):
    out = tmp_path / "r.csv"
    done = tirefriction(
        "cosim",
        ssp_paths["LuGreLumped"],
        "--master",
        "implicit",
        "--step",
        "0.01",
        "--stop",
        "0.2",
        "--set",
        "tire.sigma0=181.54",
        "--set",
        "brake.T_max=900",
        "--out",
        out,
        "--quiet",
    )
    assert done.returncode == 0, done.stderr
    table = np.genfromtxt(out, delimiter=",", names=True)
    header = out.read_text().splitlines()[0].split(",")
    assert header[0] == "time" and {
        "wheel.v",
        "wheel.omega",
        "wheel.Fn",
        "tire.F",
        "tire.F_mean",
        "tire.mu",
        "tire.vr",
        "tire.slip",
        "tire.z",
        "brake.T_brake",
    } <= set(header)
    assert table.shape == (21,) and table["brakeT_brake"][-1] == pytest.approx(900 * 0.2 / 0.5)


RUN = ["--step", "0.01", "--stop", "1", "--out", "r.csv"]


@pytest.mark.parametrize(
    "arguments, message",
    [
        (["cosim", "missing.ssp", *RUN], "no such file"),
        (["cosim", "{ssp}", *RUN, "--set", "tire.nope=1"], "unknown variable 'nope'"),
        (["cosim", "{ssp}", *RUN, "--set", "car.mass=1"], "unknown component 'car'"),
        (["cosim", "{ssp}", *RUN, "--set", "tire.sigma0"], "not component.variable=value"),
        (["cosim", "{ssp}", *RUN, "--set", "tire.mu_c=-1"], "mu_c = -1.0 must be >= 0.001"),
        (
            ["cosim", "{ssp}", *RUN, "--set", "wheel.m=-1"],
            "component wheel: initialization failed: m = -1.0 must be >= 0.1",
        ),
        (["cosim", "{ssp}", *RUN, "--set", "tire.v=5"], "tire.v is connected to wheel.v"),
        (["cosim", "{distributed}", *RUN, "--set", "tire.N=50.7"], "tire.N = 50.7 must be a 32-bit integer"),
        (["cosim", "{distributed}", *RUN, "--set", "tire.N=4294967396"], "must be a 32-bit integer"),
        (["cosim", "{distributed}", *RUN, "--set", "tire.N=inf"], "tire.N = inf must be finite"),
        (["cosim", "{ssp}", *RUN, "--set", "tire.sigma0=nan"], "tire.sigma0 = nan must be finite"),
        (["cosim", "{broken}", *RUN], "missing from the SSP"),
        (["cosim", "{ssp}", "--master", "newton", *RUN], "invalid choice"),
        (["cosim", "{ssp}", "--step", "-1", "--stop", "1", "--out", "r.csv"], "must be > 0"),
        (["cosim", "{ssp}", "--step", "0.3", "--stop", "1", "--out", "r.csv"], "multiple of the step"),
        (["cosim", "{ssp}", "--step", "0.01", "--stop", "inf", "--out", "r.csv"], "must be > 0 and finite"),
        (["cosim", "{ssp}", "--step", "1e-13", "--stop", "1000", "--out", "r.csv"], "use a larger step"),
        (
            ["cosim", "{ssp}", "--step", "0.01", "--stop", "1", "--out", "/no/such/dir/r.csv", "--quiet"],
            "No such file or directory",
        ),
        (["container", "{broken_zip}", "--step", "1e-4", "--out", "c.fmu"], "not a valid SSP"),
        (["build", "--out", "{broken_zip}/dist"], "Not a directory"),
    ],
)
def test_errors_are_one_line_with_exit_code_2(ssp_paths, tmp_path, arguments, message):
    broken = tmp_path / "broken.ssp"
    with zipfile.ZipFile(ssp_paths["Dahl"]) as source, zipfile.ZipFile(broken, "w") as target:
        for item in source.infolist():
            if not item.filename.endswith("OneWheel.fmu"):
                target.writestr(item, source.read(item))
    broken_zip = tmp_path / "broken_zip.ssp"
    broken_zip.write_text("not a zip")
    arguments = [
        a.format(ssp=ssp_paths["Dahl"], broken=broken, broken_zip=broken_zip, distributed=ssp_paths["LuGreDistributed"])
        for a in arguments
    ]
    done = tirefriction(*arguments)
    assert done.returncode == 2
    assert message in done.stderr
    assert len(done.stderr.strip().splitlines()) == 1 and "Traceback" not in done.stderr


def test_an_unknown_variable_lists_the_components_settable_names(ssp_paths, tmp_path):
    """The names a --set can give: the wheel's parameters and its inputs that no connection drives
    (T_drive; not T_brake and F), from the model declaration and the system's connections."""
    declaration = one_wheel_braking("Dahl")
    connected = {end for _, end in declaration.connections}
    model = MODELS[declaration.components["wheel"]]
    expected = sorted(
        [v.name for v in model.parameters] + [v.name for v in model.inputs if f"wheel.{v.name}" not in connected]
    )
    assert "T_drive" in expected and "T_brake" not in expected
    done = tirefriction("cosim", ssp_paths["Dahl"], *RUN, "--set", "wheel.nope=1", "--quiet")
    assert done.returncode == 2
    assert done.stderr.strip().splitlines() == [
        (
            f"tirefriction: error: unknown variable 'nope' of component 'wheel' (parameters and unconnected inputs: "
            f"{', '.join(expected)})"
        )
    ]


def test_ctrl_c_in_cosim_is_one_line_and_exit_code_130(ssp_paths, tmp_path):
    """Interrupted after its first steps (its progress bar counts them): no traceback, no CSV."""
    code, stderr = interrupted(
        ["cosim", ssp_paths["LuGreDistributed"], "--step", "1e-4", "--stop", "100", "--out", tmp_path / "r.csv"],
        r"implicit: +\d+%\|.*\| [1-9]\d*/",
        tmp_path,
    )
    assert code == 130, stderr
    assert [line for line in stderr.splitlines() if line.strip() and not line.startswith("implicit:")] == [
        "tirefriction: interrupted"
    ]  # and the progress bar's lines (split at its carriage returns)
    assert not (tmp_path / "r.csv").exists()


def test_version_and_help():
    from tirefriction import __version__

    done = tirefriction("--version")
    assert done.returncode == 0 and done.stdout.strip() == f"tirefriction {__version__}"
    done = tirefriction("--help")
    assert done.returncode == 0 and all(command in done.stdout for command in ("cosim", "container", "build"))


def test_build_with_a_broken_compiler_is_a_one_line_error(tmp_path):
    fake = tmp_path / "bin" / "gcc"
    fake.parent.mkdir()
    fake.write_text("#!/bin/sh\necho 'model.c:1:1: error: no compiler here' >&2\nexit 1\n")
    fake.chmod(0o755)
    done = tirefriction("build", "--out", tmp_path / "dist", env={**os.environ, "PATH": str(fake.parent)})
    assert done.returncode == 2, done.stderr
    lines = done.stderr.strip().splitlines()  # the progress bar's lines (split at \r), the warning, the error
    assert lines[-1] == "tirefriction: error: gcc failed on Dahl.so (1): model.c:1:1: error: no compiler here"
    assert sum("error" in line for line in lines) == 1 and "Traceback" not in done.stderr
    # without mingw-w64 on the PATH the build says that it makes no win64 binaries
    assert "WARNING: native FMUs without win64 binaries: no x86_64-w64-mingw32-gcc on this machine" in lines
    # the progress bar counted the pythonfmu FMUs and was at the first native one when gcc failed
    assert any(f" {len(PYTHON_FMU_SCRIPTS)}/" in line and "native/Dahl.fmu" in line for line in lines)


def test_container_fmu(ssp_paths, tmp_path):
    out = tmp_path / "OneWheelBraking.fmu"
    done = tirefriction("container", ssp_paths["Dahl"], "--step", "1e-4", "--out", out)
    assert done.returncode == 0, done.stderr
    assert validate_fmu(str(out)) == []
    result = simulate_fmu(str(out), stop_time=0.1, output_interval=1e-3)
    # the container's master is Jacobi with the fixed step: it matches ours at the same step
    system = System.from_ssp(ssp_paths["Dahl"])
    ours = simulate(system, "jacobi", 1e-4, 0.1)[::10]
    system.free()
    np.testing.assert_allclose(result["wheel.omega"], ours["wheel.omega"], rtol=1e-12)
    np.testing.assert_allclose(result["wheel.v"], ours["wheel.v"], rtol=1e-12)


def csv_rows(path) -> np.ndarray:
    return np.genfromtxt(path, delimiter=",", names=True, deletechars="")


@pytest.mark.parametrize(
    "stem, change, speed, wheels, tires",
    [
        ("OneWheelBraking-LuGreLumped", "wheel.v0=30", "wheel.v", ["wheel"], {"tire": "wheel.Fn"}),
        (
            "VehicleBraking-LuGreLumpedCorner-ABS",
            "system.v0=20",
            "vehicle.v",
            [f"corner_{c}" for c in CORNERS],
            {f"corner_{c}": f"vehicle.Fn_{c}" for c in CORNERS},
        ),
        (
            "VehicleBraking-LuGreLumped",
            "system.v0=20",
            "vehicle.v",
            [f"wheel_{c}" for c in CORNERS],
            {f"tire_{c}": f"vehicle.Fn_{c}" for c in CORNERS},
        ),
        # the body's own v0 is the system's: the corners follow (it gave F_FL = 157 kN in the first step)
        (
            "VehicleBraking-LuGreLumpedCorner",
            "vehicle.v0=20",
            "vehicle.v",
            [f"corner_{c}" for c in CORNERS],
            {f"corner_{c}": f"vehicle.Fn_{c}" for c in CORNERS},
        ),
    ],
)
def test_a_changed_initial_speed_starts_every_wheel_rolling_freely(dist, tmp_path, stem, change, speed, wheels, tires):
    """One --set moves every start that follows it: omega0 = v0/r (slip0 = 0), so each tire gives
    its zero-slip force, F = Fn*(sigma1 + sigma2)*vr = 0 but for the rounding of vr = r*omega0 - v0
    (a few ulp of v0); the car's first acceleration is its rolling resistance and drag alone."""
    if not (dist / "native").is_dir():
        pytest.skip("no native FMUs")
    v0 = float(change.partition("=")[2])
    out = tmp_path / "out.csv"
    done = tirefriction(
        "cosim",
        dist / "ssp" / f"{stem}-native.ssp",
        "--master",
        "jacobi",
        "--step",
        1e-3,
        "--stop",
        1e-3,
        "--set",
        change,
        "--out",
        out,
        "--quiet",
    )
    assert done.returncode == 0, done.stderr
    rows = csv_rows(out)
    assert rows[speed][0] == v0
    for wheel in wheels:
        assert rows[f"{wheel}.omega"][0] == pytest.approx(v0 / 0.3, rel=1e-15)
    for tire, load in tires.items():  # at the start and after the first step (its brake torque is 0)
        # (sigma1 + sigma2)*|vr| <= 5*1e-15*v0; the 33 % slip step of omega0 = 66.67 rad/s gave 170 kN
        assert np.all(np.abs(rows[f"{tire}.F"]) <= 5e-15 * v0 * rows[load])
    if speed == "vehicle.v":  # a_x = -(f_roll*g + c_air*v0^2/m) with the Vehicle's defaults
        assert rows["vehicle.a_x"][0] == pytest.approx(-(0.01 * 9.81 + 0.4 * v0**2 / 1500.0), rel=1e-12)


@pytest.mark.parametrize(
    "sets, message",
    [
        (
            ["system.v0=20", "corner_FL.v0=25"],
            "the parameters: system.v0 = 20.0 but corner_FL.v0 = 25.0: both are the system's one parameter system.v0",
        ),
        (["system.v1=20"], "unknown system parameter 'system.v1' (system parameters: system.v0)"),
    ],
)
def test_a_system_parameter_given_two_values_or_unknown_is_one_line_with_exit_code_2(dist, tmp_path, sets, message):
    if not (dist / "native").is_dir():
        pytest.skip("no native FMUs")
    done = tirefriction(
        "cosim",
        dist / "ssp" / "VehicleBraking-LuGreLumpedCorner-native.ssp",
        "--step",
        1e-3,
        "--stop",
        1e-3,
        "--out",
        tmp_path / "out.csv",
        "--quiet",
        *[a for value in sets for a in ("--set", value)],
    )
    assert done.returncode == 2 and message in done.stderr
    assert len(done.stderr.strip().splitlines()) == 1 and "Traceback" not in done.stderr


# a Python without the extra "sweep": importing dask, distributed or pyarrow fails as if they
# were not installed; then the command line runs (argv as given)
WITHOUT_SWEEP_EXTRA = """import sys


class NotInstalled:
    def find_spec(self, name, path=None, target=None):
        if name.partition(".")[0] in ("dask", "distributed", "pyarrow"):
            raise ModuleNotFoundError(f"No module named {name!r}", name=name)


sys.meta_path.insert(0, NotInstalled())
import tirefriction.build, tirefriction.cosim.container, tirefriction.tools.fit  # what build, container and fit import
from tirefriction.cli import run
sys.argv[0] = "tirefriction"
run()
"""


def test_without_the_sweep_extra_the_other_commands_run_and_sweep_says_what_to_install(dist, tmp_path):
    """On the native system where it was built, else the pythonfmu one (imports are what is tested)."""
    ssp = min(dist.glob("ssp/OneWheelBraking-Dahl*.ssp"), key=lambda path: "native" not in path.name)
    script = tmp_path / "without_sweep_extra.py"
    script.write_text(WITHOUT_SWEEP_EXTRA)

    def without(*args):
        return subprocess.run(
            [sys.executable, str(script), *map(str, args)], capture_output=True, text=True, cwd=tmp_path, check=False
        )

    done = without("cosim", ssp, "--step", "0.01", "--stop", "0.1", "--out", tmp_path / "r.csv", "--quiet")
    assert done.returncode == 0 and (tmp_path / "r.csv").is_file(), done.stderr
    done = without("container", ssp, "--step", "0.01", "--out", tmp_path / "c.fmu")
    assert done.returncode == 0 and (tmp_path / "c.fmu").is_file(), done.stderr
    done = without(
        "sweep", Path(__file__).parents[1] / "examples" / "sweep_braking.toml", "--out", tmp_path / "s.parquet"
    )
    assert done.returncode == 2
    assert done.stderr == 'tirefriction: error: sweeps need dask and pyarrow: pip install "tirefriction[sweep]"\n'
    # the blocker works: with it, dask cannot be imported
    check = subprocess.run(
        [sys.executable, "-c", WITHOUT_SWEEP_EXTRA.split("import tirefriction")[0] + "import dask"],
        capture_output=True,
        text=True,
        check=False,
    )
    assert check.returncode == 1 and "ModuleNotFoundError: No module named 'dask'" in check.stderr
