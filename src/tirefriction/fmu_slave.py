"""pythonfmu adapter: turns a FrictionModel into an FMI 2.0 Co-Simulation slave.

The FMU scripts in fmu_src/ only name the model; everything FMI-specific is here.
"""
import math
import sys
from typing import Any, Dict, Optional

from pythonfmu import Fmi2Slave
from pythonfmu.enums import Fmi2Causality, Fmi2Status, Fmi2Variability
from pythonfmu.variables import Integer, Real

from .interface import INPUTS, FrictionModel
from .kinematics import relative_velocity, slip_ratio
from .model_description import model_description


# pythonfmu 0.7's C++ wrapper (findClass, run by every fmi2Instantiate) re-executes the FMU
# script in its module dict and then releases a reference to that dict that it never took.
# Without compensation the dict is freed after the first instance and the next fmi2Instantiate
# in the process crashes.  Every execution of the script defines its slave class, so
# __init_subclass__ takes one reference back each time (a few bytes per instance).
_SCRIPT_GLOBALS_REFERENCES = []


class FrictionSlave(Fmi2Slave):
    """Base class of the friction FMUs; a subclass sets `model`."""
    model: FrictionModel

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
            self.register_variable(kind(variable.name, causality=Fmi2Causality[variable.causality],
                                        variability=Fmi2Variability[variable.variability]))
        self.state = None  # bristle state, created when initialization ends
        self.fixed = {}  # values of the fixed parameters at initialization
        self.stop_time = None
        self.wheel_lifted = False

    def to_xml(self, model_options: Dict[str, str] = dict()):
        from pythonfmu import __version__ as pythonfmu_version
        return model_description(self.model, f"tirefriction with PythonFMU {pythonfmu_version}",
                                 needsExecutionTool="true")

    def parameters(self) -> dict:
        return {p.name: getattr(self, p.name) for p in self.model.parameters}

    def setup_experiment(self, start_time: float, stop_time: Optional[float], tolerance: Optional[float]):
        self.stop_time = stop_time

    def input_problems(self) -> list:
        return [f"input {msg}" for v in INPUTS if (msg := v.bound_violation(getattr(self, v.name)))]

    def exit_initialization_mode(self):
        problems = self.model.parameter_problems(self.parameters()) + self.input_problems()
        if problems:
            message = "initialization failed: " + "; ".join(problems)
            self.log(message, Fmi2Status.error)
            raise ValueError(message)  # pythonfmu reports fmi2Fatal: initialization fails
        self.state = self.model.initial_state(self.parameters())
        self.fixed = {p.name: getattr(self, p.name) for p in self.model.parameters if not p.tunable}
        self._update_outputs(None)

    def _refuse(self, message: str) -> bool:
        self.log(message, Fmi2Status.discard)
        return False  # pythonfmu returns fmi2Discard; nothing has been changed

    def do_step(self, current_time: float, step_size: float) -> bool:
        if not (step_size > 0.0 and math.isfinite(step_size)):
            return self._refuse(f"step refused at t = {current_time!r}: communication step size "
                                f"{step_size!r} must be > 0 and finite")
        if self.stop_time is not None and current_time + step_size > self.stop_time * (1 + 1e-12) + 1e-12:
            return self._refuse(f"step refused: t = {current_time + step_size!r} would pass the stop "
                                f"time {self.stop_time!r} given to fmi2SetupExperiment")
        parameters = self.parameters()
        problems = self.input_problems() + self.model.parameter_problems(parameters)
        problems += [f"{name} = {parameters[name]!r} is fixed: it cannot change after "
                     f"initialization (was {value!r})"
                     for name, value in self.fixed.items() if parameters[name] != value]
        if problems:
            return self._refuse(f"step refused at t = {current_time!r}, state unchanged: "
                                + "; ".join(problems))
        self.state, mu_mean = self.model.step(self.state, self.v, self.omega, step_size, **parameters)
        self._update_outputs(mu_mean)
        return True

    def _update_outputs(self, mu_mean):
        """Outputs at the current state and held inputs; mu_mean None means no step yet."""
        parameters = self.parameters()
        self.z, mu = self.model.friction(self.state, self.v, self.omega, **parameters)
        load = self.Fn
        if load < 0.0 and not self.wheel_lifted:
            self.log(f"Fn = {load!r} < 0: wheel off the ground, F = 0", Fmi2Status.warning)
        self.wheel_lifted = load < 0.0
        load = max(load, 0.0)
        self.mu = mu if load > 0.0 else 0.0
        self.F = load * mu
        self.F_mean = load * (mu if mu_mean is None else mu_mean)
        self.vr = relative_velocity(self.v, self.omega, parameters["r"])
        self.slip = slip_ratio(self.v, self.omega, parameters["r"])

    def _get_fmu_state(self) -> Dict[str, Any]:
        """Every variable, the bristle state and the flags, as JSON-serializable values."""
        state = {v.name: getattr(self, v.name) for v in self.model.variables}
        state["state"] = None if self.state is None else self.model.state_to_json(self.state)
        state["fixed"] = self.fixed
        state["wheel_lifted"] = self.wheel_lifted
        return state

    def _set_fmu_state(self, state: Dict[str, Any]):
        for name, value in state.items():
            setattr(self, name, value)
        if self.state is not None:
            self.state = self.model.state_from_json(self.state)
