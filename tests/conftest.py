"""Shared fixtures: the FMUs are built once per test session into a temporary folder."""
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))  # build_fmu.py
sys.path.insert(0, str(Path(__file__).resolve().parent))  # fmu_runner, reference

from build_fmu import build_python_fmus  # noqa: E402


@pytest.fixture(scope="session")
def fmu_paths(tmp_path_factory) -> dict:
    out = tmp_path_factory.mktemp("dist")
    return {path.stem: path for path in build_python_fmus(out)}
