"""An FMU under validation, driven with fmpy by variable names: a case's held inputs at a step size,
the statuses it returns and the messages it logs."""

import itertools
import shutil
from functools import cached_property
from pathlib import Path

from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave

from ...cosim.process import CALLBACKS, STATUS, unique_instance_name
from ...errors import TirefrictionError
from ...fmi.variables import FMUModel
from .cases import Case, communication_points, held_inputs


def status_name(status: int) -> str:
    """fmi2OK, fmi2Warning, fmi2Discard, ... of an FMI 2.0 status code."""
    return f"fmi2{STATUS[status].title()}"


class FMU:
    """An FMU's description and, once an instance is made, its extracted files (close() removes them)."""

    def __init__(self, path: Path):
        self.path = Path(path)
        self.description = read_model_description(str(self.path), validate=False)  # checked by description.py
        self.variables = {v.name: v for v in self.description.modelVariables}

    @cached_property
    def directory(self) -> str:
        return extract(str(self.path))

    def close(self) -> None:
        if "directory" in self.__dict__:
            shutil.rmtree(self.directory, ignore_errors=True)

    def start_values(self, model: FMUModel) -> dict:
        """The FMU's own parameter values (its start values), by the model's parameter names."""
        values = {}
        for p in model.parameters:
            start = self.variables[p.name].start
            values[p.name] = int(start) if p.type == "Integer" else float(start)
        return values

    def instance(self) -> "Instance":
        return Instance(self)


class Instance:
    """One co-simulation instance; every call's failure raises FMICallException (its status)."""

    def __init__(self, fmu: FMU):
        self.fmu = fmu
        name, self.log = unique_instance_name("validate")  # [(status, category, message), ...]
        self.slave = FMU2Slave(
            guid=fmu.description.guid,
            unzipDirectory=fmu.directory,
            modelIdentifier=fmu.description.coSimulation.modelIdentifier,
            instanceName=name,
        )
        self.slave.instantiate(callbacks=CALLBACKS, loggingOn=True)
        self.time = 0.0
        self.fatal = False  # a call returned fmi2Fatal: no other call may follow

    def failed(self, error: FMICallException) -> str:
        """The status name of a failed call (remembering a fatal one)."""
        self.fatal = self.fatal or STATUS[error.status] == "FATAL"
        return status_name(error.status)

    def set(self, values: dict) -> None:
        for name, value in values.items():
            variable = self.fmu.variables[name]
            if variable.type == "Integer":
                self.slave.setInteger([variable.valueReference], [int(value)])
            else:
                self.slave.setReal([variable.valueReference], [float(value)])

    def get(self, names: list) -> list:
        return [
            float(self.slave.getInteger([self.fmu.variables[n].valueReference])[0])
            if self.fmu.variables[n].type == "Integer"
            else self.slave.getReal([self.fmu.variables[n].valueReference])[0]
            for n in names
        ]

    def initialize(self, parameters: dict, inputs: dict, stop_time: float | None) -> None:
        self.slave.setupExperiment(startTime=0.0, stopTime=stop_time)
        self.slave.enterInitializationMode()
        self.set(dict(parameters, **inputs))
        self.slave.exitInitializationMode()

    def step(self, h: float, inputs: dict) -> None:
        self.set(inputs)
        self.slave.doStep(currentCommunicationPoint=self.time, communicationStepSize=h)
        self.time += h

    def messages(self) -> str:
        return " / ".join(message for _, _, message in self.log[-3:])

    def free(self) -> None:
        """Terminate and free, unless a call failed fatally (then the instance cannot be freed)."""
        if self.fatal:
            return
        try:
            self.slave.terminate()
        except FMICallException:  # from a state that cannot terminate (FMI's error state)
            pass
        self.slave.freeInstance()


class RunFailed(TirefrictionError):
    """A call of a run that did not return fmi2OK or fmi2Warning: which one, when, what the FMU said."""


def run_case(fmu: FMU, model: FMUModel, case: Case, h: float) -> list:
    """[[t, output, ...], ...] of the FMU at every communication point of step h [s] (RunFailed)."""
    rows, names = case.rows(), [v.name for v in model.outputs]
    instance = fmu.instance()
    call = "fmi2ExitInitializationMode"
    try:
        instance.initialize(case.parameters, held_inputs(rows, 0.0, h), case.stop_time)
        table = [[0.0] + instance.get(names)]
        points = communication_points(case.stop_time, h)
        for t, end in itertools.pairwise(points):
            call = f"fmi2DoStep at t = {t:.6g} s"
            instance.time = t
            instance.step(end - t, held_inputs(rows, t, h))
            table.append([end] + instance.get(names))
    except FMICallException as error:
        raise RunFailed(f"{call} returned {instance.failed(error)}: {instance.messages()}") from None
    finally:
        instance.free()
    return table
