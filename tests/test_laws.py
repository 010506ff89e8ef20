"""The Python API of the friction laws (tirefriction.laws) against the model functions, closed forms,
the exact solutions of tests/reference.py, MFeval's Magic Formula and the files the build and
the fit write."""

import doctest
import inspect
import math
import re
import warnings
from pathlib import Path

import numpy as np
import pytest
import reference
from fmu_runner import FMUInstance
from scipy.integrate import quad
from tools.test_tir_files import mfeval_fx0, mfeval_read, reference_pressure

from tirefriction.build import build_named_sets, build_road_presets, fmu_sources
from tirefriction.cosim.ssv import ParameterSetError, write_ssv
from tirefriction.fmi.interface import COMBINED_SLIP_MODELS, FRICTION_MODELS
from tirefriction.fmi.native import HOST_PLATFORM, available_platforms, build_native_fmu
from tirefriction.laws import (
    COMBINED_SLIP_LAWS,
    LAWS,
    Dahl,
    FrictionLawError,
    LuGreDistributed,
    LuGreLumped,
    MagicFormula,
)
from tirefriction.models.dahl import dahl_steady_state
from tirefriction.models.distributed import distributed_lugre_steady_state
from tirefriction.models.distributed2d import distributed_2d_steady_state
from tirefriction.models.kinematics import slip_ratio, speeds_from_slip
from tirefriction.models.lumped import lumped_lugre_steady_state
from tirefriction.models.lumped2d import lumped_2d_steady_state
from tirefriction.models.magic_formula import magic_formula_steady_state
from tirefriction.scenarios import STIFF_TIRE
from tirefriction.tools.fit import fit, road_data, write_fit_ssv
from tirefriction.tools.tir import read_tir

ROOT = Path(__file__).resolve().parents[1]
TIR_FILES = sorted((ROOT / "tests" / "data" / "tir").glob("*.tir"))
EXAMPLE_TIRE = ROOT / "examples" / "data" / "205_60R15.tir"
MODEL_FUNCTIONS = {
    "Dahl": dahl_steady_state,
    "LuGreLumped": lumped_lugre_steady_state,
    "LuGreDistributed": distributed_lugre_steady_state,
    "MagicFormula": magic_formula_steady_state,
}
# operating points off rest: braking, driving, locked, spinning on the spot, backwards
V, OMEGA = np.meshgrid([-10.0, 0.0, 0.5, 5.0, 20.0, 40.0], [-30.0, 0.0, 3.0, 40.0, 66.0, 150.0])
OFF_REST = (V != 0.0) | (OMEGA != 0.0)
V, OMEGA = V[OFF_REST], OMEGA[OFF_REST]


@pytest.mark.parametrize("law", LAWS.values(), ids=LAWS)
def test_the_parameters_their_defaults_and_bounds_are_the_fmus(law):
    declaration = FRICTION_MODELS[law.__name__]
    assert law().parameters == declaration.default_parameters()
    signature = inspect.signature(law).parameters
    assert {name: p.default for name, p in signature.items()} == declaration.default_parameters()
    for variable in declaration.parameters:
        for bound, outside, relation in ((variable.min, -1.0, ">="), (variable.max, 1.0, "<=")):
            if bound is None:
                continue
            value = bound + outside * max(abs(bound), 1.0)
            with pytest.raises(
                FrictionLawError,
                match=rf"^{law.__name__}: {variable.name} = .* must be "
                rf"{relation} {re.escape(f'{bound:g}')}$",
            ):
                law(**{variable.name: value})


def test_unknown_names_non_numbers_and_broken_constraints_are_refused_by_name():
    with pytest.raises(FrictionLawError, match=r"LuGreLumped has no parameter 'beta' \(its parameters: sigma0, "):
        LuGreLumped(beta=1.0)
    with pytest.raises(FrictionLawError, match=r"sigma0 = '40' must be a number"):
        LuGreLumped(sigma0="40")
    with pytest.raises(FrictionLawError, match=r"^LuGreLumped: mu_s = 0.4 must be >= mu_c = 0.5$"):
        LuGreLumped(mu_s=0.4)
    with pytest.raises(FrictionLawError, match=r"^LuGreDistributed: N = 2.5 must be an integer$"):
        LuGreDistributed(N=2.5)
    with pytest.raises(FrictionLawError, match=r"^MagicFormula: mux = PDX1 \+ PDX2\*dfz = .* must be > 0 at Fz = 0"):
        MagicFormula(PDX1=0.1, PDX2=0.5)
    with pytest.raises(FrictionLawError, match=r"^MagicFormula: KPUMIN = 0.0 must be < KPUMAX = 0.0$"):
        MagicFormula(KPUMIN=0.0, KPUMAX=0.0)
    assert LuGreDistributed(N=20.0).parameters["N"] == 20  # an Integer parameter given as a whole float


def test_a_law_reads_back_from_its_repr_and_replace_checks_the_change():
    law = LuGreLumped(sigma0=181.54)
    assert law.parameters == dict(FRICTION_MODELS["LuGreLumped"].default_parameters(), sigma0=181.54)
    assert repr(law) == "LuGreLumped(sigma0=181.54)" and repr(Dahl()) == "Dahl()"
    assert eval(repr(law)) == law != LuGreLumped() and law != LuGreDistributed(sigma0=181.54)
    assert law.replace(mu_c=0.8) == LuGreLumped(sigma0=181.54, mu_c=0.8)
    with pytest.raises(FrictionLawError, match="mu_s = 0.9 must be >= mu_c = 1.0"):
        law.replace(mu_c=1.0)


@pytest.mark.parametrize("law", [LuGreLumped, LuGreDistributed])
def test_the_stiff_tire_is_the_set_the_build_writes(law, tmp_path):
    stiff = law(**STIFF_TIRE)
    assert stiff.parameters["sigma0"] == 181.54
    assert stiff.parameters == dict(FRICTION_MODELS[law.__name__].default_parameters(), **STIFF_TIRE)
    built = {path.name: path for path in build_named_sets(tmp_path)}
    assert law.from_ssv(built[f"stiff-{law.__name__}.ssv"]) == stiff


def test_from_ssv_takes_the_components_prefix_and_leaves_other_components_out(tmp_path):
    declared = {v.name: v for v in FRICTION_MODELS["LuGreLumped"].parameters}
    values = {"tire.sigma0": 181.54, "tire.mu_s": 1.2, "theta": 0.5, "wheel.J": 2.0}
    variables = {name: declared.get(name.rpartition(".")[2], declared["r"]) for name in values}
    path = write_ssv(tmp_path / "tire.ssv", "prefixed", values, variables)
    assert LuGreLumped.from_ssv(path) == LuGreLumped(sigma0=181.54, mu_s=1.2, theta=0.5)
    assert LuGreLumped.from_ssv(path, mu_c=0.7) == LuGreLumped(sigma0=181.54, mu_s=1.2, theta=0.5, mu_c=0.7)
    twice = write_ssv(
        tmp_path / "twice.ssv",
        "twice",
        {"sigma0": 40.0, "tire.sigma0": 50.0},
        variables | {"sigma0": declared["sigma0"], "tire.sigma0": declared["sigma0"]},
    )
    with pytest.raises(FrictionLawError, match="twice.ssv: sigma0 is given twice"):
        LuGreLumped.from_ssv(twice)


def test_from_ssv_refuses_a_set_of_another_model_or_out_of_bounds_naming_the_file(tmp_path):
    dahl = {v.name: v for v in FRICTION_MODELS["Dahl"].parameters}
    other = write_ssv(tmp_path / "dahl.ssv", "dahl", {"sigma0": 40.0, "beta": 2.0}, dahl)
    with pytest.raises(FrictionLawError, match=r"dahl.ssv: LuGreLumped has no parameter 'beta'"):
        LuGreLumped.from_ssv(other)
    low = write_ssv(tmp_path / "low.ssv", "low", {"mu_c": 1e-4}, dahl)
    with pytest.raises(FrictionLawError, match=r"low.ssv: Dahl: mu_c = 0.0001 must be >= 0.001"):
        Dahl.from_ssv(low)
    (tmp_path / "bad.ssv").write_text("<nothing/>")
    with pytest.raises(ParameterSetError, match="bad.ssv:1: <nothing> is not an ssv:ParameterSet"):
        Dahl.from_ssv(tmp_path / "bad.ssv")


@pytest.fixture(scope="module")
def wet_asphalt_fit():
    return fit("LuGreLumped", road_data("wet-asphalt", speeds=(10.0, 25.0)))


def test_from_fit_is_the_fitted_curve_and_the_set_the_fit_writes(wet_asphalt_fit, tmp_path):
    result = wet_asphalt_fit
    law = LuGreLumped.from_fit(result)
    data = result.data
    assert law.parameters == FRICTION_MODELS["LuGreLumped"].own_parameters(result.parameters)
    # the fit's residuals are its model's curve minus the data, evaluated point by point
    np.testing.assert_allclose(
        law.steady_mu_at(data.v, data.omega, data.Fn), data.mu + result.residuals, rtol=0, atol=1e-15
    )
    np.testing.assert_array_equal(law.steady_mu(data.slip, data.speeds, data.Fn), result.curve(data.v, data.omega))
    assert LuGreLumped.from_ssv(write_fit_ssv(result, tmp_path / "fit.ssv")) == law  # r: the default 0.3 both
    (preset,) = build_road_presets(tmp_path, {("wet-asphalt", "LuGreLumped"): result})  # roads/<road>-<Model>.ssv
    assert preset.name == "wet-asphalt-LuGreLumped.ssv" and LuGreLumped.from_ssv(preset) == law
    with pytest.raises(FrictionLawError, match="a fit of LuGreLumped, not of Dahl: use LuGreLumped.from_fit"):
        Dahl.from_fit(result)


@pytest.mark.parametrize("law", LAWS.values(), ids=LAWS)
def test_the_steady_state_is_the_model_functions_on_arrays(law):
    p = law().parameters
    for Fn in (500.0, 4000.0, 12000.0):
        expected = [
            MODEL_FUNCTIONS[law.__name__](v, omega, **p, **({"Fn": Fn} if law is MagicFormula else {}))
            for v, omega in zip(V, OMEGA)
        ]
        np.testing.assert_array_equal(law().steady_mu_at(V, OMEGA, Fn), expected)
        np.testing.assert_array_equal(law().steady_mu_at(V, OMEGA, -Fn), 0.0)  # a lifted wheel
    assert law().steady_mu_at(0.0, 0.0, 4000.0) == 0.0  # at rest


def test_the_steady_state_closed_forms():
    vr = 0.3 * OMEGA - V
    np.testing.assert_array_equal(Dahl(mu_c=0.7).steady_mu_at(V, OMEGA, 1.0), 0.7 * np.sign(vr))
    p = dict(STIFF_TIRE, kappa=6.0, sigma2=0.01, theta=1.3, alpha=0.8, sigma1=50.0)
    g = p["mu_c"] + (p["mu_s"] - p["mu_c"]) * np.exp(-(np.abs(vr / p["v_s"]) ** p["alpha"]))
    a = p["theta"] * p["sigma0"] * np.abs(vr) / g + p["kappa"] * np.abs(0.3 * OMEGA)
    z_ss = np.divide(vr, a, out=np.zeros_like(vr), where=a > 0.0)
    Fn = 3000.0
    # F_ss = Fn*(sigma0*z_ss + sigma2*vr), sigma1 drops out with dz/dt = 0
    np.testing.assert_allclose(
        LuGreLumped(**p).steady_mu_at(V, OMEGA, Fn) * Fn,
        Fn * (p["sigma0"] * z_ss + p["sigma2"] * vr),
        rtol=1e-14,
        atol=1e-12,
    )
    distributed = LuGreDistributed(**STIFF_TIRE)
    q = distributed.parameters
    rolling, locked = (vr != 0.0) & (OMEGA != 0.0), OMEGA == 0.0
    exact = [reference.distributed_steady_state(v, omega, q) for v, omega in zip(V[rolling], OMEGA[rolling])]
    np.testing.assert_allclose(distributed.steady_mu_at(V[rolling], OMEGA[rolling], 1.0), exact, rtol=1e-12, atol=1e-15)
    # a locked wheel: every bristle at its sliding deflection, sgn(vr)*g(vr)/theta + sigma2*vr
    g = q["mu_c"] + (q["mu_s"] - q["mu_c"]) * np.exp(-(np.abs(vr[locked] / q["v_s"]) ** q["alpha"]))
    np.testing.assert_allclose(
        distributed.steady_mu_at(V[locked], 0.0, 1.0),
        np.sign(vr[locked]) * g / q["theta"] + q["sigma2"] * vr[locked],
        rtol=1e-14,
    )


@pytest.mark.parametrize("law", LAWS.values(), ids=LAWS)
def test_slip_and_speed_broadcast_and_equal_the_scalar_loop(law):
    slips, speeds, loads = np.linspace(-1.0, 0.95, 9)[:, None], np.array([0.5, 5.0, 30.0]), np.array([[[2e3]], [[6e3]]])
    forces = law().steady_force(slips, speeds, loads)
    assert forces.shape == (2, 9, 3)
    r = law().parameters["r"]
    for (i, j, k), F in np.ndenumerate(forces):
        s, u, Fn = slips[j, 0], speeds[k], loads[i, 0, 0]
        assert law().steady_force(s, u, Fn) == F and isinstance(law().steady_force(s, u, Fn), float)
        v, omega = speeds_from_slip(abs(s), u, r, braking=s <= 0.0)
        model = MODEL_FUNCTIONS[law.__name__](
            v, omega, **law().parameters, **({"Fn": Fn} if law is MagicFormula else {})
        )
        assert F == Fn * model
        assert law().steady_mu(s, u, Fn) == model


def test_the_signed_slip_is_the_seeds_with_the_sign_of_vr():
    law = LuGreLumped(r=0.32)
    slips = np.linspace(-1.0, 1.0, 21)
    v, omega = law.wheel_speeds(slips, 20.0)
    assert [slip_ratio(a, b, 0.32) for a, b in zip(v, omega)] == pytest.approx(np.abs(slips), abs=1e-15)
    assert np.all(np.sign(0.32 * omega - v) == np.sign(slips))
    np.testing.assert_allclose(np.where(slips <= 0.0, v, 0.32 * omega), 20.0, rtol=1e-15)


def _times(seed: int, count: int, shortest: float, longest: float) -> np.ndarray:
    return np.concatenate(([0.0], np.cumsum(np.random.default_rng(seed).uniform(shortest, longest, count))))


def _held_step_inputs(times: np.ndarray, r: float = 0.3) -> tuple:
    """v = 20 m/s; the wheel rolls freely, then brakes at slip 0.1 from t = 0.05 s and 0.4 from
    0.15 s; the load steps from 4 kN to 5 kN at 0.1 s."""
    slip = np.where(times < 0.05, 0.0, np.where(times < 0.15, 0.1, 0.4))
    return np.full(times.size, 20.0), 20.0 * (1.0 - slip) / r, np.where(times < 0.1, 4000.0, 5000.0)


@pytest.mark.parametrize(
    "law, run",
    [
        (LuGreLumped(), reference.lumped_run),
        (LuGreLumped(**STIFF_TIRE, kappa=6.0, v_d=2.0), reference.lumped_run),
        (Dahl(), reference.dahl_run_beta1),
        (Dahl(sigma0=400.0), reference.dahl_run_beta1),
    ],
    ids=["lumped", "lumped-stiff", "dahl", "dahl-stiff"],
)
def test_simulate_is_the_exact_solution_for_held_inputs(law, run):
    times = _times(1, 60, 1e-4, 1e-2)
    v, omega, Fn = _held_step_inputs(times)
    result = law.simulate(times, v, omega, Fn)
    exact = run(list(zip(np.diff(times), v, omega, Fn)), law.parameters)
    # the models' own guarantee (tests/models/test_lumped.py, test_dahl.py): 1e-9 relative, 1e-10 N/N absolute
    np.testing.assert_allclose(result.F[1:], [row[1] for row in exact], rtol=1e-9, atol=1e-10 * 5000.0)
    np.testing.assert_allclose(result.F_mean, [row[2] for row in exact], rtol=1e-9, atol=1e-10 * 5000.0)
    assert result.state == pytest.approx(exact[-1][0], rel=1e-9)
    assert result.F[0] == law.force(law.initial_state(), v[0], omega[0], Fn[0])
    state, F_mean = law.step(law.initial_state(), v[0], omega[0], Fn[0], times[1])
    assert (state, F_mean) == (law.simulate(times[:2], v[0], omega[0], Fn[0]).state, result.F_mean[0])


def test_simulate_the_distributed_patch_is_the_exact_pde_solution():
    # every step is longer than the resolution L/N (the belt moves >= 18 mm in 1 ms; L/N = 2.5 mm):
    # exact, as in tests/models/test_distributed.py
    law = LuGreDistributed()
    times = _times(2, 40, 1e-3, 1e-2)
    v, omega, _ = _held_step_inputs(times)
    result = law.simulate(times, v, omega, 4000.0)
    exact = reference.ExactPatch(list(zip(np.diff(times), v, omega)), law.parameters)
    for k in range(times.size - 1):
        assert result.F[k + 1] == pytest.approx(4000.0 * exact.force(k), rel=1e-11, abs=4000.0 * 1e-13)
        assert result.F_mean[k] == pytest.approx(4000.0 * exact.mean_force(k), rel=1e-11, abs=4000.0 * 1e-13)


def test_simulate_the_magic_formula_is_the_exact_relaxation_with_mfevals_force():
    with pytest.warns(UserWarning, match="the relaxation length is the FMU's default"):
        law = MagicFormula.from_tir(EXAMPLE_TIRE)
    tire = mfeval_read(EXAMPLE_TIRE)
    times = _times(3, 30, 1e-4, 2e-2)
    v, omega, Fn = _held_step_inputs(times, law.parameters["r"])
    sigma, r = law.parameters["relaxation_length"], law.parameters["r"]
    result = law.simulate(times, v, omega, Fn)
    u = 0.0
    for k, h in enumerate(np.diff(times)):
        vr, a = r * omega[k] - v[k], abs(v[k]) / sigma  # du/dt = vr - a*u, held

        def force(t, u0=u, vr=vr, a=a, Fz=Fn[k]):
            deflection = vr / a + (u0 - vr / a) * math.exp(-a * t)
            return mfeval_fx0(tire, deflection / sigma, Fz, tire["NOMPRES"], epsilonx=0.0)

        u = vr / a + (u - vr / a) * math.exp(-a * h)
        peak = tire["PDX1"] * Fn[k]
        assert result.F[k + 1] == pytest.approx(force(h), abs=1e-10 * peak)
        assert result.F_mean[k] == pytest.approx(quad(force, 0.0, h, epsabs=0.0, epsrel=1e-13)[0] / h, abs=1e-10 * peak)
    assert result.state == pytest.approx(u, rel=1e-12)


@pytest.fixture(scope="module")
def native_fmus(tmp_path_factory) -> dict:
    """The C FMUs of the four laws, for this machine only (none without its compiler, as in the build)."""
    if HOST_PLATFORM not in available_platforms():
        pytest.skip(f"no C compiler for {HOST_PLATFORM}: the native FMUs are not built")
    out = tmp_path_factory.mktemp("native")
    return {
        name: build_native_fmu(FRICTION_MODELS[name], fmu_sources() / "native", out, [HOST_PLATFORM]) for name in LAWS
    }


NATIVE_CASES = {
    "Dahl": Dahl(sigma0=100.0, beta=2.0),
    "LuGreLumped": LuGreLumped(**STIFF_TIRE, kappa=6.0, v_d=2.0),
    "LuGreDistributed": LuGreDistributed(pressure=1, N=20, L=0.2),
    "MagicFormula": MagicFormula.from_tir(
        ROOT / "tests" / "data" / "tir" / "MagicFormula61_Parameters.tir", relaxation_length=0.3
    ),
}  # MF 6.1: the pressure terms


@pytest.mark.parametrize("name", NATIVE_CASES)
def test_simulate_gives_the_native_fmus_numbers(native_fmus, name):
    """The C implementation of the same declaration, driven through FMI with the law's parameters and
    the same held inputs: F and F_mean agree to 1e-12, as native and Python do on the shared vectors
    (tests/fmi/test_native.py)."""
    law = NATIVE_CASES[name]
    times = _times(4, 40, 1e-4, 1e-2)
    v, omega, Fn = _held_step_inputs(times, law.parameters["r"])
    result = law.simulate(times, v, omega, Fn)
    fmu = FMUInstance(native_fmus[name], parameters=law.parameters, inputs={"v": v[0], "omega": omega[0], "Fn": Fn[0]})
    try:
        F, F_mean = fmu.get("F"), []
        for k, h in enumerate(np.diff(times)):
            outputs = fmu.step(h, v=v[k], omega=omega[k], Fn=Fn[k])
            F.append(outputs["F"])
            F_mean.append(outputs["F_mean"])
    finally:
        fmu.free()
    np.testing.assert_allclose(result.F, F, rtol=1e-12, atol=1e-12 * 5000.0)
    np.testing.assert_allclose(result.F_mean, F_mean, rtol=1e-12, atol=1e-12 * 5000.0)


@pytest.mark.parametrize("path", TIR_FILES, ids=[p.name for p in TIR_FILES])
def test_from_tir_is_mfevals_magic_formula_on_every_file(path):
    changes = {}
    if (
        path.name == "HMMWV_Pac02Tire.tir"
    ):  # its own FZMAX lies beyond the loads where its Kx > 0: refused, as the FMU does
        with pytest.raises(
            FrictionLawError,
            match=rf"^{re.escape(str(path))}: MagicFormula: Kx/Fz = .* must be > 0 "
            r"at Fz = FZMAX = 78750.0 N",
        ):
            MagicFormula.from_tir(path)
        coefficients = read_tir(path).coefficients  # Kx > 0 up to dfz = -PKX1/PKX2
        changes = {"FZMAX": 0.9 * coefficients["FNOMIN"] * (1.0 - coefficients["PKX1"] / coefficients["PKX2"])}
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        law = MagicFormula.from_tir(path, **changes)
    assert [str(w.message) for w in caught] == list(read_tir(path).warnings)
    p, tire = law.parameters, mfeval_read(path)
    pressure = reference_pressure(path.name) if read_tir(path).pressure else tire["NOMPRES"]
    top = min(p["FZMAX"], tire["FZMAX"])
    slips = np.linspace(max(p["KPUMIN"], -1.0), p["KPUMAX"] / (1.0 + p["KPUMAX"]), 41)
    kappa = np.where(slips <= 0.0, slips, slips / (1.0 - slips))  # vr/v of the signed slip
    for Fz in np.linspace(max(p["FZMIN"], 0.05 * top), top, 4):
        exact = np.array([mfeval_fx0(tire, k, Fz, pressure, epsilonx=0.0) for k in kappa])
        ours = law.steady_force(slips, tire["LONGVL"], Fz)
        assert np.max(np.abs(ours - exact)) <= 1e-10 * np.max(np.abs(exact)), Fz


def test_bad_inputs_and_times_are_refused_by_name():
    law = LuGreLumped()
    with pytest.raises(FrictionLawError, match=r"^LuGreLumped: input v = 6000.0 must be <= 1000$"):
        law.steady_force(-0.1, np.array([10.0, 6000.0]), 4000.0)
    with pytest.raises(FrictionLawError, match=r"^LuGreLumped: input omega = 20000.0 must be <= 10000$"):
        law.steady_mu_at(20.0, np.array([60.0, 2e4]), 4000.0)
    with pytest.raises(FrictionLawError, match=r"^LuGreLumped: input Fn = nan must be finite$"):
        law.steady_mu_at(20.0, 60.0, math.nan)
    with pytest.raises(FrictionLawError, match=r"^LuGreLumped: the step h = 0.0 must be > 0 and finite$"):
        law.step(0.0, 20.0, 60.0, 4000.0, 0.0)
    with pytest.raises(FrictionLawError, match=r"^LuGreLumped: v must be a number here \(one state, one step\)"):
        law.force(0.0, np.array([20.0, 21.0]), 60.0, 4000.0)
    with pytest.raises(FrictionLawError, match=r"^LuGreLumped: h must be a number here"):
        law.step(0.0, 20.0, 60.0, 4000.0, np.array([1e-3, 2e-3]))
    with pytest.raises(FrictionLawError, match=r"^LuGreLumped: input v = 2000.0 must be <= 1000$"):
        law.simulate([0.0, 0.1], [20.0, 2000.0], 60.0, 4000.0)
    with pytest.raises(
        FrictionLawError,
        match=r"^times must be finite and increasing: times\[2\] = 0.1 after "
        r"times\[1\] = 0.1$",
    ):
        law.simulate([0.0, 0.1, 0.1], 20.0, 60.0, 4000.0)
    with pytest.raises(FrictionLawError, match=r"^omega has 2 samples for 3 times"):
        law.simulate([0.0, 0.1, 0.2], 20.0, [60.0, 60.0], 4000.0)


def test_the_python_api_page_runs_as_shown(tmp_path, monkeypatch):
    """Every code block of docs/python-api.md, run as a doctest where a user runs it: the repository
    root after the build (the named sets in dist/sets)."""
    page = ROOT / "docs" / "python-api.md"
    build_named_sets(tmp_path / "dist")
    (tmp_path / "examples").symlink_to(ROOT / "examples")
    monkeypatch.chdir(tmp_path)
    text = re.sub(r"^```.*$", "", page.read_text(), flags=re.MULTILINE)  # a fence ends the output before it
    test = doctest.DocTestParser().get_doctest(text, {}, page.name, str(page), 0)
    runner = doctest.DocTestRunner(optionflags=doctest.NORMALIZE_WHITESPACE)
    failures, tried = runner.run(test)
    assert failures == 0 and tried >= 40
    figures = re.findall(r"!\[[^]]*\]\(([^)]+)\)", page.read_text())
    assert figures and all((page.parent / figure).is_file() for figure in figures)


def test_a_state_the_law_cannot_have_is_refused():
    with pytest.raises(FrictionLawError, match=r"^LuGreLumped: nan is not a state of this law"):
        LuGreLumped().step(math.nan, 20.0, 60.0, 4000.0, 1e-3)
    patch = LuGreDistributed().initial_state()
    with pytest.raises(FrictionLawError, match=r"^LuGreDistributed: 0.0 is not a state of this law"):
        LuGreDistributed().simulate([0.0, 1e-3], 20.0, 60.0, 4000.0, state=0.0)
    with pytest.raises(FrictionLawError, match=r"^Dahl: PatchState\(.*\) is not a state of this law"):
        Dahl().force(patch, 20.0, 60.0, 4000.0)
    assert LuGreDistributed(N=1).step(patch, 20.0, 60.0, 4000.0, 1e-3)[0] != patch


# each combined-slip law, its steady-state model function and parameters with its own regimes at work
COMBINED_SLIP_CASES = {
    "LuGreLumped2D": (lumped_2d_steady_state, {"sigma0_y": 30.0, "kappa": 2.0}),
    "LuGreDistributed2D": (distributed_2d_steady_state, {"sigma0_y": 30.0, "pressure": 3}),
}


@pytest.mark.parametrize("name", COMBINED_SLIP_LAWS)
def test_the_combined_slip_law_is_its_fmus_declaration(name):
    """A combined-slip law's keyword parameters, defaults and bounds are the FMU's, as for the 1D laws."""
    declaration, law = COMBINED_SLIP_MODELS[name], COMBINED_SLIP_LAWS[name]
    assert law().parameters == declaration.default_parameters()
    signature = inspect.signature(law).parameters
    assert {key: p.default for key, p in signature.items()} == declaration.default_parameters()
    with pytest.raises(FrictionLawError, match=rf"^{name}: mu_s_y = 0.4 must be >= mu_c_y = 0.5$"):
        law(mu_s_y=0.4)
    with pytest.raises(FrictionLawError, match=rf"^{name}: input v_y = 2000.0 must be <= 1000$"):
        law().steady_forces(20.0, 2000.0, 66.0, 4000.0)
    with pytest.raises(FrictionLawError, match=r"^v_y has 2 samples for 3 times"):
        law().simulate([0.0, 0.01, 0.02], 20.0, [0.0, 1.0], 66.0, 4000.0)


@pytest.mark.parametrize("name", COMBINED_SLIP_LAWS)
def test_the_combined_slip_steady_state_is_the_model_function_on_arrays(name):
    """Arrays broadcast against the scalar model function times the load; no force at Fn <= 0 or at rest."""
    steady_state, parameters = COMBINED_SLIP_CASES[name]
    law = COMBINED_SLIP_LAWS[name](**parameters)
    angles = np.radians(np.linspace(-10.0, 10.0, 7))[:, None]
    v, v_y, omega, Fn = 20.0 * np.cos(angles), -20.0 * np.sin(angles), np.array([[50.0, 66.0, 70.0]]), 4000.0
    forces = law.steady_forces(v, v_y, omega, Fn)
    for i, j in np.ndindex(forces.Fx.shape):
        expected = steady_state(float(v[i, 0]), float(v_y[i, 0]), float(omega[0, j]), **law.parameters)
        assert (forces.Fx[i, j], forces.Fy[i, j], forces.Mz[i, j]) == tuple(Fn * f for f in expected)
    assert law.steady_forces(20.0, -1.0, 66.0, -10.0) == (0.0, 0.0, 0.0)
    assert law.steady_forces(0.0, 0.0, 0.0, 4000.0) == (0.0, 0.0, 0.0)


@pytest.mark.parametrize("name", COMBINED_SLIP_LAWS)
def test_the_combined_slip_simulation_gives_the_native_fmus_numbers(tmp_path, name):
    """The C implementation through FMI with the law's parameters and the same held inputs: every
    force and mean to 1e-12 of the largest, as on the shared vectors (tests/fmi/test_native.py)."""
    if HOST_PLATFORM not in available_platforms():
        pytest.skip(f"no C compiler for {HOST_PLATFORM}: the native FMUs are not built")
    path = build_native_fmu(COMBINED_SLIP_MODELS[name], fmu_sources() / "native", tmp_path, [HOST_PLATFORM])
    law = COMBINED_SLIP_LAWS[name](sigma0_y=30.0, mu_c_y=0.45, mu_s_y=0.8, v_d=2.0)
    times = _times(5, 40, 1e-4, 1e-2)
    v, omega, Fn = _held_step_inputs(times, law.parameters["r"])
    v_y = np.where(times < 0.08, -1.0, 1.5)  # a slip angle of 2.9 deg, then -4.3 deg
    result = law.simulate(times, v, v_y, omega, Fn)
    inputs = {"v": v[0], "v_y": v_y[0], "omega": omega[0], "Fn": Fn[0]}
    fmu = FMUInstance(path, parameters=law.parameters, inputs=inputs)
    try:
        rows = [[fmu.get(key)[0] for key in ("Fx", "Fy", "Mz")]]
        means = []
        for k, h in enumerate(np.diff(times)):
            out = fmu.step(h, v=v[k], v_y=v_y[k], omega=omega[k], Fn=Fn[k])
            rows.append([out["Fx"], out["Fy"], out["Mz"]])
            means.append([out["Fx_mean"], out["Fy_mean"], out["Mz_mean"]])
    finally:
        fmu.free()
    rows, means = np.array(rows), np.array(means)
    for k, name in enumerate(("Fx", "Fy", "Mz")):
        scale = 1e-12 * np.max(np.abs(rows[:, k]))
        np.testing.assert_allclose(getattr(result, name), rows[:, k], rtol=1e-12, atol=scale)
        np.testing.assert_allclose(getattr(result, f"{name}_mean"), means[:, k], rtol=1e-12, atol=scale)
