"""What the co-simulation benches share: one timed co-simulation of an SSP system."""
import time
from pathlib import Path

from tirefriction.cosim.masters import simulate
from tirefriction.cosim.system import CosimulationError, System


def timed_simulation(ssp: Path, master: str, h: float, stop: float, parameters: dict = None) -> tuple:
    """(the result, or the CosimulationError the master gave up with; wall time [s] per simulated
    second) of ssp from 0 to stop [s] at the step h [s]."""
    system = System.from_ssp(ssp, parameters)
    start = time.perf_counter()
    try:
        result = simulate(system, master, h, stop)
    except CosimulationError as error:
        result = error
    finally:
        wall = time.perf_counter() - start
        system.free()
    return result, wall / stop
