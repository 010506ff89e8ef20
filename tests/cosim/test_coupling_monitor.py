"""The explicit masters' coupling error monitor: its estimate on signals whose exchange error is
known in closed form, and its verdicts on the one-wheel and car systems against their monolithic
references (every diverged run stopped, no run within 1 % of v0 and 10 % of omega0 stopped)."""

import subprocess
import sys

import numpy as np
import pytest

from tirefriction.cosim.masters import COUPLING_WINDOW, CouplingMonitor, CouplingWarning, simulate
from tirefriction.cosim.monolithic import one_wheel_braking, vehicle_braking
from tirefriction.cosim.system import Connection, CosimulationError, System
from tirefriction.fmi.interface import FRICTION_MODELS, ONE_WHEEL
from tirefriction.scenarios import OMEGA0_VEHICLE, STIFF_TIRE, V0_VEHICLE
from tirefriction.tools.sweep import run_one

START = ONE_WHEEL.default_parameters()
V0, OMEGA0 = START["v0"], START["v0"] / START["r"]  # the one-wheel system's start (slip0 = 0)


class _Loop:
    """A stand-in for a system of two components in a loop, a.y -> b.u and b.F_mean -> a.F, read
    by the monitor through the exchange's source indices (outputs: [a.y, b.F_mean])."""

    def __init__(self):
        self.connections = [Connection(("a", "y"), ("b", "u")), Connection(("b", "F_mean"), ("a", "F"))]
        self.sources = np.array([0, 1])


def _watch(monitor: CouplingMonitor, outputs: np.ndarray) -> list:
    """The estimates of a Jacobi run whose outputs at the communication points are the rows of
    outputs: each input held at its source's value at the start of the step."""
    loop = _Loop()
    monitor.start(loop, loop)
    return [
        monitor.observe(k, outputs[k - 1][loop.sources], outputs[k - 1], outputs[k]) for k in range(1, len(outputs))
    ]


def test_a_ramp_has_the_lag_of_half_a_step_on_a_state_and_a_whole_step_on_a_step_mean():
    # y = k is a state: its mean over step k is k - 1/2, the held value k - 1, the error 1/2, its
    # size over the last W steps n - W/2; F_mean = 2k is a step mean: the held value is the last
    # step's, the error 2, the size 2n - W + 1 (the mean of 2k over the window)
    n, W = 3 * COUPLING_WINDOW, COUPLING_WINDOW
    k = np.arange(n + 1.0)
    estimates = _watch(CouplingMonitor(warn=lambda message: None), np.column_stack([k, 2 * k]))
    assert estimates[-1] == pytest.approx(max(0.5 / (n - W / 2), 2.0 / (2 * n - W + 1)), rel=1e-12)


def test_a_period_two_oscillation_is_stopped_and_named():
    # F_mean alternating +-1: the held value is the other sign's, the exchange error 2 of a size 1
    outputs = np.column_stack([np.zeros(101), (-1.0) ** np.arange(101)])
    with pytest.raises(CosimulationError, match=r"diverged at t = \d+: a\.F coupling error estimate"):
        _watch(CouplingMonitor(warn=lambda message: None), outputs)
    recording = CouplingMonitor(warn=lambda message: None, stop=False)
    estimates = _watch(recording, outputs)
    assert estimates[-1] == pytest.approx(2.0)
    assert recording.diverged.startswith("diverged at t = ") and recording.largest[2] == "a.F"


def test_the_warning_is_given_once_with_the_time_the_signal_and_the_estimate():
    # a state that jumps by 0.5 of its size every step: error 0.25 per step, over the window 0.25
    outputs = np.column_stack([np.arange(1001.0) % 2 * 0.5 + 1.0, np.zeros(1001)])
    messages = []
    _watch(CouplingMonitor(tolerance=0.1, limit=10.0, warn=messages.append), outputs)
    assert len(messages) == 1 and "b.u" in messages[0] and "above the tolerance 0.1" in messages[0]
    with pytest.warns(CouplingWarning, match="b.u"):
        _watch(CouplingMonitor(tolerance=0.1, limit=10.0), outputs)


def test_an_oscillation_growing_from_small_is_stopped_before_it_saturates():
    # an instability growing 2x per step from 1e-6 of the signal's size: stopped by its growth,
    # long before the estimate reaches the limit
    n = 200
    force = 1.0 + 1e-6 * (-2.0) ** np.arange(n + 1.0)
    monitor = CouplingMonitor(warn=lambda message: None)
    with pytest.raises(CosimulationError, match="a.F .* grown 10 times in 5 steps, changing sign every step"):
        _watch(monitor, np.column_stack([np.zeros(n + 1), force]))
    assert monitor.tolerance < monitor.largest[0] < monitor.limit


def _verdict(ssp, master, h, stop, parameters=None) -> tuple:
    """(the result of the whole run, monitor recording only, and whether the monitor stops it)."""
    system = System.from_ssp(ssp, parameters)
    monitor = CouplingMonitor(warn=lambda message: None, stop=False)
    try:
        result = simulate(system, master, h, stop, monitor=monitor)
    except CosimulationError:
        result = None  # an FMU refused its inputs: diverged, and stopped
    finally:
        system.free()
    return result, result is None or monitor.diverged is not None


def _one_wheel_reference(friction: str, parameters: dict) -> dict:
    """The monolithic one-wheel reference over 2 s on the 1 ms grid."""
    return one_wheel_braking(friction, 2.0, np.round(np.arange(0.0, 2.0 + 5e-4, 1e-3), 12), parameters)


def _one_wheel_row(ssp, reference: dict, parameters: dict, master: str, h: float) -> tuple:
    """(diverged, accurate, stopped) of a one-wheel run against its reference: diverged where an FMU
    refused its inputs or omega is off by more than omega0, accurate within 1 % of v0 and 10 % of
    omega0."""
    result, stopped = _verdict(ssp, master, h, 2.0, {f"tire.{k}": x for k, x in parameters.items()})
    if result is None:
        return True, False, stopped
    every = round(h / 1e-3)
    v, omega = (np.max(np.abs(result[f"wheel.{n}"] - reference[n][::every])) for n in ("v", "omega"))
    return not omega <= OMEGA0, v <= 0.01 * V0 and omega <= 0.1 * OMEGA0, stopped


@pytest.mark.slow
def test_every_diverged_one_wheel_run_is_stopped_and_no_accurate_one(dist):
    counts = {"diverged": 0, "stopped": 0, "accurate": 0, "false alarms": 0}
    for friction in FRICTION_MODELS:
        for parameters in ({}, STIFF_TIRE) if friction != "MagicFormula" else ({},):
            p = FRICTION_MODELS[friction].own_parameters(parameters)
            reference = _one_wheel_reference(friction, p)
            for master in ("jacobi", "gauss-seidel"):
                for h in (1e-3, 2e-3, 5e-3, 1e-2):  # the steps where some diverge (bench/cosim_masters.py: all)
                    ssp = dist / "ssp" / f"OneWheelBraking-{friction}-native.ssp"
                    diverged, accurate, stopped = _one_wheel_row(ssp, reference, p, master, h)
                    assert not (accurate and stopped), (friction, parameters, master, h)
                    assert stopped or not diverged, (friction, parameters, master, h)
                    counts["accurate"] += accurate
                    counts["false alarms"] += accurate and stopped
                    counts["diverged"] += diverged
                    counts["stopped"] += diverged and stopped
    print(counts)
    assert counts["diverged"] >= 14 and counts["stopped"] == counts["diverged"] and counts["accurate"] >= 30


# rows of the one-wheel table (bench/cosim_masters.py --backend python): two diverged, and the two
# accurate ones of the largest estimates, the nearest to a false alarm
PYTHONFMU_ROWS = [
    ("LuGreLumped", "default", "jacobi", 1e-3, "diverged"),
    ("LuGreDistributed", "default", "gauss-seidel", 1e-2, "diverged"),
    ("Dahl", "stiff", "gauss-seidel", 5e-3, "accurate"),
    ("Dahl", "stiff", "jacobi", 2e-3, "accurate"),
]


@pytest.mark.parametrize("friction, parameter_set, master, h, kind", PYTHONFMU_ROWS)
def test_the_pythonfmu_one_wheel_runs_get_the_verdicts_of_the_native_ones(
    dist, friction, parameter_set, master, h, kind
):
    p = FRICTION_MODELS[friction].own_parameters(STIFF_TIRE if parameter_set == "stiff" else {})
    diverged, accurate, stopped = _one_wheel_row(
        dist / "ssp" / f"OneWheelBraking-{friction}.ssp", _one_wheel_reference(friction, p), p, master, h
    )
    assert (diverged, accurate) == (kind == "diverged", kind == "accurate")
    assert stopped == diverged


@pytest.mark.slow
def test_the_car_diverged_on_separate_fmus_is_stopped_and_on_corner_modules_runs(dist):
    times = np.round(np.arange(0.0, 5.0 + 5e-4, 1e-3), 12)
    reference = vehicle_braking("LuGreLumped", times, rtol=1e-9)
    for tire, master, h, expected in (
        ("LuGreLumped", "jacobi", 0.01, True),
        ("LuGreLumped", "gauss-seidel", 0.01, True),
        ("LuGreLumpedCorner", "jacobi", 0.001, False),
        ("LuGreLumpedCorner", "gauss-seidel", 0.001, False),
        ("LuGreLumped", "gauss-seidel", 0.001, False),
    ):
        result, stopped = _verdict(dist / "ssp" / f"VehicleBraking-{tire}-native.ssp", master, h, 5.0)
        if result is None:  # an FMU refused its inputs: diverged, and stopped
            assert expected, (tire, master, h)
            continue
        unit = "corner" if tire.endswith("Corner") else "wheel"
        every = round(h / 1e-3)
        n = reference["v"][::every].size  # the reference ends where the car stops
        v = np.max(np.abs(result["vehicle.v"][:n] - reference["v"][::every]))
        omega = np.max(np.abs(result[f"{unit}_FL.omega"][:n] - reference["omega_front"][::every]))
        if expected:
            assert omega > OMEGA0_VEHICLE and stopped, (tire, master, h)  # diverged, and stopped
        else:
            assert v <= 0.01 * V0_VEHICLE and omega <= 0.1 * OMEGA0_VEHICLE and not stopped, (tire, master, h)


def test_the_command_line_stops_a_diverged_run_with_one_line_and_names_the_remedy(dist, tmp_path):
    ssp = dist / "ssp" / "OneWheelBraking-LuGreLumped-native.ssp"
    command = [
        sys.executable,
        "-m",
        "tirefriction.cli",
        "cosim",
        str(ssp),
        "--master",
        "jacobi",
        "--step",
        "0.01",
        "--stop",
        "2",
        "--quiet",
        "--out",
        str(tmp_path / "x.csv"),
    ]
    done = subprocess.run(command, capture_output=True, text=True)
    assert done.returncode == 2 and not (tmp_path / "x.csv").exists()
    lines = done.stderr.strip().splitlines()
    assert lines[-1].startswith("tirefriction: error: jacobi master diverged at t = ") and len(lines) <= 2
    assert "--master implicit" in lines[-1] and "smaller step" in lines[-1]
    unchecked = subprocess.run(command + ["--no-coupling-check"], capture_output=True, text=True)
    assert unchecked.returncode == 0 and "warning" not in unchecked.stderr
    warned = subprocess.run(
        command[:5]
        + [
            "--master",
            "jacobi",
            "--step",
            "0.005",
            "--stop",
            "2",
            "--quiet",
            "--out",
            str(tmp_path / "y.csv"),
            "--coupling-tol",
            "0.01",
            "--coupling-limit",
            "100",
        ],
        capture_output=True,
        text=True,
    )
    assert warned.returncode == 0 and warned.stderr.count("tirefriction: warning: coupling error estimate") == 1


def test_a_diverged_run_of_a_sweep_is_a_failed_row_and_a_warning_is_its_message(dist):
    ssp = dist / "ssp" / "OneWheelBraking-LuGreLumped-native.ssp"
    diverged = run_one(ssp, "jacobi", 0.01, 2.0, None, 0, {})
    assert diverged["status"] == "failed" and "diverged at t = " in diverged["message"]
    warned = run_one(dist / "ssp" / "OneWheelBraking-Dahl-native.ssp", "jacobi", 0.01, 2.0, None, 1, {})
    assert warned["status"] == "ok" and warned["message"].startswith("warning: coupling error estimate")
