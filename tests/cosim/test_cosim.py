"""Co-simulation of the one-wheel braking systems against the monolithic reference."""

import numpy as np
import pytest
from fmpy.ssp.simulation import simulate_ssp
from fmpy.ssp.ssd import read_ssd
from fmu_runner import cosimulate

from tirefriction.cosim.masters import ImplicitMaster, simulate, write_csv
from tirefriction.cosim.monolithic import one_wheel_braking
from tirefriction.cosim.system import CosimulationError, System
from tirefriction.fmi.interface import FRICTION_MODELS, ONE_WHEEL
from tirefriction.scenarios import STIFF_TIRE

FRICTIONS = ["Dahl", "LuGreLumped", "LuGreDistributed", "MagicFormula"]
BRISTLES = FRICTIONS[:3]  # the models of the stiff parameter set
STIFF = STIFF_TIRE
START = ONE_WHEEL.default_parameters()
V0, OMEGA0 = START["v0"], START["v0"] / START["r"]  # the one-wheel system's start (slip0 = 0)


def tire_parameters(friction, parameters):
    return FRICTION_MODELS[friction].own_parameters(parameters)


def run(ssp, master, h, stop=2.0, parameters=None, **options):
    return cosimulate(ssp, master, h, stop, {f"tire.{k}": v for k, v in (parameters or {}).items()}, **options)


@pytest.mark.parametrize("friction", FRICTIONS)
def test_ssp_files_are_valid_and_run_in_fmpy(ssp_paths, friction):
    ssd = read_ssd(str(ssp_paths[friction]), validate=True)
    assert [e.name for e in ssd.system.elements] == ["brake", "wheel", "tire"]
    h = 1e-4
    result = simulate_ssp(str(ssp_paths[friction]), stop_time=0.3, step_size=h)
    # fmpy's loop is Jacobi, starts every connector at 0 and labels the values after a step
    # with the step's start time: compare at the step's end time with the reference
    ours = run(ssp_paths[friction], "jacobi", h, stop=0.3)
    reference = one_wheel_braking(friction, 0.3, ours["time"])
    n = min(result.size, reference["time"].size - 1)
    assert np.max(np.abs(result["wheel.v"][:n] - reference["v"][1 : n + 1])) < 1e-3 * V0
    assert np.max(np.abs(result["wheel.omega"][:n] - reference["omega"][1 : n + 1])) < 1e-2 * OMEGA0
    assert np.max(np.abs(result["wheel.omega"][:n] - ours["wheel.omega"][1 : n + 1])) < 1e-3 * OMEGA0


@pytest.mark.parametrize(
    "friction, parameters",
    [(f, {}) for f in FRICTIONS] + [(f, STIFF) for f in BRISTLES],
    ids=[f"{f}-default" for f in FRICTIONS] + [f"{f}-stiff" for f in BRISTLES],
)
def test_implicit_master_at_10_ms_meets_the_targets(ssp_paths, friction, parameters):
    parameters = tire_parameters(friction, parameters)
    result = run(ssp_paths[friction], "implicit", 0.01, parameters=parameters)
    reference = one_wheel_braking(friction, 2.0, result["time"], parameters)
    assert np.array_equal(reference["time"], result["time"])
    assert np.max(np.abs(result["wheel.v"] - reference["v"])) <= 1e-3 * V0
    assert np.max(np.abs(result["wheel.omega"] - reference["omega"])) <= 1e-2 * OMEGA0


def test_implicit_master_at_1_ms_is_ten_times_tighter(ssp_paths):
    result = run(ssp_paths["LuGreLumped"], "implicit", 0.001)
    reference = one_wheel_braking("LuGreLumped", 2.0, result["time"])
    assert np.max(np.abs(result["wheel.v"] - reference["v"])) <= 1e-4 * V0
    assert np.max(np.abs(result["wheel.omega"] - reference["omega"])) <= 1e-3 * OMEGA0


def test_lock_and_unlock(ssp_paths):
    # stiff road: the wheel locks, then at low speed the static friction (mu_s) exceeds the
    # brake and it turns again
    result = run(ssp_paths["LuGreDistributed"], "implicit", 0.01, parameters=STIFF)
    reference = one_wheel_braking("LuGreDistributed", 2.0, result["time"], STIFF)
    locked = reference["omega"] == 0.0
    assert locked.any() and (~locked[np.argmax(locked) :]).any()  # locks, then turns again
    assert np.array_equal(result["wheel.omega"] == 0.0, locked)  # locked at the same steps, exactly


def test_initialization_and_time_grid(ssp_paths):
    result = run(ssp_paths["LuGreLumped"], "gauss-seidel", 0.001, stop=0.1)
    first = result[0]
    assert (first["wheel.v"], first["wheel.omega"], first["wheel.Fn"]) == (V0, OMEGA0, 350.0 * 9.81)
    assert first["tire.vr"] == pytest.approx(0.0, abs=1e-14)  # the tire saw the wheel's outputs
    assert np.array_equal(result["time"], np.arange(101) * 0.001)  # t_k = k*h, no drift


def test_jacobi_and_gauss_seidel_converge_at_small_steps(ssp_paths):
    for master in ("jacobi", "gauss-seidel"):
        result = run(ssp_paths["Dahl"], master, 1e-4, stop=0.6)
        reference = one_wheel_braking("Dahl", 0.6, result["time"])
        assert np.max(np.abs(result["wheel.omega"] - reference["omega"])) < 1e-2 * OMEGA0


def test_error_control_halves_steps_and_gains_accuracy(ssp_paths):
    errors = {}
    for rtol in (1e-4, 1e-6):
        system = System.from_ssp(ssp_paths["LuGreLumped"])
        master = ImplicitMaster(system, rtol=rtol)
        times = np.arange(61) * 0.01
        omega = [system.output_values()["wheel", "omega"]]
        for t in times[:-1]:
            master.step(t, 0.01)
            omega.append(system.output_values()["wheel", "omega"])
        system.free()
        reference = one_wheel_braking("LuGreLumped", 0.6, times)
        errors[rtol] = (np.max(np.abs(np.array(omega) - reference["omega"])), master.halvings)
    assert errors[1e-6][1] > errors[1e-4][1]  # more halvings at the tighter tolerance
    assert errors[1e-6][0] < 0.1 * errors[1e-4][0]


def test_non_convergence_is_an_error_not_a_wrong_answer(ssp_paths):
    system = System.from_ssp(ssp_paths["LuGreLumped"])
    try:
        master = ImplicitMaster(system, max_iterations=1, max_halvings=0)
        with pytest.raises(CosimulationError, match="no convergence|local error"):
            for k in range(100):
                master.step(k * 0.01, 0.01)
    finally:
        system.free()


def test_restart_from_a_saved_state(ssp_paths, tmp_path):
    whole = run(ssp_paths["LuGreDistributed"], "implicit", 0.01, stop=1.0)
    first = System.from_ssp(ssp_paths["LuGreDistributed"])
    simulate(first, "implicit", 0.01, 0.5)
    saved = first.serialize_state()
    first.free()
    second = System.from_ssp(ssp_paths["LuGreDistributed"])
    second.restore_serialized_state(saved)
    rest = simulate(second, "implicit", 0.01, 1.0, start_time=0.5)
    second.free()
    np.testing.assert_allclose(rest["time"], whole["time"][50:], rtol=0, atol=1e-12)
    # the interface iteration restarts (a fresh Jacobian): equal to its convergence tolerance
    np.testing.assert_allclose(rest["wheel.omega"], whole["wheel.omega"][50:], rtol=1e-7, atol=1e-7)
    np.testing.assert_allclose(rest["wheel.v"], whole["wheel.v"][50:], rtol=1e-8)


def test_results_as_structured_array_and_csv(ssp_paths, tmp_path):
    result = run(ssp_paths["Dahl"], "implicit", 0.01, stop=0.1)
    assert result.dtype.names[0] == "time"
    assert {"wheel.v", "wheel.omega", "wheel.Fn", "tire.F", "tire.F_mean", "brake.T_brake"} <= set(result.dtype.names)
    write_csv(result, tmp_path / "r.csv")
    table = np.genfromtxt(tmp_path / "r.csv", delimiter=",", names=True)
    assert np.array_equal(table["wheelomega"], result["wheel.omega"])  # 17 digits round-trip


def test_bad_system_inputs(ssp_paths, tmp_path):
    with pytest.raises(CosimulationError, match="no such file"):
        System.from_ssp(tmp_path / "missing.ssp")
    (tmp_path / "bad.ssp").write_text("not a zip")
    with pytest.raises(CosimulationError, match="not a valid SSP"):
        System.from_ssp(tmp_path / "bad.ssp")
    with pytest.raises(CosimulationError, match="unknown variable 'nope'"):
        System.from_ssp(ssp_paths["Dahl"], {"tire.nope": 1.0})
    with pytest.raises(CosimulationError, match="sigma0 = -1.0 must be >= 0.001"):
        System.from_ssp(ssp_paths["Dahl"], {"tire.sigma0": -1.0})


@pytest.mark.parametrize("tire", ["native", "python"])
def test_mixed_native_and_python_fmus(dist, tmp_path, tire):
    """A native tire with the pythonfmu wheel and brake, and the other way round, in one system."""
    from tirefriction.cosim.ssp import write_one_wheel_braking

    if not (dist / "native").is_dir():
        pytest.skip("no native FMUs: build_fmu.py could not build them here")
    wheel = "python" if tire == "native" else "native"
    fmus = {name: dist / wheel / f"{name}.fmu" for name in ("OneWheel", "BrakeTorque")}
    fmus["LuGreLumped"] = dist / tire / "LuGreLumped.fmu"
    ssp = write_one_wheel_braking(tmp_path, fmus, "LuGreLumped", "mixed")
    result = run(ssp, "implicit", 0.01)
    reference = one_wheel_braking("LuGreLumped", 2.0, result["time"])
    assert np.max(np.abs(result["wheel.v"] - reference["v"])) <= 1e-3 * V0
    assert np.max(np.abs(result["wheel.omega"] - reference["omega"])) <= 1e-2 * OMEGA0
