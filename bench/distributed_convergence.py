"""The distributed LuGre patch (bristles carried with the belt) against the exact solution of the PDE.

1. From rest, held inputs: both parameter sets, slips -0.9..0.9, v 1..40 m/s, h 0.1 / 1 / 10 ms,
   N = 1, 10, 100: the largest relative error of F (against the closed form by characteristics) and
   of F_mean (against the closed form integrated over each step by adaptive quadrature) over 40 ms
   (the loading front leaves the patch at t = L/(r*omega), 6 to 250 ms here: 1 m/s runs 300 ms).
2. Input histories, default parameters: smooth (v 5..25 m/s, slip within +-0.35, sums of sines of
   0.5..4 Hz) and jumping (random v 2..30 m/s and slip -0.5..0.5, new every 10 ms or every step),
   held over each step; pointwise error |F - F_exact| / max(|F_exact|, 0.05*Fn) and, for the jumps,
   max |F - F_exact| / max |F_exact|, against tests/reference.ExactPatch (characteristics, no grid),
   at 40 instants of each run, N = 10..1600.
3. The Python backend's step (distributed_lugre_step), N = 100, h = 1 ms, braking inputs: median us.
4. The pressure distributions: the largest error of F / F_mean against ExactPatch with the same
   weight, from rest (held v = 20 m/s, slip 0.1) and on a smooth and a jumping history, h = 1 ms,
   N = 100; the Python step's us.
The native step's cost is in bench/native_fmus.py.  Usage: python bench/distributed_convergence.py
"""

import sys
import timeit
from pathlib import Path

import numpy as np
from scipy.integrate import quad

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
import reference

from tirefriction.fmi.interface import LUGRE_DISTRIBUTED
from tirefriction.models.distributed import (
    distributed_lugre_friction,
    distributed_lugre_response_from_rest,
    distributed_lugre_step,
    patch_at_rest,
)
from tirefriction.models.kinematics import speeds_from_slip
from tirefriction.scenarios import STIFF_TIRE

DEFAULT = LUGRE_DISTRIBUTED.default_parameters()
PARAMETER_SETS = {"default": DEFAULT, "stiff": dict(DEFAULT, **STIFF_TIRE)}
SLIPS = (-0.9, -0.5, -0.1, -0.02, 0.02, 0.1, 0.5, 0.9)
SPEEDS = (1.0, 10.0, 40.0)
STEPS = (1e-4, 1e-3, 1e-2)


def run(steps, p):
    """[(F/Fn at the end, step mean)] of the patch under held steps [(h, v, omega), ...] from rest."""
    state, rows = patch_at_rest(p["L"]), []
    for h, v, omega in steps:
        state, mean = distributed_lugre_step(state, v, omega, h, **p)
        rows.append((distributed_lugre_friction(state, v, omega, **p)[1], mean))
    return rows


def from_rest_errors(p, h, N):
    """Largest relative error of F and of F_mean over slips and speeds, held inputs from rest."""
    worst_F = worst_mean = 0.0
    for slip in SLIPS:
        for speed in SPEEDS:
            v, omega = speeds_from_slip(slip, speed, p["r"], True)
            front = p["L"] / abs(p["r"] * omega)
            n = round(min(max(0.04, 1.2 * front), 0.3) / h)
            rows = run([(h, v, omega)] * n, dict(p, N=N))

            def exact(t):
                return distributed_lugre_response_from_rest(t, v, omega, **p)[1]

            for k in sorted({0, 1, n // 4, n // 2, n - 1} | {int(front / h) - 1, int(front / h)} & set(range(n))):
                t0, t1 = k * h, (k + 1) * h
                worst_F = max(worst_F, abs(rows[k][0] - exact(t1)) / abs(exact(t1)))
                kink = [front] if t0 < front < t1 else None
                mean = quad(exact, t0, t1, points=kink, epsabs=0.0, epsrel=1.2e-14, limit=200)[0] / h
                worst_mean = max(worst_mean, abs(rows[k][1] - mean) / abs(mean))
    return worst_F, worst_mean


def history_errors(steps, N, exact, samples):
    """(pointwise error, max |F - F_exact| / max |F_exact|) at the sampled steps."""
    rows = run(steps, dict(DEFAULT, N=N))
    F = np.array([rows[k][0] for k in samples])
    pointwise = np.max(np.abs(F - exact) / np.maximum(np.abs(exact), 0.05))
    return pointwise, np.max(np.abs(F - exact)) / np.max(np.abs(exact))


def main():
    print(
        "1. From rest, held inputs: largest relative error of F / of F_mean "
        f"(slips {SLIPS[0]:g}..{SLIPS[-1]:g}, v {SPEEDS[0]:g}..{SPEEDS[-1]:g} m/s)"
    )
    print("| parameters | h [ms] | N = 1 | N = 10 | N = 100 |\n|---|---:|---:|---:|---:|")
    for name, p in PARAMETER_SETS.items():
        for h in STEPS:
            cells = [from_rest_errors(p, h, N) for N in (1, 10, 100)]
            print(f"| {name} | {h * 1e3:g} | " + " | ".join(f"{F:.1e} / {m:.1e}" for F, m in cells) + " |", flush=True)

    cases = []
    for h in STEPS:
        duration = 0.3 if h < 1e-3 else 1.0
        cases += [(f"smooth {seed}", h, reference.smooth_history(h, duration, seed)) for seed in (1, 2, 3)]
        cases += [
            ("jumps every 10 ms", h, reference.jump_history(h, duration, 4, 0.01)),
            ("jumps every step", h, reference.jump_history(h, duration, 5, h)),
        ]
    print(
        "\n2. Input histories, default parameters: pointwise error (smooth: worst of 3 histories) / "
        "for the jumps also max|F - F_exact| / max|F_exact|"
    )
    cells = (10, 25, 50, 100, 200, 400, 800, 1600)
    print("| history | h [ms] | " + " | ".join(f"N = {N}" for N in cells) + " |\n|---|---:|" + "---:|" * len(cells))
    exact_cache = {}
    for label, h, steps in cases:
        samples = np.linspace(0, len(steps) - 1, 40).astype(int)
        exact_patch = reference.ExactPatch(steps, DEFAULT)
        exact_cache[label, h] = (samples, np.array([exact_patch.force(k) for k in samples]))
    for kind in ("smooth", "jumps every 10 ms", "jumps every step"):
        for h in STEPS:
            row = []
            for N in cells:
                errors = [
                    history_errors(steps, N, exact_cache[label, hh][1], exact_cache[label, hh][0])
                    for label, hh, steps in cases
                    if hh == h and label.startswith(kind)
                ]
                pointwise = max(e[0] for e in errors)
                row.append(
                    f"{pointwise:.1e}" if kind == "smooth" else f"{pointwise:.1e} / {max(e[1] for e in errors):.1e}"
                )
            print(f"| {kind} | {h * 1e3:g} | " + " | ".join(row) + " |", flush=True)

    p = DEFAULT
    v, omega = 20.0, 18.0 / p["r"]
    state = patch_at_rest(p["L"])
    for _ in range(300):
        state, _ = distributed_lugre_step(state, v, omega, 1e-3, **p)
    runs = [
        timeit.timeit(lambda: distributed_lugre_step(state, v, omega, 1e-3, **p), number=2000) / 2000 * 1e6
        for _ in range(7)
    ]
    print(
        f"\n3. Python distributed_lugre_step, N = 100, h = 1 ms, v = 20 m/s, slip 0.1 "
        f"({len(state.length)} segments): {np.median(runs):.1f} us (median of 7)"
    )

    print("\n4. Pressure distributions, h = 1 ms, N = 100: largest |error| / max(|F|, 0.05) of F / of F_mean")
    print("| pressure | from rest | smooth history | jumps every step | Python step [us] |\n|---|---:|---:|---:|---:|")
    h = 1e-3
    histories = ([(h, v, omega)] * 40, reference.smooth_history(h, 0.3, 1), reference.jump_history(h, 0.3, 5, h))
    for label, extra in (
        ("uniform", {}),
        ("parabolic", {"pressure": 1}),
        ("trapezoidal, flat 0.4", {"pressure": 2, "flat": 0.4}),
        ("triangular", {"pressure": 2, "flat": 0.0}),
        ("exponential, rate 4", {"pressure": 3, "pressure_rate": 4.0}),
    ):
        q = dict(DEFAULT, **extra)
        cells = []
        for steps in histories:
            rows, exact = run(steps, q), reference.ExactPatch(steps, q)
            samples = np.linspace(0, len(steps) - 1, 8).astype(int)
            F = max(abs(rows[k][0] - exact.force(k)) / max(abs(exact.force(k)), 0.05) for k in samples)
            mean = max(abs(rows[k][1] - exact.mean_force(k)) / max(abs(exact.mean_force(k)), 0.05) for k in samples)
            cells.append(f"{F:.1e} / {mean:.1e}")
        state = patch_at_rest(q["L"])
        for _ in range(300):
            state, _ = distributed_lugre_step(state, v, omega, h, **q)
        step = timeit.timeit(lambda: distributed_lugre_step(state, v, omega, h, **q), number=20) / 20 * 1e6
        print(f"| {label} | " + " | ".join(cells) + f" | {step:.0f} |", flush=True)


if __name__ == "__main__":
    main()
