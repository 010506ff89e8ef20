"""The targets of the fitting tool, printed as tables.

1. Every Burckhardt road fitted by the distributed model at 20 m/s with mu_c >= 0.05 (target RMS
   <= 0.02 of mu over slip 0..1), the lumped model and Dahl beside it, and the fitted values.
2. Magic Formula curves of known B, C, D, E fitted back by the MagicFormula model (target 1e-6).
3. The fits over several speeds: why a speed-independent curve needs a joint fit.

python bench/fit_targets.py
"""

import time

import numpy as np

from tirefriction.tools.fit import bcde_data, fit, road_data
from tirefriction.tools.roads import ROADS


def road_table():
    print(
        "| road | mu_peak | slip at peak | distributed RMS | max | lumped RMS | Dahl RMS | "
        "distributed: sigma0, mu_c, mu_s, v_s, alpha, sigma2 | fit time [s] |"
    )
    print("|---|---|---|---|---|---|---|---|---|")
    for road, curve in ROADS.items():
        slip, peak = curve.peak()
        start = time.perf_counter()
        distributed = fit("LuGreDistributed", road_data(road))
        elapsed = time.perf_counter() - start
        lumped, dahl = fit("LuGreLumped", road_data(road)), fit("Dahl", road_data(road))
        p = distributed.parameters
        values = ", ".join(f"{p[k]:.4g}" for k in ("sigma0", "mu_c", "mu_s", "v_s", "alpha", "sigma2"))
        print(
            f"| {road} | {peak:.3f} | {slip:.3f} | {distributed.rms:.4f} | {distributed.max_error:.4f} | "
            f"{lumped.rms:.4f} | {dahl.rms:.4f} | {values} | {elapsed:.1f} |"
        )


def recovery_table():
    print("\n| B, C, D, E | largest relative error of PCX1, PDX1, PEX1, PKX1 | largest of PHX1, PVX1 | RMS |")
    print("|---|---|---|---|")
    for B, C, D, E in ((10.0, 1.9, 1.0, 0.97), (12.0, 1.65, 1.2, 0.5), (5.0, 2.3, 0.8, -0.5), (20.0, 1.3, 0.3, 0.0)):
        result = fit("MagicFormula", bcde_data(B, C, D, E, slips=np.linspace(-1.0, 1.0, 81)))
        expected = {"PCX1": C, "PDX1": D, "PEX1": E, "PKX1": B * C * D}
        relative = max(
            abs(result.parameters[k] - v) / max(abs(v), 1e-300) if v else abs(result.parameters[k])
            for k, v in expected.items()
        )
        shifts = max(abs(result.parameters["PHX1"]), abs(result.parameters["PVX1"]))
        print(f"| {B:g}, {C:g}, {D:g}, {E:g} | {relative:.2e} | {shifts:.2e} | {result.rms:.1e} |")


def speed_table():
    print("\n| road | fitted at | RMS at 10 m/s | RMS at 20 m/s | RMS at 30 m/s |")
    print("|---|---|---|---|---|")
    for road in ("dry-asphalt", "wet-asphalt", "snow"):
        data = {s: road_data(road, speeds=(s,)) for s in (10.0, 20.0, 30.0)}
        for label, speeds in (("20 m/s", (20.0,)), ("10, 20, 30 m/s jointly", (10.0, 20.0, 30.0))):
            result = fit("LuGreDistributed", road_data(road, speeds=speeds))
            rms = [np.sqrt(np.mean((result.curve(d.v, d.omega) - d.mu) ** 2)) for d in data.values()]
            print(f"| {road} | {label} | " + " | ".join(f"{x:.4f}" for x in rms) + " |")


if __name__ == "__main__":
    road_table()
    recovery_table()
    speed_table()
