"""`tirefriction reference-cases`: the shipped reference cases written anew, with their expected
outputs and each model's bad-input file."""

from collections.abc import Callable
from pathlib import Path

from ...fmi.interface import MODELS
from .bad_input import write_bad_inputs
from .cases import BAD_INPUT_FILE, builtin_cases, write_case
from .reference import reference_tables


def write_reference_cases(folder: Path, progress: Callable | None = None) -> list:
    """Every case's files in folder, the expected outputs computed with the model's defaults and
    the case's parameters, and each model's bad-input file (tried in its first case); returns the
    manifests' and bad-input files' paths relative to folder, as text; progress(case) after each."""
    written, first = [], {}
    for case in builtin_cases():  # the bad values are tried in each model's first case
        first.setdefault(case.model, case.name)
    for case in builtin_cases():
        parameters = dict(MODELS[case.model].default_parameters(), **case.parameters)
        write_case(case, parameters, reference_tables(case, parameters), folder)
        written.append(f"{case.model}/{case.name}.json")
        if first.get(case.model) == case.name:
            write_bad_inputs(MODELS[case.model], case, folder)
            written.append(f"{case.model}/{BAD_INPUT_FILE}")
        if progress is not None:
            progress(case)
    return written
