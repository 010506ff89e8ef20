"""A small fmpy host for the tests: named variables, captured log messages, FMI statuses."""

from pathlib import Path

from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave

from tirefriction.cosim.masters import simulate
from tirefriction.cosim.process import CALLBACKS, STATUS, unique_instance_name
from tirefriction.cosim.system import System

_EXTRACTED = {}


class FMUInstance:
    """One co-simulation instance of an FMU, driven with names instead of value references."""

    def __init__(
        self,
        path: Path,
        instance_name: str = "instance",
        parameters: dict | None = None,
        inputs: dict | None = None,
        initialize: bool = True,
    ):
        path = Path(path)
        if path not in _EXTRACTED:
            _EXTRACTED[path] = (read_model_description(path), extract(path))
        self.description, directory = _EXTRACTED[path]
        self.variables = {v.name: v for v in self.description.modelVariables}
        instance_name, self.log = unique_instance_name(instance_name)  # log: (status, category, message)
        self.slave = FMU2Slave(
            guid=self.description.guid,
            unzipDirectory=directory,
            modelIdentifier=self.description.coSimulation.modelIdentifier,
            instanceName=instance_name,
        )
        self.slave.instantiate(callbacks=CALLBACKS, loggingOn=True)
        self.time = 0.0
        if initialize:
            self.initialize(parameters or {}, inputs or {})

    def initialize(self, parameters: dict, inputs: dict):
        self.slave.setupExperiment(startTime=0.0)
        self.slave.enterInitializationMode()
        self.set(**parameters, **inputs)
        self.slave.exitInitializationMode()

    def set(self, **values):
        for name, value in values.items():
            variable = self.variables[name]
            if variable.type == "Integer":
                self.slave.setInteger([variable.valueReference], [int(value)])
            else:
                self.slave.setReal([variable.valueReference], [float(value)])

    def get(self, *names) -> list:
        return [
            self.slave.getInteger([self.variables[n].valueReference])[0]
            if self.variables[n].type == "Integer"
            else self.slave.getReal([self.variables[n].valueReference])[0]
            for n in names
        ]

    def outputs(self) -> dict:
        names = [n for n, v in self.variables.items() if v.causality == "output"]
        return dict(zip(names, self.get(*names)))

    def step(self, h: float, **inputs) -> dict:
        """Set inputs, do one step of size h and return all outputs."""
        self.set(**inputs)
        self.slave.doStep(currentCommunicationPoint=self.time, communicationStepSize=h)
        self.time += h
        return self.outputs()

    def step_status(self, h: float, **inputs) -> str:
        """Like step, but return the FMI status name instead of raising."""
        try:
            self.step(h, **inputs)
        except FMICallException as error:
            return STATUS[error.status]
        return "OK"

    def free(self):
        self.slave.terminate()
        self.slave.freeInstance()


def cosimulate(ssp, master: str, h: float, stop: float, parameters: dict | None = None, **options):
    """The result of one of the project's masters on an SSP system {"component.variable": value}."""
    system = System.from_ssp(ssp, parameters)
    try:
        return simulate(system, master, h, stop, **options)
    finally:
        system.free()
