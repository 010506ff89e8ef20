"""The bad-input cases of the FMU interface's table: every input non-finite and beyond its range in
a step, every parameter beyond its range at initialization, a step size that is not > 0 and
finite, a step past the stop time, a fixed parameter changed after initialization.  Each must be
refused (a step or a set: fmi2Discard or fmi2Error; the initialization: fmi2Error or fmi2Fatal)
with a message naming the variable (or "step size", "stop time"), and a refused step must leave
the outputs as they were, and the next step with good inputs (taken at once, or from the state
saved before, where FMI's stepFailed state asks for that) must give the reference's values.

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


# what a bad value is, and the text its refusal's message must hold (None: the variable's name)
KINDS = {
    "step": None,  # an input set for a step
    "initialization": None,  # a parameter set in initialization mode
    "step size": "step size",  # variable "h": the communication step size
    "stop time": "stop time",  # variable "stopTime": the stop time of fmi2SetupExperiment; the second step passes it
    "after initialization": None,  # a fixed parameter set after initialization
}


@dataclass(frozen=True)
class BadValue:
    variable: str
    value: float
    when: str  # one of KINDS

    @property
    def name(self) -> str:
        return {
            "step": "{v} = {x} in a step",
            "initialization": "{v} = {x} at initialization",
            "step size": "step size {v} = {x}",
            "stop time": "a step past {v} = {x}",
            "after initialization": "fixed {v} = {x} set after initialization",
        }[self.when].format(v=self.variable, x=repr(self.value))

    @property
    def named_by(self) -> str:
        """What the refusal's message must name."""
        return KINDS[self.when] or self.variable


def _other_value(p) -> float:
    """A value of a parameter inside its bounds other than its default."""
    for value in (p.start + 1, p.start - 1) if p.type == "Integer" else (p.start * 1.25 or 0.1, p.start * 0.75):
        if p.bound_violation(value) is None:
            return value
    raise ValueError(f"{p.name} has no other value inside its bounds")


def bad_values(model: FMUModel, first_step: float) -> list:
    """NaN, +inf and a value past each bound of every input; a value past a bound of every
    parameter; step sizes 0, negative, NaN and inf; a stop time at the end of the first step (of
    first_step [s]); another value of every fixed parameter after initialization."""
    values = [BadValue("h", h, "step size") for h in (0.0, -first_step, math.nan, math.inf)]
    values.append(BadValue("stopTime", first_step, "stop time"))
    values += [BadValue(p.name, _other_value(p), "after initialization") for p in model.parameters if not p.tunable]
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


def write_bad_inputs(model: FMUModel, case: Case, folder: Path) -> Path:
    """folder/<Model>/bad-input.json: the bad values of the model, tried in the case."""
    path = Path(folder) / model.name / BAD_INPUT_FILE
    path.parent.mkdir(parents=True, exist_ok=True)
    manifest = {
        "model": model.name,
        "case": case.name,
        "refused_step": list(REFUSED_STEP),
        "refused_initialization": list(REFUSED_INITIALIZATION),
        "message": {kind: f"names {text!r}" if text else "names the variable" for kind, text in KINDS.items()},
        "values": [
            {"variable": b.variable, "value": repr(b.value), "when": b.when} for b in bad_values(model, case.steps[0])
        ],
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
    for bad in bad_inputs.values:
        if not _fits(model, bad):
            raise CaseError(
                f"{path}:1: {bad.variable!r} at {bad.when!r} is no bad value of {model.name} ({', '.join(KINDS)})"
            )
    return bad_inputs


def _fits(model: FMUModel, bad: BadValue) -> bool:
    """Whether a bad value is of a kind the model has."""
    inputs, parameters = {v.name for v in model.inputs}, {p.name: p for p in model.parameters}
    return {
        "step": bad.variable in inputs,
        "initialization": bad.variable in parameters,
        "step size": bad.variable == "h",
        "stop time": bad.variable == "stopTime",
        "after initialization": bad.variable in parameters and not parameters[bad.variable].tunable,
    }.get(bad.when, False)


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
        return None if bad.named_by in instance.messages() else f"the message does not name {bad.named_by}"
    return "initialization was accepted (fmi2OK)"


def _refusal(instance: Instance, error: FMICallException, bad: BadValue, refused: tuple) -> str | None:
    """What is wrong with a refusal (None: a refusing status, a message naming the value)."""
    status = instance.failed(error)
    if status not in refused:
        return f"{status}, not {' or '.join(refused)}"
    if bad.named_by not in instance.messages():
        return f"the message does not name {bad.named_by}: {instance.messages()}"
    return None


def _step_problem(
    instance: Instance, model: FMUModel, case: Case, bad: BadValue, refusing: BadInputs, reference: list, rtol: float
) -> str | None:
    h, rows, names = case.steps[0], case.rows(), [v.name for v in model.outputs]
    instance.initialize(case.parameters, held_inputs(rows, 0.0, h), bad.value if bad.when == "stop time" else None)
    instance.step(h, held_inputs(rows, 0.0, h))
    saved = instance.slave.getFMUstate() if instance.fmu.description.coSimulation.canGetAndSetFMUstate else None
    before = instance.get(names)
    step, inputs = (bad.value if bad.when == "step size" else h), held_inputs(rows, h, h)
    try:
        if bad.when == "after initialization":
            try:
                instance.set({bad.variable: bad.value})
            except FMICallException as error:  # refused when set: enough
                problem = _refusal(instance, error, bad, refusing.refused_step)
                return f"setting it returned {problem}" if problem else None
        instance.step(step, dict(inputs, **{bad.variable: bad.value}) if bad.when == "step" else inputs)
    except FMICallException as error:
        problem = _refusal(instance, error, bad, refusing.refused_step)
        if problem:
            return f"the step returned {problem}"
    else:
        return "the step was taken (fmi2OK)"
    instance.time = h
    after = instance.get(names)
    changed = [f"{name} {a!r} -> {b!r}" for name, a, b in zip(names, before, after) if a != b]
    if changed:
        return f"the refused step changed the outputs: {', '.join(changed)}"
    if bad.when in ("stop time", "after initialization"):  # no good step follows: past the stop, or with the value
        return None
    try:  # the next step with good inputs, at once (or from the saved state: FMI's stepFailed)
        instance.step(h, inputs)
    except FMICallException:
        if saved is None:  # FMI's stepFailed state, and no state to go back to: nothing more to compare
            return None
        try:
            instance.slave.setFMUstate(saved)
        except FMICallException:  # FMI's error state: only a reset may follow
            return None
        instance.time = h
        instance.step(h, inputs)
    got, wanted = instance.get(names), reference[2][1:]
    off = [
        f"{name} = {a!r} (reference {b!r})"
        for name, a, b, size in zip(names, got, wanted, sizes(reference))
        if not abs(a - b) <= rtol * size
    ]
    return f"the step after the refused one is off the reference: {', '.join(off)}" if off else None
