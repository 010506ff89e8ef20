"""The FMU declarations of the combined-slip friction laws: LuGreLumped2D and LuGreDistributed2D.

Every combined-slip FMU has the inputs v (hub speed along the wheel heading), v_y (hub lateral
speed, wheel frame), omega, Fn and the outputs Fx, Fy, Mz, their step means, slip and alpha, in the
axes of ISO 8855 and TNO's MF-Tyre (x along the heading, y to the left, z up; alpha > 0 gives
Fy > 0 and, at small alpha rolling forward, a self-aligning Mz < 0).  The longitudinal parameters
are those of the 1D models, with their defaults but kappa = 2/L; the lateral twins default to the
same values (an isotropic tire).
"""

import dataclasses

from ..models.distributed2d import (
    distributed_2d_friction,
    distributed_2d_steady_state,
    distributed_2d_step,
    patch_2d_at_rest,
    patch_2d_state_from_json,
    patch_2d_state_to_json,
    patch_2d_state_valid,
)
from ..models.kinematics import REST_SPEED, slip_ratio
from ..models.lumped2d import (
    Forces2D,
    Lumped2DState,
    lumped_2d_friction,
    lumped_2d_steady_state,
    lumped_2d_step,
    slip_angle,
)
from . import checks
from .friction_laws import (
    KAPPA,
    OUTPUTS,
    PATCH_LENGTH,
    PATCH_PARAMETERS,
    PATCH_SOURCES,
    SIGMA0,
    STRIBECK_PARAMETERS,
)
from .variables import FMUModel, Variable, finite_state
from .wheel_variables import LOAD, SPEED, WHEEL_SPEED, R

LATERAL_SPEED = Variable("v_y", "input", "m/s", "Hub lateral speed in the wheel frame (to the left)", 0.0, -1e3, 1e3)
INPUTS_2D = (
    SPEED.of_model(0.0, "Hub speed along the wheel heading"),
    LATERAL_SPEED,
    WHEEL_SPEED,
    LOAD.of_model(0.0, "Normal load (the forces are 0 with a warning when negative)"),
)

_OUTPUTS_1D = {v.name: v for v in OUTPUTS}
OUTPUTS_2D = (
    dataclasses.replace(_OUTPUTS_1D["F"], name="Fx"),
    Variable("Fy", "output", "N", "Lateral tire force at the end of the step (opposes the lateral sliding)"),
    Variable(
        "Mz",
        "output",
        "N.m",
        "Aligning moment at the end of the step (self-aligning: turns the wheel towards its travel)",
    ),
    dataclasses.replace(_OUTPUTS_1D["F_mean"], name="Fx_mean"),
    Variable("Fy_mean", "output", "N", "Mean lateral force over the last step"),
    Variable("Mz_mean", "output", "N.m", "Mean aligning moment over the last step"),
    _OUTPUTS_1D["slip"],
    Variable("alpha", "output", "rad", "Slip angle atan2(-v_y, |v|)"),
)


def _lateral_twin(variable: Variable, description: str) -> Variable:
    """The lateral parameter of a longitudinal one: its name with _y, its unit, default and bounds."""
    return Variable(
        variable.name + "_y", "parameter", variable.unit, description, variable.start, variable.min, variable.max
    )


# kappa = 2/L of the default patch: the lumped steady state is the uniform patch's at small slip (z = vr*L/(2c)),
# and a rolling tire's deflection decays with the patch's renewal at zero slip
PATCH_KAPPA = 2.0 / PATCH_LENGTH.start
_STRIBECK = {v.name: v for v in STRIBECK_PARAMETERS}
# the Stribeck exponent is gamma, as Velenis et al. name it: alpha is the slip angle here
STRIBECK_PARAMETERS_2D = tuple(
    dataclasses.replace(v, name="gamma", description="Stribeck exponent of |vr|") if v.name == "alpha" else v
    for v in STRIBECK_PARAMETERS
)
LATERAL_PARAMETERS = (
    _lateral_twin(SIGMA0, "Normalized rubber lateral stiffness"),
    _lateral_twin(_STRIBECK["sigma1"], "Normalized rubber lateral damping"),
    _lateral_twin(_STRIBECK["sigma2"], "Normalized viscous relative damping, lateral"),
    _lateral_twin(_STRIBECK["mu_c"], "Normalized Coulomb friction, lateral"),
    _lateral_twin(_STRIBECK["mu_s"], "Normalized static friction, lateral (>= mu_c_y)"),
)
LATERAL_KAPPA = _lateral_twin(
    KAPPA, "Average-lumped patch term, lateral (adds kappa_y*abs(r*omega)*z_y to the decay)"
).of_model(PATCH_KAPPA)


def _stribeck_orders(p: dict) -> list:
    problems = []
    for template, static, kinetic in (
        (checks.STRIBECK_ORDER, "mu_s", "mu_c"),
        (checks.LATERAL_STRIBECK_ORDER, "mu_s_y", "mu_c_y"),
    ):
        if p[static] < p[kinetic]:
            problems.append(template % (repr(p[static]), repr(p[kinetic])))
    return problems


def _lifted_wheel(inputs: dict, parameters: dict) -> str | None:
    if inputs["Fn"] < 0.0:
        return f"Fn = {inputs['Fn']!r} < 0: wheel off the ground, Fx = Fy = Mz = 0"
    return None


def at_rest_2d(v: float, v_y: float, omega: float) -> bool:
    """The contact at rest: |v|, |v_y|, |omega| <= REST_SPEED (the 1D rule, with v_y)."""
    return abs(v) <= REST_SPEED and abs(v_y) <= REST_SPEED and abs(omega) <= REST_SPEED


def _loaded(forces: Forces2D, Fn: float) -> dict:
    """Fx, Fy [N] and Mz [N m]: the normalized forces times max(Fn, 0)."""
    load = max(Fn, 0.0)
    return {"Fx": load * forces.x, "Fy": load * forces.y, "Mz": load * forces.m}


# the FMU layer of the combined-slip laws' C (combined_slip.h)
COMBINED_SLIP_SOURCES = ("combined_slip.c", "combined_slip.h")


def combined_slip_model(
    *,
    name: str,
    description: str,
    parameters: tuple,
    step,
    friction,
    steady_state,
    initial_state,
    c_sources: tuple = (),
    **kw,
):
    """The FMU model of a normalized combined-slip law: step(state, v, v_y, omega, h, **p) ->
    (state, step means of (Fx/Fn, Fy/Fn, Mz/Fn)), friction(state, v, v_y, omega, **p) -> those at a
    state, steady_state(v, v_y, omega, **p) -> those at held inputs after the transient.  F =
    max(Fn, 0) times them; at rest the state is released and the forces are 0."""
    names = {v.name for v in parameters}

    def steady(v, v_y, omega, Fn, p):
        if at_rest_2d(v, v_y, omega):
            return Forces2D(0.0, 0.0, 0.0)
        return steady_state(v, v_y, omega, **{k: value for k, value in p.items() if k in names})

    def evaluate(state, inputs, t, p):
        v, v_y, omega = inputs["v"], inputs["v_y"], inputs["omega"]
        rest = at_rest_2d(v, v_y, omega)
        forces = (
            _loaded(friction(state, v, v_y, omega, **p), inputs["Fn"])
            if not rest
            else dict.fromkeys(("Fx", "Fy", "Mz"), 0.0)
        )
        return {
            **forces,
            **{f"{k}_mean": value for k, value in forces.items()},
            "slip": slip_ratio(v, omega, p["r"]),
            "alpha": slip_angle(v, v_y),
        }

    def step_held(state, inputs, t, h, p):
        v, v_y, omega = inputs["v"], inputs["v_y"], inputs["omega"]
        if at_rest_2d(v, v_y, omega):
            return initial_state(p), dict.fromkeys(("Fx_mean", "Fy_mean", "Mz_mean"), 0.0)
        state, means = step(state, v, v_y, omega, h, **p)
        return state, {f"{k}_mean": value for k, value in _loaded(means, inputs["Fn"]).items()}

    return FMUModel(
        name=name,
        description=description,
        inputs=INPUTS_2D,
        outputs=OUTPUTS_2D,
        parameters=parameters,
        step=step_held,
        evaluate=evaluate,
        initial_state=initial_state,
        cross_checks=_stribeck_orders,
        input_warning=_lifted_wheel,
        steady_state=steady,
        c_sources=COMBINED_SLIP_SOURCES + c_sources,
        **kw,
    )


# at rest dz/dt = vr: every force is Fn*(sigma1_i(vr) + sigma2_i)*vr_i, and Mz = -Fn*sigma1_y(vr)*c*z_y = 0
_FORCE_AT_REST = ("v", "v_y", "omega", "Fn", "v_d", "r")
LUGRE_LUMPED_2D = combined_slip_model(
    name="LuGreLumped2D",
    description="Lumped 2D LuGre tire friction model with the aligning moment (combined slip)",
    parameters=(SIGMA0,)
    + STRIBECK_PARAMETERS_2D
    + (KAPPA.of_model(PATCH_KAPPA),)
    + LATERAL_PARAMETERS
    + (LATERAL_KAPPA, PATCH_LENGTH, R),
    step=lumped_2d_step,
    friction=lumped_2d_friction,
    steady_state=lumped_2d_steady_state,
    initial_state=lambda p: Lumped2DState(),
    state_to_json=list,
    state_from_json=lambda data: Lumped2DState(*(float(x) for x in data)),
    state_is_valid=lambda data, p: isinstance(data, list) and len(data) == 3 and finite_state(data),
    initial_dependencies={
        "Fx": _FORCE_AT_REST + ("sigma1", "sigma2"),
        "Fy": _FORCE_AT_REST + ("sigma1_y", "sigma2_y"),
        "Mz": (),
        "Fx_mean": _FORCE_AT_REST + ("sigma1", "sigma2"),
        "Fy_mean": _FORCE_AT_REST + ("sigma1_y", "sigma2_y"),
        "Mz_mean": (),
        "slip": ("v", "omega", "r"),
        "alpha": ("v", "v_y"),
    },
)

LUGRE_DISTRIBUTED_2D = combined_slip_model(
    name="LuGreDistributed2D",
    description="Distributed 2D LuGre tire friction model over the contact patch with the aligning moment (combined slip)",
    parameters=(SIGMA0,) + STRIBECK_PARAMETERS_2D + LATERAL_PARAMETERS + (PATCH_LENGTH, *PATCH_PARAMETERS, R),
    step=distributed_2d_step,
    friction=distributed_2d_friction,
    steady_state=distributed_2d_steady_state,
    initial_state=lambda p: patch_2d_at_rest(p["L"]),
    state_to_json=patch_2d_state_to_json,
    state_from_json=patch_2d_state_from_json,
    state_is_valid=patch_2d_state_valid,
    c_sources=PATCH_SOURCES,
    # at rest z = 0 and dz/dt = vr: the forces are Fn*(sigma1_i(vr) + sigma2_i)*vr_i, and the
    # moment their first moment, Fn*(sigma1_y(vr) + sigma2_y)*vr_y*integral of q*x
    initial_dependencies={
        "Fx": _FORCE_AT_REST + ("sigma1", "sigma2"),
        "Fy": _FORCE_AT_REST + ("sigma1_y", "sigma2_y"),
        "Mz": _FORCE_AT_REST + ("sigma1_y", "sigma2_y", "L", "pressure", "pressure_rate"),
        "Fx_mean": _FORCE_AT_REST + ("sigma1", "sigma2"),
        "Fy_mean": _FORCE_AT_REST + ("sigma1_y", "sigma2_y"),
        "Mz_mean": _FORCE_AT_REST + ("sigma1_y", "sigma2_y", "L", "pressure", "pressure_rate"),
        "slip": ("v", "omega", "r"),
        "alpha": ("v", "v_y"),
    },
)

COMBINED_SLIP_MODELS = {model.name: model for model in (LUGRE_LUMPED_2D, LUGRE_DISTRIBUTED_2D)}
