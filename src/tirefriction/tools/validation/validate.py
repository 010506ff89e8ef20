"""`tirefriction validate`: one FMU against its model's declaration, ModelStructure, reference cases
and bad-input cases.  Each check is a named result with its problems (none: passed)."""

import json
import subprocess
import sys
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

from ...errors import TirefrictionError
from ...fmi.interface import CORNER_MODELS, MODELS
from ...fmi.variables import FMUModel
from .bad_input import bad_input_problem, read_bad_inputs
from .cases import BAD_INPUT_FILE, SHIPPED, CaseFiles, read_cases
from .compare import worst_error
from .description import description_problems, is_fmi2_cosimulation
from .reference import reference_tables
from .runner import FMU, RunFailed, run_case
from .structure import structure_problems

# a corner module's tolerance per unit of its substep tolerance rtol: the local error control of
# omega leaves global errors of F and mu up to 2.1e-4 at rtol = 1e-6 on the shipped cases
CORNER_TOLERANCE_PER_RTOL = 1000.0


class ValidationError(TirefrictionError):
    """An FMU that cannot be validated at all (not an FMU, a model that cannot be told)."""


@dataclass
class Check:
    """One check of an FMU: its name, what is wrong (empty: passed), notes, seconds taken."""

    name: str
    problems: list = field(default_factory=list)
    notes: list = field(default_factory=list)
    seconds: float = 0.0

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


def tolerance(model: FMUModel, case_rtol: float, parameters: dict, rtol: float | None) -> float:
    """The comparison's rtol: the user's, or the case's (a corner's scaled with its substep rtol)."""
    if rtol is not None:
        return rtol
    if model.name in CORNER_MODELS:
        return max(case_rtol, CORNER_TOLERANCE_PER_RTOL * parameters["rtol"])
    return case_rtol


def _timed(name: str, run) -> Check:
    start = time.perf_counter()
    check = Check(name)
    run(check)
    check.seconds = time.perf_counter() - start
    return check


def _case_checks(fmu: FMU, model: FMUModel, files: CaseFiles, rtol: float | None) -> list:
    case = files.case
    parameters = dict(fmu.start_values(model), **case.parameters)
    references = files.expected if parameters == files.parameters else reference_tables(case, parameters)
    tol = tolerance(model, case.rtol, parameters, rtol)
    names = [v.name for v in model.outputs]
    units = {v.name: v.unit for v in model.outputs}
    checks = []
    for h in case.steps:

        def run(check, h=h):
            if references is not files.expected:
                check.notes.append("reference computed with the FMU's own parameter values")
            try:
                table = run_case(fmu, model, case, h)
            except RunFailed as error:
                check.problems.append(f"{case.name} at h = {h:g} s: {error}")
                return
            worst = worst_error(table, references[h], names)
            line = f"{case.name} at h = {h:g} s: {worst.describe(units[worst.output])}"
            if not worst.error <= tol:
                check.problems.append(f"{line} > rtol {tol:g}")
            else:
                check.notes.append(f"{line} <= rtol {tol:g}" if worst.error > 0.0 else line)

        checks.append(_timed(f"{case.name} h={h:g}", run))
    return checks


def validate_fmu(
    path: Path, model: str | None = None, cases: Path | None = None, rtol: float | None = None
) -> FMUReport:
    """Every check of one FMU (ValidationError where it cannot be validated at all)."""
    fmu = open_fmu(path)
    declaration = identify(fmu, model)
    case_files = read_cases(cases or SHIPPED, declaration.name)
    checks = []

    def describe(check):
        check.problems, check.notes = description_problems(fmu, declaration)

    checks.append(_timed("model description", describe))
    if not is_fmi2_cosimulation(fmu) or any("is missing" in problem for problem in checks[0].problems):
        return FMUReport(fmu.path, declaration.name, checks)  # nothing to drive (by name)

    def structure(check):
        check.problems = structure_problems(fmu, declaration)

    checks.append(_timed("model structure", structure))
    for files in case_files:
        checks += _case_checks(fmu, declaration, files, rtol)
    bad_inputs = read_bad_inputs(cases or SHIPPED, declaration)
    if bad_inputs is None:
        checks[0].notes.append(f"no {BAD_INPUT_FILE} among the cases: no bad-input checks")
        return FMUReport(fmu.path, declaration.name, checks)
    try:
        first = next(files for files in case_files if files.case.name == bad_inputs.case)
    except StopIteration:
        raise ValidationError(
            f"{BAD_INPUT_FILE} of {declaration.name}: no case {bad_inputs.case!r} to try the values in"
        ) from None
    parameters = dict(fmu.start_values(declaration), **first.case.parameters)
    h = first.case.steps[0]
    reference = first.expected[h] if parameters == first.parameters else reference_tables(first.case, parameters)[h]
    tol = tolerance(declaration, first.case.rtol, parameters, rtol)
    for bad in bad_inputs.values:

        def refused(check, bad=bad):
            problem = bad_input_problem(fmu, declaration, first.case, bad, bad_inputs, reference, tol)
            if problem:
                check.problems.append(f"bad input {bad.name}: {problem}")

        checks.append(_timed(f"bad input {bad.name}", refused))
    return FMUReport(fmu.path, declaration.name, checks)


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
    print(REPORT_MARK + json.dumps(answer))
    exit_process(0)


def validate_isolated(
    path: Path, model: str | None = None, cases: Path | None = None, rtol: float | None = None
) -> FMUReport:
    """validate_fmu in a process of its own: an FMU that crashes its process fails validation
    instead of ending the validator, and pythonfmu FMUs of the same model identifier do not share
    the Python modules they load (pythonfmu imports an FMU's script once per process)."""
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
    return FMUReport(Path(path), answer["model"], [Check(**check) for check in answer["checks"]])
