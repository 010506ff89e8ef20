"""What the co-simulation benches share: one timed co-simulation of an SSP system."""

import time
from pathlib import Path

from tirefriction.cosim.masters import CouplingMonitor, simulate
from tirefriction.cosim.system import CosimulationError, System


def timed_simulation(
    ssp: Path, master: str, h: float, stop: float, parameters: dict | None = None, monitor=True
) -> tuple:
    """(the result, or the CosimulationError the master gave up with; wall time [s] per simulated
    second) of ssp from 0 to stop [s] at the step h [s]; monitor: simulate's coupling monitor."""
    system = System.from_ssp(ssp, parameters)
    start = time.perf_counter()
    try:
        result = simulate(system, master, h, stop, monitor=monitor)
    except CosimulationError as error:
        result = error
    finally:
        wall = time.perf_counter() - start
        system.free()
    return result, wall / stop


def watching_monitor() -> CouplingMonitor:
    """The default coupling monitor of the explicit masters, recording instead of stopping or
    warning: afterwards its largest estimate and whether (and where) it would have stopped."""
    return CouplingMonitor(warn=lambda message: None, stop=False)


def monitor_cell(monitor: CouplingMonitor) -> str:
    """The largest coupling error estimate of a run and whether the default monitor stops it."""
    if monitor is None:
        return ""
    stop = monitor.diverged.split(":")[0].replace("diverged at ", "stop ") if monitor.diverged else "runs"
    return f"{monitor.largest[0]:7.3f} {stop:>14}"
