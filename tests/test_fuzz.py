"""The project's own FMI fuzzer (tests/native_host/fmi_fuzz.c) against every native FMU, built with
AddressSanitizer and UndefinedBehaviorSanitizer from the FMU's own sources.

Seeded and reproducible: TIREFRICTION_FUZZ_SEQUENCES (default 20000 per FMU) and
TIREFRICTION_FUZZ_SEED (default 20261215) choose the run; a broken invariant fails the test with
the minimized call sequence, which `fmi_fuzz SEED SEQUENCES K` replays with every message.
"""
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent / "native_host"))
import host  # noqa: E402

from tirefriction.interface import MODELS  # noqa: E402

pytestmark = pytest.mark.skipif(not (shutil.which("gcc") and sys.platform.startswith("linux")),
                                reason="the fuzzer is built with gcc on Linux")

FUZZER = Path(__file__).resolve().parent / "native_host" / "fmi_fuzz.c"
SEQUENCES = int(os.environ.get("TIREFRICTION_FUZZ_SEQUENCES", "20000"))
SEED = int(os.environ.get("TIREFRICTION_FUZZ_SEED", "20261215"))


@pytest.fixture(scope="module")
def fuzzers(dist, tmp_path_factory) -> dict:
    """{name: the fuzzer built with the FMU's sources and the sanitizers}."""
    if not (dist / "native").is_dir():
        pytest.skip("no native FMUs: build_fmu.py could not build them here")
    root = tmp_path_factory.mktemp("fuzz")
    programs = {}
    for name in MODELS:
        directory, _ = host.unpack(dist / "native" / f"{name}.fmu", root / name)
        sources = directory / "sources"
        programs[name] = root / f"fmi_fuzz_{name}"
        subprocess.run(["gcc", "-std=c99", "-O1", *host.WARNINGS, *host.SANITIZERS, "-I", str(sources),
                        *sorted(map(str, sources.glob("*.c"))), str(FUZZER), "-o", str(programs[name]), "-lm"],
                       check=True, capture_output=True, text=True)
    return programs


@pytest.mark.parametrize("name", MODELS)
def test_no_fuzzed_call_sequence_breaks_an_invariant(fuzzers, name):
    done = subprocess.run([str(fuzzers[name]), str(SEED), str(SEQUENCES)], capture_output=True, text=True,
                          env={**os.environ, **host.SANITIZER_ENVIRONMENT}, timeout=600)
    assert done.returncode == 0, f"{done.stdout}\n{done.stderr[-3000:]}"
    summary = re.search(r"steps OK (\d+), Warning (\d+), Discard (\d+), Error (\d+); (\d+) replays", done.stdout)
    assert summary, done.stdout
    ok, warning, discard, error, replays = map(int, summary.groups())
    # the run exercised what it checks: accepted, refused and illegal steps, and rollbacks
    assert ok > SEQUENCES and discard > SEQUENCES / 100 and error > SEQUENCES and replays > SEQUENCES / 10


def test_the_fuzzer_finds_a_planted_bug(fuzzers, tmp_path, dist):
    """The harness itself: the FMU with the checks of restored states and of step outputs taken
    out (the poisoned-state finding of issue 9) is caught, and the report is a minimized sequence."""
    directory, _ = host.unpack(dist / "native" / "LuGreLumped.fmu", tmp_path / "planted")
    sources = directory / "sources"
    layer = sources / "fmi2_layer.c"
    text = layer.read_text()
    checks = ["if (!all_finite(&instance->run.values[N_INPUTS], N_OUTPUTS)) {  /* the last line of defence */",
              'return all_finite(snapshot->state, snapshot->state_size) ? NULL : "its model state is not finite";']
    assert all(check in text for check in checks)
    layer.write_text(text.replace(checks[0], "if (0) {").replace(checks[1], "return NULL;"))
    program = tmp_path / "fmi_fuzz_planted"
    subprocess.run(["gcc", "-std=c99", "-O1", "-I", str(sources), *sorted(map(str, sources.glob("*.c"))),
                    str(FUZZER), "-o", str(program), "-lm"], check=True, capture_output=True, text=True)
    done = subprocess.run([str(program), str(SEED), "20000"], capture_output=True, text=True, timeout=600)
    assert done.returncode == 1, done.stdout
    report = done.stdout.splitlines()
    assert "non-finite" in report[0] and "minimized:" in report[0]
    assert 2 <= len(report) - 1 <= 10  # a few calls, one per line
