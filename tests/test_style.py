"""The tree is lint- and format-clean: ruff (the rules and the format of pyproject.toml) for Python,
clang-format (.clang-format) for C."""

import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def run(*command: str) -> subprocess.CompletedProcess:
    return subprocess.run(command, cwd=ROOT, capture_output=True, text=True, check=False)


def test_python_passes_ruff_check():
    result = run(sys.executable, "-m", "ruff", "check", "--no-cache", ".")
    assert result.returncode == 0, result.stdout + result.stderr


def test_python_is_ruff_formatted():
    result = run(sys.executable, "-m", "ruff", "format", "--check", "--no-cache", ".")
    assert result.returncode == 0, result.stdout + result.stderr


def c_sources() -> list[str]:
    listed = run("git", "ls-files", "*.c", "*.h")
    if listed.returncode == 0 and listed.stdout.strip():
        return listed.stdout.split()
    return [
        str(path.relative_to(ROOT))
        for pattern in ("*.c", "*.h")
        for path in ROOT.rglob(pattern)
        if not {"dist", ".ci", "build"} & set(path.relative_to(ROOT).parts)
    ]


@pytest.mark.skipif(shutil.which("clang-format") is None, reason="clang-format is not installed (.ci/run installs it)")
def test_c_is_clang_formatted():
    result = run("clang-format", "--dry-run", "--Werror", *c_sources())
    assert result.returncode == 0, result.stderr[-4000:]
