"""The package as users install it: the built wheel alone in a fresh virtual environment, used
outside the repository (needs the package registry for the dependencies, as pip always does)."""

import os
import shutil
import subprocess
import sys
import venv
import zipfile
from importlib.metadata import requires, version
from pathlib import Path

import numpy as np
import pytest
from fmu_runner import cosimulate
from packaging.requirements import Requirement

from tirefriction import __version__
from tirefriction.build import NAMED_SET_MODELS, NAMED_SETS, PRESET_MODELS
from tirefriction.tools.roads import ROADS

ROOT = Path(__file__).resolve().parents[2]
# what a checkout may hold beside the sources: nothing of it may reach the wheel (.hypothesis, the
# examples database, is written to while another pytest-xdist worker runs the property tests)
_BUILD_PRODUCTS = shutil.ignore_patterns(
    ".git", ".ci", "build", "dist", "*.egg-info", "__pycache__", ".pytest_cache", ".hypothesis", ".venv"
)


def not_sources(directory, names) -> set:
    """What the clean copy leaves out: the build products, and the CSV and FMU files that runs leave
    at the top of the checkout (the package's own CSV files, its reference cases, are sources)."""
    ignored = set(_BUILD_PRODUCTS(directory, names))
    if Path(directory) == ROOT:
        ignored |= {name for name in names if name.endswith((".csv", ".fmu"))}
    return ignored


def run(command, cwd, **options):
    done = subprocess.run([str(c) for c in command], cwd=cwd, capture_output=True, text=True, **options)
    assert done.returncode == 0, f"{command}: {done.stdout[-2000:]}{done.stderr[-3000:]}"
    return done.stdout


def base_dependency_pins() -> str:
    """The versions of this environment for the package's base dependencies, so that the fresh
    environment computes with the same numpy and scipy."""
    needed = [Requirement(r) for r in requires("tirefriction")]
    names = [r.name for r in needed if r.marker is None or r.marker.evaluate()]  # extras and other Pythons out
    return "\n".join(f"{name}=={version(name)}" for name in names) + "\n"


def in_extra(requirement: Requirement, extra: str) -> bool:
    """Whether a requirement comes with the extra only (not with the base package)."""
    marker = requirement.marker
    return marker is not None and marker.evaluate({"extra": extra}) and not marker.evaluate({"extra": ""})


def test_sweeps_are_an_extra_that_the_test_extra_includes():
    """The FMU-only user installs neither dask nor pyarrow; the tests run the sweeps."""
    needed = [Requirement(r) for r in requires("tirefriction")]
    base = {r.name for r in needed if not any(in_extra(r, e) for e in ("sweep", "test", "examples", "hosts", "docs"))}
    sweep = {r.name for r in needed if in_extra(r, "sweep")}
    assert sweep == {"dask", "pyarrow"} and not sweep & base
    (itself,) = [r for r in needed if r.name == "tirefriction" and in_extra(r, "test")]
    assert "sweep" in itself.extras


@pytest.fixture(scope="module")
def wheel(tmp_path_factory) -> Path:
    """The wheel, built from a clean copy of the sources: a build/ folder left in the checkout by an
    earlier build would otherwise fill in files that the package data misses."""
    work = tmp_path_factory.mktemp("wheel")
    shutil.copytree(ROOT, work / "source", ignore=not_sources)
    run(
        [sys.executable, "-m", "pip", "wheel", "--no-deps", "--quiet", "--wheel-dir", work / "wheel", work / "source"],
        work,
    )
    (built,) = (work / "wheel").glob("tirefriction-*.whl")
    return built


def test_every_source_file_is_in_the_wheel(wheel):
    """Every Python module and C source of the package (the packages found by discovery, the C
    sources of every native model folder) is in the wheel."""
    package = ROOT / "src" / "tirefriction"
    sources = {
        ("tirefriction" / path.relative_to(package)).as_posix()
        for path in package.rglob("*")
        if path.suffix in (".py", ".c", ".h", ".csv", ".json") and "__pycache__" not in path.parts
    }
    with zipfile.ZipFile(wheel) as archive:
        packaged = set(archive.namelist())
    assert {
        "tirefriction/fmu_src/native/Dahl/model.c",
        "tirefriction/fmi/interface.py",
        "tirefriction/tools/validation/cases/Dahl/slip-steps.json",
    } <= sources
    assert sources <= packaged, sorted(sources - packaged)


@pytest.fixture(scope="module")
def installed(tmp_path_factory, wheel):
    """(the tirefriction command of a fresh environment with only the wheel installed, a work folder)."""
    work = tmp_path_factory.mktemp("install")
    (work / "pins.txt").write_text(base_dependency_pins())
    venv.create(work / "env", with_pip=True)
    bin_dir = work / "env" / ("Scripts" if os.name == "nt" else "bin")
    run([bin_dir / "python", "-m", "pip", "install", "--quiet", "--constraint", work / "pins.txt", wheel], work)
    return bin_dir / "tirefriction", work


@pytest.mark.slow
def test_the_installed_command_builds_and_cosimulates(installed, dist):
    tirefriction, work = installed
    assert "build" in run([tirefriction, "--help"], work) and "cosim" in run([tirefriction, "cosim", "--help"], work)
    assert run([tirefriction, "--version"], work).strip() == f"tirefriction {__version__}"
    # without the extra "sweep": no dask, and the sweep command says what to install
    done = subprocess.run(
        [tirefriction, "sweep", ROOT / "examples" / "sweep_braking.toml", "--out", "s.parquet"],
        cwd=work,
        capture_output=True,
        text=True,
        check=False,
    )
    assert done.returncode == 2
    assert done.stderr == 'tirefriction: error: sweeps need dask and pyarrow: pip install "tirefriction[sweep]"\n'
    built = run([tirefriction, "build", "--out", "fmus"], work).split()
    # the FMUs and systems of the tests' build, the road presets (which the tests fit only where they
    # use them) and the named sets
    expected = sorted(
        [p.relative_to(dist).as_posix() for p in dist.rglob("*") if p.suffix in (".fmu", ".ssp")]
        + [f"roads/{road}-{model}.ssv" for road in ROADS for model in PRESET_MODELS]
        + [f"sets/{name}-{model}.ssv" for name in NAMED_SETS for model in NAMED_SET_MODELS]
    )
    assert sorted(Path(p).relative_to("fmus").as_posix() for p in built) == expected
    systems = ["OneWheelBraking-LuGreLumped.ssp"]
    if (dist / "native").is_dir():  # none without gcc
        systems.append("OneWheelBraking-LuGreDistributed-native.ssp")
    for ssp in systems:
        run(
            [
                tirefriction,
                "cosim",
                work / "fmus" / "ssp" / ssp,
                "--master",
                "implicit",
                "--step",
                "0.01",
                "--stop",
                "0.5",
                "--quiet",
                "--out",
                "result.csv",
            ],
            work,
        )
        header = (work / "result.csv").read_text().splitlines()[0].split(",")
        got = dict(zip(header, np.loadtxt(work / "result.csv", delimiter=",", skiprows=1).T))
        # the same FMUs built from the checkout, run here with the same numpy and scipy: the same numbers
        expected = cosimulate(dist / "ssp" / ssp, "implicit", 0.01, 0.5, progress=False)
        for name in ("time", "wheel.v", "wheel.omega", "tire.F_mean"):
            np.testing.assert_array_equal(got[name], expected[name])
    # the reference cases installed with the package: the installed command validates what it built
    assert "2 of 2 FMUs passed" in run(
        [
            tirefriction,
            "validate",
            work / "fmus" / "python" / "Dahl.fmu",
            work / "fmus" / "python" / "Wheel.fmu",
            "--quiet",
        ],
        work,
    )
