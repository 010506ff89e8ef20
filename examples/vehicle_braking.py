"""Emergency stop of the two-axle car from 100 km/h, with and without ABS, on two tires.

The VehicleBraking-<Friction>Corner[-ABS] systems (four corner modules, the Vehicle FMU, two
BrakeTorque FMUs and the ABS FMU) run with the implicit master at 10 ms, native FMUs where they
were built, on tire sets that stand for a real road and tire: the default Magic Formula tire
(Pacejka's 205/60R15) and the lumped LuGre tire with the dry-asphalt and wet-asphalt presets
(fitted to Burckhardt's curves, applied by name: FMUS/roads/<road>-LuGreLumped.ssv).  Writes
vehicle_braking.png (speed, wheel slips, normal loads and brake torques) and prints the stopping
distances and times beside the bound v0^2/(2*g*mu_peak).
"""

import numpy as np
from common import parse_arguments, plt, save

from tirefriction.build import build_native_fmus, build_python_fmus, build_road_presets, build_systems, fit_road_presets
from tirefriction.cosim.braking_numbers import braking_bound, peak_friction, stopping_point
from tirefriction.cosim.masters import simulate
from tirefriction.cosim.process import exit_process
from tirefriction.cosim.ssv import read_ssv
from tirefriction.cosim.system import System
from tirefriction.fmi.interface import FRICTION_MODELS
from tirefriction.models.vehicle import CORNERS
from tirefriction.scenarios import V0_VEHICLE

# label: (friction model, road preset FMUS/roads/<name>.ssv or None for the defaults)
TIRES = {
    "Magic Formula 205/60R15": ("MagicFormula", None),
    "lumped LuGre, dry-asphalt": ("LuGreLumped", "dry-asphalt-LuGreLumped"),
    "lumped LuGre, wet-asphalt": ("LuGreLumped", "wet-asphalt-LuGreLumped"),
}
STEP, STOP = 0.01, 7.0


def system_path(fmus, friction: str, abs_control: bool):
    """The corner-module system, native if built (the FMUs and systems are built when missing)."""
    suffix = "-ABS" if abs_control else ""
    for variant in ("-native", ""):
        path = fmus / "ssp" / f"VehicleBraking-{friction}Corner{suffix}{variant}.ssp"
        if path.exists():
            return path
    build_systems(fmus, build_python_fmus(fmus))
    build_systems(fmus, build_native_fmus(fmus), "native")
    return system_path(fmus, friction, abs_control)


def preset(fmus, name: str) -> dict:
    """The road preset FMUS/roads/<name>.ssv (<road>-<Model>), fitted when missing."""
    path = fmus / "roads" / f"{name}.ssv"
    if not path.exists():
        road, model = name.rsplit("-", 1)
        build_road_presets(fmus, fit_road_presets(roads=(road,), models=(model,)))
    return read_ssv(path)


def run(fmus, friction: str, tire: dict, abs_control: bool) -> np.ndarray:
    parameters = {
        f"corner_{c}.{k}": v for c in CORNERS for k, v in FRICTION_MODELS[friction].own_parameters(tire).items()
    }
    system = System.from_ssp(system_path(fmus, friction, abs_control), parameters)
    try:
        return simulate(system, "implicit", STEP, STOP)
    finally:
        system.free()


def main():
    args = parse_arguments(__doc__.splitlines()[0])
    figure, axes = plt.subplots(2, 2, figsize=(11, 7), sharex=True)
    rows = []
    for (tire_name, (friction, name)), colour in zip(TIRES.items(), ("tab:blue", "tab:red", "tab:green")):
        model = FRICTION_MODELS[friction]
        tire = preset(args.fmus, name) if name else {}
        mu_peak = peak_friction(
            model, model.own_parameters(tire), speeds=np.linspace(0.5, V0_VEHICLE, 12), loads=(2000.0, 4000.0, 6000.0)
        )
        for abs_control, style in ((False, "--"), (True, "-")):
            result = run(args.fmus, friction, tire, abs_control)
            label = f"{tire_name}, {'ABS' if abs_control else 'no ABS'}"
            t = result["time"]
            distance, time = stopping_point(t, result["vehicle.x"], result["vehicle.v"])
            rows.append((label, distance, time, braking_bound(V0_VEHICLE, mu_peak)))
            axes[0, 0].plot(t, 3.6 * result["vehicle.v"], style, color=colour, label=label)
            for corner, width in (("FL", 1.6), ("RL", 0.8)):
                axes[0, 1].plot(t, result[f"corner_{corner}.slip"], style, color=colour, lw=width)
                axes[1, 0].plot(t, result[f"vehicle.Fn_{corner}"] / 1000.0, style, color=colour, lw=width)
                source = f"abs.T_{corner}" if abs_control else f"brake_{'front' if corner == 'FL' else 'rear'}.T_brake"
                axes[1, 1].plot(t, result[source], style, color=colour, lw=width)
    axes[0, 0].set(ylabel="speed [km/h]", title="Emergency stop from 100 km/h (implicit master, 10 ms)")
    axes[0, 1].set(ylabel="slip (thick: front, thin: rear)", ylim=(-0.05, 1.05))
    axes[1, 0].set(ylabel="normal load per wheel [kN]", xlabel="time [s]")
    axes[1, 1].set(ylabel="brake torque per wheel [N m]", xlabel="time [s]")
    axes[0, 0].legend(fontsize=8)
    for axis in axes.flat:
        axis.grid(alpha=0.3)
    save(figure, args.out, "vehicle_braking.png")
    print(f"{'case':<48} {'stopping distance [m]':>22} {'time [s]':>9} {'v0^2/(2 g mu_peak) [m]':>23}")
    for label, distance, time, bound in rows:
        print(f"{label:<48} {distance:>22.2f} {time:>9.2f} {bound:>23.2f}")


if __name__ == "__main__":
    main()
    exit_process(0)
