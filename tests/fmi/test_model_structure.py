"""ModelStructure of every FMU against its behaviour: perturb each known and see which outputs move.

FMI 2.0: an output in <InitialUnknowns> may depend (in initialization mode) only on the knowns
(inputs, parameters) its `dependencies` list; an output in <Outputs> with dependencies="" does
not feed through from any input after initialization.  The declared dependencies must also be
real (each one moves the output, at the generic operating point or at rest), so that hosts see no
algebraic loop that is not there.
"""

import pytest
from fmpy import read_model_description
from fmu_runner import FMUInstance

from tirefriction.fmi.interface import MODELS

# a generic operating point (no output is zero by accident): braking, 0.25 s into the brake ramp
START_TIME = 0.25
INPUTS = {
    "v": 20.0,
    "omega": 60.0,
    "Fn": 3000.0,
    "F": -1500.0,
    "T_drive": 40.0,
    "T_brake": 300.0,
    "F_FL": -1500.0,
    "F_FR": -1400.0,
    "F_RL": -700.0,
    "F_RR": -600.0,  # the vehicle
    "omega_FL": 60.0,
    "omega_FR": 61.0,
    "omega_RL": 62.0,
    "omega_RR": 63.0,
    "T_front": 800.0,
    "T_rear": 300.0,
}
# at rest: the car stopped on locked wheels, where the tires' force is the reaction 0 and the car is
# held (dependencies through that switch move nothing at the generic point)
AT_REST = {"v": 0.0, "omega": 0.0, "omega_FL": 0.0, "omega_FR": 0.0, "omega_RL": 0.0, "omega_RR": 0.0, "v0": 0.0}
# a corner's wheel just off rest: omega0 = v0*(1 - slip0)/r = 1.2e-5 rad/s, above REST_SPEED = 1e-5,
# and below it once slip0 is perturbed (0.5 -> 0.625): the at-rest switch makes F depend on slip0
NEAR_REST = dict(AT_REST, v0=1.2e-5 * 0.3 / 0.5, slip0=0.5)
# the Magic Formula's pressure terms at work (its defaults have none): off the nominal pressure, and
# the pressure clamped to PRESMAX and to PRESMIN (where those move the force)
PRESSURED = {"PPX1": -0.5, "PPX2": 0.3, "PPX3": -0.2, "PPX4": 0.1, "INFLPRES": 250000.0}
POINTS = ({}, AT_REST, NEAR_REST, PRESSURED, dict(PRESSURED, INFLPRES=2e6), dict(PRESSURED, INFLPRES=5e3))


def perturbations(variable, point: dict) -> list:
    """Other values inside the variable's bounds (mu_s >= mu_c holds too: mu_c 0.5 -> 0.625 stays
    below mu_s 0.9); an input also changes its sign (mu = F/Fn depends on Fn only through its sign)."""
    value = point.get(variable.name, INPUTS.get(variable.name, variable.start))
    if variable.type == "Integer":
        values = [37 if variable.max >= 37 else int(variable.max if value != variable.max else variable.min)]
    elif value == 0.0:
        values = [0.1]
    else:
        values = [value * 1.25] + ([-value] if variable.causality == "input" and variable.min < 0.0 else [])
    assert all(variable.bound_violation(v) is None for v in values), variable.name
    return values


def declared(path):
    """{output name: (names of its initial dependencies, names of its output dependencies)}."""
    description = read_model_description(str(path))
    initial = {u.variable.name: {d.name for d in u.dependencies} for u in description.initialUnknowns}
    return {u.variable.name: (initial[u.variable.name], {d.name for d in u.dependencies}) for u in description.outputs}


def instance_at_operating_point(path, model, initialize: bool, point: dict | None = None):
    """An instance at INPUTS, or with the values of point instead (inputs and parameters)."""
    point = point or {}
    instance = FMUInstance(path, "structure", initialize=False)
    instance.slave.setupExperiment(startTime=START_TIME)
    instance.slave.enterInitializationMode()
    instance.set(
        **{v.name: point.get(v.name, INPUTS[v.name]) for v in model.inputs},
        **{p.name: point[p.name] for p in model.parameters if p.name in point},
    )
    if initialize:
        instance.slave.exitInitializationMode()
        instance.time = START_TIME
        instance.step(1e-3)
    return instance


def moved_outputs(instance, variable, before: dict, point: dict | None = None) -> set:
    """The outputs that change when variable is perturbed (then restored)."""
    (original,) = instance.get(variable.name)
    moved = set()
    for value in perturbations(variable, point or {}):
        instance.set(**{variable.name: value})
        after = instance.outputs()
        moved |= {name for name in before if after[name] != before[name]}
    instance.set(**{variable.name: original})
    assert instance.outputs() == before
    return moved


@pytest.mark.parametrize("name", MODELS)
def test_initial_unknowns_have_the_dependencies_they_really_have(fmu_paths, name):
    model = MODELS[name]
    dependencies = declared(fmu_paths[name])
    assert set(dependencies) == {v.name for v in model.outputs}
    instances = [instance_at_operating_point(fmu_paths[name], model, False, point) for point in POINTS]
    try:
        befores = [instance.outputs() for instance in instances]
        for variable in model.inputs + model.parameters:
            moved = set().union(
                *(
                    moved_outputs(instance, variable, before, point)
                    for instance, before, point in zip(instances, befores, POINTS)
                )
            )
            for output in moved:
                assert variable.name in dependencies[output][0], (
                    f"{name}.{output} changes with {variable.name} in initialization mode, not declared"
                )
            for output, (initial, _) in dependencies.items():
                if variable.name in initial:
                    assert output in moved, f"{name}.{output} declared to depend on {variable.name}, but it does not"
    finally:
        for instance in instances:
            instance.slave.exitInitializationMode()
            instance.free()


@pytest.mark.parametrize("name", MODELS)
def test_no_output_feeds_through_after_initialization(fmu_paths, name):
    model = MODELS[name]
    dependencies = declared(fmu_paths[name])
    assert all(outputs == set() for _, outputs in dependencies.values())
    instance = instance_at_operating_point(fmu_paths[name], model, initialize=True)
    try:
        before = instance.outputs()
        for variable in model.inputs + tuple(p for p in model.parameters if p.tunable):
            assert moved_outputs(instance, variable, before) == set(), variable.name
    finally:
        instance.free()


def test_the_wheel_breaks_the_loop_at_initialization(fmu_paths):
    """OneWheel's outputs start from its parameters: the tire/wheel loop is no algebraic loop."""
    description = read_model_description(str(fmu_paths["OneWheel"]))
    assert description.initialUnknowns
    assert all(d.causality == "parameter" for u in description.initialUnknowns for d in u.dependencies)
