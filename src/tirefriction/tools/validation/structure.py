"""An FMU's ModelStructure against its behaviour: perturb each known and see which outputs move.

FMI 2.0: an output in <InitialUnknowns> may depend (in initialization mode) only on the knowns
(inputs, parameters) its `dependencies` list; an output in <Outputs> with dependencies="" does
not feed through from any input after initialization (the interface of these models: outputs are
the values at the end of the last step).  The declared dependencies must also be real (each one
moves the output at one of the operating points), so that hosts see no algebraic loop that is not
there.
"""

from fmpy.fmi1 import FMICallException

from ...fmi.variables import FMUModel, Variable
from .runner import FMU, Instance, status_name

# a generic operating point (no output is zero by accident): braking, 0.25 s into the brake ramp
START_TIME = 0.25
OPERATING_POINT = {
    "v": 20.0,
    "v_y": -1.5,  # a combined-slip tire at a slip angle of 4.3 deg
    "omega": 60.0,
    "Fn": 3000.0,
    "F": -1500.0,
    "T_drive": 40.0,
    "T_brake": 300.0,
    "F_FL": -1500.0,
    "F_FR": -1400.0,
    "F_RL": -700.0,
    "F_RR": -600.0,
    "omega_FL": 60.0,
    "omega_FR": 61.0,
    "omega_RL": 62.0,
    "omega_RR": 63.0,
    "T_front": 800.0,
    "T_rear": 300.0,
}
# at rest: the car stopped on locked wheels, where the tires' force is the reaction 0 and the car is
# held (dependencies through that switch move nothing at the generic point)
AT_REST = {
    "v": 0.0,
    "v_y": 0.0,
    "omega": 0.0,
    "omega_FL": 0.0,
    "omega_FR": 0.0,
    "omega_RL": 0.0,
    "omega_RR": 0.0,
    "v0": 0.0,
}
# a corner's wheel just off rest: omega0 = v0*(1 - slip0)/r = 1.2e-5 rad/s, above REST_SPEED = 1e-5,
# and below it once slip0 is perturbed (0.5 -> 0.625): the at-rest switch makes F depend on slip0
NEAR_REST = dict(AT_REST, v0=1.2e-5 * 0.3 / 0.5, slip0=0.5)
# the Magic Formula's pressure terms at work (its defaults have none): off the nominal pressure, and
# the pressure clamped to PRESMAX and to PRESMIN (where those move the force)
PRESSURED = {"PPX1": -0.5, "PPX2": 0.3, "PPX3": -0.2, "PPX4": 0.1, "INFLPRES": 250000.0}
# the bristle damping sigma1*exp(-(|vr|/v_d)^2) at work: through it a combined-slip tire's Fx moves with v_y
DAMPED = {"v_d": 2.0}
# a distributed patch whose pressure is not symmetric about its centre (exponentially decreasing):
# at rest a combined-slip tire's aligning moment is the lever of its damping force
SKEWED = dict(DAMPED, pressure=3)
POINTS = (
    {},
    AT_REST,
    NEAR_REST,
    PRESSURED,
    dict(PRESSURED, INFLPRES=2e6),
    dict(PRESSURED, INFLPRES=5e3),
    DAMPED,
    SKEWED,
)


def perturbations(variable: Variable, point: dict) -> list:
    """Other values inside the variable's bounds (mu_s >= mu_c holds too: mu_c 0.5 -> 0.625 stays
    below mu_s 0.9); an input also changes its sign (mu = F/Fn depends on Fn only through its sign)."""
    value = point.get(variable.name, OPERATING_POINT.get(variable.name, variable.start))
    if variable.type == "Integer":
        values = [37 if variable.max >= 37 else int(variable.max if value != variable.max else variable.min)]
    elif value == 0.0:
        values = [0.1]
    else:
        values = [value * 1.25] + ([-value] if variable.causality == "input" and variable.min < 0.0 else [])
    return [v for v in values if variable.bound_violation(v) is None]


def _names(dependencies, knowns: set) -> set:
    """The names of an Unknown's dependencies; without the attribute, every known (FMI 2.0)."""
    return set(knowns) if dependencies is None else {d.name for d in dependencies}


def declared_dependencies(fmu: FMU, model: FMUModel | None = None) -> dict:
    """{output name: (names of its initial dependencies, names of its output dependencies)} of the
    FMU's outputs (only the model's, if given); an output the FMU leaves out of <InitialUnknowns>
    depends on every known there (FMI 2.0)."""
    description = fmu.description
    knowns = {v.name for v in description.modelVariables if v.causality in ("input", "parameter")}
    wanted = {v.name for v in model.outputs} if model is not None else None
    initial = {u.variable.name: _names(u.dependencies, knowns) for u in description.initialUnknowns}
    return {
        u.variable.name: (initial.get(u.variable.name, knowns), _names(u.dependencies, knowns))
        for u in description.outputs
        if wanted is None or u.variable.name in wanted
    }


def _instance_at(fmu: FMU, model: FMUModel, initialize: bool, point: dict) -> Instance:
    instance = fmu.instance()
    instance.slave.setupExperiment(startTime=START_TIME)
    instance.slave.enterInitializationMode()
    instance.set(
        {
            **{v.name: point.get(v.name, OPERATING_POINT.get(v.name, v.start)) for v in model.inputs},
            **{p.name: point[p.name] for p in model.parameters if p.name in point},
        }
    )
    if initialize:
        instance.slave.exitInitializationMode()
        instance.time = START_TIME
        instance.step(1e-3, {})
    return instance


def _outputs(instance: Instance, model: FMUModel) -> dict:
    names = [v.name for v in model.outputs]
    return dict(zip(names, instance.get(names)))


def _moved(instance: Instance, model: FMUModel, variable, before: dict, point: dict) -> set:
    """The outputs that change when variable is perturbed (then restored)."""
    (original,) = instance.get([variable.name])
    moved = set()
    for value in perturbations(variable, point):
        instance.set({variable.name: value})
        after = _outputs(instance, model)
        moved |= {name for name in before if after[name] != before[name]}
    instance.set({variable.name: original})
    return moved


def structure_problems(fmu: FMU, model: FMUModel) -> list:
    """Messages for every dependency the ModelStructure leaves out or declares without effect."""
    dependencies = declared_dependencies(fmu, model)
    problems = [
        f"output {v.name} is not in <ModelStructure><Outputs>" for v in model.outputs if v.name not in dependencies
    ]
    if problems:
        return problems
    try:
        instances = [_instance_at(fmu, model, False, point) for point in POINTS]
        befores = [_outputs(instance, model) for instance in instances]
        for variable in model.inputs + model.parameters:
            moved = set().union(
                *(_moved(i, model, variable, b, point) for i, b, point in zip(instances, befores, POINTS))
            )
            for output in sorted(moved):
                if variable.name not in dependencies[output][0]:
                    problems.append(
                        f"{output} changes with {variable.name} in initialization mode, but its <InitialUnknowns> "
                        f"dependencies do not list {variable.name}"
                    )
            for output, (initial, _) in dependencies.items():
                if variable.name in initial and output not in moved:
                    problems.append(
                        f"{output} is declared to depend on {variable.name} in initialization mode, but does not move "
                        "with it"
                    )
        for instance in instances:
            instance.slave.exitInitializationMode()
            instance.free()
        instance = _instance_at(fmu, model, True, {})
        before = _outputs(instance, model)
        for variable in model.inputs + tuple(p for p in model.parameters if p.tunable):
            for output in sorted(_moved(instance, model, variable, before, {})):
                problems.append(
                    f"{output} changes with {variable.name} after initialization (direct feedthrough): the "
                    "outputs of these models are the values at the end of the last step"
                )
        for output, (_, feedthrough) in dependencies.items():
            if feedthrough:
                problems.append(
                    f"{output} declares the output dependencies {' '.join(sorted(feedthrough))}: the outputs of "
                    'these models do not feed through (dependencies="")'
                )
        instance.free()
    except FMICallException as error:
        problems.append(f"the perturbation check could not run: an FMI call returned {status_name(error.status)}")
    return problems
