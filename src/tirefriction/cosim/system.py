"""A co-simulation system read from an SSP file: FMU instances (fmpy FMU2Slave) and connections.

The masters (tirefriction.cosim.masters) drive a System; it owns everything FMI-specific: instantiation with
parameters, consistent initialization, value access by name and FMU state save/restore.
"""

import math
import shutil
import tempfile
import zipfile
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import FMU2Slave, fmi2Real, fmi2ValueReference

from ..errors import TirefrictionError
from .process import CALLBACKS, unique_instance_name
from .ssp_reader import CosimulationFileError, read_system
from .systems import SYSTEM


class CosimulationError(TirefrictionError):
    """A problem with the system description or its use (bad file, unknown variable, ...)."""


class StepRefused(CosimulationError):
    """An FMU refused a step with fmi2Discard, e.g. for inputs out of its range."""


@dataclass
class Component:
    name: str
    slave: FMU2Slave
    variables: dict  # name -> fmpy ModelVariable
    inputs: list
    outputs: list
    unzip_directory: str
    can_get_and_set_state: bool = False  # the FMU's canGetAndSetFMUstate
    usable: bool = False  # instantiated and not failed fatally (then FMI allows no further call)
    log: list = field(default_factory=list)  # (status, category, message) from the FMU

    def errors(self, since: int = 0) -> str:
        """The FMU's own error messages since log entry `since` (errors and refusals before
        fatal wrapper messages), on one line."""
        for kinds in (("DISCARD", "ERROR"), ("FATAL",)):
            messages = [m for status, _, m in self.log[since:] if status in kinds]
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
            self.slave.setInteger(
                [self.variables[n].valueReference for n in integers], [int(v) for v in integers.values()]
            )


@dataclass(frozen=True)
class Connection:
    source: tuple  # (component name, output name)
    target: tuple  # (component name, input name)

    @property
    def carries_step_mean(self) -> bool:
        """Outputs named *_mean are means over the last step (e.g. the tire's F_mean)."""
        return self.source[1].endswith("_mean")


class Exchange:
    """Every output of a system as one array, and the connected inputs set from a vector of the
    connections' values: one fmi2GetReal per component for all its outputs and one fmi2SetReal
    per component for all its connected inputs, with the value references and buffers built once
    (fmpy's getReal and setReal build them on every call)."""

    def __init__(self, system: "System"):
        self.names = [(c.name, o) for c in system.components.values() for o in c.outputs]
        position = {name: i for i, name in enumerate(self.names)}
        self.sources = np.array([position[k.source] for k in system.connections], dtype=int)
        self._reads, start = [], 0
        for c in system.components.values():
            if c.outputs:
                self._reads.append(
                    (
                        c.slave,
                        *_buffers([c.variables[o].valueReference for o in c.outputs]),
                        slice(start, start + len(c.outputs)),
                    )
                )
            start += len(c.outputs)
        self.targets_of = {
            name: np.array([i for i, k in enumerate(system.connections) if k.target[0] == name], dtype=int)
            for name in system.components
        }
        self._writes, self.not_real = {}, {}
        for c in system.components.values():
            real = [i for i in self.targets_of[c.name] if c.variables[system.connections[i].target[1]].type == "Real"]
            if real:
                references = [c.variables[system.connections[i].target[1]].valueReference for i in real]
                self._writes[c.name] = (c.slave, *_buffers(references), np.array(real, dtype=int))
            others = {system.connections[i].target[1]: i for i in self.targets_of[c.name] if i not in real}
            if others:
                self.not_real[c.name] = (c, others)

    def read(self) -> np.ndarray:
        """The value of every output, in the order of names."""
        values = np.empty(len(self.names))
        for slave, references, size, buffer, view, where in self._reads:
            slave.fmi2GetReal(slave.component, references, size, buffer)
            values[where] = view
        return values

    def write(self, connection_values: np.ndarray, component: str | None = None):
        """Each connected input (of one component, or of all) set to its connection's value (in
        the order of the connections); Real inputs with one fmi2SetReal per component."""
        for name, (slave, references, size, buffer, view, which) in self._writes.items():
            if component in (None, name):
                view[:] = connection_values[which]
                slave.fmi2SetReal(slave.component, references, size, buffer)
        for name, (target, others) in self.not_real.items():
            if component in (None, name):
                target.set({variable: connection_values[i] for variable, i in others.items()})


def _buffers(references: list) -> tuple:
    """(value references, count, a value buffer and a numpy view of it) for fmi2Get/SetReal."""
    buffer = (fmi2Real * len(references))()
    return (fmi2ValueReference * len(references))(*references), len(references), buffer, np.ctypeslib.as_array(buffer)


@dataclass
class System:
    """Components in the order of the SSP, and the connections between them."""

    name: str
    components: dict = field(default_factory=dict)
    connections: list = field(default_factory=list)
    directory: str = ""
    bound: dict = field(default_factory=dict)  # the SSP's parameter bindings {"component.variable": value}
    system_parameters: dict = field(default_factory=dict)  # {"system.<name>": ["component.parameter", ...]}

    @classmethod
    def from_ssp(
        cls, path, parameters: dict | None = None, start_time: float = 0.0, stop_time: float | None = None
    ) -> "System":
        """Read an SSP, instantiate every FMU with its parameter bindings and then parameters
        {"component.variable": value} (which win; "system.<name>", a parameter of the system,
        sets that parameter of each component bound to the system's value) and initialize the
        system consistently (inputs from connected outputs, sources first)."""
        path = Path(path)
        if not path.is_file():
            raise CosimulationError(f"{path}: no such file")
        try:
            ssd = read_system(path)
        except CosimulationFileError as error:
            raise CosimulationError(str(error)) from None
        system = cls(ssd.name, directory=tempfile.mkdtemp(prefix="tirefriction_ssp_"))
        try:
            with zipfile.ZipFile(path) as archive:
                archive.extractall(system.directory)
            for name, source in ssd.elements:
                system._add_component(name, Path(system.directory) / source)
            for source, target in ssd.connections:
                system._connect(source, target)
            for name, targets in ssd.system_parameters.items():
                system.system_parameters[f"{SYSTEM}.{name}"] = [
                    ".".join(system.variable(".".join(t), "parameter")) for t in targets
                ]
            system.bound = dict(ssd.parameters)
            system._initialize(system.resolved(parameters), start_time, stop_time)
        except BaseException:
            system.free()
            raise
        return system

    def _add_component(self, name: str, fmu: Path):
        if not fmu.is_file():
            raise CosimulationError(f"component {name}: FMU {fmu.name} is missing from the SSP")
        try:
            description = read_model_description(str(fmu))
            directory = extract(str(fmu))
            instance_name, log = unique_instance_name(name)
            slave = FMU2Slave(
                guid=description.guid,
                unzipDirectory=directory,
                modelIdentifier=description.coSimulation.modelIdentifier,
                instanceName=instance_name,
            )
        except Exception as error:  # not a zip, no binary for this platform, bad XML, ...
            raise CosimulationError(f"component {name}: cannot load {fmu.name} ({error})") from error
        variables = {v.name: v for v in description.modelVariables}
        self.components[name] = Component(
            name,
            slave,
            variables,
            [v.name for v in description.modelVariables if v.causality == "input"],
            [v.name for v in description.modelVariables if v.causality == "output"],
            directory,
            bool(description.coSimulation.canGetAndSetFMUstate),
            log=log,
        )

    def _connect(self, source: tuple, target: tuple):
        for (component, variable), causality in ((source, "output"), (target, "input")):
            self.variable(f"{component}.{variable}", causality)
        self.connections.append(Connection(source, target))

    def resolved(self, parameters: dict | None = None) -> dict:
        """{"component.variable": value} of the SSP's bindings and then parameters (which win), each
        system parameter "system.<name>" given to every component parameter it stands for: those
        are one value (the body and every wheel start at one speed), so giving any of them gives
        it, and two different values are refused."""
        return {**self._spread(self.bound, "the SSP's bindings"), **self._spread(parameters or {}, "the parameters")}

    def _spread(self, values: dict, where: str) -> dict:
        unknown = [k for k in values if k.partition(".")[0] == SYSTEM and k not in self.system_parameters]
        if unknown:
            raise CosimulationError(
                f"unknown system parameter {unknown[0]!r} (system parameters: "
                f"{', '.join(self.system_parameters) or 'none'})"
            )
        values = dict(values)
        for name, targets in self.system_parameters.items():
            given = [(k, values.pop(k)) for k in (name, *targets) if k in values]
            if not given:
                continue
            (first, value), *rest = given
            other = next(((k, v) for k, v in rest if v != value), None)
            if other:
                raise CosimulationError(
                    f"{where}: {first} = {value!r} but {other[0]} = {other[1]!r}: both are "
                    f"the system's one parameter {name} ({', '.join(targets)}); give one value"
                )
            values.update(dict.fromkeys(targets, value))
        return values

    def variable(self, path: str, causality: str | None = None):
        """(component, variable name) of "component.variable", checked."""
        component, _, name = path.partition(".")
        if component not in self.components:
            raise CosimulationError(
                f"unknown component {component!r} in {path!r} (components: {', '.join(self.components)})"
            )
        variables = self.components[component].variables
        if name not in variables:
            kinds = f"{causality}s" if causality else "parameters and unconnected inputs"
            raise CosimulationError(
                f"unknown variable {name!r} of component {component!r} ({kinds}: "
                f"{', '.join(self.names_of(component, causality)) or 'none'})"
            )
        if causality is not None and variables[name].causality != causality:
            raise CosimulationError(f"{path} is not an {causality}")
        return component, name

    def names_of(self, component: str, causality: str | None = None) -> list:
        """The sorted names of a component's variables of a causality, or (None) those that can be
        given a value: its parameters and the inputs no connection drives."""
        connected = {c.target for c in self.connections}
        return sorted(
            n
            for n, v in self.components[component].variables.items()
            if (
                v.causality == causality
                if causality
                else v.causality == "parameter" or (v.causality == "input" and (component, n) not in connected)
            )
        )

    def reset(self, parameters: dict | None = None, start_time: float = 0.0, stop_time: float | None = None):
        """Back to the start (fmi2Reset of every FMU, loaded and instantiated once) and initialized
        again with the SSP's bindings and then parameters, as from_ssp does."""
        for component in self.components.values():
            try:
                component.slave.reset()
            except FMICallException as error:
                component.usable = False
                raise CosimulationError(f"component {component.name}: reset failed ({error})") from error
        self._initialize(self.resolved(parameters), start_time, stop_time, instantiate=False)

    def _initialize(self, parameters: dict, start_time: float, stop_time, instantiate: bool = True):
        grouped = {}
        connected = {c.target: c.source for c in self.connections}
        for path, value in parameters.items():
            component, name = self.variable(path)
            variable = self.components[component].variables[name]
            if variable.causality not in ("parameter", "input"):
                raise CosimulationError(f"{path} is neither a parameter nor an input")
            if (component, name) in connected:
                raise CosimulationError(f"{path} is connected to {'.'.join(connected[component, name])}")
            if not math.isfinite(value):
                raise CosimulationError(f"{path} = {value!r} must be finite")
            if variable.type == "Integer" and not (value == int(value) and -(2**31) <= value < 2**31):
                raise CosimulationError(f"{path} = {value!r} must be a 32-bit integer")
            grouped.setdefault(component, {})[name] = value
        for component in self.components.values():
            if instantiate:
                component.slave.instantiate(callbacks=CALLBACKS, loggingOn=True)
                component.usable = True
            component.slave.setupExperiment(startTime=start_time, stopTime=stop_time)
            component.slave.enterInitializationMode()
            component.set(grouped.get(component.name, {}))
        # leave initialization sources first, each with its inputs set from initialized outputs
        remaining = list(self.components)
        while remaining:
            ready = [c for c in remaining if all(s[0] not in remaining for s in self._sources(c))]
            name = ready[0] if ready else remaining[0]  # a cycle: the first in SSP order
            self.feed_inputs(self.output_values(), name)
            component = self.components[name]
            logged = len(component.log)
            try:
                component.slave.exitInitializationMode()
            except FMICallException as error:
                component.usable = error.status < 4
                raise CosimulationError(f"component {name}: {component.errors(logged) or error}") from error
            remaining.remove(name)
        self.feed_inputs(self.output_values())

    def _sources(self, component: str) -> list:
        return [c.source for c in self.connections if c.target[0] == component]

    def output_values(self) -> dict:
        """{(component, output): value} of every output."""
        values = {}
        for component in self.components.values():
            values.update(zip(((component.name, o) for o in component.outputs), component.get(component.outputs)))
        return values

    def feed_inputs(self, output_values: dict, component: str | None = None):
        """Set the connected inputs of one component (or of all) from the values of their source
        outputs, {(component, output): value}."""
        for name in [component] if component else self.components:
            self.components[name].set(
                {c.target[1]: output_values[c.source] for c in self.connections if c.target[0] == name}
            )

    def do_step(self, t: float, h: float, component: str | None = None, names=None):
        """Step one component (or those named, or all); StepRefused on fmi2Discard,
        CosimulationError if worse."""
        for name in [component] if component else names if names is not None else self.components:
            c = self.components[name]
            logged = len(c.log)
            try:
                c.slave.doStep(currentCommunicationPoint=t, communicationStepSize=h)
            except FMICallException as error:
                c.usable = error.status < 4
                kind = StepRefused if error.status == 2 else CosimulationError
                raise kind(f"component {name} refused the step at t = {t:g}: {c.errors(logged) or error}") from None

    def _call(self, name: str, function, *arguments):
        """An FMI call on a component; a failure marks a fatally failed instance unusable."""
        component = self.components[name]
        logged = len(component.log)
        try:
            return function(*arguments)
        except FMICallException as error:
            component.usable = error.status < 4
            raise CosimulationError(f"component {name}: {component.errors(logged) or error}") from None

    def get_state(self) -> dict:
        return {name: self._call(name, c.slave.getFMUstate) for name, c in self.components.items()}

    def set_state(self, state: dict, names=None):
        """Every component (or those named) back to its state in state (from get_state)."""
        for name in self.components if names is None else names:
            self._call(name, self.components[name].slave.setFMUstate, state[name])

    def serialize_state(self) -> dict:
        """{component: bytes} of the whole system state, for a restart in another process."""
        serialized = {}
        for name, c in self.components.items():
            state = self._call(name, c.slave.getFMUstate)
            serialized[name] = bytes(self._call(name, c.slave.serializeFMUstate, state))
            c.slave.freeFMUstate(state)
        return serialized

    def restore_serialized_state(self, serialized: dict):
        for name, c in self.components.items():
            state = self._call(name, c.slave.deSerializeFMUstate, serialized[name])
            self._call(name, c.slave.setFMUstate, state)
            c.slave.freeFMUstate(state)

    def free_state(self, state: dict):
        for name, c in self.components.items():
            if c.usable:
                c.slave.freeFMUstate(state[name])

    def free(self):
        for component in self.components.values():
            if component.usable:
                try:
                    component.slave.terminate()
                except FMICallException:  # not initialized: freeing is still allowed
                    pass
                component.slave.freeInstance()
                component.usable = False
            shutil.rmtree(component.unzip_directory, ignore_errors=True)
        shutil.rmtree(self.directory, ignore_errors=True)
