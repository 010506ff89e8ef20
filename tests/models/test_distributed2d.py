"""Distributed 2D LuGre: against the 1D model, mirror symmetry, the solution by characteristics
(reference.ExactPatch2D, no grid), the steady state against quadrature of the steady profile, and
the brush model's small-slip trail for every pressure distribution."""

import itertools
import math

import numpy as np
import pytest
import reference
from scipy.integrate import quad

from tirefriction.fmi.interface import LUGRE_DISTRIBUTED, LUGRE_DISTRIBUTED_2D
from tirefriction.models.distributed import distributed_lugre_friction, distributed_lugre_step, patch_at_rest
from tirefriction.models.distributed2d import (
    MOMENT_IDENTITY_LOSS,
    _rates,
    distributed_2d_friction,
    distributed_2d_steady_state,
    distributed_2d_step,
    patch_2d_at_rest,
    patch_2d_state_from_json,
    patch_2d_state_to_json,
    patch_2d_state_valid,
)

DEFAULT = LUGRE_DISTRIBUTED_2D.default_parameters()
ANISOTROPIC = dict(DEFAULT, sigma0_y=25.0, sigma1_y=2.0, sigma2_y=0.004, mu_c_y=0.45, mu_s_y=0.8, v_d=3.0, sigma0=60.0)
PRESSURES = [0, 1, 2, 3]


def held_inputs(seed, n=16, steps=(1e-3, 1e-2, 0.05)):
    """Random held (h, v, v_y, omega): braking, driving, slip angles up to 20 deg, one reversal."""
    rng = np.random.default_rng(seed)
    rows = []
    for k in range(n):
        v = rng.uniform(5.0, 30.0) * (-1.0 if k == n // 2 else 1.0)
        alpha, slip = rng.uniform(-0.35, 0.35), rng.uniform(-0.4, 0.4)
        rows.append((float(rng.choice(steps)), v, -abs(v) * math.tan(alpha), v * (1.0 - slip) / DEFAULT["r"]))
    return rows


def run(steps, p, state=None):
    """[(forces at the end, step means)] per held step (h, v, v_y, omega) and the final state."""
    state = patch_2d_at_rest(p["L"]) if state is None else state
    rows = []
    for h, v, v_y, omega in steps:
        state, means = distributed_2d_step(state, v, v_y, omega, h, **p)
        rows.append((distributed_2d_friction(state, v, v_y, omega, **p), means))
    return rows, state


@pytest.mark.parametrize("pressure", PRESSURES)
def test_without_lateral_speed_the_longitudinal_force_is_the_1d_models_and_the_rest_zero(pressure):
    """v_y = 0: Fx as LuGreDistributed's to 1e-14 of its size, Fy = Mz = 0 exactly."""
    p = dict(ANISOTROPIC, pressure=pressure)
    p1 = LUGRE_DISTRIBUTED.own_parameters(dict(p, alpha=p["gamma"]))
    steps = [(h, v, 0.0, omega) for h, v, _, omega in held_inputs(pressure, n=10)]
    rows, _ = run(steps, p)
    state = patch_at_rest(p["L"])
    for (h, v, _, omega), (forces, means) in zip(steps, rows):
        state, mu_mean = distributed_lugre_step(state, v, omega, h, **p1)
        mu = distributed_lugre_friction(state, v, omega, **p1)[1]
        assert means.x == pytest.approx(mu_mean, abs=1e-14 * max(abs(mu_mean), 1.0))
        assert forces.x == pytest.approx(mu, abs=1e-14 * max(abs(mu), 1.0))
        assert (forces.y, forces.m, means.y, means.m) == (0.0,) * 4


@pytest.mark.parametrize("pressure", [0, 3])
def test_a_mirrored_lateral_speed_mirrors_fy_and_mz_and_a_wheel_turned_round_keeps_mz(pressure):
    """Bit for bit: v_y -> -v_y mirrors Fy and Mz; (v, v_y, omega) -> -(v, v_y, omega) flips Fx and
    Fy and keeps Mz (the moment about the vertical of the same motion seen from the turned wheel)."""
    p = dict(ANISOTROPIC, pressure=pressure)
    steps = held_inputs(3, n=8)
    rows, _ = run(steps, p)
    mirrored, _ = run([(h, v, -v_y, omega) for h, v, v_y, omega in steps], p)
    turned, _ = run([(h, -v, -v_y, -omega) for h, v, v_y, omega in steps], p)
    for (forces, means), (f, m), (tf, tm) in zip(rows, mirrored, turned):
        for a, b, c in ((forces, f, tf), (means, m, tm)):
            assert (b.x, b.y, b.m) == (a.x, -a.y, -a.m)
            assert (c.x, c.y, c.m) == (-a.x, -a.y, a.m)


def _worst(rows, exact, indices, mean_every=1):
    """max over the steps of |error| / max |F| of the run (end values, and step means at every
    mean_every-th index; an output that is 0 all run: its |error|)."""
    scale = [max(abs(exact.forces(k)[i]) for k in indices) or 1.0 for i in range(3)]
    worst = 0.0
    for n, k in enumerate(indices):
        pairs = [(rows[k][0], exact.forces(k))]
        if n % mean_every == 0:
            pairs.append((rows[k][1], exact.mean_forces(k)))
        for got, want in pairs:
            worst = max(worst, *(abs(got[i] - want[i]) / scale[i] for i in range(3)))
    return worst


@pytest.mark.parametrize("pressure", PRESSURES)
@pytest.mark.parametrize("N", [1, 100])
def test_from_rest_held_inputs_are_the_solution_by_characteristics_at_every_N(pressure, N):
    """Held inputs from rest, through the front passage: every force, moment and step mean within
    1e-12 of the run's largest (the material of held steps has one profile shape, which every
    integral is exact for)."""
    p = dict(ANISOTROPIC, pressure=pressure, N=N)
    for v, v_y, omega in [(20.0, -1.5, 64.0), (10.0, 2.0, 28.0)]:
        steps = [(2e-3, v, v_y, omega)] * 12
        rows, _ = run(steps, p)
        assert _worst(rows, reference.ExactPatch2D(steps, p), [0, 1, 5, 11]) < 1e-12


@pytest.mark.parametrize("pressure", PRESSURES)
def test_piecewise_constant_inputs_are_the_solution_by_characteristics(pressure):
    """Inputs that jump every step, steps of 1 to 50 ms (their material longer than L/N: nothing is
    merged): within 1e-12 of the run's largest values."""
    p = dict(ANISOTROPIC, pressure=pressure)
    steps = held_inputs(10 + pressure)
    rows, _ = run(steps, p)
    assert _worst(rows, reference.ExactPatch2D(steps, p), range(len(steps))) < 1e-12


def test_where_the_moment_identity_would_lose_digits_the_mean_is_still_exact():
    """Near free rolling at 1e-6 rad the decay is 1e-5 of the transport: the step mean of Mz is the
    time quadrature (the identity would amplify rounding by more than MOMENT_IDENTITY_LOSS)."""
    p = dict(DEFAULT)
    v = 20.0
    steps = [(1e-3, v, -v * math.tan(1e-6), v / p["r"])] * 4 + [(1e-3, v, -v * math.tan(2e-6), v / p["r"])] * 4
    q = _rates(v, steps[0][2], v / p["r"], p)
    assert q.y.c / (q.y.a * p["L"]) > MOMENT_IDENTITY_LOSS
    rows, _ = run(steps, p)
    assert _worst(rows, reference.ExactPatch2D(steps, p), range(len(steps))) < 1e-12


@pytest.mark.parametrize("h", [1e-4, 1e-3, 1e-2])
def test_a_slip_angle_sweep_while_braking_meets_the_target_at_n_100(h):
    """A smooth history (slip angle swept to +-8 deg and back while braking at up to 15 % slip):
    pointwise within 1e-3 of max |F| of each output at N = 100 (below the resolution at 0.1 ms the
    material of steps is merged)."""
    p = dict(DEFAULT)
    duration = 0.06 if h < 1e-3 else 0.12  # past the peak slip angle (at 0.05 s)
    t = np.arange(round(duration / h)) * h
    v = 20.0 - 20.0 * t
    alpha = np.radians(8.0) * np.sin(2 * np.pi * 5.0 * t)  # its peak at 0.05 s
    slip = 0.15 * np.sin(np.pi * t / 0.12) ** 2
    steps = [(h, a, -a * math.tan(b), a * (1.0 - s) / p["r"]) for a, b, s in zip(v, alpha, slip)]
    rows, _ = run(steps, p)
    indices = np.linspace(0, len(steps) - 1, 10).astype(int)
    assert _worst(rows, reference.ExactPatch2D(steps, p), indices, mean_every=3) < 1e-3


@pytest.mark.parametrize("H", [1e-4, 0.01, 1.0])
def test_one_step_equals_many(H):
    """From a loaded profile, one held step of H and 4 steps of H/4 (material longer than L/N):
    the same forces, and the mean of the means is the mean."""
    p = dict(ANISOTROPIC)
    _, start = run(held_inputs(5, n=6), p)
    v, v_y, omega = 15.0, -1.0, 48.0
    if H < 1e-3:
        p = dict(p, N=2000)  # the material of H/4 (0.36 mm) longer than L/N: no merge
    (one, mean), _ = run([(H, v, v_y, omega)], p, start)[0][-1], None
    rows, _ = run([(H / 4, v, v_y, omega)] * 4, p, start)
    for i in range(3):
        scale = max(abs(one[i]), abs(mean[i]), 1e-3)
        assert rows[-1][0][i] == pytest.approx(one[i], abs=1e-12 * scale)
        assert sum(row[1][i] for row in rows) / 4 == pytest.approx(mean[i], abs=1e-12 * scale)


def steady_by_quadrature(v, v_y, omega, p):
    """(Fx/Fn, Fy/Fn, Mz/Fn) of the steady profiles z_i = (vr_i/C_i)*(1 - exp(-C_i*zeta/c)) by
    adaptive quadrature, with the rates written out (reference.coupled_decay_rates)."""
    vr = (p["r"] * omega - v, -v_y)
    rates = reference.coupled_decay_rates(*vr, p)
    c, L = abs(p["r"] * omega), p["L"]
    q = reference.PressureWeight(p).q
    side = -1.0 if p["r"] * omega < 0.0 else 1.0
    breaks = reference.PressureWeight(p).breaks or None

    def z(i, zeta):
        return vr[i] / rates[i] * -math.expm1(-rates[i] * zeta / c)

    def integral(f):
        return quad(f, 0.0, L, points=breaks, epsabs=0.0, epsrel=1e-12, limit=200)[0]

    weight = lambda zeta: float(q(np.array([zeta]))[0])  # noqa: E731
    sig = (p["sigma0"], p["sigma0_y"]), (p["sigma2"], p["sigma2_y"])
    fx, fy = (sig[0][i] * integral(lambda s, i=i: weight(s) * z(i, s)) + sig[1][i] * vr[i] for i in (0, 1))
    lever = integral(lambda s: weight(s) * (L / 2 - s))
    mz = side * (p["sigma0_y"] * integral(lambda s: weight(s) * (L / 2 - s) * z(1, s)) + p["sigma2_y"] * vr[1] * lever)
    return fx, fy, mz


@pytest.mark.parametrize("pressure", PRESSURES)
def test_the_steady_state_is_the_closed_form(pressure):
    """The closed form against quadrature of the steady profiles (1e-11), and long held inputs reach
    it (1e-12), combined slip, forward and reversing."""
    p = dict(ANISOTROPIC, pressure=pressure)
    for v, v_y, omega in [(20.0, -1.0, 64.0), (10.0, 3.0, 30.0), (25.0, -0.2, 90.0), (-15.0, 1.0, -45.0)]:
        steady = distributed_2d_steady_state(v, v_y, omega, **p)
        for got, want in zip(steady, steady_by_quadrature(v, v_y, omega, p)):
            assert got == pytest.approx(want, rel=1e-11, abs=1e-15)
        ((forces, _),) = run([(1e-3, v, v_y, omega), (1e3, v, v_y, omega)], p)[0][-1:]
        for got, want in zip(forces, steady):
            assert got == pytest.approx(want, rel=1e-12, abs=1e-15)


def brush_trail(p):
    """The small-slip pneumatic trail of the patch whose force density is q*sigma0*z with z linear
    in zeta: integral q*zeta*(zeta - L/2) / integral q*zeta, by quadrature."""
    q = reference.PressureWeight(p).q
    L = p["L"]
    weight = lambda zeta: float(q(np.array([zeta]))[0])  # noqa: E731
    top = quad(lambda s: weight(s) * s * (s - L / 2), 0.0, L, epsabs=0.0, epsrel=1e-12)[0]
    return top / quad(lambda s: weight(s) * s, 0.0, L, epsabs=0.0, epsrel=1e-12)[0]


@pytest.mark.parametrize("pressure", PRESSURES)
def test_the_small_slip_trail_is_the_brush_models_and_the_moment_self_aligning(pressure):
    """Free rolling at 1e-4 rad: trail -Mz/Fy the brush value for the pressure (L/6 uniform, L/10
    parabolic), Fy > 0 and Mz < 0 for alpha > 0 (ISO 8855), and the trail falls as the patch slides."""
    p = dict(DEFAULT, pressure=pressure, sigma2_y=0.0)
    v = 20.0
    omega = v / p["r"]
    steady = distributed_2d_steady_state(v, -v * math.tan(1e-4), omega, **p)
    assert steady.y > 0.0 and steady.m < 0.0
    assert -steady.m / steady.y == pytest.approx(brush_trail(p), rel=1e-3)
    if pressure == 0:
        assert brush_trail(p) == pytest.approx(p["L"] / 6, rel=1e-12)
    alphas = np.radians([1.0, 5.0, 15.0, 60.0])
    trails = [-f.m / f.y for f in (distributed_2d_steady_state(v, -v * math.tan(a), omega, **p) for a in alphas)]
    assert all(later < earlier for earlier, later in itertools.pairwise(trails))


def test_state_serialization_round_trips_and_bad_states_are_refused():
    p = dict(ANISOTROPIC, N=5)
    _, state = run(held_inputs(1, n=6), p)
    data = patch_2d_state_to_json(state)
    assert patch_2d_state_valid(data, p) and patch_2d_state_from_json(data) == state
    unequal = [data[0], [list(values) for values in data[1]]]
    unequal[1][2][0] *= 1.5  # a segment length of the lateral field that the longitudinal one lacks
    assert not patch_2d_state_valid(unequal, p)
    assert not patch_2d_state_valid(data[:1], p) and not patch_2d_state_valid("x", p)
