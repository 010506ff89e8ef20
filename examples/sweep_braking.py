"""Stopping distance over road condition, initial speed and brake torque: sweeps on Dask.

Runs the sweeps of sweep_braking.toml (OneWheelBraking-LuGreLumped, implicit master at 10 ms,
3 x 3 x 3 = 27 runs) and sweep_vehicle.toml (the car on four LuGreLumped corner modules, Jacobi
at 1 ms, 3 roads x 4 pedal torques) with native FMUs on a dask.distributed LocalCluster with one
worker process per core, results in sweep_braking.parquet and sweep_vehicle.parquet, and draws
sweep_braking.png: a heat map of the one-wheel stopping distance over theta and v0 at the middle
brake torque, the stopping distance over the brake torque for each theta at v0 = 20 m/s, and the
car's stopping distance over the pedal torque for each theta.
"""

from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
from common import parse_arguments, plt, save

from tirefriction.build import build_native_fmus, build_systems
from tirefriction.cosim.process import exit_process
from tirefriction.scenarios import FRONT_SHARE
from tirefriction.tools.sweep import run_sweep

HERE = Path(__file__).resolve().parent
# spec: the system it runs here
SWEEPS = {
    "sweep_braking": "OneWheelBraking-LuGreLumped-native.ssp",
    "sweep_vehicle": "VehicleBraking-LuGreLumpedCorner-native.ssp",
}


def sweep(fmus: Path, out: Path, name: str) -> list:
    """The rows of a fresh run of the sweep `name` on the native system (built when missing)."""
    system = fmus / "ssp" / SWEEPS[name]
    if not system.exists():
        build_systems(fmus, build_native_fmus(fmus), "native")
    results = out / f"{name}.parquet"
    results.unlink(missing_ok=True)  # a fresh sweep (the command line resumes instead)
    summary = run_sweep(HERE / f"{name}.toml", results, system=system, progress=False)
    print(f"{name}: {summary['runs']} runs, {summary['ok']} ok, {summary['failed']} failed; {results}")
    return [row for row in pq.read_table(results).to_pylist() if row["status"] == "ok"]


def main():
    args = parse_arguments(__doc__.splitlines()[0])
    args.out.mkdir(parents=True, exist_ok=True)
    rows = sweep(args.fmus, args.out, "sweep_braking")
    car = sweep(args.fmus, args.out, "sweep_vehicle")
    thetas = sorted({row["tire.theta"] for row in rows})
    speeds = sorted({row["wheel.v0"] for row in rows})
    torques = sorted({row["brake.T_max"] for row in rows})
    distance = {(row["tire.theta"], row["wheel.v0"], row["brake.T_max"]): row["stopping_distance"] for row in rows}

    figure, (heat, lines, vehicle) = plt.subplots(1, 3, figsize=(16, 4.2))
    middle = torques[len(torques) // 2]
    grid = np.array([[distance.get((theta, v0, middle), np.nan) for v0 in speeds] for theta in thetas])
    image = heat.imshow(grid, origin="lower", aspect="auto", cmap="viridis")
    heat.set(
        xticks=range(len(speeds)),
        xticklabels=[f"{v:g}" for v in speeds],
        yticks=range(len(thetas)),
        yticklabels=[f"{t:g}" for t in thetas],
        xlabel="v0 [m/s]",
        ylabel="road condition theta",
        title=f"stopping distance [m], T_max = {middle:g} N m",
    )
    for i, j in np.ndindex(grid.shape):
        light = grid[i, j] > np.nanmean(grid)
        heat.text(j, i, f"{grid[i, j]:.1f}", ha="center", va="center", color="black" if light else "white", fontsize=9)
    figure.colorbar(image, ax=heat)
    for theta in thetas:
        lines.plot(torques, [distance.get((theta, 20.0, T), np.nan) for T in torques], "o-", label=f"theta = {theta:g}")
    lines.set(xlabel="brake torque T_max [N m]", ylabel="stopping distance [m]", title="v0 = 20 m/s")
    lines.grid(alpha=0.3)
    lines.legend()
    for theta in sorted({row["corner_FL.theta"] for row in car}):
        points = sorted(
            (row["brake_front.T_max"] / (FRONT_SHARE / 2), row["stopping_distance"])
            for row in car
            if row["corner_FL.theta"] == theta
        )
        vehicle.plot(*zip(*points), "o-", label=f"theta = {theta:g}")
    vehicle.set(
        xlabel="pedal torque [N m]",
        ylabel="stopping distance [m]",
        title="the car from 100 km/h (corner modules, Jacobi 1 ms)",
    )
    vehicle.grid(alpha=0.3)
    vehicle.legend()
    save(figure, args.out, "sweep_braking.png")
    print(f"{'theta':>6} {'v0 [m/s]':>9} " + " ".join(f"{f'T={T:g} N m':>12}" for T in torques))
    for theta in thetas:
        for v0 in speeds:
            print(
                f"{theta:>6g} {v0:>9g} " + " ".join(f"{distance.get((theta, v0, T), np.nan):>12.2f}" for T in torques)
            )
    print(f"\nthe car: {'theta':>6} {'pedal [N m]':>12} {'stopping distance [m]':>22} {'time [s]':>9}")
    for row in car:
        print(
            f"         {row['corner_FL.theta']:>6g} {row['brake_front.T_max'] / (FRONT_SHARE / 2):>12.0f} "
            f"{row['stopping_distance']:>22.2f} {row['stopping_time']:>9.2f}"
        )


if __name__ == "__main__":
    main()
    exit_process(0)
