"""Fit each friction model to the example tire's Magic Formula at Fz = 4 kN, then brake one wheel past the
peak of the curve on the MagicFormula FMU and on the fitted LuGre FMUs side by side (implicit master, 10 ms)."""

import matplotlib.pyplot as plt
import numpy as np
from common import ROOT, fmu_path, parse_arguments, save

from tirefriction.cosim.masters import simulate
from tirefriction.cosim.process import exit_process
from tirefriction.cosim.system import System
from tirefriction.tools.fit import fit, plot_fits, tir_data
from tirefriction.tools.tir import read_tir

LOAD, SPEED = 4000.0, 20.0  # [N], [m/s]: the load of the fit and the braking's initial speed
BRAKE = {"brake.T_max": 1600.0, "brake.t_ramp": 0.5}  # [N.m], [s]: past the tire's peak (1.21*4 kN*0.3135 m)
STOP = 2.5  # [s]


def main():
    args = parse_arguments(__doc__)
    fmu_path(args.fmus, "MagicFormula")  # builds the FMUs and systems if missing
    tire = read_tir(ROOT / "examples" / "data" / "205_60R15.tir")
    data = tir_data(tire, LOAD, speeds=(SPEED,), slips=-np.linspace(0.0, 1.0, 41))
    results = [fit(model, data) for model in ("Dahl", "LuGreLumped", "LuGreDistributed")]
    print("| model | RMS of mu | max error |\n|---|---|---|")
    for result in results:
        print(f"| {result.model} | {result.rms:.4f} | {result.max_error:.4f} |")
    args.out.mkdir(parents=True, exist_ok=True)
    print(plot_fits(results, args.out / "fit_magic_formula.png"))

    figure, (speed_axis, force_axis) = plt.subplots(1, 2, figsize=(11, 4.5))
    wheel = {"wheel.m": LOAD / 9.81, "wheel.r": tire.unloaded_radius, "wheel.v0": SPEED}  # rolling freely at the start
    # fitted at 20 m/s, the LuGre sets grip more at lower speeds (their Stribeck function is one of
    # vr = -s*v): a joint fit over the speeds of the stop follows the speed-independent Magic Formula
    joint = fit(
        "LuGreDistributed", tir_data(tire, LOAD, speeds=(5.0, 10.0, 15.0, 20.0), slips=-np.linspace(0.0, 1.0, 41))
    )
    tires = (
        [("MagicFormula", "MagicFormula", tire.fmu_parameters())]
        + [(r.model, f"{r.model} (fitted at 20 m/s)", r.parameters) for r in results[1:]]
        + [(joint.model, f"{joint.model} (fitted at 5..20 m/s)", joint.parameters)]
    )
    print(f"| tire | v at {STOP:g} s [m/s] | distance [m] | wheel locked at [s] |\n|---|---|---|---|")
    for k, (model, label, parameters) in enumerate(tires):
        ssp = args.fmus / "ssp" / f"OneWheelBraking-{model}.ssp"
        tire_values = {f"tire.{name}": value for name, value in parameters.items() if name != "r"}
        system = System.from_ssp(ssp, {**wheel, **BRAKE, **tire_values, "tire.r": tire.unloaded_radius}, stop_time=STOP)
        try:
            result = simulate(system, "implicit", 0.01, STOP, progress=False)
        finally:
            system.free()
        distance = float(np.sum(0.5 * (result["wheel.v"][1:] + result["wheel.v"][:-1]) * np.diff(result["time"])))
        locked = (
            result["time"][np.argmax(result["wheel.omega"] <= 0.0)] if np.any(result["wheel.omega"] <= 0.0) else np.nan
        )
        print(f"| {label} | {result['wheel.v'][-1]:.3f} | {distance:.2f} | {locked:.2f} |")
        speed_axis.plot(result["time"], result["wheel.v"], color=f"C{k}", label=f"{label}: v")
        speed_axis.plot(
            result["time"], tire.unloaded_radius * result["wheel.omega"], "--", color=f"C{k}", label=f"{label}: r*omega"
        )
        force_axis.plot(result["time"], -result["tire.F_mean"] / LOAD, color=f"C{k}", label=label)
    speed_axis.set_xlabel("t [s]"), speed_axis.set_ylabel("speed [m/s]"), speed_axis.grid(True)
    speed_axis.legend(fontsize=7)
    speed_axis.set_title("One-wheel braking, 205/60R15 at 4 kN")
    force_axis.set_xlabel("t [s]"), force_axis.set_ylabel("|F| / Fn"), force_axis.grid(True)
    force_axis.legend(fontsize=8)
    save(figure, args.out, "fit_magic_formula_braking.png")


if __name__ == "__main__":
    main()
    exit_process(0)  # without pythonfmu's library destructors (see tirefriction.cosim.process)
