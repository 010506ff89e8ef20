"""Sweeps on a real dask.distributed LocalCluster (worker processes) against plain runs and the
monolithic reference."""

import math
import re
from concurrent.futures import ThreadPoolExecutor

import numpy as np
import pyarrow.parquet as pq
import pytest
from dask.distributed import LocalCluster
from interrupting import interrupted
from scipy.stats import norm, qmc

from tirefriction import __version__
from tirefriction.cli import main
from tirefriction.cosim.braking_numbers import key_numbers
from tirefriction.cosim.masters import simulate
from tirefriction.cosim.monolithic import one_wheel_braking
from tirefriction.cosim.ssv import write_ssv
from tirefriction.cosim.system import System
from tirefriction.fmi.interface import LUGRE_LUMPED
from tirefriction.models.vehicle import CORNERS
from tirefriction.tools import sweep as sweep_module
from tirefriction.tools.sweep import (
    METADATA_SPEC,
    METADATA_SYSTEM,
    METADATA_VERSION,
    RUN_NUMBERS,
    run_one,
    run_sweep,
    write_results,
)
from tirefriction.tools.sweep_spec import SweepSpecError, read_spec, run_parameters

STOP = 2.0
SPEC = """system = "{system}"
master = "implicit"
step = 0.01
stop = {stop}
[grid]
"tire.theta" = [0.6, 1.0]
"brake.T_max" = [800.0, -5.0, 1200.0]
[list]
"wheel.v0" = [8.0, 10.0]
"wheel.slip0" = [0.0, 0.05]
"""
RUNS = 2 * 3 * 2


@pytest.fixture(scope="module")
def cluster():
    """Two worker processes, closed after the module's tests."""
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0") as local:
        yield local.scheduler_address


@pytest.fixture
def system(dist):
    path = dist / "ssp" / "OneWheelBraking-LuGreLumped-native.ssp"
    if not path.exists():
        pytest.skip("no native FMUs: build_fmu.py could not build them here")
    return path


def write_spec(tmp_path, system, text=SPEC, stop=STOP):
    path = tmp_path / "spec.toml"
    path.write_text(text.format(system=system.as_posix(), stop=stop))
    return path


def plain_run(system, parameters: dict) -> np.ndarray:
    loaded = System.from_ssp(system, parameters)
    try:
        return simulate(loaded, "implicit", 0.01, STOP)
    finally:
        loaded.free()


@pytest.fixture(scope="module")
def swept(cluster, dist, tmp_path_factory):
    """The sweep of SPEC, with its trajectories."""
    tmp_path = tmp_path_factory.mktemp("sweep")
    path = dist / "ssp" / "OneWheelBraking-LuGreLumped-native.ssp"
    if not path.exists():
        pytest.skip("no native FMUs: build_fmu.py could not build them here")
    spec = write_spec(tmp_path, path)
    summary = run_sweep(
        spec, tmp_path / "out.parquet", scheduler=cluster, trajectories=tmp_path / "runs", progress=False
    )
    return spec, tmp_path, summary, pq.read_table(tmp_path / "out.parquet")


def test_every_run_is_a_row_and_a_failing_one_does_not_stop_the_sweep(swept, system):
    """A negative brake torque in the middle of the grid fails at initialization; the other runs
    give exactly the figures of a plain run in this process (the workers reset and reuse their
    FMUs between runs)."""
    _, _, summary, table = swept
    rows = table.to_pylist()
    assert [row["run"] for row in rows] == list(range(RUNS))
    assert summary == {
        "runs": RUNS,
        "skipped": 0,
        "ok": 8,
        "failed": 4,
        "failure": summary["failure"],
        "dashboard": summary["dashboard"],
    }
    assert summary["failure"].startswith("run ") and "T_max" in summary["failure"]
    for row in rows:
        if row["brake.T_max"] < 0.0:
            assert row["status"] == "failed" and "T_max" in row["message"]
            assert all(math.isnan(row[name]) for name in RUN_NUMBERS)
            continue
        assert row["status"] == "ok" and row["message"] == "" and row["wall"] > 0.0
        parameters = {name: row[name] for name in ("tire.theta", "brake.T_max", "wheel.v0", "wheel.slip0")}
        expected = key_numbers(plain_run(system, parameters))
        assert {name: row[name] for name in RUN_NUMBERS} == pytest.approx(expected, rel=0, abs=0, nan_ok=True)


def test_the_stopping_distance_of_a_run_against_the_monolithic_reference(swept):
    """|x - x_ref| <= t_stop * max|v - v_ref| <= t_stop * 1e-3 * v0 (the implicit master's tested
    bound on v at 10 ms), over a distance of about v0*t_stop/2: relative 2e-3."""
    _, _, _, table = swept
    row = next(
        r for r in table.to_pylist() if r["tire.theta"] == 1.0 and r["brake.T_max"] == 1200.0 and r["wheel.v0"] == 10.0
    )
    times = np.round(np.arange(0.0, STOP + 0.005, 0.01), 10)
    reference = one_wheel_braking(
        "LuGreLumped",
        STOP,
        times,
        {"theta": 1.0},
        brake_parameters={"T_max": 1200.0},
        wheel_parameters={"v0": 10.0, "slip0": row["wheel.slip0"]},
    )
    result = np.zeros(times.size, dtype=[("time", float), ("wheel.v", float)])
    result["time"], result["wheel.v"] = times, reference["v"]
    expected = key_numbers(result)["stopping_distance"]
    assert math.isfinite(row["stopping_distance"])
    assert row["stopping_distance"] == pytest.approx(expected, rel=2e-3)


def test_trajectories_are_written_per_run(swept, system):
    _, tmp_path, _, table = swept
    row = table.to_pylist()[0]
    trajectory = pq.read_table(tmp_path / "runs" / "run-000000.parquet")
    expected = plain_run(system, {name: row[name] for name in ("tire.theta", "brake.T_max", "wheel.v0", "wheel.slip0")})
    assert trajectory.column_names == list(expected.dtype.names)
    np.testing.assert_array_equal(trajectory.column("wheel.v").to_numpy(), expected["wheel.v"])
    for row in table.to_pylist():  # none for the failed runs
        assert (tmp_path / "runs" / f"run-{row['run']:06d}.parquet").exists() == (row["status"] == "ok")


def test_metadata_round_trip(swept):
    spec, _, _, table = swept
    assert table.schema.metadata[METADATA_SPEC].decode() == spec.read_text()
    assert table.schema.metadata[METADATA_VERSION].decode() == __version__
    assert table.schema.metadata[METADATA_SYSTEM].decode() == str(read_spec(spec).system)


def rows_without_wall(table) -> list:
    """The rows, NaN written as a string so that equal rows compare equal."""
    return [
        {k: "nan" if isinstance(v, float) and math.isnan(v) else v for k, v in row.items() if k != "wall"}
        for row in table.to_pylist()
    ]


def test_resume_runs_only_what_is_missing(swept, cluster, tmp_path):
    """An interrupted sweep (its file holds 5 of the 12 rows) runs the other 7 and ends with the
    same rows as the complete sweep; a second call runs nothing; another spec is refused."""
    spec, _, _, complete = swept
    sweep = read_spec(spec)
    out = tmp_path / "out.parquet"
    write_results(out, complete.to_pylist()[:5], sweep)
    summary = run_sweep(spec, out, scheduler=cluster, progress=False)
    assert (summary["skipped"], summary["ok"] + summary["failed"]) == (5, 7)
    assert rows_without_wall(pq.read_table(out)) == rows_without_wall(complete)
    assert run_sweep(spec, out, scheduler=cluster, progress=False)["skipped"] == RUNS
    other = tmp_path / "other.toml"
    other.write_text(spec.read_text().replace("stop = 2.0", "stop = 1.0"))
    with pytest.raises(SweepSpecError, match="another spec or system"):
        run_sweep(other, out, scheduler=cluster, progress=False)
    python_fmus = sweep.system.with_name("OneWheelBraking-LuGreLumped.ssp")  # the same variables
    with pytest.raises(SweepSpecError, match="another spec or system"):
        run_sweep(spec, out, scheduler=cluster, progress=False, system=python_fmus)


def test_the_command_line_on_a_local_cluster(system, tmp_path, capsys):
    """Without --scheduler: a LocalCluster of --workers processes; parameter sets as varied values."""
    write_ssv(
        tmp_path / "stiff.ssv", "stiff", {"sigma0": 181.54, "mu_s": 1.2}, {v.name: v for v in LUGRE_LUMPED.parameters}
    )
    spec = tmp_path / "spec.toml"
    # Jacobi at 0.1 ms: at 1 ms this stiff tire's wheel oscillates (35 to 64 % of omega0 off the
    # reference) and the master's coupling monitor stops the runs
    spec.write_text(
        f'system = "{system.as_posix()}"\nmaster = "jacobi"\nstep = 0.0001\nstop = 0.2\n'
        f'[grid]\n"tire" = ["stiff.ssv"]\n"tire.theta" = [0.5, 1.0]\n'
    )
    assert main(["sweep", str(spec), "--out", str(tmp_path / "r.parquet"), "--workers", "1", "--quiet"]) == 0
    assert "2 runs, 0 done before, 2 ok, 0 failed" in capsys.readouterr().out
    rows = pq.read_table(tmp_path / "r.parquet").to_pylist()
    assert [row["tire"] for row in rows] == ["stiff.ssv", "stiff.ssv"]
    loaded = System.from_ssp(system, {"tire.sigma0": 181.54, "tire.mu_s": 1.2, "tire.theta": 1.0})
    try:
        expected = key_numbers(simulate(loaded, "jacobi", 0.0001, 0.2))
    finally:
        loaded.free()
    assert rows[1]["peak_mu"] == expected["peak_mu"]


def test_grid_list_and_sample_expand_as_specified(system, tmp_path):
    spec = tmp_path / "spec.toml"
    spec.write_text(
        f'system = "{system.as_posix()}"\nmaster = "implicit"\nstep = 0.01\nstop = 1\n'
        '[grid]\n"brake.T_max" = {start = 10.0, stop = 1000.0, num = 3, log = true}\n'
        '[sample]\nmethod = "sobol"\nn = 8\nseed = 3\n[sample.parameters]\n'
        '"tire.sigma0" = {loguniform = [10.0, 1000.0]}\n"tire.mu_c" = {normal = [0.5, 0.05]}\n'
    )
    sweep = read_spec(spec)
    assert sweep.names == ("brake.T_max", "tire.sigma0", "tire.mu_c")
    assert len(sweep.runs) == 3 * 8
    assert sorted({run[0] for run in sweep.runs}) == pytest.approx([10.0, 100.0, 1000.0])
    unit = qmc.Sobol(2, seed=3).random(8)
    np.testing.assert_allclose([run[1] for run in sweep.runs[:8]], 10.0 * 100.0 ** unit[:, 0], rtol=1e-12)
    np.testing.assert_allclose([run[2] for run in sweep.runs[:8]], norm.ppf(unit[:, 1], 0.5, 0.05), rtol=1e-12)
    assert read_spec(spec).runs == sweep.runs  # seeded


def test_list_groups_vary_together_and_cross_each_other(system, tmp_path):
    spec = tmp_path / "spec.toml"
    spec.write_text(
        f'system = "{system.as_posix()}"\nmaster = "implicit"\nstep = 0.01\nstop = 1\n'
        '[[list]]\n"wheel.v0" = [10.0, 20.0]\n"wheel.slip0" = [0.0, 0.2]\n'
        '[[list]]\n"tire.theta" = [1.0, 2.0, 3.0]\n"tire.sigma0" = [40.0, 80.0, 120.0]\n'
    )
    sweep = read_spec(spec)
    assert sweep.names == ("wheel.v0", "wheel.slip0", "tire.theta", "tire.sigma0")
    assert sweep.runs == tuple(
        (v, w, theta, sigma)
        for v, w in ((10.0, 0.0), (20.0, 0.2))
        for theta, sigma in ((1.0, 40.0), (2.0, 80.0), (3.0, 120.0))
    )


@pytest.mark.parametrize(
    "text, line, message",
    [
        ('system = "{system}"\nmaster = "implicit"\nstep = 0.01\nstop = 1\nstep = 2\n', 5, "not TOML"),
        ('system = "{system}"\nmaster = "newton"\nstep = 0.01\nstop = 1\n', 2, "master 'newton'"),
        ('system = "{system}"\nmaster = "implicit"\nstep = -0.01\nstop = 1\n', 3, "step = -0.01"),
        ('system = "nowhere.ssp"\nmaster = "implicit"\nstep = 0.01\nstop = 1\n', 1, "no such file"),
        ('system = "{system}"\nmaster = "implicit"\nstep = 0.01\nstop = 1\nwarp = 3\n', 5, "unknown key 'warp'"),
        (
            'system = "{system}"\nmaster = "implicit"\nstep = 0.01\nstop = 1\n[list]\n"a.b" = [1.0]\n"a.c" = [1.0, 2.0]\n',
            6,
            "one length",
        ),
        (
            'system = "{system}"\nmaster = "implicit"\nstep = 0.01\nstop = 1\n[grid]\n"a.b" = [1.0, "x"]\n',
            6,
            "finite number",
        ),
        (
            'system = "{system}"\nmaster = "implicit"\nstep = 0.01\nstop = 1\n[sample]\nn = 4\n[sample.parameters]\n'
            '"a.b" = {{uniform = [2.0, 1.0]}}\n',
            8,
            "low < high",
        ),
        ('system = "{system}"\nmaster = "implicit"\nstep = 0.03\nstop = 1\n', 4, "positive multiple of the step"),
        (
            'system = "{system}"\nmaster = "implicit"\nstep = 0.01\nstop = 1\n[grid]\n"tire" = {{start = 1, stop = 2, num = 2}}\n',
            6,
            "not a range",
        ),
        (
            'system = "{system}"\nmaster = "implicit"\nstep = 0.01\nstop = 1\n[grid]\n"a.b" = {{start = 1, stop = inf, num = 2}}\n',
            6,
            "finite numbers",
        ),
        (
            (
                'system = "{system}"\nmaster = "implicit"\nstep = 0.01\nstop = 1\n[grid]\n"tire.theta" = [1.0]\n'
                '"tire.thetaX" = [0.5, 1.0]\n'
            ),
            7,
            "tire.thetaX: tire (LuGreLumped) has no parameter or unconnected input 'thetaX'",
        ),
        (
            'system = "{system}"\nmaster = "implicit"\nstep = 0.01\nstop = 1\n[list]\n"car.mass" = [1.0]\n',
            6,
            "car.mass: no component 'car' in OneWheelBraking-LuGreLumped-native.ssp (components: brake, wheel, tire)",
        ),
        (
            'system = "{system}"\nmaster = "implicit"\nstep = 0.01\nstop = 1\n[grid]\n"tire.v" = [1.0]\n',
            6,
            "tire (LuGreLumped) has no parameter or unconnected input 'v'",
        ),  # driven by wheel.v
        (
            (
                'system = "{system}"\nmaster = "implicit"\nstep = 0.01\nstop = 1\n[sample]\nn = 4\n[sample.parameters]\n'
                '"brake.nope" = {{uniform = [1.0, 2.0]}}\n'
            ),
            8,
            "brake (BrakeTorque) has no parameter or unconnected input",
        ),
    ],
)
def test_a_bad_spec_is_one_line_naming_file_and_line(system, tmp_path, capsys, text, line, message):
    spec = tmp_path / "spec.toml"
    spec.write_text(text.format(system=system.as_posix()))
    with pytest.raises(SweepSpecError, match=re.escape(message)) as error:
        read_spec(spec)
    assert str(error.value).startswith(f"{spec}:{line}: ") and "\n" not in str(error.value)
    assert main(["sweep", str(spec), "--out", str(tmp_path / "r.parquet")]) == 2
    assert capsys.readouterr().err.startswith(f"tirefriction: error: {spec}:{line}: ")


def test_an_unknown_name_lists_what_the_component_can_be_given(system, tmp_path):
    """The names listed are the model's declared parameters and its inputs that no connection of
    the system drives (the tire's inputs all are; the wheel's T_drive is not)."""
    from tirefriction.cosim.systems import one_wheel_braking as declaration_of
    from tirefriction.fmi.interface import MODELS

    declaration = declaration_of("LuGreLumped")
    connected = {end for _, end in declaration.connections}
    for component in ("tire", "wheel"):
        model = MODELS[declaration.components[component]]
        expected = sorted(
            [v.name for v in model.parameters]
            + [v.name for v in model.inputs if f"{component}.{v.name}" not in connected]
        )
        spec = write_spec(
            tmp_path,
            system,
            f'system = "{{system}}"\nmaster = "jacobi"\nstep = 0.01\nstop = 1\n[grid]\n"{component}.nope" = [1.0]\n',
        )
        with pytest.raises(SweepSpecError) as error:
            read_spec(spec)
        assert str(error.value).endswith(f"(it has: {', '.join(expected)})")
    assert "T_drive" in expected


def test_a_sweep_whose_every_run_failed_exits_1_and_one_with_failures_warns(system, cluster, tmp_path, capsys):
    """Exit code 1 and one line with the first failure when no run succeeds; a warning line with the
    count when some do (exit code 0)."""
    text = f'system = "{system.as_posix()}"\nmaster = "jacobi"\nstep = 0.01\nstop = 0.1\n[grid]\n"brake.T_max" = {{}}\n'
    spec = tmp_path / "spec.toml"
    spec.write_text(text.format("[-5.0, -6.0]"))
    assert main(["sweep", str(spec), "--out", str(tmp_path / "r.parquet"), "--scheduler", cluster, "--quiet"]) == 1
    captured = capsys.readouterr()
    assert "2 runs, 0 done before, 0 ok, 2 failed" in captured.out
    assert captured.err.count("\n") == 1 and captured.err.startswith(
        "tirefriction: error: every one of the 2 runs failed (run "
    )
    assert "T_max" in captured.err and str(tmp_path / "r.parquet") in captured.err
    spec.write_text(text.format("[-5.0, 800.0, 900.0]"))
    assert main(["sweep", str(spec), "--out", str(tmp_path / "s.parquet"), "--scheduler", cluster, "--quiet"]) == 0
    captured = capsys.readouterr()
    assert "3 runs, 0 done before, 2 ok, 1 failed" in captured.out
    assert captured.err.count("\n") == 1 and captured.err.startswith(
        "tirefriction: warning: 1 of 3 runs failed (run 0: "
    )


@pytest.mark.slow  # 14 to 33 s measured: a LocalCluster started in a subprocess
def test_ctrl_c_ends_a_sweep_with_one_line_and_leaves_it_resumable(system, cluster, tmp_path):
    """SIGINT to the command's process group (Ctrl-C) once runs are done: exit code 130, one line,
    no traceback; the results file holds the runs done and a second call runs only the others."""
    runs = 60
    spec = tmp_path / "spec.toml"
    spec.write_text(
        f'system = "{system.as_posix()}"\nmaster = "implicit"\nstep = 0.01\nstop = 0.2\n[grid]\n'
        f'"tire.theta" = {{start = 0.5, stop = 2.0, num = {runs}}}\n'
    )
    out = tmp_path / "r.parquet"
    code, stderr = interrupted(["sweep", spec, "--out", out, "--workers", "1"], rf"\| [1-9]\d*/{runs} ", tmp_path)
    assert code == 130, stderr
    assert [line for line in stderr.splitlines() if line.strip() and not line.startswith("sweep:")] == [
        "tirefriction: interrupted"
    ]  # and the progress bar's lines (split at its carriage returns)
    rows = pq.read_table(out).to_pylist()
    assert 1 <= len(rows) < runs and all(row["status"] == "ok" for row in rows)
    summary = run_sweep(spec, out, scheduler=cluster, progress=False)
    assert (summary["skipped"], summary["ok"]) == (len(rows), runs - len(rows))
    assert [row["run"] for row in pq.read_table(out).to_pylist()] == list(range(runs))


def test_a_varied_number_wins_over_a_parameter_set_that_holds_it(system, tmp_path):
    """As --set wins over --parameters in cosim: the set first, then the run's numbers."""
    write_ssv(
        tmp_path / "set.ssv", "set", {"theta": 1.0, "sigma0": 181.54}, {v.name: v for v in LUGRE_LUMPED.parameters}
    )
    spec = tmp_path / "spec.toml"
    spec.write_text(
        f'system = "{system.as_posix()}"\nmaster = "jacobi"\nstep = 0.001\nstop = 0.1\n'
        '[grid]\n"tire" = ["set.ssv"]\n"tire.theta" = [0.5, 2.0]\n'
    )
    sweep = read_spec(spec)
    assert [run_parameters(sweep, values, tmp_path) for values in sweep.runs] == [
        {"tire.theta": 0.5, "tire.sigma0": 181.54},
        {"tire.theta": 2.0, "tire.sigma0": 181.54},
    ]


def test_runs_in_threads_of_one_worker_do_not_share_fmus(system):
    """A worker with several threads (dask-jobqueue's default): each thread has its own FMUs."""
    arguments = [(system, "implicit", 0.01, 0.5, 1e-4, k, {"tire.theta": 1.0 + 0.5 * (k % 2)}) for k in range(4)]
    with ThreadPoolExecutor(4) as pool:
        rows = list(pool.map(lambda a: run_one(*a), arguments))
    assert [row["status"] for row in rows] == ["ok"] * 4
    for row, (_, _, _, _, _, _, parameters) in zip(rows, arguments):
        loaded = System.from_ssp(system, parameters)
        try:
            expected = key_numbers(simulate(loaded, "implicit", 0.01, 0.5))
        finally:
            loaded.free()
        assert row["peak_mu"] == expected["peak_mu"] and row["max_slip"] == expected["max_slip"]


def test_results_of_another_version_are_not_resumed(system, tmp_path, monkeypatch):
    spec = write_spec(tmp_path, system)
    sweep = read_spec(spec)
    write_results(tmp_path / "out.parquet", [], sweep)
    monkeypatch.setattr(sweep_module, "__version__", "0.0.0")
    with pytest.raises(SweepSpecError, match="written by tirefriction"):
        run_sweep(spec, tmp_path / "out.parquet", progress=False)


def test_a_swept_system_v0_starts_the_whole_car_rolling_freely(dist, tmp_path):
    """The car's one initial speed through the sweep's own path: a spec varying "system.v0", its
    run parameters, and the worker's system loaded once and then reset for each run."""
    path = dist / "ssp" / "VehicleBraking-LuGreLumpedCorner-ABS-native.ssp"
    if not path.exists():
        pytest.skip("no native FMUs: build_fmu.py could not build them here")
    spec = tmp_path / "spec.toml"
    spec.write_text(
        f'system = "{path.as_posix()}"\nmaster = "jacobi"\nstep = 0.01\nstop = 0.1\n'
        '[list]\n"system.v0" = [15.0, 20.0, 15.0]\n'
    )
    sweep = read_spec(spec)
    try:
        for values in sweep.runs:
            parameters = run_parameters(sweep, values, tmp_path)
            assert parameters == {"system.v0": values[0]}
            outputs = sweep_module._system(path, parameters).output_values()
            assert outputs["vehicle", "v"] == values[0]
            for corner in CORNERS:
                assert outputs[f"corner_{corner}", "omega"] == pytest.approx(values[0] / 0.3, rel=1e-15)
                assert abs(outputs[f"corner_{corner}", "F"]) <= 5e-15 * values[0] * outputs["vehicle", f"Fn_{corner}"]
    finally:
        sweep_module._drop(path)
