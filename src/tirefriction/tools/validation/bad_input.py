"""The bad-input cases: every input non-finite and beyond its range in a step, every parameter
beyond its range at initialization.  Each must be refused (a step: fmi2Discard or fmi2Error; the
initialization: fmi2Error or fmi2Fatal) with a message naming the variable, and a refused step
must leave the outputs as they were, and the next step with good inputs (taken at once, or from the
state saved before, where FMI's stepFailed state asks for that) must give the reference's values.

On disk, beside the model's cases: <Model>/bad-input.json names the case the values are tried in
(in its second step, at its first step size), the statuses that count as refused, and the values
(as text: "nan", "inf", numbers).
"""

import json
import math
from dataclasses import dataclass
from pathlib import Path

from fmpy.fmi1 import FMICallException

from ...fmi.variables import FMUModel
from .cases import BAD_INPUT_FILE, Case, CaseError, held_inputs
from .compare import sizes
from .runner import FMU, Instance

REFUSED_STEP = ("fmi2Discard", "fmi2Error")
REFUSED_INITIALIZATION = ("fmi2Error", "fmi2Fatal")


@dataclass(frozen=True)
class BadInputs:
    """A model's bad-input file: the case the values are tried in, the values, the statuses that
    refuse a step and an initialization."""

    case: str
    values: list
    refused_step: tuple = REFUSED_STEP
    refused_initialization: tuple = REFUSED_INITIALIZATION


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


def write_bad_inputs(model: FMUModel, case: str, folder: Path) -> Path:
    """folder/<Model>/bad-input.json: the bad values of the model, tried in the case named."""
    path = Path(folder) / model.name / BAD_INPUT_FILE
    path.parent.mkdir(parents=True, exist_ok=True)
    manifest = {
        "model": model.name,
        "case": case,
        "refused_step": list(REFUSED_STEP),
        "refused_initialization": list(REFUSED_INITIALIZATION),
        "message": "names the variable",
        "values": [{"variable": b.variable, "value": repr(b.value), "when": b.when} for b in bad_values(model)],
    }
    path.write_text(json.dumps(manifest, indent=1) + "\n")
    return path


def read_bad_inputs(folder: Path, model: FMUModel) -> BadInputs | None:
    """The BadInputs of folder/<Model>/bad-input.json; None without that file (CaseError naming
    the file for one that cannot be read)."""
    path = Path(folder) / model.name / BAD_INPUT_FILE
    if not path.is_file():
        return None
    try:
        manifest = json.loads(path.read_text())
        values = [BadValue(v["variable"], float(v["value"]), v["when"]) for v in manifest["values"]]
        bad_inputs = BadInputs(
            manifest["case"],
            values,
            tuple(manifest["refused_step"]),
            tuple(manifest["refused_initialization"]),
        )
    except json.JSONDecodeError as error:
        raise CaseError(f"{path}:{error.lineno}: not JSON ({error.msg})") from None
    except (KeyError, TypeError, ValueError) as error:
        raise CaseError(f"{path}:1: not a list of bad values ({error!r})") from None
    known = {v.name: v for v in model.inputs + model.parameters}
    for bad in values:
        if bad.variable not in known or bad.when != (
            "step" if known[bad.variable].causality == "input" else "initialization"
        ):
            raise CaseError(
                f"{path}:1: {bad.variable!r} at {bad.when!r} is no input at a step or parameter at initialization of {model.name}"
            )
    return bad_inputs


def bad_input_problem(
    fmu: FMU, model: FMUModel, case: Case, bad: BadValue, refusing: BadInputs, reference: list, rtol: float
) -> str | None:
    """What is wrong with the FMU's answer to one bad value (None: refused as it must be); case:
    the good run it is tried in, refusing: the statuses that refuse, reference: the case's rows at
    its first step size, rtol: the tolerance of the comparison with it."""
    instance = fmu.instance()
    try:
        if bad.when == "initialization":
            return _initialization_problem(instance, case, bad, refusing)
        return _step_problem(instance, model, case, bad, refusing, reference, rtol)
    finally:
        instance.free()


def _initialization_problem(instance: Instance, case: Case, bad: BadValue, refusing: BadInputs) -> str | None:
    h = case.steps[0]
    try:
        instance.initialize(dict(case.parameters, **{bad.variable: bad.value}), held_inputs(case.rows(), 0.0, h), None)
    except FMICallException as error:
        status = instance.failed(error)
        if status not in refusing.refused_initialization:
            return f"initialization returned {status}, not {' or '.join(refusing.refused_initialization)}"
        return None if bad.variable in instance.messages() else f"the message does not name {bad.variable}"
    return "initialization was accepted (fmi2OK)"


def _step_problem(
    instance: Instance, model: FMUModel, case: Case, bad: BadValue, refusing: BadInputs, reference: list, rtol: float
) -> str | None:
    h, rows, names = case.steps[0], case.rows(), [v.name for v in model.outputs]
    instance.initialize(case.parameters, held_inputs(rows, 0.0, h), None)
    instance.step(h, held_inputs(rows, 0.0, h))
    saved = instance.slave.getFMUstate() if instance.fmu.description.coSimulation.canGetAndSetFMUstate else None
    before = instance.get(names)
    try:
        instance.step(h, dict(held_inputs(rows, h, h), **{bad.variable: bad.value}))
    except FMICallException as error:
        status = instance.failed(error)
        if status not in refusing.refused_step:
            return f"the step returned {status}, not {' or '.join(refusing.refused_step)}"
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
        if saved is None:  # FMI's stepFailed state, and no state to go back to: nothing more to compare
            return None
        instance.slave.setFMUstate(saved)
        instance.time = h
        instance.step(h, held_inputs(rows, h, h))
    got, wanted = instance.get(names), reference[2][1:]
    off = [
        f"{name} = {a!r} (reference {b!r})"
        for name, a, b, size in zip(names, got, wanted, sizes(reference))
        if not abs(a - b) <= rtol * size
    ]
    return f"the step after the refused one is off the reference: {', '.join(off)}" if off else None
