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

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "native_host"))
import host

from tirefriction.fmi.interface import CORNER_MODELS, MODELS

pytestmark = pytest.mark.skipif(
    not (shutil.which("gcc") and sys.platform.startswith("linux")), reason="the fuzzer is built with gcc on Linux"
)

FUZZER = Path(__file__).resolve().parents[1] / "native_host" / "fmi_fuzz.c"
SEQUENCES = int(os.environ.get("TIREFRICTION_FUZZ_SEQUENCES", "20000"))
SEED = int(os.environ.get("TIREFRICTION_FUZZ_SEED", "20261215"))


def build_fuzzer(sources: Path, program: Path, flags=()) -> Path:
    """The fuzzer with the FMU's sources; it includes the FMI layer itself (fmi2_layer.c)."""
    model_sources = sorted(str(p) for p in sources.glob("*.c") if p.name != "fmi2_layer.c")
    subprocess.run(
        [
            "gcc",
            "-std=c99",
            "-O1",
            *host.WARNINGS,
            *flags,
            "-I",
            str(sources),
            *model_sources,
            str(FUZZER),
            "-o",
            str(program),
            "-lm",
        ],
        check=True,
        capture_output=True,
        text=True,
    )
    return program


@pytest.fixture(scope="module")
def fuzzers(dist, tmp_path_factory) -> dict:
    """{name: the fuzzer built with the FMU's sources and the sanitizers}."""
    if not (dist / "native").is_dir():
        pytest.skip("no native FMUs: build_fmu.py could not build them here")
    root = tmp_path_factory.mktemp("fuzz")
    return {
        name: build_fuzzer(
            host.unpack(dist / "native" / f"{name}.fmu", root / name)[0] / "sources",
            root / f"fmi_fuzz_{name}",
            host.SANITIZERS,
        )
        for name in MODELS
    }


@pytest.mark.parametrize("name", MODELS)
def test_no_fuzzed_call_sequence_breaks_an_invariant(fuzzers, name):
    # a corner module's step runs its law's step some hundreds of times: a tenth of the sequences
    # (the Magic Formula corner takes about 35 ms per sequence under the sanitizers)
    sequences = SEQUENCES // 10 if name in CORNER_MODELS else SEQUENCES
    done = subprocess.run(
        [str(fuzzers[name]), str(SEED), str(sequences)],
        capture_output=True,
        text=True,
        env={**os.environ, **host.SANITIZER_ENVIRONMENT},
        timeout=600,
    )
    assert done.returncode == 0, f"{done.stdout}\n{done.stderr[-3000:]}"
    summary = re.search(r"steps OK (\d+), Warning (\d+), Discard (\d+), Error (\d+); (\d+) replays", done.stdout)
    assert summary, done.stdout
    ok, _warning, discard, error, replays = map(int, summary.groups())
    # the run exercised what it checks: accepted, refused and illegal steps, and rollbacks
    # (the ABS and the corner modules refuse steps too long for them: half as many accepted ones)
    accepted = sequences / 2 if name in CORNER_MODELS or name == "ABS" else sequences
    assert ok > accepted and discard > sequences / 100 and error > sequences and replays > sequences / 10


# Fixes taken back one at a time (the layer's call-sequence checks, then its INT_MIN), and each documented
# invariant broken on purpose: the fuzzer must find each (file, the fixed code, the bug).
PLANTED = {
    "no checksum of serialized states": (
        "LuGreLumped",
        "fmi2_layer.c",
        'return "its bytes were changed (checksum)";',
        "(void)0;",
        "a state whose bytes were changed was restored",
    ),
    "state kept after a refused step": (
        "OneWheel",
        "fmi2_layer.c",
        "memcpy(instance->state, instance->backup, used * sizeof(double));",
        "",
        "a refused step changed",
    ),
    "underflowing sign test": (
        "OneWheel",
        "numerics.c",
        "if (omega_end != 0.0 && (omega_end > 0.0) == (omega > 0.0)) return omega_end;",
        "if (omega_end * omega > 0.0) return omega_end;",
        "refused for non-finite outputs inside the bounds",
    ),
    "negative stop-time tolerance": (
        "BrakeTorque",
        "fmi2_layer.c",
        "t + h > stop + STOP_TIME_TOLERANCE * (fabs(stop) > 1.0 ? fabs(stop) : 1.0)",
        "t + h > stop * (1 + STOP_TIME_TOLERANCE) + STOP_TIME_TOLERANCE",
        "refused for passing it",
    ),
    "INT_MIN refused in a saved state": (
        "LuGreDistributed",
        "fmi2_layer.c",
        "value >= INT_MIN && value <= INT_MAX",
        "fabs(value) <= INT_MAX",
        "a serialized state did not restore",
    ),
    "bristles beyond their bound": (
        "LuGreLumped",
        "numerics.c",
        "*end = z * exp(-a * h) + b * weights[0];",
        "*end = z * exp(-a * h) + 1.5 * b * weights[0];",
        "beyond the bristle bound",
    ),
    "a lifted tire's force": (
        "LuGreLumped",
        "friction.c",
        "fmax(values[VR_Fn], 0.0)",
        "values[VR_Fn]",
        "a lifted tire (Fn < 0) gave a force",
    ),
    "a brake that does not hold": (
        "Wheel",
        "numerics.c",
        "fmax(fabs(free_torque) - T_brake, 0.0)",
        "fabs(free_torque)",
        "a stopped wheel turned",
    ),
    "a car at rest on locked wheels pushed": (
        "Vehicle",
        "model.c",
        "return v == 0.0 && (locked ||",
        "return v == 0.0 && (locked < 0 ||",
        "a car at rest on locked wheels moved",
    ),
    "an ABS torque above the demand": (
        "ABS",
        "model.c",
        "phase == BUILD ? demand :",
        "phase == BUILD ? 1.1 * demand :",
        "an ABS brake torque left",
    ),
}


@pytest.mark.parametrize("bug", PLANTED)
def test_the_fuzzer_finds_a_planted_bug(dist, tmp_path, bug):
    """The harness itself: with one fix taken back, or a documented invariant broken, it reports the
    broken invariant as a minimized call sequence."""
    name, source, fixed, broken, finding = PLANTED[bug]
    if not (dist / "native").is_dir():
        pytest.skip("no native FMUs: build_fmu.py could not build them here")
    sources = host.unpack(dist / "native" / f"{name}.fmu", tmp_path / "planted")[0] / "sources"
    text = (sources / source).read_text()
    assert fixed in text
    (sources / source).write_text(text.replace(fixed, broken))
    program = build_fuzzer(sources, tmp_path / "fmi_fuzz_planted")
    done = subprocess.run([str(program), str(SEED), "20000"], capture_output=True, text=True, timeout=600)
    assert done.returncode == 1, done.stdout
    report = done.stdout.splitlines()
    assert finding in report[0] and "minimized:" in report[0], report[0]
    assert 1 <= len(report) - 1 <= 12  # a few calls, one per line
