"""The bad-input cases: every input non-finite and beyond its range in a step, every parameter
beyond its range at initialization.  Each must be refused (a step: fmi2Discard or fmi2Error; the
initialization: fmi2Error or fmi2Fatal) with a message naming the variable, and a refused step
must leave the outputs as they were, and the next step with good inputs (taken at once, or from the
state saved before, where FMI's stepFailed state asks for that) must give the reference's values."""

import math
from dataclasses import dataclass

from fmpy.fmi1 import FMICallException

from ...cosim.process import STATUS
from ...fmi.variables import FMUModel
from .cases import Case, held_inputs
from .compare import sizes
from .runner import FMU

REFUSED_STEP = ("DISCARD", "ERROR")
REFUSED_INITIALIZATION = ("ERROR", "FATAL")


@dataclass(frozen=True)
class BadValue:
    variable: str
    value: float
    when: str  # "step" (an input) or "initialization" (a parameter)

    @property
    def name(self) -> str:
        return f"{self.variable} = {self.value!r} at {self.when}"


def bad_values(model: FMUModel) -> list:
    """NaN, +inf and a value past each bound of every input; a value past a bound of every parameter."""
    values = []
    for v in model.inputs:
        values += [BadValue(v.name, math.nan, "step"), BadValue(v.name, math.inf, "step")]
        values += [BadValue(v.name, 2.0 * v.max + 1.0, "step")] if v.max is not None else []
        values += [BadValue(v.name, 2.0 * v.min - 1.0, "step")] if v.min is not None else []
    for p in model.parameters:
        if p.min is not None:
            beyond = p.min - 1 if p.type == "Integer" else (p.min / 2.0 if p.min > 0.0 else p.min - 1.0)
        else:
            beyond = p.max + 1 if p.type == "Integer" else 2.0 * p.max + 1.0
        values.append(BadValue(p.name, beyond, "initialization"))
    return values


def bad_input_problem(fmu: FMU, model: FMUModel, case: Case, bad: BadValue, reference: list, rtol: float) -> str | None:
    """What is wrong with the FMU's answer to one bad value (None: refused as it must be); case:
    the good run it is tried in, reference: that case's rows at its first step size, rtol: the
    tolerance of the comparison with it."""
    h = case.steps[0]
    rows = case.rows()
    instance = fmu.instance()
    if bad.when == "initialization":
        try:
            instance.initialize(dict(case.parameters, **{bad.variable: bad.value}), held_inputs(rows, 0.0, h), None)
        except FMICallException as error:
            status = STATUS[error.status]
            if status not in REFUSED_INITIALIZATION:
                return f"initialization returned fmi2{status.title()}, not fmi2Error or fmi2Fatal"
            return None if bad.variable in instance.messages() else f"the message does not name {bad.variable}"
        instance.free()
        return "initialization was accepted (fmi2OK)"
    names = [v.name for v in model.outputs]
    instance.initialize(case.parameters, held_inputs(rows, 0.0, h), None)
    instance.step(h, held_inputs(rows, 0.0, h))
    saved = instance.slave.getFMUstate() if fmu.description.coSimulation.canGetAndSetFMUstate else None
    before = instance.get(names)
    try:
        instance.step(h, dict(held_inputs(rows, h, h), **{bad.variable: bad.value}))
    except FMICallException as error:
        status = STATUS[error.status]
        if status not in REFUSED_STEP:
            return f"the step returned fmi2{status.title()}, not fmi2Discard or fmi2Error"
        if bad.variable not in instance.messages():
            return f"the message does not name {bad.variable}: {instance.messages()}"
    else:
        return "the step was taken (fmi2OK)"
    instance.time = h
    after = instance.get(names)
    changed = [f"{name} {a!r} -> {b!r}" for name, a, b in zip(names, before, after) if a != b]
    if changed:
        return f"the refused step changed the outputs: {', '.join(changed)}"
    try:  # the next step with good inputs, at once (or from the saved state: FMI's stepFailed)
        instance.step(h, held_inputs(rows, h, h))
    except FMICallException:
        if saved is None:
            return None
        instance.slave.setFMUstate(saved)
        instance.time = h
        instance.step(h, held_inputs(rows, h, h))
    got, wanted = instance.get(names), reference[2][1:]
    instance.free()
    off = [
        f"{name} = {a!r} (reference {b!r})"
        for name, a, b, size in zip(names, got, wanted, sizes(reference))
        if not abs(a - b) <= rtol * size
    ]
    return f"the step after the refused one is off the reference: {', '.join(off)}" if off else None
