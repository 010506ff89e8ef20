"""pythonfmu adapter: turns an FMUModel into an FMI 2.0 Co-Simulation slave.

The FMU scripts in fmu_src/ only name the model; everything FMI-specific is here: variable
registration, the generated modelDescription.xml, input and parameter checks, logging, state.
"""
import json
import math
import sys
import zlib
from typing import Any, Dict, Optional

from pythonfmu import Fmi2Slave
from pythonfmu.enums import Fmi2Causality, Fmi2Status, Fmi2Variability
from pythonfmu.variables import Integer, Real

from ..models.numerics import StepNotTaken
from .variables import FMUModel, finite_state
from .model_description import model_description

# pythonfmu 0.7's C++ wrapper (findClass, run by every fmi2Instantiate) re-executes the FMU
# script in its module dict and then releases a reference to that dict that it never took.
# Without compensation the dict is freed after the first instance and the next fmi2Instantiate
# in the process crashes.  Every execution of the script defines its slave class, so
# __init_subclass__ takes one reference back each time (a few bytes per instance).
_SCRIPT_GLOBALS_REFERENCES = []


def _checksum(state: dict) -> int:
    """CRC-32 of a state's JSON text (floats as repr: the same text after a round trip)."""
    return zlib.crc32(json.dumps(state, sort_keys=True).encode())


def _non_finite(outputs: dict) -> str:
    """'' if every output is finite, else a message naming the others (as the native FMUs say it)."""
    bad = [f"{name} = {value!r}" for name, value in outputs.items() if not math.isfinite(value)]
    return (f"the outputs {' '.join(bad)} are not finite (the parameters or the step size are beyond what "
            "the arithmetic of this model can represent)") if bad else ""


class ModelSlave(Fmi2Slave):
    """Base class of the project's pythonfmu FMUs; a subclass sets `model`."""
    model: FMUModel

    def __init_subclass__(cls, **kwargs):
        super().__init_subclass__(**kwargs)
        _SCRIPT_GLOBALS_REFERENCES.append(vars(sys.modules[cls.__module__]))

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.modelName = self.model.name
        self.description = self.model.description
        for variable in self.model.variables:
            setattr(self, variable.name, variable.start)
            kind = Integer if variable.type == "Integer" else Real
            getter = (lambda name=variable.name: self._output(name)) if variable.causality == "output" else None
            self.register_variable(kind(variable.name, causality=Fmi2Causality[variable.causality],
                                        variability=Fmi2Variability[variable.variability], getter=getter))
        self.state = None  # model state, created when initialization ends
        self.initialized = False
        self.fixed = {}  # values of the fixed parameters at initialization
        self.time = 0.0
        self.stop_time = None
        self.warning = None  # the input warning in force, logged when it first appears

    def to_xml(self, model_options: Dict[str, str] = dict()):
        from pythonfmu import __version__ as pythonfmu_version
        return model_description(self.model, f"tirefriction with PythonFMU {pythonfmu_version}",
                                 needsExecutionTool="true")

    def parameters(self) -> dict:
        return {p.name: getattr(self, p.name) for p in self.model.parameters}

    def inputs(self) -> dict:
        return {v.name: getattr(self, v.name) for v in self.model.inputs}

    def input_problems(self) -> list:
        return [f"input {msg}" for v in self.model.inputs if (msg := v.bound_violation(getattr(self, v.name)))]

    def setup_experiment(self, start_time: float, stop_time: Optional[float], tolerance: Optional[float]):
        self.time = start_time
        self.stop_time = stop_time

    def exit_initialization_mode(self):
        parameters = self.parameters()
        problems = self.model.parameter_problems(parameters) + self.input_problems()
        if problems:
            message = "initialization failed: " + "; ".join(problems)
            self.log(message, Fmi2Status.error)
            raise ValueError(message)  # pythonfmu reports fmi2Fatal: initialization fails
        state = self.model.initial_state(parameters)
        outputs = self._outputs_at(state, self.time, {})
        problem = _non_finite(outputs)
        if problem:
            message = f"initialization failed: {problem}"
            self.log(message, Fmi2Status.error)
            raise ValueError(message)
        self.state = state
        self.fixed = {p.name: parameters[p.name] for p in self.model.parameters if not p.tunable}
        self.initialized = True
        self._set_outputs(outputs)

    def _output(self, name: str) -> float:
        """An output; before initialization ends, its value at the initial state of the values
        set so far (its start value while one of them is out of its bounds, or where it is not finite)."""
        if self.initialized:
            return getattr(self, name)
        parameters = self.parameters()
        if self.model.parameter_problems(parameters) or self.input_problems():
            return getattr(self, name)
        value = self.model.evaluate(self.model.initial_state(parameters), self.inputs(), self.time, parameters)[name]
        return value if math.isfinite(value) else getattr(self, name)

    def _refuse(self, message: str) -> bool:
        self.log(message, Fmi2Status.discard)
        return False  # pythonfmu returns fmi2Discard; nothing has been changed

    def do_step(self, current_time: float, step_size: float) -> bool:
        if not (step_size > 0.0 and math.isfinite(step_size)):
            return self._refuse(f"step refused at t = {current_time!r}: communication step size "
                                f"{step_size!r} must be > 0 and finite")
        end = current_time + step_size
        if not math.isfinite(end):
            return self._refuse(f"step refused: it would end at t + h = {end!r}, not a finite time")
        # a few rounding errors of a host's running time past the stop time are accepted, for any sign
        if self.stop_time is not None and not end <= self.stop_time + 1e-12 * max(abs(self.stop_time), 1.0):
            return self._refuse(f"step refused: t = {end!r} would pass the stop time "
                                f"{self.stop_time!r} given to fmi2SetupExperiment")
        parameters = self.parameters()
        problems = self.input_problems() + self.model.parameter_problems(parameters)
        problems += [f"{name} = {parameters[name]!r} is fixed: it cannot change after "
                     f"initialization (was {value!r})"
                     for name, value in self.fixed.items() if parameters[name] != value]
        if problems:
            return self._refuse(f"step refused at t = {current_time!r}, state unchanged: "
                                + "; ".join(problems))
        try:
            state, step_means = self.model.step(self.state, self.inputs(), current_time, step_size, parameters)
        except StepNotTaken as error:  # a model's solver that cannot meet its tolerance
            return self._refuse(f"step refused at t = {current_time!r} with h = {step_size!r}, state unchanged: {error}")
        outputs = self._outputs_at(state, end, step_means)
        problem = _non_finite(outputs)
        if problem:  # the last line of defence: never a non-finite output with fmi2OK
            return self._refuse(f"step refused at t = {current_time!r} with h = {step_size!r}, state unchanged: "
                                f"{problem}")
        self.state, self.time = state, end
        self._set_outputs(outputs)
        return True

    def _outputs_at(self, state, t: float, step_means: dict) -> dict:
        """Outputs at a state, time and the held inputs, with the step means of the last step."""
        outputs = self.model.evaluate(state, self.inputs(), t, self.parameters())
        outputs.update(step_means)
        return outputs

    def _set_outputs(self, outputs: dict):
        for name, value in outputs.items():
            setattr(self, name, value)
        inputs = self.inputs()
        warning = self.model.input_warning(inputs, self.parameters())
        if warning and not self.warning:
            self.log(warning, Fmi2Status.warning)
        self.warning = warning

    def _get_fmu_state(self) -> Dict[str, Any]:
        """Every variable, the model state, time and flags, as JSON-serializable values."""
        state = {v.name: getattr(self, v.name) for v in self.model.variables}
        state["state"] = self.model.state_to_json(self.state) if self.initialized else None
        for name in ("initialized", "fixed", "time", "stop_time", "warning"):
            state[name] = getattr(self, name)
        return state

    @staticmethod
    def _fmu_state_to_bytes(state: Dict[str, Any]) -> bytes:
        """fmi2SerializeFMUstate: the state's JSON with a CRC-32 of it."""
        return json.dumps(dict(state, checksum=_checksum(state))).encode()

    @staticmethod
    def _fmu_state_from_bytes(data: bytes) -> Dict[str, Any]:
        """fmi2DeSerializeFMUstate: bytes changed on the way fail (pythonfmu: fmi2Fatal)."""
        state = json.loads(data.decode())
        if state.pop("checksum", None) != _checksum(state):
            raise ValueError("fmi2DeSerializeFMUstate: the state's bytes were changed (checksum)")
        return state

    def _set_fmu_state(self, state: Dict[str, Any]):
        """Restore a state; one with non-finite values (bytes from a file) fails with fmi2Fatal,
        the only failure pythonfmu reports here, and changes nothing."""
        parameters = {p.name: state[p.name] for p in self.model.parameters}
        times = [state["time"]] + ([] if state["stop_time"] is None else [state["stop_time"]])
        if not (finite_state([state[v.name] for v in self.model.outputs] + times)
                and (not state["initialized"] or self.model.state_is_valid(state["state"], parameters))):
            message = "fmi2SetFMUstate: the state has non-finite values; nothing changed"
            self.log(message, Fmi2Status.error)
            raise ValueError(message)
        for name, value in state.items():
            setattr(self, name, value)
        if self.initialized:
            self.state = self.model.state_from_json(self.state)
