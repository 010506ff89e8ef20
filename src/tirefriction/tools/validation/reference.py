"""The reference outputs of a case: the package's model run as an FMU runs it, with the inputs
held over each communication step.

Every model but the corner modules is exact for held inputs (the bristle equations solved exactly,
the characteristics of the patch, the wheel's and the car's held-force motion, the ABS's sampled
logic and modulator): its reference is the same at every step size.  A corner module solves the
stiff wheel/tire loop with error-controlled substeps: its reference is that solve converged, at
the substep tolerance CONVERGED_RTOL.
"""

import itertools

from ...fmi.interface import CORNER_MODELS, MODELS
from .cases import CONVERGED_RTOL, Case, communication_points, held_inputs


def reference_parameters(model_name: str, parameters: dict) -> dict:
    """The parameters the reference runs with: a corner's substeps converged."""
    return dict(parameters, rtol=CONVERGED_RTOL) if model_name in CORNER_MODELS else dict(parameters)


def reference_rows(case: Case, parameters: dict, h: float) -> list:
    """[[t, output, ...], ...] at every communication point of step h [s], outputs in the order of
    the model's declaration; parameters: every parameter of the model."""
    model = MODELS[case.model]
    p = reference_parameters(case.model, parameters)
    rows, points = case.rows(), communication_points(case.stop_time, h)
    state = model.initial_state(p)
    inputs = held_inputs(rows, 0.0, h)
    outputs = model.evaluate(state, inputs, 0.0, p)
    table = [[0.0] + [outputs[v.name] for v in model.outputs]]
    for t, end in itertools.pairwise(points):
        inputs = held_inputs(rows, t, h)
        state, means = model.step(state, inputs, t, end - t, p)
        outputs = dict(model.evaluate(state, inputs, end, p), **means)
        table.append([end] + [outputs[v.name] for v in model.outputs])
    return table


def reference_tables(case: Case, parameters: dict) -> dict:
    """{h: reference_rows} for every step of the case.  A corner module's converged solution does
    not depend on the communication step: it is solved once at the finest step, and a coarser
    step's points are every k-th point of it, its step mean F_mean the mean of the k fine ones."""
    if case.model not in CORNER_MODELS:
        return {h: reference_rows(case, parameters, h) for h in case.steps}
    finest = min(case.steps)
    fine = reference_rows(case, parameters, finest)
    names = [v.name for v in MODELS[case.model].outputs]
    tables = {}
    for h in case.steps:
        k = round(h / finest)
        rows = [list(fine[0])]
        for i in range(k, len(fine), k):
            row = list(fine[i])
            for j, name in enumerate(names, start=1):
                if name.endswith("_mean"):
                    row[j] = sum(fine[i - m][j] for m in range(k)) / k
            rows.append(row)
        tables[h] = rows
    return tables
