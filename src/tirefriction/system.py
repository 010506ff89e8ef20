"""A co-simulation system read from an SSP file: FMU instances (fmpy FMU2Slave) and connections.

The masters in cosim.py drive a System; it owns everything FMI-specific: instantiation with
parameters, consistent initialization, value access by name and FMU state save/restore.
"""
import ctypes
import shutil
import tempfile
import zipfile
from dataclasses import dataclass, field
from pathlib import Path

from fmpy import calloc, extract, free, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (FMU2Slave, fmi2CallbackAllocateMemoryTYPE, fmi2CallbackFreeMemoryTYPE,
                       fmi2CallbackFunctions, fmi2CallbackLoggerTYPE)
from fmpy.logging import addLoggerProxy
from fmpy.ssp.ssd import read_ssd

STATUS = ("OK", "WARNING", "DISCARD", "ERROR", "FATAL", "PENDING")
# Callbacks handed to FMUs stay alive until the process ends: an FMU that failed fatally cannot
# be freed and may still call its logger when the process unloads it.
_CALLBACKS = []


def logging_callbacks(messages: list) -> fmi2CallbackFunctions:
    """FMI callbacks that append (status, category, message) of every FMU log call to messages.
    Keep the returned object alive as long as the instance."""
    def logger(component, instance_name, status, category, message):
        messages.append((STATUS[status], (category or b"").decode(), (message or b"").decode()))

    callbacks = fmi2CallbackFunctions()
    callbacks.logger = fmi2CallbackLoggerTYPE(logger)
    callbacks.allocateMemory = fmi2CallbackAllocateMemoryTYPE(calloc)
    callbacks.freeMemory = fmi2CallbackFreeMemoryTYPE(free)
    addLoggerProxy(ctypes.byref(callbacks))
    _CALLBACKS.append(callbacks)
    return callbacks


class CosimulationError(Exception):
    """A problem with the system description or its use (bad file, unknown variable, ...)."""


class StepRefused(CosimulationError):
    """An FMU refused a step (fmi2Discard or worse), e.g. for inputs out of its range."""


@dataclass
class Component:
    name: str
    slave: FMU2Slave
    variables: dict  # name -> fmpy ModelVariable
    inputs: list
    outputs: list
    unzip_directory: str
    usable: bool = False  # instantiated and not failed fatally (then FMI allows no further call)
    log: list = field(default_factory=list)  # (status, category, message) from the FMU
    callbacks: object = None

    def errors(self) -> str:
        """The FMU's own error messages (errors and refusals before fatal wrapper messages), one line."""
        for kinds in (("DISCARD", "ERROR"), ("FATAL",)):
            messages = [m for status, _, m in self.log if status in kinds]
            if messages:
                return " ".join("; ".join(messages).split())
        return ""

    def get(self, names) -> list:
        return list(self.slave.getReal([self.variables[n].valueReference for n in names])) if names else []

    def set(self, values: dict):
        reals = {n: v for n, v in values.items() if self.variables[n].type == "Real"}
        integers = {n: v for n, v in values.items() if self.variables[n].type == "Integer"}
        if reals:
            self.slave.setReal([self.variables[n].valueReference for n in reals], [float(v) for v in reals.values()])
        if integers:
            self.slave.setInteger([self.variables[n].valueReference for n in integers],
                                  [int(v) for v in integers.values()])


@dataclass(frozen=True)
class Connection:
    source: tuple  # (component name, output name)
    target: tuple  # (component name, input name)

    @property
    def carries_step_mean(self) -> bool:
        """Outputs named *_mean are means over the last step (e.g. the tire's F_mean)."""
        return self.source[1].endswith("_mean")


@dataclass
class System:
    """Components in the order of the SSP, and the connections between them."""
    name: str
    components: dict = field(default_factory=dict)
    connections: list = field(default_factory=list)
    directory: str = ""

    @classmethod
    def from_ssp(cls, path, parameters: dict = None, start_time: float = 0.0,
                 stop_time: float = None) -> "System":
        """Read an SSP, instantiate every FMU with parameters {"component.variable": value}
        and initialize the system consistently (inputs from connected outputs, sources first)."""
        path = Path(path)
        if not path.is_file():
            raise CosimulationError(f"{path}: no such file")
        try:
            ssd = read_ssd(str(path))
        except Exception as error:  # lxml, zip and schema errors
            raise CosimulationError(f"{path}: not a valid SSP ({error})") from error
        system = cls(ssd.name or path.stem, directory=tempfile.mkdtemp(prefix="tirefriction_ssp_"))
        try:
            with zipfile.ZipFile(path) as archive:
                archive.extractall(system.directory)
            for element in ssd.system.elements:
                system._add_component(element.name, Path(system.directory) / element.source)
            for connection in ssd.system.connections:
                system._connect((connection.startElement, connection.startConnector),
                                (connection.endElement, connection.endConnector))
            system._initialize(parameters or {}, start_time, stop_time)
        except BaseException:
            system.free()
            raise
        return system

    def _add_component(self, name: str, fmu: Path):
        if not fmu.is_file():
            raise CosimulationError(f"component {name}: FMU {fmu.name} is missing from the SSP")
        description = read_model_description(str(fmu))
        directory = extract(str(fmu))
        slave = FMU2Slave(guid=description.guid, unzipDirectory=directory,
                          modelIdentifier=description.coSimulation.modelIdentifier, instanceName=name)
        variables = {v.name: v for v in description.modelVariables}
        self.components[name] = Component(
            name, slave, variables,
            [v.name for v in description.modelVariables if v.causality == "input"],
            [v.name for v in description.modelVariables if v.causality == "output"], directory)

    def _connect(self, source: tuple, target: tuple):
        for (component, variable), causality in ((source, "output"), (target, "input")):
            self.variable(f"{component}.{variable}", causality)
        self.connections.append(Connection(source, target))

    def variable(self, path: str, causality: str = None):
        """(component, variable name) of "component.variable", checked."""
        component, _, name = path.partition(".")
        if component not in self.components:
            raise CosimulationError(f"unknown component {component!r} in {path!r} "
                               f"(components: {', '.join(self.components)})")
        variables = self.components[component].variables
        if name not in variables:
            raise CosimulationError(f"unknown variable {name!r} of component {component!r}")
        if causality is not None and variables[name].causality != causality:
            raise CosimulationError(f"{path} is not an {causality}")
        return component, name

    def _initialize(self, parameters: dict, start_time: float, stop_time):
        grouped = {}
        for path, value in parameters.items():
            component, name = self.variable(path)
            if self.components[component].variables[name].causality not in ("parameter", "input"):
                raise CosimulationError(f"{path} is neither a parameter nor an input")
            grouped.setdefault(component, {})[name] = value
        for component in self.components.values():
            component.callbacks = logging_callbacks(component.log)
            component.slave.instantiate(callbacks=component.callbacks, loggingOn=True)
            component.usable = True
            component.slave.setupExperiment(startTime=start_time, stopTime=stop_time)
            component.slave.enterInitializationMode()
            component.set(grouped.get(component.name, {}))
        # leave initialization sources first, each with its inputs set from initialized outputs
        remaining = list(self.components)
        while remaining:
            ready = [c for c in remaining if all(s[0] not in remaining for s in self._sources(c))]
            name = ready[0] if ready else remaining[0]  # a cycle: the first in SSP order
            self._set_inputs(name, self.output_values())
            try:
                self.components[name].slave.exitInitializationMode()
            except FMICallException as error:
                self.components[name].usable = error.status < 4
                raise CosimulationError(f"component {name}: "
                                        f"{self.components[name].errors() or error}") from error
            remaining.remove(name)
        for name in self.components:
            self._set_inputs(name, self.output_values())

    def _sources(self, component: str) -> list:
        return [c.source for c in self.connections if c.target[0] == component]

    def output_values(self) -> dict:
        """{(component, output): value} of every output."""
        values = {}
        for component in self.components.values():
            values.update(zip(((component.name, o) for o in component.outputs), component.get(component.outputs)))
        return values

    def _set_inputs(self, component: str, values: dict):
        self.components[component].set({c.target[1]: values[c.source] for c in self.connections
                                        if c.target[0] == component})

    def set_connected_inputs(self, values: dict, component: str = None):
        """Set the inputs of one component (or of all) from {(component, output): value}."""
        for name in ([component] if component else self.components):
            self._set_inputs(name, values)

    def set_inputs(self, values: dict):
        """Set connected inputs directly: {(component, input): value}."""
        for (component, name), value in values.items():
            self.components[component].set({name: value})

    def do_step(self, t: float, h: float, component: str = None):
        for name in ([component] if component else self.components):
            try:
                self.components[name].slave.doStep(currentCommunicationPoint=t, communicationStepSize=h)
            except FMICallException as error:
                self.components[name].usable = error.status < 4
                raise StepRefused(f"component {name} refused the step at t = {t:g}: "
                                  f"{self.components[name].errors() or error}") from None

    def get_state(self) -> dict:
        return {name: c.slave.getFMUstate() for name, c in self.components.items()}

    def set_state(self, state: dict):
        for name, c in self.components.items():
            c.slave.setFMUstate(state[name])

    def serialize_state(self) -> dict:
        """{component: bytes} of the whole system state, for a restart in another process."""
        serialized = {}
        for name, c in self.components.items():
            state = c.slave.getFMUstate()
            serialized[name] = bytes(c.slave.serializeFMUstate(state))
            c.slave.freeFMUstate(state)
        return serialized

    def restore_serialized_state(self, serialized: dict):
        for name, c in self.components.items():
            state = c.slave.deSerializeFMUstate(serialized[name])
            c.slave.setFMUstate(state)
            c.slave.freeFMUstate(state)

    def free_state(self, state: dict):
        for name, c in self.components.items():
            c.slave.freeFMUstate(state[name])

    def free(self):
        for component in self.components.values():
            if component.usable:
                try:
                    component.slave.terminate()
                except FMICallException:  # not initialized: freeing is still allowed
                    pass
                component.slave.freeInstance()
            shutil.rmtree(component.unzip_directory, ignore_errors=True)
        shutil.rmtree(self.directory, ignore_errors=True)
