"""Run an SSP system in a third-party co-simulation host and save the trajectories.

python third_party.py HOST SYSTEM.ssp STEP STOP OUT.npy [--parameter-set NAME] component.variable ...

HOST is libcosim (libcosimpy) or ecos (ecospy).  libcosim applies an SSP's ParameterBindings by
itself; ecos keeps each bound ssv:ParameterSet as a named set that applies when it is selected at
initialization (--parameter-set NAME). OUT.npy holds one row per communication point
after the start (the host's time first, then the variables). Run in a process of its own: a host
that crashes takes only this process down.
"""

import sys

import numpy as np


def run_libcosim(ssp: str, step: float, stop: float, names: list, parameter_set: str | None = None) -> np.ndarray:
    from libcosimpy.CosimEnums import CosimExecutionState
    from libcosimpy.CosimExecution import CosimExecution
    from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
    from libcosimpy.CosimObserver import CosimObserver

    log_output_level(CosimLogLevel.WARNING)
    nanoseconds = round(step * 1e9)  # libcosim counts time in integer nanoseconds
    execution = CosimExecution.from_ssp_file(ssp_path=ssp, step_size=nanoseconds)
    observer = CosimObserver.create_last_value()
    execution.add_observer(observer)
    slaves = {info.name.decode(): info.index for info in execution.slave_infos()}
    references = {
        name: {v.name.decode(): v.reference for v in execution.slave_variables(index)} for name, index in slaves.items()
    }
    wanted = [(slaves[c], references[c][v]) for c, v in (n.split(".") for n in names)]
    rows = []
    for _ in range(round(stop / step)):
        if not execution.step():
            raise RuntimeError(f"libcosim: step failed: {execution.status()}")
        time = execution.status().current_time * 1e-9
        rows.append([time] + [observer.last_real_values(index, [reference])[0] for index, reference in wanted])
    if execution.status().state == CosimExecutionState.ERROR:
        raise RuntimeError(f"libcosim: {execution.status()}")
    return np.array(rows)


def run_ecos(ssp: str, step: float, stop: float, names: list, parameter_set: str | None = None) -> np.ndarray:
    from ecospy import EcosSimulation
    from ecospy.lib import EcosLib

    EcosLib.set_log_level("warn")
    rows = []
    with EcosSimulation(ssp_path=ssp, step_size=step) as simulation:
        simulation.init(parameter_set=parameter_set)
        for _ in range(round(stop / step)):
            simulation.step()
            rows.append([simulation.get_time()] + [simulation.get_real(n.replace(".", "::")) for n in names])
        simulation.terminate()
    return np.array(rows)


HOSTS = {"libcosim": run_libcosim, "ecos": run_ecos}

if __name__ == "__main__":
    host, ssp, step, stop, out, *names = sys.argv[1:]
    parameter_set = None
    if names[:1] == ["--parameter-set"]:
        parameter_set, names = names[1], names[2:]
    np.save(out, HOSTS[host](ssp, float(step), float(stop), names, parameter_set))
