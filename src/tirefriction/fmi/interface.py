"""The FMU interface of every friction model, declared once.

Variable names, units, descriptions, defaults and bounds live here; the FMU adapters, the
parameter checks and every modelDescription.xml are generated from these declarations.
Defaults are those of Canudas de Wit & Tsiotras (CDC 1999, Table 1).
"""
import functools
import math
from dataclasses import dataclass, field
from typing import Callable, Optional

from ..models.dahl import dahl_friction, dahl_steady_state, dahl_step
from ..models.distributed import (MAX_LENGTH, distributed_lugre_friction, distributed_lugre_steady_state,
                                  distributed_lugre_step, patch_at_rest, patch_state_from_json,
                                  patch_state_to_json, patch_state_valid)
from ..models.kinematics import at_rest, relative_velocity, slip_ratio
from ..models.lumped import lumped_lugre_friction, lumped_lugre_steady_state, lumped_lugre_step
from ..models.magic_formula import (magic_formula_friction, magic_formula_steady_state, magic_formula_step,
                                    pressure_change, pressure_factors, steady_slip)
from ..models.abs_control import ControllerState, WheelMemory, controller_at_rest, controller_step
from ..models.corner import CornerError, CornerState, corner_step
from ..models.vehicle import (CORNERS, VehicleState, body_propagators, suspension_forces,
                              vehicle_acceleration, vehicle_step, wheels_locked)
from ..models.wheel import brake_ramp, initial_wheel_speed, one_wheel_step, wheel_step


@dataclass(frozen=True)
class Variable:
    """One FMI scalar variable; its bounds are inclusive."""
    name: str
    causality: str  # "input", "output" or "parameter"
    unit: str  # "1" for dimensionless
    description: str
    start: float = 0.0
    min: Optional[float] = None
    max: Optional[float] = None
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
        if self.min is not None and not value >= self.min:
            return f"{self.name} = {value!r} must be >= {self.min:g}"
        if self.max is not None and not value <= self.max:
            return f"{self.name} = {value!r} must be <= {self.max:g}"
        return None


def _parameter(name, unit, description, start, low, high):
    """A tunable parameter in [low, high]: a physical quantity that must be positive gets a
    smallest value no real tire or wheel goes below, so that the arithmetic cannot underflow to 0
    or overflow (a bristle bound mu_s/(theta*sigma0), a decay rate theta*sigma0*|vr|/g)."""
    return Variable(name, "parameter", unit, description, start, min=low, max=high)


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

SIGMA0 = _parameter("sigma0", "1/m", "Normalized rubber longitudinal stiffness", 40.0, 1e-3, 1e7)
MU_C = _parameter("mu_c", "1", "Normalized Coulomb friction", 0.5, 1e-3, 10.0)
R = _parameter("r", "m", "Effective tire radius", 0.3, 1e-2, 10.0)
STRIBECK_PARAMETERS = (
    Variable("sigma1", "parameter", "s/m", "Normalized rubber longitudinal damping", 4.9487, min=0.0, max=1e5),
    Variable("sigma2", "parameter", "s/m", "Normalized viscous relative damping", 0.0018, min=0.0, max=1e3),
    MU_C,
    _parameter("mu_s", "1", "Normalized static friction (>= mu_c)", 0.9, 1e-3, 10.0),
    _parameter("v_s", "m/s", "Stribeck relative velocity", 12.5, 1e-3, 1e4),
    _parameter("alpha", "1", "Stribeck exponent", 0.5, 1e-2, 10.0),
    _parameter("theta", "1", "Road condition factor (1: dry reference road)", 1.0, 1e-3, 1e3),
    Variable("v_d", "parameter", "m/s", "Stribeck-like velocity of the bristle damping: sigma1*exp(-(vr/v_d)^2); "
             "0: constant sigma1 (the seed's model)", 0.0, min=0.0, max=1e4),
)


def _no_state(parameters: dict) -> None:
    return None


def _no_checks(parameters: dict) -> list:
    return []


def _no_warning(inputs: dict, parameters: dict) -> Optional[str]:
    return None


def _numbers(data) -> list:
    """The numbers of a model state in its JSON form (None, a number or nested lists of numbers)."""
    if data is None:
        return []
    if isinstance(data, (list, tuple)):
        return [x for item in data for x in _numbers(item)]
    return [data]


def finite_state(data, parameters: dict = None) -> bool:
    """Whether every number of a model state (its JSON form) is finite."""
    return all(isinstance(x, (int, float)) and math.isfinite(x) for x in _numbers(data))


@dataclass(frozen=True)
class FMUModel:
    """Everything an FMU needs to know about a model; the FMI layer is generic over this.

    step(state, inputs, t, h, parameters) -> (state at t + h, outputs that are step means)
    evaluate(state, inputs, t, parameters) -> all outputs at time t (step means as if h -> 0)
    initial_state(parameters) -> the state at the start; state_to_json/state_from_json for FMU states
    cross_checks(parameters) -> messages for constraints between parameters
    input_warning(inputs, parameters) -> a warning to log when the inputs enter a degraded regime, or None
    steady_state(v, omega, Fn, parameters) -> the steady F/Fn of a friction model at held inputs (None: no model of it)
    state_is_valid(state in its JSON form, parameters) -> whether a restored state is one the model can have
    initial_dependencies: {output: names of the inputs and parameters its value in
    initialization mode depends on} (ModelStructure/InitialUnknowns).  After initialization no
    output depends on an input: outputs are the values at the end of the last step.
    """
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
    steady_state: Optional[Callable] = None
    law_checks: bool = False  # a friction law with constraints and warnings of its own
    law: Optional[dict] = None  # a friction model's law: what its corner module is built from

    def __post_init__(self):
        knowns = {v.name for v in self.inputs + self.parameters}
        if set(self.initial_dependencies) != {v.name for v in self.outputs}:
            raise ValueError(f"{self.name}: initial dependencies declared for {sorted(self.initial_dependencies)}, "
                             f"not for the outputs {[v.name for v in self.outputs]}")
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

    def own_parameters(self, values: dict) -> dict:
        """The entries of values that are parameters of this model."""
        names = {p.name for p in self.parameters}
        return {k: v for k, v in values.items() if k in names}

    def parameter_problems(self, values: dict) -> list:
        """Messages for every parameter outside its bounds (empty when all are valid)."""
        problems = [msg for p in self.parameters if (msg := p.bound_violation(values[p.name]))]
        return problems + (self.cross_checks(values) if not problems else [])


def _stribeck_order(parameters: dict) -> list:
    if "mu_s" in parameters and parameters["mu_s"] < parameters["mu_c"]:
        return [f"mu_s = {parameters['mu_s']!r} must be >= mu_c = {parameters['mu_c']!r}"]
    return []


def _lifted_wheel(inputs: dict, parameters: dict) -> Optional[str]:
    if inputs["Fn"] < 0.0:
        return f"Fn = {inputs['Fn']!r} < 0: wheel off the ground, F = 0"
    return None


def friction_model(name: str, description: str, parameters: tuple, step: Callable,
                   friction: Callable, steady_state: Callable, initial_force_dependencies: tuple,
                   initial_state: Callable = lambda parameters: 0.0,
                   state_to_json: Callable = float, state_from_json: Callable = float,
                   state_is_valid: Callable = finite_state, load_dependent: bool = False,
                   cross_checks: Callable = _stribeck_order, input_warning: Callable = _lifted_wheel,
                   deflection: str = "Mean bristle deflection over the contact patch",
                   reports_work: bool = False) -> FMUModel:
    """The FMU model of a normalized friction law.

    step(state, v, omega, h, **parameters) -> (state, mean F/Fn over the step),
    friction(state, v, omega, **parameters) -> (mean deflection z [m], F/Fn) and
    steady_state(v, omega, **parameters) -> F/Fn at held inputs after the transient; a
    load_dependent law also gets Fn = the normal load [N] among the keywords.
    F = max(Fn, 0) * F/Fn: a lifted wheel (Fn < 0) transmits no force.
    initial_force_dependencies: the inputs and parameters F, F_mean and mu depend on at the
    initial state (bristles at rest, z = 0); deflection: the description of the output z;
    reports_work: a step whose cost varies, which adds its work to a StepWork passed as `work`
    (numerics.StepWork; every step counts 1 besides).
    At rest (tirefriction.models.kinematics.at_rest: |v|, |omega| <= REST_SPEED) a step releases the
    state to initial_state and F = 0 (the FMU and its corner module alike).
    """
    law_step, law_friction = step, friction

    def step(state, v, omega, h, work=None, **p):
        if work is not None:
            work.done += 1
        if at_rest(v, omega):
            return initial_state(p), 0.0
        return law_step(state, v, omega, h, work=work, **p) if reports_work else law_step(state, v, omega, h, **p)

    def friction(state, v, omega, **p):
        z, mu = law_friction(state, v, omega, **p)
        return (z, 0.0) if at_rest(v, omega) else (z, mu)

    def keywords(inputs, p):
        return dict(p, Fn=max(inputs["Fn"], 0.0)) if load_dependent else p

    def evaluate(state, inputs, t, p):
        v, omega, load = inputs["v"], inputs["omega"], max(inputs["Fn"], 0.0)
        z, mu = friction(state, v, omega, **keywords(inputs, p))
        return {"F": load * mu, "F_mean": load * mu, "mu": mu if load > 0.0 else 0.0,
                "vr": relative_velocity(v, omega, p["r"]), "slip": slip_ratio(v, omega, p["r"]), "z": z}

    def step_held(state, inputs, t, h, p):
        state, mu_mean = step(state, inputs["v"], inputs["omega"], h, **keywords(inputs, p))
        return state, {"F_mean": max(inputs["Fn"], 0.0) * mu_mean}

    def steady(v, omega, Fn, p):
        if at_rest(v, omega):
            return 0.0
        return steady_state(v, omega, **keywords({"Fn": Fn}, model.own_parameters(p)))

    kinematic = ("v", "omega", "r")
    dependencies = {"F": initial_force_dependencies, "F_mean": initial_force_dependencies,
                    "mu": initial_force_dependencies, "vr": kinematic, "slip": kinematic, "z": ()}
    outputs = OUTPUTS[:-1] + (Variable("z", "output", "m", deflection),)
    model = FMUModel(name, description, INPUTS, outputs, parameters, step_held, evaluate,
                     initial_state, state_to_json, state_from_json, cross_checks, input_warning,
                     dependencies, state_is_valid, steady,
                     cross_checks is not _stribeck_order or input_warning is not _lifted_wheel,
                     dict(parameters=parameters, step=step, friction=friction, keywords=keywords,
                          initial_force_dependencies=initial_force_dependencies, initial_state=initial_state,
                          state_to_json=state_to_json, state_from_json=state_from_json,
                          state_is_valid=state_is_valid))
    return model


DAHL = friction_model(
    "Dahl", "Dahl friction model (normalized by the normal load)",
    (SIGMA0, MU_C,
     _parameter("beta", "1", "Shape exponent of the stress-strain curve", 1.0, 1e-2, 10.0),
     R),
    dahl_step, dahl_friction, dahl_steady_state,
    initial_force_dependencies=())  # F = Fn*sigma0*z = 0 at rest

LUGRE_LUMPED = friction_model(
    "LuGreLumped", "Lumped LuGre tire friction model with Stribeck effect",
    (SIGMA0,) + STRIBECK_PARAMETERS + (
        Variable("kappa", "parameter", "1/m", "Average-lumped patch term (adds kappa*abs(r*omega)*z to the decay)", 0.0,
                 min=0.0, max=1e4),
        R),
    lumped_lugre_step, lumped_lugre_friction, lumped_lugre_steady_state,
    # at rest dz/dt = vr: F = Fn*(sigma1(vr) + sigma2)*vr
    initial_force_dependencies=("v", "omega", "Fn", "sigma1", "v_d", "sigma2", "r"))

LUGRE_DISTRIBUTED = friction_model(
    "LuGreDistributed", "Distributed LuGre tire friction model over the contact patch",
    (SIGMA0,) + STRIBECK_PARAMETERS + (
        _parameter("L", "m", "Contact patch length", 0.25, 1e-3, MAX_LENGTH),
        Variable("N", "parameter", "1", "Resolution: the material of steps shorter than L/N is merged up to L/N",
                 100, min=1, max=100000, type="Integer", tunable=False),
        Variable("pressure", "parameter", "1", "Normal pressure over the patch: 0 uniform, 1 parabolic, "
                 "2 trapezoidal, 3 exponentially decreasing", 0, min=0, max=3, type="Integer", tunable=False),
        Variable("flat", "parameter", "1", "Flat fraction of the trapezoidal pressure (pressure = 2)", 0.5,
                 min=0.0, max=1.0),
        Variable("pressure_rate", "parameter", "1", "Rate beta of the exponential pressure exp(-beta*zeta/L) "
                 "(pressure = 3)", 2.0, min=0.0, max=50.0),
        R),
    distributed_lugre_step, distributed_lugre_friction, distributed_lugre_steady_state,
    # at rest z = 0 and dz/dt = vr: F = Fn*(sigma1(vr) + sigma2)*vr
    initial_force_dependencies=("v", "omega", "Fn", "sigma1", "v_d", "sigma2", "r"),
    initial_state=lambda parameters: patch_at_rest(parameters["L"]),
    state_to_json=patch_state_to_json, state_from_json=patch_state_from_json,
    state_is_valid=patch_state_valid, reports_work=True)

def _coefficient(name, description, start, low, high, unit="1"):
    return Variable(name, "parameter", unit, description, start, min=low, max=high)


# Defaults: the 205/60R15 91V car tire of Pacejka (2006), Table 4.2, as in examples/data/205_60R15.tir
# (MF 5.2: no pressure terms; the pressure range is MFeval's default)
MAGIC_FORMULA_COEFFICIENTS = (
    _coefficient("FNOMIN", "Nominal wheel load", 4000.0, 10.0, 1e6, "N"),
    _coefficient("PCX1", "Shape factor Cx", 1.685, 1e-2, 10.0),
    _coefficient("PDX1", "Longitudinal friction mux at FNOMIN", 1.21, 1e-3, 10.0),
    _coefficient("PDX2", "Variation of mux with load", -0.037, -10.0, 10.0),
    _coefficient("PEX1", "Curvature factor Ex at FNOMIN", 0.344, -1e3, 1e3),
    _coefficient("PEX2", "Variation of Ex with load", 0.095, -1e3, 1e3),
    _coefficient("PEX3", "Variation of Ex with load squared", -0.02, -1e3, 1e3),
    _coefficient("PEX4", "Factor of Ex's dependence on the sign of the slip", 0.0, -10.0, 10.0),
    _coefficient("PKX1", "Slip stiffness Kx/Fz at FNOMIN", 21.51, 1e-3, 1e3),
    _coefficient("PKX2", "Variation of Kx/Fz with load", -0.163, -1e3, 1e3),
    _coefficient("PKX3", "Exponent of the variation of Kx/Fz with load", 0.245, -10.0, 10.0),
    _coefficient("PHX1", "Horizontal shift SHx at FNOMIN", -0.002, -1.0, 1.0),
    _coefficient("PHX2", "Variation of SHx with load", 0.002, -1.0, 1.0),
    _coefficient("PVX1", "Vertical shift SVx/Fz at FNOMIN", 0.0, -1.0, 1.0),
    _coefficient("PVX2", "Variation of SVx/Fz with load", 0.0, -1.0, 1.0),
    _coefficient("PPX1", "Variation of Kx/Fz with the inflation pressure (MF 6.1; 0 for MF 5.x)", 0.0, -1e3, 1e3),
    _coefficient("PPX2", "Variation of Kx/Fz with the pressure squared", 0.0, -1e3, 1e3),
    _coefficient("PPX3", "Variation of mux with the inflation pressure (MF 6.1; 0 for MF 5.x)", 0.0, -1e3, 1e3),
    _coefficient("PPX4", "Variation of mux with the pressure squared", 0.0, -1e3, 1e3),
    _coefficient("INFLPRES", "Inflation pressure p (clamped to [PRESMIN, PRESMAX])", 220000.0, 0.0, 1e8, "Pa"),
    _coefficient("NOMPRES", "Nominal inflation pressure of the data: dpi = (p - NOMPRES)/NOMPRES", 220000.0,
                 1e3, 1e8, "Pa"),
    _coefficient("PRESMIN", "Smallest pressure of the data's range", 10000.0, 0.0, 1e8, "Pa"),
    _coefficient("PRESMAX", "Largest pressure of the data's range", 1e6, 0.0, 1e8, "Pa"),
)
MAGIC_FORMULA_PARAMETERS = MAGIC_FORMULA_COEFFICIENTS + (
    _coefficient("FZMIN", "Smallest load of the data's range (below it: a warning, the formula extrapolates)",
                 100.0, 0.0, 1e7, "N"),
    _coefficient("FZMAX", "Largest load of the data's range (above it: the force at FZMAX, a warning)", 10000.0, 10.0,
                 1e7, "N"),
    _coefficient("KPUMIN", "Smallest slip of the data's range: kappa' is clamped to [KPUMIN, KPUMAX]", -1.5,
                 -1e3, 0.0),
    _coefficient("KPUMAX", "Largest slip of the data's range", 1.5, 0.0, 1e3),
    _parameter("relaxation_length", "m", "Longitudinal relaxation length sigma (kappa' lags kappa by sigma/|v|)",
               0.125, 1e-3, 10.0),
)


def _load_changes(p: dict) -> tuple:
    """dfz at the ends of the load range [0, FZMAX] of the coefficients."""
    return -1.0, p["FZMAX"] / p["FNOMIN"] - 1.0


B_RANGE = (1e-100, 1e100)  # the stiffness factor Bx = Kx/(Cx*Dx) stays in here over the load range


def _range_problems(p: dict) -> list:
    """Each range of the data must be a range: FZMIN < FZMAX, KPUMIN < KPUMAX, PRESMIN < PRESMAX."""
    return [f"{low} = {p[low]!r} must be < {high} = {p[high]!r}"
            for low, high in (("FZMIN", "FZMAX"), ("KPUMIN", "KPUMAX"), ("PRESMIN", "PRESMAX"))
            if not p[low] < p[high]]


def _magic_formula_checks(p: dict) -> list:
    """The ranges; the pressure factors of Kx and mux must be > 0 at the (clamped) pressure; mux =
    (PDX1 + PDX2*dfz)*factor and Kx/Fz = (PKX1 + PKX2*dfz)*exp(PKX3*dfz)*factor must stay > 0 over
    the load range [0, FZMAX], and Bx = Kx/(Cx*Dx) within B_RANGE (each factor is monotone in dfz,
    so the ends decide: Bx lies between the products of the factors' extremes)."""
    problems = _range_problems(p)
    if problems:
        return problems
    dpi = pressure_change(p["INFLPRES"], p["NOMPRES"], p["PRESMIN"], p["PRESMAX"])
    pressure = pressure_factors(dpi, p["PPX1"], p["PPX2"], p["PPX3"], p["PPX4"])
    for factor, terms, of in zip(pressure, ("PPX1*dpi + PPX2", "PPX3*dpi + PPX4"), ("Kx", "mux")):
        if not factor > 0.0:
            problems.append(f"the pressure factor of {of} 1 + {terms}*dpi^2 = {factor!r} must be > 0 at "
                            f"dpi = {dpi!r} (INFLPRES = {p['INFLPRES']!r} Pa in [PRESMIN, PRESMAX])")
    if problems:
        return problems
    ends = _load_changes(p)
    for dfz, where in zip(ends, ("Fz = 0", f"Fz = FZMAX = {p['FZMAX']!r} N")):
        if not p["PDX1"] + p["PDX2"] * dfz > 0.0:
            problems.append(f"mux = PDX1 + PDX2*dfz = {p['PDX1'] + p['PDX2'] * dfz!r} must be > 0 at {where}")
        if not p["PKX1"] + p["PKX2"] * dfz > 0.0:
            problems.append(f"Kx/Fz = (PKX1 + PKX2*dfz)*exp(PKX3*dfz) must be > 0 at {where} "
                            f"(PKX1 + PKX2*dfz = {p['PKX1'] + p['PKX2'] * dfz!r})")
        if not abs(p["PKX3"] * dfz) <= 230.0:
            problems.append(f"PKX3*dfz = {p['PKX3'] * dfz!r} must be within [-230, 230] at {where}")
    if problems:
        return problems
    stiffness = [(p["PKX1"] + p["PKX2"] * dfz) * pressure[0] for dfz in ends]
    friction = [(p["PDX1"] + p["PDX2"] * dfz) * pressure[1] for dfz in ends]
    growth = [p["PKX3"] * dfz for dfz in ends]
    highest = max(stiffness) * math.exp(max(growth)) / (p["PCX1"] * min(friction))
    lowest = min(stiffness) * math.exp(min(growth)) / (p["PCX1"] * max(friction))
    if not (lowest >= B_RANGE[0] and highest <= B_RANGE[1]):
        problems.append(f"Bx = Kx/(Cx*Dx) must stay within [{B_RANGE[0]:g}, {B_RANGE[1]:g}] over the load range "
                        f"[0, FZMAX]: it may reach {lowest!r} to {highest!r}")
    return problems


def _magic_formula_warning(inputs: dict, parameters: dict) -> Optional[str]:
    """The first of: the load above FZMAX (the force at FZMAX) or below FZMIN (extrapolated),
    the wheel lifted, the pressure outside [PRESMIN, PRESMAX] (clamped), off rest the slip
    kappa = vr/|v| outside [KPUMIN, KPUMAX] (clamped; where omega is an input: not in the corner
    module, whose omega is its state)."""
    p, Fn = parameters, inputs["Fn"]
    if Fn > p["FZMAX"]:
        return f"Fn = {Fn!r} > FZMAX = {p['FZMAX']!r}: the force is that at FZMAX (beyond the tire data)"
    if 0.0 < Fn < p["FZMIN"]:
        return f"Fn = {Fn!r} < FZMIN = {p['FZMIN']!r}: the formula is extrapolated below the tire data's loads"
    lifted = _lifted_wheel(inputs, parameters)
    if lifted:
        return lifted
    if not p["PRESMIN"] <= p["INFLPRES"] <= p["PRESMAX"]:
        return (f"INFLPRES = {p['INFLPRES']!r} Pa is outside [PRESMIN, PRESMAX] = [{p['PRESMIN']!r}, "
                f"{p['PRESMAX']!r}]: the pressure is clamped to it")
    v = inputs["v"]
    if "omega" not in inputs or at_rest(v, inputs["omega"]):  # at rest F = 0
        return None
    kappa = steady_slip(v, inputs["omega"], p["r"])
    for limit, outside in (("KPUMIN", kappa < p["KPUMIN"]), ("KPUMAX", kappa > p["KPUMAX"])):
        if outside:
            return (f"the slip kappa = vr/|v| = {kappa!r} is outside [KPUMIN, KPUMAX] = [{p['KPUMIN']!r}, "
                    f"{p['KPUMAX']!r}]: the force is that at {limit} = {p[limit]!r}")
    return None


MAGIC_FORMULA = friction_model(
    "MagicFormula", "Magic Formula longitudinal pure-slip force with a relaxation-length transient",
    MAGIC_FORMULA_PARAMETERS + (R,),
    magic_formula_step, magic_formula_friction, magic_formula_steady_state,
    # at u = 0 the force is Fx(0, Fn), 0 at rest (kinematics.at_rest): the load, v, omega and every
    # coefficient with the pressure (not the relaxation length; kappa' = 0 is inside [KPUMIN, KPUMAX])
    initial_force_dependencies=("v", "omega", "Fn") + tuple(v.name for v in MAGIC_FORMULA_COEFFICIENTS),
    load_dependent=True, cross_checks=_magic_formula_checks, input_warning=_magic_formula_warning,
    deflection="Longitudinal deflection u of the contact point (transient slip kappa' = u/relaxation_length)",
    reports_work=True)

FRICTION_MODELS = {model.name: model for model in (DAHL, LUGRE_LUMPED, LUGRE_DISTRIBUTED, MAGIC_FORMULA)}

# The stiff, high-grip tire of the benchmark scenarios (besides the defaults)
STIFF_TIRE = dict(sigma0=181.54, sigma1=0.7, mu_c=0.8, mu_s=1.55, v_s=6.57)


def _wheel_step(state, inputs, t, h, p):
    v, omega = one_wheel_step(*state, inputs["F"], inputs["T_drive"], inputs["T_brake"], h,
                              m=p["m"], J=p["J"], r=p["r"])
    return (v, omega), {}


def _wheel_outputs(state, inputs, t, p):
    return {"v": state[0], "omega": state[1], "Fn": p["m"] * p["g"]}


TIRE_FORCE = Variable("F", "input", "N", "Longitudinal tire force on the wheel", 0.0, min=-1e7, max=1e7)
WHEEL_TORQUES = (
    Variable("T_drive", "input", "N.m", "Drive torque", 0.0, min=-1e6, max=1e6),
    Variable("T_brake", "input", "N.m", "Brake torque magnitude; opposes rotation, holds a stopped wheel",
             0.0, min=0.0, max=1e6))

# A start that is not given follows the one that is: the wheel at slip0 of the speed v0
INITIAL_SLIP = Variable("slip0", "parameter", "1", "Initial braking slip (v0 - r*omega0)/v0: the wheel starts at "
                        "omega0 = v0*(1 - slip0)/r (0: rolling freely at v0, 1: locked)", 0.0, min=0.0, max=1.0,
                        tunable=False)
INITIAL_WHEEL_SPEED = ("v0", "slip0", "r")  # what omega0 depends on

ONE_WHEEL = FMUModel(
    "OneWheel", "One-wheel (quarter-car longitudinal) system with a Coulomb brake",
    (TIRE_FORCE,) + WHEEL_TORQUES,
    (Variable("v", "output", "m/s", "Vehicle speed"),
     Variable("omega", "output", "rad/s", "Wheel angular velocity"),
     Variable("Fn", "output", "N", "Normal load m*g")),
    (_parameter("m", "kg", "Quarter-vehicle mass", 350.0, 0.1, 1e5),
     _parameter("J", "kg.m2", "Wheel moment of inertia", 1.0, 1e-3, 1e3),
     R,
     _parameter("g", "m/s2", "Gravitational acceleration", 9.81, 0.1, 100.0),
     Variable("v0", "parameter", "m/s", "Initial vehicle speed", 20.0, min=-1e3, max=1e3, tunable=False),
     INITIAL_SLIP),
    _wheel_step, _wheel_outputs,
    initial_state=lambda p: (p["v0"], initial_wheel_speed(p["v0"], p["slip0"], p["r"])),
    state_to_json=list, state_from_json=tuple,
    initial_dependencies={"v": ("v0",), "omega": INITIAL_WHEEL_SPEED, "Fn": ("m", "g")})


def _brake_outputs(state, inputs, t, p):
    return {"T_brake": brake_ramp(t, t_start=p["t_start"], t_ramp=p["t_ramp"], T_max=p["T_max"])}


BRAKE_TORQUE = FMUModel(
    "BrakeTorque", "Brake torque ramp from 0 at t_start to T_max at t_start + t_ramp, then held",
    (),
    (Variable("T_brake", "output", "N.m", "Brake torque"),),
    (Variable("t_start", "parameter", "s", "Start of the ramp", 0.0, min=0.0, max=1e6),
     Variable("t_ramp", "parameter", "s", "Duration of the ramp (0: a step)", 0.5, min=0.0, max=1e6),
     Variable("T_max", "parameter", "N.m", "Final brake torque", 1200.0, min=0.0, max=1e6)),
    lambda state, inputs, t, h, p: (state, {}), _brake_outputs,
    initial_dependencies={"T_brake": ("t_start", "t_ramp", "T_max")})

# The vehicle of the braking systems: a mid-size car at 100 km/h
V0_VEHICLE = 100.0 / 3.6
WHEEL_RADIUS = 0.3
OMEGA0_VEHICLE = V0_VEHICLE / WHEEL_RADIUS
CORNER_FORCES = tuple(Variable(f"F_{c}", "input", "N", f"Longitudinal force of the {c} tire", 0.0, min=-1e7, max=1e7)
                      for c in CORNERS)
# a car at rest with every wheel locked is held (tirefriction.models.vehicle.held_at_rest); the ABS's inputs alike
WHEEL_SPEEDS = tuple(Variable(f"omega_{c}", "input", "rad/s", f"Speed of the {c} wheel", 0.0, min=-1e4, max=1e4)
                     for c in CORNERS)
CORNER_LOADS = tuple(Variable(f"Fn_{c}", "output", "N", f"Normal load of the {c} tire (its suspension force, "
                              "0 once the wheel would lift)") for c in CORNERS)
VEHICLE_PARAMETERS = (
    _parameter("m", "kg", "Vehicle mass", 1500.0, 1.0, 1e6),
    _parameter("wheelbase", "m", "Wheelbase l", 2.7, 0.1, 100.0),
    _parameter("a", "m", "CG behind the front axle (< wheelbase)", 1.2, 0.01, 100.0),
    Variable("h_cg", "parameter", "m", "CG height above the road", 0.55, min=0.0, max=100.0),
    _parameter("I_pitch", "kg.m2", "Pitch moment of inertia", 2500.0, 0.1, 1e8),
    _parameter("k", "N/m", "Suspension stiffness per corner", 30000.0, 1.0, 1e9),
    Variable("d", "parameter", "N.s/m", "Suspension damping per corner", 3000.0, min=0.0, max=1e8),
    Variable("c_air", "parameter", "N.s2/m2", "Aerodynamic drag rho*Cd*A/2 (0.4: Cd*A = 0.65 m2)", 0.4, min=0.0, max=1e4),
    Variable("f_roll", "parameter", "1", "Rolling resistance coefficient (force f_roll*m*g at the road)", 0.01,
             min=0.0, max=1.0),
    _parameter("g", "m/s2", "Gravitational acceleration", 9.81, 0.1, 100.0),
    Variable("v0", "parameter", "m/s", "Initial speed (100 km/h), in static equilibrium", V0_VEHICLE, min=-1e3,
             max=1e3, tunable=False),
)


def _vehicle_checks(p: dict) -> list:
    if not p["a"] < p["wheelbase"]:
        return [f"a = {p['a']!r} must be < wheelbase = {p['wheelbase']!r} (the CG between the axles)"]
    return []


@functools.lru_cache(maxsize=8)
def _cached_propagators(h: float, m: float, I_pitch: float, k: float, d: float, a: float, wheelbase: float):
    return body_propagators(dict(m=m, I_pitch=I_pitch, k=k, d=d, a=a, wheelbase=wheelbase), h)


def _wheels_locked(inputs) -> bool:
    return wheels_locked(tuple(inputs[w.name] for w in WHEEL_SPEEDS))


def _vehicle_step(state, inputs, t, h, p):
    propagators = _cached_propagators(h, p["m"], p["I_pitch"], p["k"], p["d"], p["a"], p["wheelbase"])
    forces, locked = tuple(inputs[f.name] for f in CORNER_FORCES), _wheels_locked(inputs)
    end = vehicle_step(state, forces, h, propagators, locked=locked, **p)
    # the step mean; below 1 ns the difference quotient loses its digits: the acceleration at the start
    return end, {"a_x": (end.v - state.v) / h if h >= 1e-9
                 else vehicle_acceleration(state, forces, locked=locked, **p)}


def _vehicle_outputs(state, inputs, t, p):
    forces = tuple(inputs[f.name] for f in CORNER_FORCES)
    a_x = vehicle_acceleration(state, forces, locked=_wheels_locked(inputs), **p)
    outputs = {"x": state.x, "v": state.v, "a_x": a_x, "pitch": state.pitch, "heave": state.heave}
    outputs.update({load.name: max(force, 0.0) for load, force in zip(CORNER_LOADS, suspension_forces(state, p))})
    return outputs


VEHICLE = FMUModel(
    "Vehicle", "Longitudinal two-axle car with pitch and heave on four suspension spring/damper units",
    CORNER_FORCES + WHEEL_SPEEDS,
    (Variable("x", "output", "m", "Distance travelled"),
     Variable("v", "output", "m/s", "Speed (of the body and of every hub)"),
     Variable("a_x", "output", "m/s2", "Mean longitudinal acceleration over the last step (at the start and "
              "for steps below 1 ns: the acceleration the inputs give)"),
     Variable("pitch", "output", "rad", "Pitch angle, nose down positive"),
     Variable("heave", "output", "m", "CG height above its static equilibrium")) + CORNER_LOADS,
    VEHICLE_PARAMETERS, _vehicle_step, _vehicle_outputs,
    initial_state=lambda p: VehicleState(0.0, p["v0"], 0.0, 0.0, 0.0, 0.0),
    state_to_json=list, state_from_json=lambda data: VehicleState(*data), cross_checks=_vehicle_checks,
    initial_dependencies=dict(
        {"x": (), "v": ("v0",), "pitch": (), "heave": (),
         "a_x": tuple(f.name for f in CORNER_FORCES + WHEEL_SPEEDS) + ("m", "g", "f_roll", "c_air", "v0")},
        **{load.name: ("m", "g", "wheelbase", "a") for load in CORNER_LOADS}))

WHEEL_INERTIA = _parameter("J", "kg.m2", "Wheel moment of inertia", 1.2, 1e-3, 1e3)
WHEEL_RADIUS_PARAMETER = _parameter("r", "m", "Effective tire radius", WHEEL_RADIUS, 1e-2, 10.0)
WHEEL_START = (Variable("v0", "parameter", "m/s", "Initial hub speed (100 km/h: the car's v0)", V0_VEHICLE,
                        min=-1e3, max=1e3, tunable=False), INITIAL_SLIP)

WHEEL = FMUModel(
    "Wheel", "Rotation of one wheel with a Coulomb brake: J*domega/dt = T_drive - T_brake*sgn(omega) - r*F",
    (TIRE_FORCE,) + WHEEL_TORQUES,
    (Variable("omega", "output", "rad/s", "Wheel angular velocity"),),
    (WHEEL_INERTIA, WHEEL_RADIUS_PARAMETER) + WHEEL_START,
    lambda state, inputs, t, h, p: (wheel_step(state, inputs["F"], inputs["T_drive"], inputs["T_brake"], h,
                                               J=p["J"], r=p["r"]), {}),
    lambda state, inputs, t, p: {"omega": state},
    initial_state=lambda p: initial_wheel_speed(p["v0"], p["slip0"], p["r"]), state_to_json=float,
    state_from_json=float, initial_dependencies={"omega": INITIAL_WHEEL_SPEED})


ABS_WHEELS = tuple(f"omega_{c}" for c in CORNERS)
ABS_PARAMETERS = (
    _parameter("T_s", "s", "Sample period of the controller (a step may span at most 10000)", 0.01, 1e-4, 1.0),
    Variable("peak_drop", "parameter", "1", "Relative fall of the tire torque estimate below its peak that marks "
             "the peak as passed", 0.05, min=0.0, max=0.9),
    Variable("peak_slope", "parameter", "1", "Least relative fall of the estimate per unit slip past the peak",
             0.25, min=0.0, max=100.0),
    Variable("slip_min", "parameter", "1", "Slip below which no peak counts as passed", 0.02, min=0.0, max=1.0),
    _parameter("decel_hold", "m/s2", "Wheel deceleration r*domega/dt beyond which the torque is held", 15.0,
               1e-3, 1e4),
    Variable("slip_reapply", "parameter", "1", "Slip below which the brake is applied again once a peak was passed",
             0.08, min=0.0, max=1.0),
    Variable("v_min", "parameter", "m/s", "Speed below which the controller is off", 2.0, min=0.0, max=1e3),
    Variable("tau", "parameter", "s", "Time constant of the hydraulic modulator", 0.02, min=0.0, max=10.0),
    _parameter("rate_build", "N.m/s", "Largest rate of brake torque increase", 15000.0, 1.0, 1e9),
    _parameter("rate_release", "N.m/s", "Largest rate of brake torque decrease", 30000.0, 1.0, 1e9),
    WHEEL_INERTIA, WHEEL_RADIUS_PARAMETER,
)


def _abs_step(state, inputs, t, h, p):
    demands = (inputs["T_front"], inputs["T_front"], inputs["T_rear"], inputs["T_rear"])
    return controller_step(state, tuple(inputs[w] for w in ABS_WHEELS), inputs["v"], demands, t, h, **p), {}


def _abs_state_valid(data, parameters: dict) -> bool:
    """Finite, phases 0, 1 or 2, a whole sample count >= 0, a period > 0 once started (0 before)."""
    phase, *_, sample, origin, started, memory, period = data
    return (finite_state(data) and all(x in (0, 1, 2) for x in phase) and sample >= 0 and sample == int(sample)
            and started in (0, 1) and (period > 0.0 if started else period == 0.0))


def _abs_state_from_json(data) -> ControllerState:
    phase, torque, angle, distance, elapsed, previous, sample, origin, started, memory, period = data
    return ControllerState(tuple(int(x) for x in phase), tuple(torque), tuple(angle), distance, elapsed,
                           tuple(previous), int(sample), origin, int(started),
                           tuple(WheelMemory(*wheel) for wheel in memory), period)


ABS = FMUModel(
    "ABS", "ABS releasing each brake past the peak of its tire torque estimate, with a hydraulic modulator per wheel",
    tuple(Variable(w, "input", "rad/s", f"Speed of the {w[-2:]} wheel", 0.0, min=-1e4, max=1e4) for w in ABS_WHEELS)
    + (Variable("v", "input", "m/s", "Vehicle speed", 0.0, min=-1e3, max=1e3),
       Variable("T_front", "input", "N.m", "Brake demand of each front wheel", 0.0, min=0.0, max=1e6),
       Variable("T_rear", "input", "N.m", "Brake demand of each rear wheel", 0.0, min=0.0, max=1e6)),
    tuple(Variable(f"T_{c}", "output", "N.m", f"Brake torque of the {c} wheel") for c in CORNERS)
    + tuple(Variable(f"phase_{c}", "output", "1", f"Phase of the {c} wheel: 0 build, 1 hold, 2 release")
            for c in CORNERS),
    ABS_PARAMETERS, _abs_step,
    lambda state, inputs, t, p: dict(zip([f"T_{c}" for c in CORNERS] + [f"phase_{c}" for c in CORNERS],
                                         state.torque + tuple(float(x) for x in state.phase))),
    initial_state=lambda p: controller_at_rest(), state_to_json=lambda s: [list(s.phase), list(s.torque),
                                                                            list(s.angle), s.distance, s.elapsed,
                                                                            list(s.previous), s.sample, s.origin,
                                                                            s.started, [list(m) for m in s.memory],
                                                                            s.period],
    state_from_json=_abs_state_from_json, state_is_valid=_abs_state_valid,
    initial_dependencies=dict({f"T_{c}": () for c in CORNERS}, **{f"phase_{c}": () for c in CORNERS}))


CORNER_RTOL = Variable("rtol", "parameter", "1", "Local error tolerance of the wheel/tire substeps", 1e-6,
                       min=1e-12, max=1e-1)


def corner_model(friction: FMUModel) -> FMUModel:
    """<Friction>Corner: the wheel and the tire `friction` in one FMU (tirefriction.models.corner)."""
    law = friction.law
    names = {p.name for p in law["parameters"]}

    def law_keywords(inputs, p):
        return law["keywords"](inputs, {k: v for k, v in p.items() if k in names})

    def step(state, inputs, t, h, p):
        v, keywords = inputs["v"], law_keywords(inputs, p)
        def advance(law_state, omega, delta, work):
            return law["step"](law_state, v, omega, delta, work=work, **keywords)
        state, F_mean = corner_step(advance, state, v, max(inputs["Fn"], 0.0), inputs["T_drive"], inputs["T_brake"],
                                    h, J=p["J"], r=p["r"], rtol=p["rtol"])
        if not finite_state(law["state_to_json"](state.law)):
            raise CornerError("the tire's state would not be finite")
        return state, F_mean

    def evaluate(state, inputs, t, p):
        v, load = inputs["v"], max(inputs["Fn"], 0.0)
        _, mu = law["friction"](state.law, v, state.omega, **law_keywords(inputs, p))
        return {"F": load * mu, "F_mean": load * mu, "omega": state.omega, "slip": slip_ratio(v, state.omega, p["r"]),
                "mu": mu if load > 0.0 else 0.0}

    def corner_step_means(state, inputs, t, h, p):
        state, F_mean = step(state, inputs, t, h, p)
        return state, {"F_mean": F_mean}

    # the slip sees the wheel through r*omega, which starts at v0*(1 - slip0): no r; the force also
    # through the contact's at-rest switch on omega itself (kinematics.at_rest): v0, slip0 and r
    rolling = ("v0", "slip0")
    force = tuple(dict.fromkeys(n for k in law["initial_force_dependencies"]
                                for n in (INITIAL_WHEEL_SPEED if k == "omega" else (k,))))
    outputs = {o.name: o for o in friction.outputs}
    return FMUModel(
        f"{friction.name}Corner", f"Corner module: one wheel's rotation and its tire ({friction.description})",
        (INPUTS[0], INPUTS[2]) + WHEEL_TORQUES,
        (outputs["F"], outputs["F_mean"], Variable("omega", "output", "rad/s", "Wheel angular velocity"),
         outputs["slip"], outputs["mu"]),
        law["parameters"] + (WHEEL_INERTIA,) + WHEEL_START + (CORNER_RTOL,),
        corner_step_means, evaluate,
        initial_state=lambda p: CornerState(law["initial_state"](p), initial_wheel_speed(p["v0"], p["slip0"], p["r"]),
                                            0.0),
        state_to_json=lambda s: [law["state_to_json"](s.law), s.omega, s.substep],
        state_from_json=lambda data: CornerState(law["state_from_json"](data[0]), data[1], data[2]),
        cross_checks=friction.cross_checks, input_warning=friction.input_warning,
        state_is_valid=lambda data, p: (finite_state(data[1:]) and data[2] >= 0.0
                                        and law["state_is_valid"](data[0], p)),
        initial_dependencies={"F": force, "F_mean": force, "mu": force, "omega": INITIAL_WHEEL_SPEED,
                              "slip": ("v",) + rolling},
        law_checks=friction.law_checks)


CORNER_MODELS = {model.name: model for model in map(corner_model, FRICTION_MODELS.values())}

MODELS = {model.name: model for model in (*FRICTION_MODELS.values(), ONE_WHEEL, BRAKE_TORQUE, VEHICLE, WHEEL, ABS,
                                          *CORNER_MODELS.values())}


def interface_table_markdown(models=(DAHL, LUGRE_LUMPED, LUGRE_DISTRIBUTED), leave_out=()) -> str:
    """A README interface table of the given FMUs, generated from the declarations (without the
    variables in leave_out)."""
    rows = ["| variable | causality | unit | default | range | FMUs | description |",
            "|---|---|---|---|---|---|---|"]
    seen = {}
    for model in models:
        for variable in model.variables:
            if variable not in leave_out:
                seen.setdefault(variable, []).append(model.name)
    for variable, names in seen.items():
        low = "" if variable.min is None else f"[{variable.min:g}"
        high = "" if variable.max is None else f"{variable.max:g}]"
        kind = variable.causality if variable.tunable else "parameter (fixed)"
        default = "" if variable.causality == "output" else f"{variable.start:g}"
        where = "all" if len(names) == len(models) else ", ".join(names)
        rows.append(f"| `{variable.name}` | {kind} | {variable.unit} | {default} | "
                    f"{low + ', ' + high if low else ''} | {where} | {variable.description} |")
    return "\n".join(rows)


def initial_dependencies_markdown(models=tuple(MODELS.values())) -> str:
    """A README table of what each output depends on in initialization mode (InitialUnknowns)."""
    rows = ["| FMU | outputs | depend in initialization mode on |", "|---|---|---|"]
    for model in models:
        grouped = {}  # outputs with the same knowns share a row
        for output in model.outputs:
            grouped.setdefault(tuple(model.initial_dependencies[output.name]), []).append(output.name)
        for knowns, outputs in grouped.items():
            rows.append(f"| {model.name} | {', '.join(f'`{o}`' for o in outputs)} | "
                        f"{', '.join(f'`{k}`' for k in knowns) if knowns else 'no input or parameter'} |")
    return "\n".join(rows)


def corner_table_markdown() -> str:
    """The README table of the corner modules' own variables (each also has its friction law's parameters)."""
    law_parameters = {p for model in FRICTION_MODELS.values() for p in model.parameters if p.name != "r"}
    return interface_table_markdown(tuple(CORNER_MODELS.values()), leave_out=law_parameters)


if __name__ == "__main__":
    print(interface_table_markdown(), end="\n\n")
    print(interface_table_markdown((MAGIC_FORMULA,)), end="\n\n")
    print(interface_table_markdown((ONE_WHEEL, BRAKE_TORQUE)), end="\n\n")
    print(interface_table_markdown((VEHICLE, WHEEL, ABS)), end="\n\n")
    print(corner_table_markdown(), end="\n\n")
    print(initial_dependencies_markdown())
