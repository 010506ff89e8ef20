"""`tirefriction validate`: one FMU against its model's declaration, ModelStructure, reference cases
and bad-input cases.  Each check is a named result with its problems (none: passed)."""

import json
import subprocess
import sys
import time
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from pathlib import Path

from ...errors import TirefrictionError
from ...fmi.interface import CORNER_MODELS, MODELS
from ...fmi.variables import FMUModel
from .bad_input import BadInputs, bad_input_problem, read_bad_inputs
from .cases import BAD_INPUT_FILE, SHIPPED, CaseError, CaseFiles, read_cases
from .compare import worst_error
from .description import description_problems, is_fmi2_cosimulation, missing_variables
from .reference import reference_tables
from .runner import FMU, RunFailed, run_case
from .structure import structure_problems

# a corner module's tolerance per unit of its substep tolerance rtol: the local error control of
# omega leaves global errors of F and mu up to 3.5e-4 at rtol = 1e-6 on the shipped cases (about
# 350 times rtol); at most CORNER_TOLERANCE_LIMIT, whatever the FMU's rtol
CORNER_TOLERANCE_PER_RTOL = 1000.0
CORNER_TOLERANCE_LIMIT = 1e-2


class ValidationError(TirefrictionError):
    """An FMU that cannot be validated at all (not an FMU, a model that cannot be told)."""


@dataclass
class Check:
    """One check of an FMU: its name, what is wrong (empty: passed), notes, seconds taken."""

    name: str
    problems: list = field(default_factory=list)
    notes: list = field(default_factory=list)
    seconds: float = 0.0
    error: float = 0.0  # a case's worst error relative to the output's size (0: exact, or no case)

    @property
    def passed(self) -> bool:
        return not self.problems


@dataclass
class FMUReport:
    path: Path
    model: str
    checks: list

    @property
    def passed(self) -> bool:
        return all(check.passed for check in self.checks)


def open_fmu(path: Path) -> FMU:
    path = Path(path)
    if not path.is_file():
        raise ValidationError(f"{path}: no such file")
    try:
        return FMU(path)
    except Exception as error:  # fmpy raises plain exceptions for a file that is not an FMU
        raise ValidationError(f"{path}: not an FMU ({error})") from None


def identify(fmu: FMU, model: str | None = None) -> FMUModel:
    """The model of an FMU: `model` if given, else the FMU's model identifier or model name."""
    if model is not None:
        if model not in MODELS:
            raise ValidationError(f"--model {model!r} is none of {', '.join(MODELS)}")
        return MODELS[model]
    names = [fmu.description.modelName]
    if fmu.description.coSimulation is not None:
        names.insert(0, fmu.description.coSimulation.modelIdentifier)
    for name in names:
        if name in MODELS:
            return MODELS[name]
    raise ValidationError(
        f"{fmu.path}: its model identifier and name ({', '.join(names)}) are none of {', '.join(MODELS)}: "
        "give the model it follows with --model"
    )


@dataclass(frozen=True)
class ModelCases:
    """What a model is validated with: its cases and its bad-input file (None: no bad-input checks)."""

    cases: list
    bad_inputs: BadInputs | None


def read_model_cases(folder: Path, model: FMUModel) -> ModelCases:
    """A model's cases and bad-input file, every file read and checked (CaseError naming it)."""
    cases = read_cases(folder, model.name)
    bad_inputs = read_bad_inputs(folder, model)
    if bad_inputs is not None and bad_inputs.case not in {files.case.name for files in cases}:
        raise CaseError(
            f"{Path(folder) / model.name / BAD_INPUT_FILE}:1: no case {bad_inputs.case!r} to try the values in"
        )
    return ModelCases(cases, bad_inputs)


def tolerance(model: FMUModel, case_rtol: float, parameters: dict, rtol: float | None) -> float:
    """The comparison's rtol: the user's, or the case's (a corner's scaled with its substep rtol,
    up to CORNER_TOLERANCE_LIMIT)."""
    if rtol is not None:
        return rtol
    if model.name in CORNER_MODELS:
        return max(case_rtol, min(CORNER_TOLERANCE_PER_RTOL * parameters["rtol"], CORNER_TOLERANCE_LIMIT))
    return case_rtol


@dataclass(frozen=True)
class Reference:
    """The reference of a case for one FMU: {h: rows}, the tolerance, and whether it was computed
    (the FMU's parameter values are not those of the case's expected outputs)."""

    tables: dict
    tolerance: float
    computed: bool


def case_reference(fmu: FMU, model: FMUModel, files: CaseFiles, rtol: float | None) -> Reference:
    """The reference with the FMU's own parameter values (its start values, and the case's)."""
    parameters = dict(fmu.start_values(model), **files.case.parameters)
    computed = parameters != files.parameters
    tables = reference_tables(files.case, parameters) if computed else files.expected
    return Reference(tables, tolerance(model, files.case.rtol, parameters, rtol), computed)


def _timed(name: str, run: Callable) -> Check:
    start = time.perf_counter()
    check = Check(name)
    run(check)
    check.seconds = time.perf_counter() - start
    return check


def _case_checks(fmu: FMU, model: FMUModel, files: CaseFiles, reference: Reference) -> list:
    case, names = files.case, [v.name for v in model.outputs]
    units = {v.name: v.unit for v in model.outputs}

    def run(check: Check, h: float):
        if reference.computed:
            check.notes.append("reference computed with the FMU's own parameter values")
        try:
            table = run_case(fmu, model, case, h)
        except RunFailed as error:
            check.problems.append(f"{case.name} at h = {h:g} s: {error}")
            return
        worst = worst_error(table, reference.tables[h], names)
        check.error = worst.error
        line = f"{case.name} at h = {h:g} s: {worst.describe(units[worst.output])}"
        if not worst.error <= reference.tolerance:
            check.problems.append(f"{line} > rtol {reference.tolerance:g}")
        else:
            check.notes.append(f"{line} <= rtol {reference.tolerance:g}" if worst.error > 0.0 else line)

    return [_timed(f"{case.name} h={h:g}", lambda check, h=h: run(check, h)) for h in case.steps]


def validate_fmu(
    path: Path, model: str | None = None, cases: Path | None = None, rtol: float | None = None
) -> FMUReport:
    """Every check of one FMU (ValidationError where it cannot be validated at all, CaseError for
    case files that cannot be read)."""
    fmu = open_fmu(path)
    try:
        declaration = identify(fmu, model)
        return FMUReport(
            fmu.path, declaration.name, _checks(fmu, declaration, read_model_cases(cases or SHIPPED, declaration), rtol)
        )
    finally:
        fmu.close()


def _checks(fmu: FMU, model: FMUModel, model_cases: ModelCases, rtol: float | None) -> list:
    def describe(check):
        check.problems, check.notes = description_problems(fmu, model)

    checks = [_timed("model description", describe)]
    if not is_fmi2_cosimulation(fmu) or missing_variables(fmu, model):
        return checks  # nothing to drive (by name)

    def structure(check):
        check.problems = structure_problems(fmu, model)

    checks.append(_timed("model structure", structure))
    references = {}
    for files in model_cases.cases:
        references[files.case.name] = case_reference(fmu, model, files, rtol)
        checks += _case_checks(fmu, model, files, references[files.case.name])
    bad_inputs = model_cases.bad_inputs
    if bad_inputs is None:
        checks[0].notes.append(f"no {BAD_INPUT_FILE} among the cases: no bad-input checks")
        return checks
    files = next(files for files in model_cases.cases if files.case.name == bad_inputs.case)
    reference = references[bad_inputs.case]
    first = reference.tables[files.case.steps[0]]

    def refused(check, bad):
        problem = bad_input_problem(fmu, model, files.case, bad, bad_inputs, first, reference.tolerance)
        if problem:
            check.problems.append(f"bad input {bad.name}: {problem}")

    return checks + [
        _timed(f"bad input {bad.name}", lambda check, bad=bad: refused(check, bad)) for bad in bad_inputs.values
    ]


# the child's report is the last line of its stdout after this mark (an FMU may print too)
REPORT_MARK = "tirefriction-validate-report: "
_CHILD = (
    "import sys; from tirefriction.tools.validation.validate import report_to_parent; report_to_parent(sys.argv[1])"
)


def report_to_parent(request: str) -> None:
    """In the child process: validate the FMU of the JSON request, print the report, exit without
    the libraries' destructors (tirefriction.cosim.process.exit_process)."""
    from ...cosim.process import exit_process

    arguments = json.loads(request)
    try:
        report = validate_fmu(
            arguments["path"],
            arguments["model"],
            Path(arguments["cases"]) if arguments["cases"] else None,
            arguments["rtol"],
        )
        answer = {"model": report.model, "checks": [asdict(check) for check in report.checks]}
    except TirefrictionError as error:
        answer = {"error": str(error)}
    except Exception as error:  # an FMU that makes fmpy or the package fail: reported, not a traceback
        answer = {"failed": f"{type(error).__name__}: {error}"}
    print(REPORT_MARK + json.dumps(answer))
    exit_process(0)


def validate_isolated(
    path: Path, model: str | None = None, cases: Path | None = None, rtol: float | None = None
) -> FMUReport:
    """validate_fmu in a process of its own: an FMU that crashes its
    process fails validation instead of ending the validator, and pythonfmu FMUs of the same model
    identifier do not share the Python modules they load (pythonfmu imports an FMU's script once
    per process)."""
    request = json.dumps({"path": str(path), "model": model, "cases": str(cases) if cases else None, "rtol": rtol})
    done = subprocess.run([sys.executable, "-c", _CHILD, request], capture_output=True, text=True)
    answers = [line[len(REPORT_MARK) :] for line in done.stdout.splitlines() if line.startswith(REPORT_MARK)]
    if not answers:
        last = (done.stderr.strip().splitlines() or ["no message"])[-1]
        crash = Check("run", [f"the FMU ended the validating process (exit code {done.returncode}): {last}"])
        return FMUReport(Path(path), model or "unknown", [crash])
    answer = json.loads(answers[-1])
    if "error" in answer:
        raise ValidationError(answer["error"])
    if "failed" in answer:
        failed = Check("run", [f"the validation stopped on an error: {answer['failed']}"])
        return FMUReport(Path(path), model or "unknown", [failed])
    return FMUReport(Path(path), answer["model"], [Check(**check) for check in answer["checks"]])
