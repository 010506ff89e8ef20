"""The FMU declarations of the corner modules: one wheel's rotation and its tire in one FMU
(<Friction>Corner, tirefriction.models.corner), made from each friction law's declaration."""

from ..models.corner import CornerError, CornerState, corner_step
from ..models.kinematics import slip_ratio
from ..models.wheel import initial_wheel_speed
from .friction_laws import FRICTION_MODELS, INPUTS
from .variables import FMUModel, Variable, finite_state
from .wheel_variables import INITIAL_WHEEL_SPEED, WHEEL_INERTIA, WHEEL_START, WHEEL_TORQUES

CORNER_RTOL = Variable(
    "rtol", "parameter", "1", "Local error tolerance of the wheel/tire substeps", 1e-6, min=1e-12, max=1e-1
)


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

        state, F_mean = corner_step(
            advance,
            state,
            v,
            max(inputs["Fn"], 0.0),
            inputs["T_drive"],
            inputs["T_brake"],
            h,
            J=p["J"],
            r=p["r"],
            rtol=p["rtol"],
        )
        if not finite_state(law["state_to_json"](state.law)):
            raise CornerError("the tire's state would not be finite")
        return state, F_mean

    def evaluate(state, inputs, t, p):
        v, load = inputs["v"], max(inputs["Fn"], 0.0)
        _, mu = law["friction"](state.law, v, state.omega, **law_keywords(inputs, p))
        return {
            "F": load * mu,
            "F_mean": load * mu,
            "omega": state.omega,
            "slip": slip_ratio(v, state.omega, p["r"]),
            "mu": mu if load > 0.0 else 0.0,
        }

    def corner_step_means(state, inputs, t, h, p):
        state, F_mean = step(state, inputs, t, h, p)
        return state, {"F_mean": F_mean}

    # the slip sees the wheel through r*omega, which starts at v0*(1 - slip0): no r; the force also
    # through the contact's at-rest switch on omega itself (kinematics.at_rest): v0, slip0 and r
    rolling = ("v0", "slip0")
    force = tuple(
        dict.fromkeys(
            n for k in law["initial_force_dependencies"] for n in (INITIAL_WHEEL_SPEED if k == "omega" else (k,))
        )
    )
    outputs = {o.name: o for o in friction.outputs}
    return FMUModel(
        name=f"{friction.name}Corner",
        description=f"Corner module: one wheel's rotation and its tire ({friction.description})",
        inputs=(INPUTS[0], INPUTS[2]) + WHEEL_TORQUES,
        outputs=(
            outputs["F"],
            outputs["F_mean"],
            Variable("omega", "output", "rad/s", "Wheel angular velocity"),
            outputs["slip"],
            outputs["mu"],
        ),
        parameters=law["parameters"] + (WHEEL_INERTIA,) + WHEEL_START + (CORNER_RTOL,),
        step=corner_step_means,
        evaluate=evaluate,
        initial_state=lambda p: CornerState(
            law["initial_state"](p), initial_wheel_speed(p["v0"], p["slip0"], p["r"]), 0.0
        ),
        state_to_json=lambda s: [law["state_to_json"](s.law), s.omega, s.substep],
        state_from_json=lambda data: CornerState(law["state_from_json"](data[0]), data[1], data[2]),
        cross_checks=friction.cross_checks,
        input_warning=friction.input_warning,
        state_is_valid=lambda data, p: finite_state(data[1:]) and data[2] >= 0.0 and law["state_is_valid"](data[0], p),
        initial_dependencies={
            "F": force,
            "F_mean": force,
            "mu": force,
            "omega": INITIAL_WHEEL_SPEED,
            "slip": ("v",) + rolling,
        },
        law_checks=friction.law_checks,
        tire=friction,
    )


CORNER_MODELS = {model.name: model for model in map(corner_model, FRICTION_MODELS.values())}
