"""An FMU's modelDescription.xml against a model's declaration: fmpy's validation of the file, then
every declared variable by name with its causality, variability, type, unit and range."""

from fmpy.validation import validate_fmu

from ...fmi.variables import FMUModel
from .runner import FMU


def _line(variable) -> str:
    return f"modelDescription.xml:{variable.sourceline}: " if getattr(variable, "sourceline", None) else ""


def _same_bound(declared: float | None, given) -> bool:
    return declared is None or (given is not None and float(given) == float(declared))


def is_fmi2_cosimulation(fmu: FMU) -> bool:
    return fmu.description.fmiVersion == "2.0" and fmu.description.coSimulation is not None


def missing_variables(fmu: FMU, model: FMUModel) -> list:
    """The names of the model's variables the FMU lacks."""
    return [v.name for v in model.variables if v.name not in fmu.variables]


def description_problems(fmu: FMU, model: FMUModel) -> tuple[list, list]:
    """(problems, notes): what breaks the interface, and what a host could only miss (a range the
    FMU does not declare)."""
    problems = [f"fmpy: {message}" for message in validate_fmu(str(fmu.path))]
    notes = []
    if not is_fmi2_cosimulation(fmu):
        kind = "Co-Simulation" if fmu.description.coSimulation is not None else "without Co-Simulation"
        problems.append(
            f"an FMI {fmu.description.fmiVersion} FMU {kind}: the reference cases drive FMI 2.0 Co-Simulation FMUs"
        )
    for declared in model.variables:
        given = fmu.variables.get(declared.name)
        if given is None:
            problems.append(f"{declared.name} ({declared.causality}, {declared.unit}) is missing")
            continue
        where = _line(given)
        for field, wanted, found in (
            ("causality", declared.causality, given.causality),
            ("variability", declared.variability, given.variability),
            ("type", declared.type, given.type),
        ):
            if wanted != found:
                problems.append(f"{where}{declared.name} has {field} {found!r}, the model's is {wanted!r}")
        unit = given.unit or (given.declaredType.unit if given.declaredType is not None else None)
        if declared.type == "Real" and (unit or "1") != declared.unit:  # dimensionless: "1" or no unit
            problems.append(f"{where}{declared.name} has unit {unit!r}, the model's is {declared.unit!r}")
        for bound, wanted, found in (("min", declared.min, given.min), ("max", declared.max, given.max)):
            if found is None and wanted is not None:
                notes.append(f"{where}{declared.name} declares no {bound} (the model's is {wanted:g})")
            elif not _same_bound(wanted, found):
                problems.append(f"{where}{declared.name} has {bound} = {found}, the model's is {wanted:g}")
    return problems, notes
