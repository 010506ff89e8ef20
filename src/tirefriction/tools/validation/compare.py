"""The comparison of an FMU's outputs with the reference: every output at every communication
point, relative to that output's largest magnitude over the case (its own size)."""

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class Worst:
    """The largest relative error of a run: which output, when, how large against its size."""

    output: str
    time: float
    error: float  # |FMU - reference| / size
    value: float
    reference: float
    size: float

    def describe(self, unit: str = "") -> str:
        if self.error == 0.0:
            return "every output equals the reference at every communication point"
        unit = f" {unit}" if unit and unit != "1" else ""
        return (
            f"{self.output} = {self.value:.10g}{unit} at t = {self.time:.6g} s, reference {self.reference:.10g}{unit}: "
            f"error {self.error:.2e} of its size {self.size:.4g}{unit}"
        )


def sizes(reference: list) -> list:
    """Each column's largest magnitude (1 where a column is 0 throughout: its error is absolute)."""
    columns = list(zip(*reference))[1:]
    return [max((abs(x) for x in column), default=0.0) or 1.0 for column in columns]


def worst_error(table: list, reference: list, names: list) -> Worst:
    """The worst output of table against reference (rows [t, output, ...] at the same points); a
    non-finite output or a missing point counts as an infinite error."""
    scale = sizes(reference)
    worst = Worst(names[0], 0.0, 0.0, 0.0, 0.0, scale[0])
    if len(table) != len(reference):
        return Worst(names[0], table[-1][0] if table else 0.0, math.inf, math.nan, math.nan, scale[0])
    for row, expected in zip(table, reference):
        for name, value, wanted, size in zip(names, row[1:], expected[1:], scale):
            error = abs(value - wanted) / size if math.isfinite(value) else math.inf
            if not error <= worst.error:
                worst = Worst(name, expected[0], error, value, wanted, size)
    return worst
