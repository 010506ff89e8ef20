"""The package as users install it: the built wheel alone in a fresh virtual environment, used
outside the repository (needs the package registry for the dependencies, as pip always does)."""
import os
import subprocess
import sys
import venv
from pathlib import Path

import numpy as np
import pytest

from tirefriction import __version__
from tirefriction.cosim import simulate
from tirefriction.system import System

ROOT = Path(__file__).resolve().parents[1]


def run(command, cwd, **options):
    done = subprocess.run([str(c) for c in command], cwd=cwd, capture_output=True, text=True, **options)
    assert done.returncode == 0, f"{command}: {done.stdout[-2000:]}{done.stderr[-3000:]}"
    return done.stdout


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    """(the tirefriction command of a fresh environment with only the wheel installed, a work folder)."""
    work = tmp_path_factory.mktemp("install")
    run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--quiet", "--wheel-dir", work / "wheel", ROOT], work)
    (wheel,) = (work / "wheel").glob("tirefriction-*.whl")
    venv.create(work / "env", with_pip=True)
    bin_dir = work / "env" / ("Scripts" if os.name == "nt" else "bin")
    run([bin_dir / "python", "-m", "pip", "install", "--quiet", wheel], work)
    return bin_dir / "tirefriction", work


@pytest.mark.slow
def test_the_installed_command_builds_and_cosimulates(installed, dist):
    tirefriction, work = installed
    assert "build" in run([tirefriction, "--help"], work) and "cosim" in run([tirefriction, "cosim", "--help"], work)
    assert run([tirefriction, "--version"], work).strip() == f"tirefriction {__version__}"
    built = run([tirefriction, "build", "--out", "fmus"], work).split()
    expected = sorted(p.relative_to(dist).as_posix() for p in dist.rglob("*") if p.suffix in (".fmu", ".ssp"))
    assert sorted(Path(p).relative_to("fmus").as_posix() for p in built) == expected
    for ssp in ("OneWheelBraking-LuGreDistributed-native.ssp", "OneWheelBraking-LuGreLumped.ssp"):
        run([tirefriction, "cosim", work / "fmus" / "ssp" / ssp, "--master", "implicit", "--step", "0.01",
             "--stop", "0.5", "--quiet", "--out", "result.csv"], work)
        header = (work / "result.csv").read_text().splitlines()[0].split(",")
        got = dict(zip(header, np.loadtxt(work / "result.csv", delimiter=",", skiprows=1).T))
        # the same FMUs built from the checkout, run here: the same numbers
        system = System.from_ssp(dist / "ssp" / ssp)
        try:
            expected = simulate(system, "implicit", 0.01, 0.5, progress=False)
        finally:
            system.free()
        for name in ("time", "wheel.v", "wheel.omega", "tire.F_mean"):
            np.testing.assert_array_equal(got[name], expected[name])
