"""Shared fixtures: the FMUs and SSP systems are built once per test session into a temporary folder."""
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))  # build_fmu.py
sys.path.insert(0, str(Path(__file__).resolve().parent))  # fmu_runner, reference

from build_fmu import build_python_fmus, build_systems  # noqa: E402


@pytest.fixture(scope="session")
def dist(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("dist")
    build_systems(out, build_python_fmus(out))
    return out


@pytest.fixture(scope="session")
def fmu_paths(dist) -> dict:
    return {path.stem: path for path in (dist / "python").glob("*.fmu")}


@pytest.fixture(scope="session")
def ssp_paths(dist) -> dict:
    return {path.stem.split("-")[1]: path for path in (dist / "ssp").glob("*.ssp")}
