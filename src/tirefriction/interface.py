"""The FMU interface of every friction model, declared once.

Variable names, units, descriptions, defaults and bounds live here; the FMU adapters, the
parameter checks and every modelDescription.xml are generated from these declarations.
Defaults are those of Canudas de Wit & Tsiotras (CDC 1999, Table 1).
"""
import math
from dataclasses import dataclass
from typing import Callable, Optional

from .dahl import dahl_friction, dahl_step
from .distributed import (distributed_lugre_friction, distributed_lugre_step, patch_at_rest,
                          patch_state_from_json, patch_state_to_json)
from .lumped import lumped_lugre_friction, lumped_lugre_step


@dataclass(frozen=True)
class Variable:
    """One FMI scalar variable. Bounds are inclusive unless min_exclusive is set."""
    name: str
    causality: str  # "input", "output" or "parameter"
    unit: str  # "1" for dimensionless
    description: str
    start: float = 0.0
    min: Optional[float] = None
    max: Optional[float] = None
    min_exclusive: bool = False
    type: str = "Real"  # "Real" or "Integer"
    tunable: bool = True

    @property
    def variability(self) -> str:
        if self.causality == "parameter":
            return "tunable" if self.tunable else "fixed"
        return "continuous" if self.type == "Real" else "discrete"

    def bound_violation(self, value: float) -> Optional[str]:
        """A message naming the variable and the bound it breaks, or None."""
        if self.type == "Integer" and value != int(value):
            return f"{self.name} = {value!r} must be an integer"
        if not math.isfinite(value):
            return f"{self.name} = {value!r} must be finite"
        if self.min is not None:
            if self.min_exclusive and not value > self.min:
                return f"{self.name} = {value!r} must be > {self.min:g}"
            if not self.min_exclusive and not value >= self.min:
                return f"{self.name} = {value!r} must be >= {self.min:g}"
        if self.max is not None and not value <= self.max:
            return f"{self.name} = {value!r} must be <= {self.max:g}"
        return None


def _positive(name, unit, description, start, max_value):
    return Variable(name, "parameter", unit, description, start, min=0.0, max=max_value,
                    min_exclusive=True)


INPUTS = (
    Variable("v", "input", "m/s", "Vehicle (hub) longitudinal speed", 0.0, min=-1e3, max=1e3),
    Variable("omega", "input", "rad/s", "Wheel angular velocity", 0.0, min=-1e4, max=1e4),
    Variable("Fn", "input", "N", "Normal load (F = 0 with a warning when negative)", 0.0,
             min=-1e7, max=1e7),
)

OUTPUTS = (
    Variable("F", "output", "N", "Longitudinal tire force at the end of the step"),
    Variable("F_mean", "output", "N", "Mean longitudinal force over the last step (impulse / step size)"),
    Variable("mu", "output", "1", "Normalized friction F/Fn (0 when Fn <= 0)"),
    Variable("vr", "output", "m/s", "Relative velocity r*omega - v"),
    Variable("slip", "output", "1", "Longitudinal slip: braking (v - r*omega)/v, driving (r*omega - v)/(r*omega)"),
    Variable("z", "output", "m", "Mean bristle deflection over the contact patch"),
)

SIGMA0 = _positive("sigma0", "1/m", "Normalized rubber longitudinal stiffness", 40.0, 1e7)
MU_C = _positive("mu_c", "1", "Normalized Coulomb friction", 0.5, 10.0)
R = _positive("r", "m", "Effective tire radius", 0.3, 10.0)
STRIBECK_PARAMETERS = (
    Variable("sigma1", "parameter", "s/m", "Normalized rubber longitudinal damping", 4.9487, min=0.0, max=1e5),
    Variable("sigma2", "parameter", "s/m", "Normalized viscous relative damping", 0.0018, min=0.0, max=1e3),
    MU_C,
    Variable("mu_s", "parameter", "1", "Normalized static friction (>= mu_c)", 0.9, min=0.0, max=10.0,
             min_exclusive=True),
    _positive("v_s", "m/s", "Stribeck relative velocity", 12.5, 1e4),
    _positive("alpha", "1", "Stribeck exponent", 0.5, 10.0),
    _positive("theta", "1", "Road condition factor (1: dry reference road)", 1.0, 1e3),
)


def _bristle_at_rest(parameters: dict) -> float:
    return 0.0


@dataclass(frozen=True)
class FrictionModel:
    """A friction model: its parameters and its normalized step and output functions.

    step(state, v, omega, h, **parameters) -> (new state, mean F/Fn over the step)
    friction(state, v, omega, **parameters) -> (mean deflection z [m], F/Fn)
    initial_state(parameters) -> bristles at rest; state_to_json/state_from_json for FMU states.
    """
    name: str
    description: str
    parameters: tuple
    step: Callable
    friction: Callable
    initial_state: Callable = _bristle_at_rest
    state_to_json: Callable = float
    state_from_json: Callable = float

    @property
    def variables(self) -> tuple:
        return INPUTS + OUTPUTS + self.parameters

    def default_parameters(self) -> dict:
        return {p.name: (int(p.start) if p.type == "Integer" else p.start) for p in self.parameters}

    def parameter_problems(self, values: dict) -> list:
        """Messages for every parameter outside its bounds (empty when all are valid)."""
        problems = [msg for p in self.parameters if (msg := p.bound_violation(values[p.name]))]
        if "mu_s" in values and values["mu_s"] < values["mu_c"]:
            problems.append(f"mu_s = {values['mu_s']!r} must be >= mu_c = {values['mu_c']!r}")
        return problems


DAHL = FrictionModel(
    "Dahl", "Dahl friction model (normalized by the normal load)",
    (SIGMA0, MU_C,
     _positive("beta", "1", "Shape exponent of the stress-strain curve", 1.0, 10.0),
     R),
    dahl_step, dahl_friction)

LUGRE_LUMPED = FrictionModel(
    "LuGreLumped", "Lumped LuGre tire friction model with Stribeck effect",
    (SIGMA0,) + STRIBECK_PARAMETERS + (
        Variable("kappa", "parameter", "1/m", "Average-lumped patch term (adds kappa*abs(r*omega)*z to the decay)", 0.0,
                 min=0.0, max=1e4),
        R),
    lumped_lugre_step, lumped_lugre_friction)

LUGRE_DISTRIBUTED = FrictionModel(
    "LuGreDistributed", "Distributed LuGre tire friction model over the contact patch",
    (SIGMA0,) + STRIBECK_PARAMETERS + (
        _positive("L", "m", "Contact patch length", 0.25, 10.0),
        Variable("N", "parameter", "1", "Number of cells over the patch", 100, min=1, max=10000,
                 type="Integer", tunable=False),
        R),
    distributed_lugre_step, distributed_lugre_friction,
    initial_state=lambda parameters: patch_at_rest(int(parameters["N"])),
    state_to_json=patch_state_to_json, state_from_json=patch_state_from_json)

MODELS = {model.name: model for model in (DAHL, LUGRE_LUMPED, LUGRE_DISTRIBUTED)}


def interface_table_markdown() -> str:
    """The README's interface table, generated from the declarations."""
    rows = ["| variable | causality | unit | default | range | FMUs | description |",
            "|---|---|---|---|---|---|---|"]
    seen = {}
    for model in MODELS.values():
        for variable in model.variables:
            seen.setdefault(variable, []).append(model.name)
    for variable, models in seen.items():
        low = "" if variable.min is None else ("(" if variable.min_exclusive else "[") + f"{variable.min:g}"
        high = "" if variable.max is None else f"{variable.max:g}]"
        kind = variable.causality if variable.tunable else "parameter (fixed)"
        default = "" if variable.causality == "output" else f"{variable.start:g}"
        where = "all" if len(models) == len(MODELS) else ", ".join(models)
        rows.append(f"| `{variable.name}` | {kind} | {variable.unit} | {default} | "
                    f"{low + ', ' + high if low else ''} | {where} | {variable.description} |")
    return "\n".join(rows)


if __name__ == "__main__":
    print(interface_table_markdown())
