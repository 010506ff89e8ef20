"""The example scripts run against freshly built FMUs and write their figures."""

import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"
FIGURES = [
    ("dahl_response.py", "dahl_normalized_force.png"),
    ("lumped_lugre.py", "lumped_lugre.png"),
    ("steady_state_curves.py", "steady_state_curves.png"),
    ("distributed_transient.py", "distributed_transient.png"),
    ("cosim_braking.py", "cosim_braking.png"),
    ("fit_magic_formula.py", "fit_magic_formula_braking.png"),
    ("python_api.py", "python_api.png"),
    ("combined_slip.py", "combined_slip.png"),
    ("combined_slip_distributed.py", "combined_slip_distributed.png"),
    pytest.param("vehicle_braking.py", "vehicle_braking.png", marks=pytest.mark.slow),
    pytest.param("sweep_braking.py", "sweep_braking.png", marks=pytest.mark.slow),
]


def test_every_example_is_run_here_and_listed_in_the_docs():
    scripts = {p.name for p in EXAMPLES.glob("*.py")} - {"common.py"}
    tested = {getattr(case, "values", case)[0] for case in FIGURES}  # a pytest.param has its values apart
    listed = (ROOT / "docs" / "getting-started.md").read_text()
    assert tested == scripts
    assert [s for s in sorted(scripts) if f"| `examples/{s}` |" not in listed] == []


@pytest.mark.parametrize("script, figure", FIGURES)
def test_example_writes_png(dist, tmp_path, script, figure):
    subprocess.run(
        [sys.executable, str(EXAMPLES / script), "--fmus", str(dist), "--out", str(tmp_path)],
        check=True,
        capture_output=True,
        cwd=EXAMPLES,
    )
    assert (tmp_path / figure).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
