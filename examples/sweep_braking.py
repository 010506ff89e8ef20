"""Stopping distance over road condition, initial speed and brake torque: a sweep on Dask.

Runs the sweep of sweep_braking.toml (OneWheelBraking-LuGreLumped with native FMUs, implicit
master at 10 ms, 3 x 3 x 3 = 27 runs) on a dask.distributed LocalCluster with one worker process
per core, results in sweep_braking.parquet, and draws sweep_braking.png: a heat map of the
stopping distance over theta and v0 at the middle brake torque, and the stopping distance over
the brake torque for each theta at v0 = 20 m/s.
"""
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq

from common import parse_arguments, plt, save
from tirefriction.build import build_native_fmus, build_systems
from tirefriction.cosim.system import exit_process
from tirefriction.tools.sweep import run_sweep

SPEC = Path(__file__).resolve().parent / "sweep_braking.toml"
SYSTEM = "OneWheelBraking-LuGreLumped-native.ssp"


def system_path(fmus: Path) -> Path:
    """The native system, built when missing."""
    path = fmus / "ssp" / SYSTEM
    if not path.exists():
        build_systems(fmus, build_native_fmus(fmus), "native")
    return path


def main():
    args = parse_arguments(__doc__.splitlines()[0])
    args.out.mkdir(parents=True, exist_ok=True)
    results = args.out / "sweep_braking.parquet"
    results.unlink(missing_ok=True)  # a fresh sweep (the command line resumes instead)
    summary = run_sweep(SPEC, results, system=system_path(args.fmus), progress=False)
    rows = [row for row in pq.read_table(results).to_pylist() if row["status"] == "ok"]
    thetas = sorted({row["tire.theta"] for row in rows})
    speeds = sorted({row["wheel.v0"] for row in rows})
    torques = sorted({row["brake.T_max"] for row in rows})
    distance = {(row["tire.theta"], row["wheel.v0"], row["brake.T_max"]): row["stopping_distance"] for row in rows}

    figure, (heat, lines) = plt.subplots(1, 2, figsize=(11, 4.2))
    middle = torques[len(torques) // 2]
    grid = np.array([[distance.get((theta, v0, middle), np.nan) for v0 in speeds] for theta in thetas])
    image = heat.imshow(grid, origin="lower", aspect="auto", cmap="viridis")
    heat.set(xticks=range(len(speeds)), xticklabels=[f"{v:g}" for v in speeds], yticks=range(len(thetas)),
             yticklabels=[f"{t:g}" for t in thetas], xlabel="v0 [m/s]", ylabel="road condition theta",
             title=f"stopping distance [m], T_max = {middle:g} N m")
    for i, j in np.ndindex(grid.shape):
        light = grid[i, j] > np.nanmean(grid)
        heat.text(j, i, f"{grid[i, j]:.1f}", ha="center", va="center", color="black" if light else "white", fontsize=9)
    figure.colorbar(image, ax=heat)
    for theta in thetas:
        lines.plot(torques, [distance.get((theta, 20.0, T), np.nan) for T in torques], "o-", label=f"theta = {theta:g}")
    lines.set(xlabel="brake torque T_max [N m]", ylabel="stopping distance [m]", title="v0 = 20 m/s")
    lines.grid(alpha=0.3)
    lines.legend()
    save(figure, args.out, "sweep_braking.png")
    print(f"{summary['runs']} runs, {summary['ok']} ok, {summary['failed']} failed; {results}")
    print(f"{'theta':>6} {'v0 [m/s]':>9} " + " ".join(f"{f'T={T:g} N m':>12}" for T in torques))
    for theta in thetas:
        for v0 in speeds:
            print(f"{theta:>6g} {v0:>9g} " + " ".join(f"{distance.get((theta, v0, T), np.nan):>12.2f}"
                                                      for T in torques))


if __name__ == "__main__":
    main()
    exit_process(0)
