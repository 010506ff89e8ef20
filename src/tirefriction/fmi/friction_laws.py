"""The FMU declarations of the friction laws: Dahl, LuGre lumped and distributed, Magic Formula.

Every friction FMU has the inputs v, omega, Fn and the outputs F, F_mean, mu, vr, slip, z; each law
declares its parameters and gives its equations (tirefriction.models).  Defaults are those of
Canudas de Wit & Tsiotras (CDC 1999, Table 1); the Magic Formula's those of Pacejka (2006), Table 4.2.
"""

import math
from collections.abc import Callable

from ..models.dahl import dahl_friction, dahl_steady_state, dahl_step
from ..models.distributed import (
    MAX_LENGTH,
    distributed_lugre_friction,
    distributed_lugre_steady_state,
    distributed_lugre_step,
    patch_at_rest,
    patch_state_from_json,
    patch_state_to_json,
    patch_state_valid,
)
from ..models.kinematics import at_rest, relative_velocity, slip_ratio
from ..models.lumped import lumped_lugre_friction, lumped_lugre_steady_state, lumped_lugre_step
from ..models.magic_formula import (
    magic_formula_friction,
    magic_formula_steady_state,
    magic_formula_step,
    pressure_change,
    pressure_factors,
    steady_slip,
)
from . import checks
from .variables import FMUModel, Variable, finite_state, parameter
from .wheel_variables import LOAD, SPEED, WHEEL_SPEED, R

INPUTS = (SPEED, WHEEL_SPEED, LOAD)

OUTPUTS = (
    Variable("F", "output", "N", "Longitudinal tire force at the end of the step"),
    Variable("F_mean", "output", "N", "Mean longitudinal force over the last step (impulse / step size)"),
    Variable("mu", "output", "1", "Normalized friction F/Fn (0 when Fn <= 0)"),
    Variable("vr", "output", "m/s", "Relative velocity r*omega - v"),
    Variable("slip", "output", "1", "Longitudinal slip: braking (v - r*omega)/v, driving (r*omega - v)/(r*omega)"),
    Variable("z", "output", "m", "Mean bristle deflection over the contact patch"),
)

SIGMA0 = parameter("sigma0", "1/m", "Normalized rubber longitudinal stiffness", 40.0, 1e-3, 1e7)
MU_C = parameter("mu_c", "1", "Normalized Coulomb friction", 0.5, 1e-3, 10.0)
STRIBECK_PARAMETERS = (
    Variable("sigma1", "parameter", "s/m", "Normalized rubber longitudinal damping", 4.9487, min=0.0, max=1e5),
    Variable("sigma2", "parameter", "s/m", "Normalized viscous relative damping", 0.0018, min=0.0, max=1e3),
    MU_C,
    parameter("mu_s", "1", "Normalized static friction (>= mu_c)", 0.9, 1e-3, 10.0),
    parameter("v_s", "m/s", "Stribeck relative velocity", 12.5, 1e-3, 1e4),
    parameter("alpha", "1", "Stribeck exponent", 0.5, 1e-2, 10.0),
    parameter("theta", "1", "Road condition factor (1: dry reference road)", 1.0, 1e-3, 1e3),
    Variable(
        "v_d",
        "parameter",
        "m/s",
        "Stribeck-like velocity of the bristle damping: sigma1*exp(-(vr/v_d)^2); 0: constant sigma1 (the seed's model)",
        0.0,
        min=0.0,
        max=1e4,
    ),
)

KAPPA = Variable(
    "kappa",
    "parameter",
    "1/m",
    "Average-lumped patch term (adds kappa*abs(r*omega)*z to the decay)",
    0.0,
    min=0.0,
    max=1e4,
)
PATCH_LENGTH = parameter("L", "m", "Contact patch length", 0.25, 1e-3, MAX_LENGTH)


def _stribeck_order(parameters: dict) -> list:
    if "mu_s" in parameters and parameters["mu_s"] < parameters["mu_c"]:
        return [checks.STRIBECK_ORDER % (repr(parameters["mu_s"]), repr(parameters["mu_c"]))]
    return []


def _lifted_wheel(inputs: dict, parameters: dict) -> str | None:
    if inputs["Fn"] < 0.0:
        return f"Fn = {inputs['Fn']!r} < 0: wheel off the ground, F = 0"
    return None


def friction_model(
    *,
    name: str,
    description: str,
    parameters: tuple,
    step: Callable,
    friction: Callable,
    steady_state: Callable,
    initial_force_dependencies: tuple,
    initial_state: Callable = lambda parameters: 0.0,
    state_to_json: Callable = float,
    state_from_json: Callable = float,
    state_is_valid: Callable = finite_state,
    load_dependent: bool = False,
    cross_checks: Callable = _stribeck_order,
    input_warning: Callable = _lifted_wheel,
    deflection: str = "Mean bristle deflection over the contact patch",
    reports_work: bool = False,
    c_sources: tuple = (),
) -> FMUModel:
    """The FMU model of a normalized friction law.

    step(state, v, omega, h, **parameters) -> (state, mean F/Fn over the step),
    friction(state, v, omega, **parameters) -> (mean deflection z [m], F/Fn) and
    steady_state(v, omega, **parameters) -> F/Fn at held inputs after the transient; a
    load_dependent law also gets Fn = the normal load [N] among the keywords.
    F = max(Fn, 0) * F/Fn: a lifted wheel (Fn < 0) transmits no force.
    initial_force_dependencies: the inputs and parameters F, F_mean and mu depend on at the
    initial state (bristles at rest, z = 0); deflection: the description of the output z;
    reports_work: a step whose cost varies, which adds its work to a StepWork passed as `work`
    (numerics.StepWork; every step counts 1 besides); c_sources: the shared C files of its model.c.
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
        return {
            "F": load * mu,
            "F_mean": load * mu,
            "mu": mu if load > 0.0 else 0.0,
            "vr": relative_velocity(v, omega, p["r"]),
            "slip": slip_ratio(v, omega, p["r"]),
            "z": z,
        }

    def step_held(state, inputs, t, h, p):
        state, mu_mean = step(state, inputs["v"], inputs["omega"], h, **keywords(inputs, p))
        return state, {"F_mean": max(inputs["Fn"], 0.0) * mu_mean}

    def steady_curve(points, Fn, p):
        """The steady F/Fn at each (v, omega) of points at the load Fn (the parameters read once)."""
        own = keywords({"Fn": Fn}, model.own_parameters(p))
        return [0.0 if at_rest(v, omega) else steady_state(v, omega, **own) for v, omega in points]

    def steady(v, omega, Fn, p):
        return steady_curve(((v, omega),), Fn, p)[0]

    kinematic = ("v", "omega", "r")
    dependencies = {
        "F": initial_force_dependencies,
        "F_mean": initial_force_dependencies,
        "mu": initial_force_dependencies,
        "vr": kinematic,
        "slip": kinematic,
        "z": (),
    }
    outputs = OUTPUTS[:-1] + (Variable("z", "output", "m", deflection),)
    model = FMUModel(
        name=name,
        description=description,
        inputs=INPUTS,
        outputs=outputs,
        parameters=parameters,
        step=step_held,
        evaluate=evaluate,
        initial_state=initial_state,
        state_to_json=state_to_json,
        state_from_json=state_from_json,
        cross_checks=cross_checks,
        input_warning=input_warning,
        initial_dependencies=dependencies,
        state_is_valid=state_is_valid,
        steady_state=steady,
        steady_curve=steady_curve,
        law_checks=cross_checks is not _stribeck_order or input_warning is not _lifted_wheel,
        c_sources=c_sources,
        law={
            "parameters": parameters,
            "step": step,
            "friction": friction,
            "keywords": keywords,
            "initial_force_dependencies": initial_force_dependencies,
            "initial_state": initial_state,
            "state_to_json": state_to_json,
            "state_from_json": state_from_json,
            "state_is_valid": state_is_valid,
        },
    )
    return model


DAHL = friction_model(
    name="Dahl",
    description="Dahl friction model (normalized by the normal load)",
    parameters=(SIGMA0, MU_C, parameter("beta", "1", "Shape exponent of the stress-strain curve", 1.0, 1e-2, 10.0), R),
    step=dahl_step,
    friction=dahl_friction,
    steady_state=dahl_steady_state,
    initial_force_dependencies=(),
)  # F = Fn*sigma0*z = 0 at rest

LUGRE_LUMPED = friction_model(
    name="LuGreLumped",
    description="Lumped LuGre tire friction model with Stribeck effect",
    parameters=(SIGMA0,)
    + STRIBECK_PARAMETERS
    + (
        KAPPA,
        R,
    ),
    step=lumped_lugre_step,
    friction=lumped_lugre_friction,
    steady_state=lumped_lugre_steady_state,
    # at rest dz/dt = vr: F = Fn*(sigma1(vr) + sigma2)*vr
    initial_force_dependencies=("v", "omega", "Fn", "sigma1", "v_d", "sigma2", "r"),
)

# the distributed patch's C (patch.h), its resolution and pressure distribution
PATCH_SOURCES = ("patch.c", "patch.h")
PATCH_PARAMETERS = (
    Variable(
        "N",
        "parameter",
        "1",
        "Resolution: the material of steps shorter than L/N is merged up to L/N",
        100,
        min=1,
        max=100000,
        type="Integer",
        tunable=False,
    ),
    Variable(
        "pressure",
        "parameter",
        "1",
        "Normal pressure over the patch: 0 uniform, 1 parabolic, 2 trapezoidal, 3 exponentially decreasing",
        0,
        min=0,
        max=3,
        type="Integer",
        tunable=False,
    ),
    Variable(
        "flat", "parameter", "1", "Flat fraction of the trapezoidal pressure (pressure = 2)", 0.5, min=0.0, max=1.0
    ),
    Variable(
        "pressure_rate",
        "parameter",
        "1",
        "Rate beta of the exponential pressure exp(-beta*zeta/L) (pressure = 3)",
        2.0,
        min=0.0,
        max=50.0,
    ),
)

LUGRE_DISTRIBUTED = friction_model(
    name="LuGreDistributed",
    description="Distributed LuGre tire friction model over the contact patch",
    parameters=(SIGMA0,)
    + STRIBECK_PARAMETERS
    + (
        PATCH_LENGTH,
        *PATCH_PARAMETERS,
        R,
    ),
    step=distributed_lugre_step,
    friction=distributed_lugre_friction,
    steady_state=distributed_lugre_steady_state,
    # at rest z = 0 and dz/dt = vr: F = Fn*(sigma1(vr) + sigma2)*vr
    initial_force_dependencies=("v", "omega", "Fn", "sigma1", "v_d", "sigma2", "r"),
    initial_state=lambda parameters: patch_at_rest(parameters["L"]),
    state_to_json=patch_state_to_json,
    state_from_json=patch_state_from_json,
    state_is_valid=patch_state_valid,
    reports_work=True,
    c_sources=PATCH_SOURCES,
)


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
    _coefficient(
        "NOMPRES", "Nominal inflation pressure of the data: dpi = (p - NOMPRES)/NOMPRES", 220000.0, 1e3, 1e8, "Pa"
    ),
    _coefficient("PRESMIN", "Smallest pressure of the data's range", 10000.0, 0.0, 1e8, "Pa"),
    _coefficient("PRESMAX", "Largest pressure of the data's range", 1e6, 0.0, 1e8, "Pa"),
)
MAGIC_FORMULA_PARAMETERS = MAGIC_FORMULA_COEFFICIENTS + (
    _coefficient(
        "FZMIN",
        "Smallest load of the data's range (below it: a warning, the formula extrapolates)",
        100.0,
        0.0,
        1e7,
        "N",
    ),
    _coefficient(
        "FZMAX", "Largest load of the data's range (above it: the force at FZMAX, a warning)", 10000.0, 10.0, 1e7, "N"
    ),
    _coefficient("KPUMIN", "Smallest slip of the data's range: kappa' is clamped to [KPUMIN, KPUMAX]", -1.5, -1e3, 0.0),
    _coefficient("KPUMAX", "Largest slip of the data's range", 1.5, 0.0, 1e3),
    parameter(
        "relaxation_length",
        "m",
        "Longitudinal relaxation length sigma (kappa' lags kappa by sigma/|v|)",
        0.125,
        1e-3,
        10.0,
    ),
)


def _load_changes(p: dict) -> tuple:
    """dfz at the ends of the load range [0, FZMAX] of the coefficients."""
    return -1.0, p["FZMAX"] / p["FNOMIN"] - 1.0


def _range_problems(p: dict) -> list:
    """Each range of the data must be a range: FZMIN < FZMAX, KPUMIN < KPUMAX, PRESMIN < PRESMAX."""
    return [
        checks.DATA_RANGE % (low, repr(p[low]), high, repr(p[high]))
        for low, high in (("FZMIN", "FZMAX"), ("KPUMIN", "KPUMAX"), ("PRESMIN", "PRESMAX"))
        if not p[low] < p[high]
    ]


def _magic_formula_checks(p: dict) -> list:
    """The ranges; the pressure factors of Kx and mux must be > 0 at the (clamped) pressure; mux =
    (PDX1 + PDX2*dfz)*factor and Kx/Fz = (PKX1 + PKX2*dfz)*exp(PKX3*dfz)*factor must stay > 0 over
    the load range [0, FZMAX], and Bx = Kx/(Cx*Dx) within checks.B_RANGE (each factor is monotone in dfz,
    so the ends decide: Bx lies between the products of the factors' extremes)."""
    problems = _range_problems(p)
    if problems:
        return problems
    dpi = pressure_change(p["INFLPRES"], p["NOMPRES"], p["PRESMIN"], p["PRESMAX"])
    pressure = pressure_factors(dpi, p["PPX1"], p["PPX2"], p["PPX3"], p["PPX4"])
    for factor, terms, of in zip(pressure, ("PPX1*dpi + PPX2", "PPX3*dpi + PPX4"), ("Kx", "mux")):
        if not factor > 0.0:
            problems.append(checks.PRESSURE_FACTOR % (of, terms, repr(factor), repr(dpi), repr(p["INFLPRES"])))
    if problems:
        return problems
    ends = _load_changes(p)
    for dfz, where in zip(ends, (checks.AT_NO_LOAD, checks.AT_FZMAX % repr(p["FZMAX"]))):
        if not p["PDX1"] + p["PDX2"] * dfz > 0.0:
            problems.append(checks.FRICTION_POSITIVE % (repr(p["PDX1"] + p["PDX2"] * dfz), where))
        if not p["PKX1"] + p["PKX2"] * dfz > 0.0:
            problems.append(checks.STIFFNESS_POSITIVE % (where, repr(p["PKX1"] + p["PKX2"] * dfz)))
        if not abs(p["PKX3"] * dfz) <= checks.GROWTH_LIMIT:
            problems.append(checks.GROWTH_RANGE % (repr(p["PKX3"] * dfz), where))
    if problems:
        return problems
    stiffness = [(p["PKX1"] + p["PKX2"] * dfz) * pressure[0] for dfz in ends]
    friction = [(p["PDX1"] + p["PDX2"] * dfz) * pressure[1] for dfz in ends]
    growth = [p["PKX3"] * dfz for dfz in ends]
    highest = max(stiffness) * math.exp(max(growth)) / (p["PCX1"] * min(friction))
    lowest = min(stiffness) * math.exp(min(growth)) / (p["PCX1"] * max(friction))
    if not (lowest >= checks.B_RANGE[0] and highest <= checks.B_RANGE[1]):
        problems.append(checks.SHAPE_RANGE % (repr(lowest), repr(highest)))
    return problems


def _magic_formula_warning(inputs: dict, parameters: dict) -> str | None:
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
        return (
            f"INFLPRES = {p['INFLPRES']!r} Pa is outside [PRESMIN, PRESMAX] = [{p['PRESMIN']!r}, "
            f"{p['PRESMAX']!r}]: the pressure is clamped to it"
        )
    v = inputs["v"]
    if "omega" not in inputs or at_rest(v, inputs["omega"]):  # at rest F = 0
        return None
    kappa = steady_slip(v, inputs["omega"], p["r"])
    for limit, outside in (("KPUMIN", kappa < p["KPUMIN"]), ("KPUMAX", kappa > p["KPUMAX"])):
        if outside:
            return (
                f"the slip kappa = vr/|v| = {kappa!r} is outside [KPUMIN, KPUMAX] = [{p['KPUMIN']!r}, "
                f"{p['KPUMAX']!r}]: the force is that at {limit} = {p[limit]!r}"
            )
    return None


MAGIC_FORMULA = friction_model(
    name="MagicFormula",
    description="Magic Formula longitudinal pure-slip force with a relaxation-length transient",
    parameters=MAGIC_FORMULA_PARAMETERS + (R,),
    step=magic_formula_step,
    friction=magic_formula_friction,
    steady_state=magic_formula_steady_state,
    # at u = 0 the force is Fx(0, Fn), 0 at rest (kinematics.at_rest): the load, v, omega and every
    # coefficient with the pressure (not the relaxation length; kappa' = 0 is inside [KPUMIN, KPUMAX])
    initial_force_dependencies=("v", "omega", "Fn") + tuple(v.name for v in MAGIC_FORMULA_COEFFICIENTS),
    load_dependent=True,
    cross_checks=_magic_formula_checks,
    input_warning=_magic_formula_warning,
    deflection="Longitudinal deflection u of the contact point (transient slip kappa' = u/relaxation_length)",
    reports_work=True,
)

FRICTION_MODELS = {model.name: model for model in (DAHL, LUGRE_LUMPED, LUGRE_DISTRIBUTED, MAGIC_FORMULA)}
