"""Distributed LuGre: the material-node patch against the exact solution of the PDE.

References: the closed-form steady state (mpmath), the closed-form response from rest (checked
against quadrature here), and reference.ExactPatch, the solution by characteristics for any held
input history (no grid).
"""

import math

import mpmath as mp
import numpy as np
import pytest
import reference

from tirefriction.fmi.interface import LUGRE_DISTRIBUTED
from tirefriction.models.distributed import (
    PatchState,
    distributed_lugre_friction,
    distributed_lugre_response_from_rest,
    distributed_lugre_steady_state,
    distributed_lugre_step,
    patch_at_rest,
    patch_profile,
    patch_state_from_json,
    patch_state_to_json,
    patch_state_valid,
    segment_capacity,
)
from tirefriction.models.kinematics import speeds_from_slip, stribeck
from tirefriction.scenarios import STIFF_TIRE

DEFAULT = LUGRE_DISTRIBUTED.default_parameters()
STIFF = dict(DEFAULT, **STIFF_TIRE)
SLIPS = [s for s in np.round(np.linspace(-0.9, 0.9, 19), 12) if s != 0.0]


def run(steps, p, state=None):
    """[(F/Fn at the end, F/Fn step mean)] per held step [(h, v, omega), ...] and the final state."""
    state = patch_at_rest(p["L"]) if state is None else state
    rows = []
    for h, v, omega in steps:
        state, mu_mean = distributed_lugre_step(state, v, omega, h, **p)
        rows.append((distributed_lugre_friction(state, v, omega, **p)[1], mu_mean))
    return rows, state


def pointwise_error(rows, exact, indices):
    """max |F - F_exact| / max(|F_exact|, 0.05) over the given steps (F/Fn, end of step)."""
    return max(abs(rows[k][0] - exact.force(k)) / max(abs(exact.force(k)), 0.05) for k in indices)


@pytest.mark.parametrize("p", [DEFAULT, STIFF], ids=["default", "stiff"])
@pytest.mark.parametrize("braking", [True, False], ids=["braking-formula", "driving-formula"])
@pytest.mark.parametrize("speed", [1.0, 5.0, 20.0, 40.0])
def test_steady_state_is_the_closed_form_at_any_N(p, braking, speed):
    for N in (1, 7, 100):
        for slip in SLIPS:
            v, omega = speeds_from_slip(slip, speed, p["r"], braking)
            rows, _ = run([(0.001, v, omega), (1e3, v, omega)], dict(p, N=N))
            steady = reference.distributed_steady_state(v, omega, p)
            # exact: only rounding of a few terms of size <= mu_s
            assert rows[-1][0] == pytest.approx(steady, rel=1e-12, abs=1e-15)
            assert distributed_lugre_steady_state(v, omega, **p) == pytest.approx(steady, rel=1e-12, abs=1e-15)


def test_response_from_rest_closed_form_against_quadrature():
    for v, omega in [(20.0, 60.0), (20.0, 70.0), (5.0, 0.0), (30.0, 40.0)]:
        for t in [1e-4, 2e-3, 0.01, 0.02, 0.5]:
            exact = reference.distributed_from_rest(t, v, omega, DEFAULT)
            closed = distributed_lugre_response_from_rest(t, v, omega, **DEFAULT)[1]
            assert closed == pytest.approx(exact, rel=1e-11, abs=1e-13)


def test_exact_patch_reference_against_the_closed_form_from_rest():
    for v, omega in [(20.0, 60.0), (25.0, 25.0 * 0.98 / 0.3)]:
        exact = reference.ExactPatch([(0.002, v, omega)] * 10, DEFAULT)
        for k in (0, 4, 9):
            closed = distributed_lugre_response_from_rest(0.002 * (k + 1), v, omega, **DEFAULT)[1]
            assert exact.force(k) == pytest.approx(closed, rel=1e-13)


@pytest.mark.parametrize("p", [DEFAULT, STIFF], ids=["default", "stiff"])
@pytest.mark.parametrize("h", [1e-4, 1e-3, 1e-2])
def test_from_rest_held_inputs_exact_at_every_N(p, h):
    # F and F_mean equal the solution of the PDE (to rounding) at N = 1 as at N = 100: the
    # material of held steps has one profile shape, which every integral is exact for
    duration = 0.02 if h < 1e-3 else 0.05  # past the front passage L/(r*omega) <= 0.01 s but for 1 m/s
    for slip, speed in [(0.02, 25.0), (-0.3, 10.0), (0.9, 40.0), (0.1, 1.0)]:
        v, omega = speeds_from_slip(slip, speed, p["r"], True)
        steps = [(h, v, omega)] * round(duration / h)
        exact = reference.ExactPatch(steps, p)
        for N in (1, 100):
            rows, _ = run(steps, dict(p, N=N))
            for k in sorted({0, 1, len(steps) // 3, len(steps) - 1}):
                closed = distributed_lugre_response_from_rest(h * (k + 1), v, omega, **p)[1]
                assert rows[k][0] == pytest.approx(closed, rel=1e-12, abs=1e-14)
            for k in (1, len(steps) - 1):  # the reference's own quadrature and summation error: ~1e-13
                assert rows[k][1] == pytest.approx(exact.mean_force(k), rel=1e-11, abs=1e-13)


@pytest.mark.parametrize("h", [1e-3, 1e-2])
def test_varying_inputs_exact_where_each_step_is_longer_than_the_resolution(h):
    # at 1 ms and 10 ms every step's material is longer than L/N (2.5 mm): nothing is merged,
    # so smooth and jumping inputs alike are solved exactly
    for steps in (reference.smooth_history(h, 0.3, 1), reference.jump_history(h, 0.3, 2, h)):
        rows, _ = run(steps, DEFAULT)
        exact = reference.ExactPatch(steps, DEFAULT)
        indices = np.linspace(0, len(steps) - 1, 12).astype(int)
        assert pointwise_error(rows, exact, indices) < 1e-9
        for k in indices[::4]:
            assert rows[k][1] == pytest.approx(exact.mean_force(k), rel=1e-9, abs=1e-11)


@pytest.mark.slow
def test_varying_inputs_below_the_resolution_meet_the_targets():
    # at 0.1 ms the material of a step (0.2..3 mm) is shorter than L/N at N = 100 and is merged:
    # the targets are 1e-3 (smooth, pointwise) and 1e-3 of max |F| (inputs that jump every step)
    h = 1e-4
    smooth = reference.smooth_history(h, 0.15, 3)
    rows, _ = run(smooth, DEFAULT)
    indices = np.linspace(0, len(smooth) - 1, 15).astype(int)
    assert pointwise_error(rows, reference.ExactPatch(smooth, DEFAULT), indices) < 1e-3
    jumps = reference.jump_history(h, 0.1, 4, h)
    rows, _ = run(jumps, DEFAULT)
    exact = reference.ExactPatch(jumps, DEFAULT)
    indices = np.linspace(0, len(jumps) - 1, 15).astype(int)
    worst = max(abs(rows[k][0] - exact.force(k)) for k in indices)
    assert worst < 1e-3 * max(abs(exact.force(k)) for k in indices)


@pytest.mark.parametrize("p", [DEFAULT, STIFF], ids=["default", "stiff"])
@pytest.mark.parametrize("H", [1e-6, 1e-4, 0.01, 1.0])
def test_one_step_equals_many_and_the_mean_is_the_impulse(p, H):
    # from a profile loaded under other inputs, one held step of H and m steps of H/m: the same
    # state (exact in time) and the same impulse (the mean of the sub-step means)
    _, loaded = run([(0.003, 20.0, 62.0), (0.002, 5.0, 20.0)], p)
    v, omega, m = 18.0, 40.0, 64
    one, _ = run([(H, v, omega)], p, loaded)
    many, _ = run([(H / m, v, omega)] * m, dict(p, N=100000), loaded)  # no merging
    assert many[-1][0] == pytest.approx(one[0][0], rel=1e-12, abs=1e-14)
    assert np.mean([row[1] for row in many]) == pytest.approx(one[0][1], rel=1e-11, abs=1e-14)


def test_standstill_locked_wheel_and_reversal():
    _, moving = run([(0.004, 20.0, 60.0)], DEFAULT)
    held, mu_mean = distributed_lugre_step(moving, 0.0, 0.0, 1.0, **DEFAULT)
    assert held == moving  # standstill: nothing moves
    assert mu_mean == distributed_lugre_friction(moving, 0.0, 0.0, **DEFAULT)[1]
    # locked wheel sliding: nothing enters, every bristle relaxes to vr/a
    rows, state = run([(10.0, 10.0, 0.0)], DEFAULT)
    assert rows[0][0] == pytest.approx(reference.distributed_steady_state(10.0, 1e-300, DEFAULT), rel=1e-12)
    assert len(state.length) == 1
    # omega changing sign: the belt speed is |r*omega|, the leading edge stays at zeta = 0, so the
    # steady state depends on |omega| only through c (the seed's formulation)
    rows, _ = run([(0.01, 10.0, 40.0), (10.0, 10.0, -40.0)], DEFAULT)
    assert rows[-1][0] == pytest.approx(reference.distributed_steady_state(10.0, -40.0, DEFAULT), rel=1e-12)


def test_nearly_locked_wheel_is_finite():
    for omega in (1e-2, 1e-5, 1e-300):
        rows, state = run([(1e-3, 20.0, omega), (1.0, 20.0, omega)], STIFF)
        assert all(math.isfinite(x) for values in state for x in values)
        assert rows[-1][0] == pytest.approx(reference.distributed_steady_state(20.0, omega, STIFF), rel=1e-9)


def test_bounded_segments_and_maximum_principle():
    # any step sizes from 1 us to 10 s: at most 2N + 3 segments, and the deflections never leave
    # the envelope of the steady deflections g/(theta*sigma0) of the inputs applied
    rng = np.random.default_rng(3)
    for N in (1, 4, 50):
        p = dict(STIFF, N=N)
        state, bound = patch_at_rest(p["L"]), 0.0
        for h in rng.choice([1e-6, 1e-5, 1e-3, 0.1, 1.0, 10.0], 300):
            v = rng.uniform(0.0, 40.0)
            omega = (v + rng.uniform(-30.0, 30.0)) / p["r"]
            vr = p["r"] * omega - v
            bound = max(bound, stribeck(vr, p["mu_c"], p["mu_s"], p["v_s"], p["alpha"]) / (p["theta"] * p["sigma0"]))
            state, mu_mean = distributed_lugre_step(state, v, omega, h, **p)
            assert len(state.length) <= segment_capacity(N) and math.isfinite(mu_mean)
            assert max(map(abs, state.z_lead + state.z_trail)) <= bound * (1 + 1e-12)
            assert patch_state_valid(patch_state_to_json(state), p)


@pytest.mark.parametrize("h", [1e300, 1.7e308])
def test_step_longer_than_overflow_reaches_steady_state(h):
    state, mu_mean = distributed_lugre_step(patch_at_rest(DEFAULT["L"]), 20.0, 50.0, h, **DEFAULT)
    steady = distributed_lugre_steady_state(20.0, 50.0, **DEFAULT)
    assert distributed_lugre_friction(state, 20.0, 50.0, **DEFAULT)[1] == pytest.approx(steady, rel=1e-12)
    assert mu_mean == pytest.approx(steady, rel=1e-12)


def test_state_round_trip_and_validity():
    _, state = run(reference.smooth_history(1e-3, 0.05, 5), DEFAULT)
    data = patch_state_to_json(state)
    assert patch_state_from_json(data) == state and patch_state_valid(data, DEFAULT)
    bad = [list(values) for values in data]
    for field, value in [(2, -1e-3), (3, -1.0), (4, 0.9), (0, float("nan"))]:
        broken = [list(values) for values in bad]
        broken[field][1] = value
        assert not patch_state_valid(broken, DEFAULT)
    assert not patch_state_valid([values[:1] for values in data[:4]], DEFAULT)
    assert not patch_state_valid([[0.0] * 300] * 4 + [[0.5] * 300], dict(DEFAULT, N=100))


@pytest.mark.parametrize("h", [1e-9, 1e-12, 1e-18, 1e-30, 1e-300, 5e-324])
def test_tiny_steps_mean_is_the_force(h):
    # the step mean tends to the force as h -> 0 (|dF/dt|*h away); the length of the material
    # that leaves in the step is c*h itself, never a difference of numbers near L
    _, loaded = run([(0.01, 20.0, 60.0)], DEFAULT)
    F = distributed_lugre_friction(loaded, 20.0, 60.0, **DEFAULT)[1]
    _, mean = distributed_lugre_step(loaded, 20.0, 60.0, h, **DEFAULT)
    assert mean == pytest.approx(F, rel=1e-12 + 2e2 * h)  # |dF/dt| / |F| < 200 /s here


def test_belt_speeds_where_kappa_times_length_would_overflow():
    # a finite a/c whose product with a patch length overflows: the belt counts as standing
    p = dict(DEFAULT, L=10.0)
    a = p["theta"] * p["sigma0"] * 20.0 / stribeck(-20.0, p["mu_c"], p["mu_s"], p["v_s"], p["alpha"])
    omega = a / 1e308 / p["r"]
    rows, state = run([(1e307, 20.0, omega), (1e-3, 20.0, omega)], p)
    assert all(math.isfinite(x) for row in rows for x in row)
    assert rows[-1][0] == pytest.approx(reference.distributed_steady_state(20.0, 1e-300, p), rel=1e-12)
    # and material merged below 1e-290 m keeps a finite exponent
    rows, state = run([(5e-324, 20.0, 60.0)] * 5 + [(1e-3, 20.0, 60.0)], DEFAULT)
    assert patch_state_valid(patch_state_to_json(state), DEFAULT)


PRESSURES = {
    "parabolic": {"pressure": 1},
    "trapezoidal": {"pressure": 2, "flat": 0.4},
    "triangular": {"pressure": 2, "flat": 0.0},
    "exponential": {"pressure": 3, "pressure_rate": 4.0},
}


def pressure_density(p):
    """q(zeta) of the parameters, in mpmath, from the definitions (docs/models.md, tirefriction.models.pressure)."""
    L, kind = mp.mpf(p["L"]), p.get("pressure", 0)
    if kind == 1:
        return lambda z: 6 * z * (L - z) / L**3
    if kind == 2:
        ramp = (1 - mp.mpf(p["flat"])) * L / 2
        return lambda z: min(min(z, L - z) / ramp, 1) / (L - ramp)
    if kind == 3:
        beta = mp.mpf(p["pressure_rate"])
        return lambda z: beta / L * mp.exp(-beta * z / L) / (1 - mp.exp(-beta))
    return lambda z: 1 / L


@pytest.mark.parametrize("name", PRESSURES)
def test_pressure_steady_state_closed_form_against_quadrature(name):
    # F_ss/Fn = sigma0*integral of q*z_ss + sigma2*vr with z_ss = (vr/a)*(1 - exp(-a*zeta/c)),
    # by 30-digit quadrature, against the closed form (the Laplace transform of q) and the scheme
    for p in (dict(DEFAULT, **PRESSURES[name]), dict(STIFF, **PRESSURES[name])):
        q, L = pressure_density(p), p["L"]
        breaks = [0, L] if p["pressure"] != 2 else [0, (1 - p["flat"]) * L / 2, L - (1 - p["flat"]) * L / 2, L]
        with mp.workdps(30):
            assert mp.quad(q, breaks) == pytest.approx(1.0, rel=1e-25)
            for slip, speed in [(0.02, 20.0), (0.1, 20.0), (-0.4, 5.0), (0.9, 40.0)]:
                v, omega = speeds_from_slip(slip, speed, p["r"], True)
                vr = mp.mpf(p["r"]) * omega - v
                g = p["mu_c"] + (p["mu_s"] - p["mu_c"]) * mp.exp(-(abs(vr / p["v_s"]) ** p["alpha"]))
                a, c = p["theta"] * p["sigma0"] * abs(vr) / g, abs(p["r"] * mp.mpf(omega))
                exact = (
                    p["sigma0"] * mp.quad(lambda z: q(z) * (vr / a) * -mp.expm1(-a * z / c), breaks) + p["sigma2"] * vr
                )
                assert distributed_lugre_steady_state(v, omega, **p) == pytest.approx(float(exact), rel=1e-13)
                for N in (1, 100):
                    rows, _ = run([(0.003, v, omega), (1e3, v, omega)], dict(p, N=N))
                    assert rows[-1][0] == pytest.approx(float(exact), rel=1e-12)


@pytest.mark.parametrize("pressure", [{}, PRESSURES["parabolic"]], ids=["uniform", "parabolic"])
def test_damped_mean_force_against_the_patch_integral(pressure):
    # F/Fn = sigma0*Z + sigma1*exp(-(vr/v_d)^2)*(patch mean of dz/dt) + sigma2*vr, the factor
    # constant over each held step: F and F_mean exact on inputs that jump (|vr| up to 15 m/s)
    p = dict(DEFAULT, v_d=5.0, **pressure)
    steps = reference.jump_history(1e-2, 0.12, 3, 1e-2)
    rows, _ = run(steps, p)
    exact = reference.ExactPatch(steps, p)
    for k in range(len(steps)):
        assert rows[k][0] == pytest.approx(exact.force(k), rel=1e-11, abs=1e-13)
        assert rows[k][1] == pytest.approx(exact.mean_force(k), rel=1e-11, abs=1e-13)


def test_damped_response_from_rest_closed_form_against_quadrature():
    p = dict(DEFAULT, v_d=5.0)
    for v, omega in [(20.0, 60.0), (20.0, 70.0), (30.0, 40.0)]:
        for t in [2e-3, 0.02]:
            exact = reference.distributed_from_rest(t, v, omega, p)
            assert distributed_lugre_response_from_rest(t, v, omega, **p)[1] == pytest.approx(
                exact, rel=1e-11, abs=1e-13
            )


@pytest.mark.parametrize("name", PRESSURES)
@pytest.mark.parametrize("h", [1e-3, 1e-2])
def test_pressure_transients_exact(name, h):
    # held inputs from rest and varying inputs, each step's material longer than L/N: F exact (the
    # weighted integrals are closed forms) and F_mean to the time quadrature's 1e-13
    p = dict(DEFAULT, **PRESSURES[name])
    for steps in (
        [(h, 20.0, 55.0)] * int(0.04 / h),
        reference.smooth_history(h, 0.12, 2),
        reference.jump_history(h, 0.12, 3, h),
    ):
        rows, _ = run(steps, p)
        exact = reference.ExactPatch(steps, p)
        for k in sorted({0, 1, len(steps) // 2, len(steps) - 1}):
            assert rows[k][0] == pytest.approx(exact.force(k), rel=1e-11, abs=1e-13)
            assert rows[k][1] == pytest.approx(exact.mean_force(k), rel=1e-11, abs=1e-13)


@pytest.mark.parametrize("h", [1e-6, 5e-3, 2e-2])
def test_a_lengthened_patch_holds_undeflected_bristles_in_its_new_part(h):
    # the patch renewed on L = 1 mm, then lengthened to 0.8 m: before, the last segment's shape was
    # continued to 0.8 m (z = 0.835 m against the bound mu_s/(theta*sigma0) = 0.0225 m); the new part
    # starts undeflected, checked against the characteristics; h = 2e-2 s carries it out of the patch
    # (N = 100 000: L/N = 8 um, shorter than the 60 um that enter in 1 us, so nothing is merged)
    p1, p2 = dict(DEFAULT, L=0.001, N=100_000), dict(DEFAULT, L=0.8, N=100_000)
    first, second = (-20.0, 50.0), (-10.0, 200.0)
    state, _ = distributed_lugre_step(patch_at_rest(p1["L"]), *first, 1e-3, **p1)
    assert sum(state.length) == p1["L"]  # renewed: the material ends at the old trailing edge
    state, mu_mean = distributed_lugre_step(state, *second, h, **p2)
    exact = reference.LengthenedPatch(DEFAULT, first, second, p1["L"], p2["L"])
    z_mean, mu = distributed_lugre_friction(state, *second, **p2)
    assert mu == pytest.approx(exact.force(h), rel=1e-11, abs=1e-13)
    assert mu_mean == pytest.approx(exact.mean_force(h), rel=1e-10, abs=1e-12)
    bound = DEFAULT["mu_s"] / (DEFAULT["theta"] * DEFAULT["sigma0"])
    profile = patch_profile(state, np.linspace(0.0, p2["L"], 801))
    assert max(map(abs, profile)) <= bound and abs(z_mean) <= bound


def test_a_lengthened_full_patch_stays_within_its_capacity():
    # a patch of 2N + 3 segments lengthened: the new part is one more segment, the front merged
    p = dict(DEFAULT, N=2, L=0.1)
    count = segment_capacity(p["N"])
    deflections = tuple(0.001 * j for j in range(count + 1))
    state = PatchState(deflections[:-1], deflections[1:], (p["L"] / count,) * count, (0.0,) * count, (0.5,) * count)
    longer = dict(p, L=0.3)
    state, _ = distributed_lugre_step(state, 20.0, 60.0, 1e-4, **longer)
    assert len(state.length) == count and sum(state.length) >= longer["L"]
    assert state.z_lead[-1] == state.z_trail[-1] != 0.0  # the new part, undeflected, then loaded over the step
    assert patch_state_valid(patch_state_to_json(state), longer)
