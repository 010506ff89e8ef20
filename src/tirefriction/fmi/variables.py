"""The types of the FMU declarations: Variable (one FMI scalar) and FMUModel (one FMU's model).

The FMU adapters of both backends, the parameter checks and every modelDescription.xml are
generated from declarations of these types (tirefriction.fmi.interface collects them)."""

import dataclasses
import functools
import math
from collections.abc import Callable
from dataclasses import KW_ONLY, dataclass, field
from typing import Optional


@dataclass(frozen=True)
class Variable:
    """One FMI scalar variable; its bounds are inclusive."""

    name: str
    causality: str  # "input", "output" or "parameter"
    unit: str  # "1" for dimensionless
    description: str
    start: float = 0.0
    min: float | None = None
    max: float | None = None
    type: str = "Real"  # "Real" or "Integer"
    tunable: bool = True

    @property
    def variability(self) -> str:
        if self.causality == "parameter":
            return "tunable" if self.tunable else "fixed"
        return "continuous" if self.type == "Real" else "discrete"

    def bound_violation(self, value: float) -> str | None:
        """A message naming the variable and the bound it breaks, or None."""
        if self.type == "Integer" and value != int(value):
            return f"{self.name} = {value!r} must be an integer"
        if not math.isfinite(value):
            return f"{self.name} = {value!r} must be finite"
        if self.min is not None and not value >= self.min:
            return f"{self.name} = {value!r} must be >= {self.min:g}"
        if self.max is not None and not value <= self.max:
            return f"{self.name} = {value!r} must be <= {self.max:g}"
        return None

    def of_model(self, start: float, description: str | None = None) -> "Variable":
        """The same variable (name, unit, bounds) with a model's own default and, if given, its own
        description."""
        return dataclasses.replace(self, start=start, description=description or self.description)


def parameter(name: str, unit: str, description: str, start: float, low: float, high: float) -> Variable:
    """A tunable parameter in [low, high]: a physical quantity that must be positive gets a
    smallest value no real tire or wheel goes below, so that the arithmetic cannot underflow to 0
    or overflow (a bristle bound mu_s/(theta*sigma0), a decay rate theta*sigma0*|vr|/g)."""
    return Variable(name, "parameter", unit, description, start, min=low, max=high)


def _no_state(parameters: dict) -> None:
    return None


def _no_checks(parameters: dict) -> list:
    return []


def _no_warning(inputs: dict, parameters: dict) -> str | None:
    return None


def state_numbers(data) -> list:
    """The numbers of a model state in its JSON form (None, a number or nested lists of numbers)."""
    if data is None:
        return []
    if isinstance(data, (list, tuple)):
        return [x for item in data for x in state_numbers(item)]
    return [data]


def finite_state(data, parameters: dict | None = None) -> bool:
    """Whether every number of a model state (its JSON form) is finite."""
    return all(isinstance(x, (int, float)) and math.isfinite(x) for x in state_numbers(data))


@dataclass(frozen=True)
class FMUModel:
    """Everything an FMU needs to know about a model; the FMI layer is generic over this.

    step(state, inputs, t, h, parameters) -> (state at t + h, outputs that are step means)
    evaluate(state, inputs, t, parameters) -> all outputs at time t (step means as if h -> 0)
    initial_state(parameters) -> the state at the start; state_to_json/state_from_json for FMU states
    cross_checks(parameters) -> messages for constraints between parameters
    input_warning(inputs, parameters) -> a warning to log when the inputs enter a degraded regime, or None
    steady_state(v, omega, Fn, parameters) -> the steady F/Fn of a friction model at held inputs (None: no model of it);
    of a combined-slip model (v, v_y, omega, Fn, parameters) -> the steady (Fx/Fn, Fy/Fn, Mz/Fn)
    steady_curve([(v, omega), ...], Fn, parameters) -> a friction model's steady F/Fn at each point
    state_is_valid(state in its JSON form, parameters) -> whether a restored state is one the model can have
    initial_dependencies: {output: names of the inputs and parameters its value in
    initialization mode depends on} (ModelStructure/InitialUnknowns).  After initialization no
    output depends on an input: outputs are the values at the end of the last step.
    law: a friction model's law, what its corner module is built from (tirefriction.fmi.friction_laws);
    tire: a corner module's friction model (tirefriction.fmi.corners).
    c_sources: the shared C files its native model.c uses besides the FMI layer and the numerics
    (a corner module: its tire's).
    """

    _: KW_ONLY  # every field by name
    name: str
    description: str
    inputs: tuple
    outputs: tuple
    parameters: tuple
    step: Callable
    evaluate: Callable
    initial_state: Callable = _no_state
    state_to_json: Callable = _no_state
    state_from_json: Callable = _no_state
    cross_checks: Callable = _no_checks
    input_warning: Callable = _no_warning
    initial_dependencies: dict = field(default_factory=dict)
    state_is_valid: Callable = finite_state
    steady_state: Callable | None = None
    steady_curve: Callable | None = None
    law_checks: bool = False  # a friction law with constraints and warnings of its own
    law: dict | None = None
    tire: Optional["FMUModel"] = None
    c_sources: tuple = ()

    def __post_init__(self):
        knowns = {v.name for v in self.inputs + self.parameters}
        if set(self.initial_dependencies) != {v.name for v in self.outputs}:
            raise ValueError(
                f"{self.name}: initial dependencies declared for {sorted(self.initial_dependencies)}, "
                f"not for the outputs {[v.name for v in self.outputs]}"
            )
        for output in self.outputs:
            unknown = set(self.initial_dependencies[output.name]) - knowns
            if unknown:
                raise ValueError(f"{self.name}.{output.name} depends on unknown variables {sorted(unknown)}")

    @property
    def variables(self) -> tuple:
        return self.inputs + self.outputs + self.parameters

    @property
    def has_cross_checks(self) -> bool:
        return self.cross_checks is not _no_checks

    @property
    def has_input_warning(self) -> bool:
        return self.input_warning is not _no_warning

    @property
    def has_state_check(self) -> bool:
        return self.state_is_valid is not finite_state

    def default_parameters(self) -> dict:
        return {p.name: (int(p.start) if p.type == "Integer" else p.start) for p in self.parameters}

    @functools.cached_property
    def parameter_names(self) -> frozenset:
        return frozenset(p.name for p in self.parameters)

    def own_parameters(self, values: dict) -> dict:
        """The entries of values that are parameters of this model."""
        names = self.parameter_names
        return {k: v for k, v in values.items() if k in names}

    def parameter_problems(self, values: dict) -> list:
        """Messages for every parameter outside its bounds (empty when all are valid)."""
        problems = [msg for p in self.parameters if (msg := p.bound_violation(values[p.name]))]
        return problems + (self.cross_checks(values) if not problems else [])
