"""The Magic Formula model against properties of the formula, an ODE solver and 30-digit quadrature."""

import math

import mpmath
import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.optimize import minimize_scalar

from tirefriction.fmi.interface import MAGIC_FORMULA
from tirefriction.models.magic_formula import (
    magic_formula_mu,
    magic_formula_steady_state,
    magic_formula_step,
    shape_factors,
)

P = MAGIC_FORMULA.default_parameters()
# the formula itself: without the ranges of the data (the slip clamp is tested on its own)
COEFFICIENTS = {k: v for k, v in P.items() if k not in ("FZMIN", "FZMAX", "KPUMIN", "KPUMAX", "relaxation_length", "r")}
CENTERED = dict(COEFFICIENTS, PHX1=0.0, PHX2=0.0, PVX1=0.0, PVX2=0.0)


@pytest.mark.parametrize("Fz", [2000.0, 4000.0, 7000.0])
def test_peak_is_D_and_slope_at_zero_slip_is_BCD(Fz):
    """Without shifts the peak of Fx/Fz is mux (sin = 1, as Cx > 1) and the slope at kappa = 0 is Kx/Fz."""
    B, C, mux = shape_factors(Fz, **CENTERED)
    peak = minimize_scalar(
        lambda k: -magic_formula_mu(float(k), Fz, **CENTERED),
        bounds=(0.0, 0.5),
        method="bounded",
        options={"xatol": 1e-12},
    )
    assert -peak.fun == pytest.approx(mux, rel=1e-12)
    assert mux == pytest.approx(P["PDX1"] + P["PDX2"] * (Fz / P["FNOMIN"] - 1.0), rel=1e-15)
    h = 1e-6
    slope = (magic_formula_mu(h, Fz, **CENTERED) - magic_formula_mu(-h, Fz, **CENTERED)) / (2 * h)
    dfz = Fz / P["FNOMIN"] - 1.0
    assert slope == pytest.approx((P["PKX1"] + P["PKX2"] * dfz) * math.exp(P["PKX3"] * dfz), rel=1e-9)
    assert B * C * mux == pytest.approx(slope, rel=1e-9)


def test_limits_at_infinite_slip_and_symmetry_without_shifts():
    Fz = 4000.0
    _B, C, mux = shape_factors(Fz, **CENTERED)
    E = P["PEX1"]
    assert magic_formula_mu(math.inf, Fz, **CENTERED) == pytest.approx(mux * math.sin(C * math.pi / 2), rel=1e-15)
    assert magic_formula_mu(1e12, Fz, **CENTERED) == pytest.approx(magic_formula_mu(math.inf, Fz, **CENTERED), rel=1e-9)
    with_e1 = dict(CENTERED, PEX1=1.0)  # Ex = 1: the inner argument tends to atan(inf) = pi/2
    assert magic_formula_mu(math.inf, Fz, **with_e1) == pytest.approx(mux * math.sin(C * math.atan(math.pi / 2)))
    for kappa in (0.01, 0.1, 0.5):
        assert magic_formula_mu(-kappa, Fz, **CENTERED) == -magic_formula_mu(kappa, Fz, **CENTERED)
    assert E < 1


def _exact_mean(u0, vr, a, h, sigma, Fz, P=P):
    """30-digit quadrature of Fx/Fz over the step on the exact deflection u(t)."""
    mpmath.mp.dps = 30
    u0, vr, a, h = map(mpmath.mpf, (u0, vr, a, h))

    def u(t):
        return u0 + vr * t if a == 0 else u0 * mpmath.exp(-a * t) + vr / a * (1 - mpmath.exp(-a * t))

    def mu(t):  # the formula in mpmath, the slip clamped to [KPUMIN, KPUMAX]
        kappa = min(max(u(t) / sigma, P["KPUMIN"]), P["KPUMAX"])
        dfz = mpmath.mpf(Fz) / P["FNOMIN"] - 1
        kx = kappa + P["PHX1"] + P["PHX2"] * dfz
        mux = P["PDX1"] + P["PDX2"] * dfz
        B = (P["PKX1"] + P["PKX2"] * dfz) * mpmath.exp(P["PKX3"] * dfz) / (P["PCX1"] * mux)
        E = min((P["PEX1"] + P["PEX2"] * dfz + P["PEX3"] * dfz**2) * (1 - P["PEX4"] * mpmath.sign(kx)), 1)
        return (
            mux * mpmath.sin(P["PCX1"] * mpmath.atan(B * kx - E * (B * kx - mpmath.atan(B * kx))))
            + P["PVX1"]
            + P["PVX2"] * dfz
        )

    points = [h * k / 64 for k in range(65)]
    # the steep part of the curve: where kx = kappa' + SHx crosses 0, with points graded around it
    shift = P["PHX1"] + P["PHX2"] * (mpmath.mpf(Fz) / P["FNOMIN"] - 1)
    target, end = -shift * sigma, (vr / a if a != 0 else None)
    if a == 0:
        crossing = (target - u0) / vr if vr != 0 else -1
    else:
        ratio = (target - end) / (u0 - end) if u0 != end else -1
        crossing = -mpmath.log(ratio) / a if 0 < ratio < 1 else -1
    if 0 < crossing < h:
        points += [
            crossing + s * d for d in (10.0**-k * h for k in range(1, 12)) for s in (-1, 1) if 0 < crossing + s * d < h
        ] + [crossing]
    for limit in (P["KPUMIN"], P["KPUMAX"]):  # the kinks of the clamp
        if a == 0:
            kink = (limit * sigma - u0) / vr if vr != 0 else -1
        else:
            ratio = (limit * sigma - end) / (u0 - end) if u0 != end else -1
            kink = -mpmath.log(ratio) / a if 0 < ratio < 1 else -1
        if 0 < kink < h:
            points.append(kink)
    return float(mpmath.quad(mu, sorted(set(points))) / h)


CASES = [  # (u0 [m], v [m/s], omega [rad/s], h [s], Fn [N])
    (0.0, 20.0, 60.0, 0.001, 4000.0),  # braking, slip 0.1, from rest
    (0.0, 20.0, 40.0, 0.01, 4000.0),  # slip 0.4 over the peak in one step
    (0.02, 20.0, 66.0, 0.01, 3000.0),  # relaxing back through zero slip
    (-0.01, 1.0, 0.0, 0.1, 5000.0),  # locked wheel at low speed
    (0.0, 0.0, 10.0, 0.01, 4000.0),  # spinning at standstill: a = 0, u grows linearly
    (0.0, 40.0, 100.0, 10.0, 4000.0),  # a*h = 3200: the steady state
    (0.003, 5.0, 16.0, 0.001, 12000.0),  # above FZMAX: the force at FZMAX
    (0.0, 2.0, 40.0, 0.1, 4000.0),  # spinning up: kappa' passes KPUMAX = 1.5 in the step (5 at the end)
    (0.3, 0.0, -20.0, 0.1, 4000.0),  # a = 0, from kappa' = 2.4 down through KPUMAX, 0 and KPUMIN
]


SHIFTED = [{"PHX1": 0.1, "PKX1": 100.0}, {"PHX1": 0.3, "PKX1": 200.0}, {"PHX1": 1.0, "PKX1": 1000.0}]


@pytest.mark.parametrize("u0, v, omega, h, Fn", CASES)
def test_step_is_exact_for_held_inputs(u0, v, omega, h, Fn):
    p = MAGIC_FORMULA.default_parameters()
    sigma, r = p["relaxation_length"], p["r"]
    u_end, mean = magic_formula_step(u0, v, omega, h, Fn=Fn, **p)
    vr, a = r * omega - v, abs(v) / sigma
    ode = solve_ivp(lambda t, u: [vr - a * u[0]], (0.0, h), [u0], method="DOP853", rtol=1e-13, atol=1e-16)
    assert u_end == pytest.approx(ode.y[0, -1], rel=1e-10, abs=1e-15)
    Fz = min(Fn, p["FZMAX"])  # above FZMAX the force is Fx(FZMAX): F/Fn = (Fx/Fz)*FZMAX/Fn
    # Gauss-Legendre on pieces with a Bernstein ellipse rho > 7: below rounding of the ~100 terms
    assert mean == pytest.approx(_exact_mean(u0, vr, a, h, sigma, Fz) * Fz / Fn, abs=1e-14)


@pytest.mark.parametrize("shifted", SHIFTED, ids=lambda s: f"PHX1={s['PHX1']}")
def test_step_mean_is_exact_where_the_curve_is_shifted_far_from_zero_slip(shifted):
    """The steep part of the curve sits at kappa' = -SHx: the quadrature pieces follow it there."""
    p = dict(MAGIC_FORMULA.default_parameters(), **shifted)
    sigma, v = p["relaxation_length"], 20.0
    omega = v / p["r"]
    _u_end, mean = magic_formula_step(-2 * sigma, v, omega, 0.05, Fn=4000.0, **p)
    assert mean == pytest.approx(
        _exact_mean(-2 * sigma, p["r"] * omega - v, v / sigma, 0.05, sigma, 4000.0, p), abs=1e-14
    )


def test_long_step_reaches_the_steady_state_and_the_steady_state_is_the_formula():
    p = MAGIC_FORMULA.default_parameters()
    for slip in (-0.9, -0.2, -0.05, 0.0, 0.05, 0.3):
        v = 20.0
        omega = v * (1 + slip) / p["r"]  # kappa = (r*omega - v)/|v| = slip
        u, _ = magic_formula_step(0.0, v, omega, 100.0, Fn=4000.0, **p)
        steady = magic_formula_steady_state(v, omega, Fn=4000.0, **p)
        assert steady == pytest.approx(magic_formula_mu(slip, 4000.0, **COEFFICIENTS), rel=1e-14, abs=1e-15)
        assert u / p["relaxation_length"] == pytest.approx(slip, rel=1e-14, abs=1e-15)


def test_model_outputs_lifted_wheel_and_warning():
    p = MAGIC_FORMULA.default_parameters()
    inputs = {"v": 20.0, "omega": 60.0, "Fn": -10.0}
    out = MAGIC_FORMULA.evaluate(0.01, inputs, 0.0, p)
    assert out["F"] == 0.0 and out["mu"] == 0.0
    assert "wheel off the ground" in MAGIC_FORMULA.input_warning(inputs, p)
    assert "FZMAX" in MAGIC_FORMULA.input_warning(dict(inputs, Fn=2e4), p)
    assert MAGIC_FORMULA.input_warning(dict(inputs, Fn=4000.0), p) is None


def test_parameter_checks_name_the_coefficients_and_the_load():
    p = MAGIC_FORMULA.default_parameters()
    assert MAGIC_FORMULA.parameter_problems(p) == []
    problems = MAGIC_FORMULA.parameter_problems(dict(p, PDX2=-1.0))  # mux = 1.21 - 1.5 at FZMAX
    assert problems and "PDX1 + PDX2*dfz" in problems[0] and "FZMAX" in problems[0]
    assert "PKX1 + PKX2*dfz" in MAGIC_FORMULA.parameter_problems(dict(p, PKX2=30.0))[0]  # at Fz = 0


def test_python_step_time():
    """Budget of the pythonfmu backend: a step of a braking history is well under a millisecond."""
    import time

    p = MAGIC_FORMULA.default_parameters()
    start = time.perf_counter()
    u = 0.0
    for k in range(200):
        u, _ = magic_formula_step(u, 20.0, 60.0 - 0.1 * k, 0.001, Fn=4000.0, **p)
    assert (time.perf_counter() - start) / 200 < 2e-3
    assert np.isfinite(u)


def test_the_slip_is_clamped_to_the_data_range_with_a_warning():
    """kappa' beyond [KPUMIN, KPUMAX] gives the force at the limit (MFeval's clamp of kappa, before
    the shift SHx); the warning names the slip and the limit, not at rest and not for a lifted wheel."""
    p = MAGIC_FORMULA.default_parameters()
    for kappa, limit in ((3.0, 1.5), (40.0, 1.5), (math.inf, 1.5), (-2.0, -1.5)):
        assert magic_formula_mu(kappa, 4000.0, **P) == magic_formula_mu(limit, 4000.0, **P)
    assert magic_formula_mu(1.2, 4000.0, **P) == magic_formula_mu(1.2, 4000.0, **COEFFICIENTS)
    spinning = {"v": 10.0, "omega": 30.0 / p["r"], "Fn": 4000.0}  # kappa = 2
    assert MAGIC_FORMULA.input_warning(spinning, p) == (
        "the slip kappa = vr/|v| = 2.0 is outside [KPUMIN, KPUMAX] = [-1.5, 1.5]: the force is that at KPUMAX = 1.5"
    )
    assert "KPUMAX" in MAGIC_FORMULA.input_warning(dict(spinning, v=0.0), p)  # kappa = +inf
    assert MAGIC_FORMULA.input_warning(dict(spinning, v=0.0, omega=1e-6), p) is None  # at rest
    assert "wheel off the ground" in MAGIC_FORMULA.input_warning(dict(spinning, Fn=-1.0), p)


def test_the_load_and_pressure_ranges_warn_and_the_ranges_are_checked():
    p = MAGIC_FORMULA.default_parameters()
    rolling = {"v": 20.0, "omega": 20.0 / p["r"], "Fn": 50.0}
    assert MAGIC_FORMULA.input_warning(rolling, p) == (
        "Fn = 50.0 < FZMIN = 100.0: the formula is extrapolated below the tire data's loads"
    )
    high = dict(p, INFLPRES=2e6)
    assert "INFLPRES = 2000000.0 Pa is outside [PRESMIN, PRESMAX]" in MAGIC_FORMULA.input_warning(
        dict(rolling, Fn=3000.0), high
    )
    # the pressure is clamped: at PRESMAX = 1e6 Pa, dpi = (1e6 - 2.2e5)/2.2e5
    pressured = dict(P, PPX1=-0.1, PPX3=-0.05)
    dpi = (1e6 - 2.2e5) / 2.2e5
    B, C, mux = shape_factors(4000.0, **dict(pressured, INFLPRES=2e6))
    assert mux == pytest.approx(1.21 * (1 - 0.05 * dpi), rel=1e-15)
    assert B * C * mux == pytest.approx(21.51 * (1 - 0.1 * dpi), rel=1e-15)
    for low, high_name in (("FZMIN", "FZMAX"), ("KPUMIN", "KPUMAX"), ("PRESMIN", "PRESMAX")):
        bad = dict(p, **{low: p[high_name]}) if low != "KPUMIN" else dict(p, KPUMIN=0.0, KPUMAX=0.0)
        assert (
            MAGIC_FORMULA.parameter_problems(bad)[0].startswith(f"{low} = ")
            and f"must be < {high_name}" in MAGIC_FORMULA.parameter_problems(bad)[0]
        )
    negative = dict(p, PPX1=-1.0, INFLPRES=5e5)  # 1 - dpi < 0 at dpi = 1.27
    assert "the pressure factor of Kx 1 + PPX1*dpi + PPX2*dpi^2" in MAGIC_FORMULA.parameter_problems(negative)[0]
