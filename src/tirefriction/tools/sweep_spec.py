"""Sweep specs (TOML) read and checked: the runs of a sweep of an SSP system (run by
tirefriction.tools.sweep).

A sweep spec names the system, the master, the step and the stop time, and the values varied:
    system = "../dist/ssp/OneWheelBraking-LuGreLumped-native.ssp"   # relative to the spec
    master = "implicit"          # jacobi, gauss-seidel or implicit
    step = 0.01                  # [s]
    stop = 3.0                   # [s]
    [grid]                       # every combination
    "tire.theta" = [0.5, 1.0]
    "brake.T_max" = {start = 500.0, stop = 1500.0, num = 3}       # linspace (log = true: geomspace)
    "tire" = ["../dist/roads/wet-asphalt-LuGreLumped.ssv"]      # a component: parameter sets (SSV)
    [list]                       # varied together, all of one length ([[list]]: several such groups)
    "wheel.v0" = [10.0, 20.0]
    "wheel.slip0" = [0.0, 0.1]
    [sample]                     # n points of scipy.stats.qmc, seeded
    method = "sobol"             # sobol, lhs or random
    n = 16
    seed = 1
    [sample.parameters]
    "tire.sigma0" = {uniform = [100.0, 300.0]}      # also normal = [mean, sd], loguniform = [lo, hi]
The runs are grid x list (x each further [[list]] group) x sample; every varied name is checked
against the system's SSP (a component, or one of its parameters and unconnected inputs) before
any run.
"""

import itertools
import math
import re
from pathlib import Path
from typing import NamedTuple

import numpy as np

try:
    import tomllib
except ModuleNotFoundError:  # Python 3.10
    import tomli as tomllib

from ..cosim.masters import MASTERS, step_count
from ..cosim.ssp_reader import CosimulationFileError, component_of, settable_variables
from ..cosim.ssv import read_ssv
from ..cosim.system import CosimulationError
from ..errors import TirefrictionError

SPEC_KEYS = {"system", "master", "step", "stop", "rtol", "grid", "list", "sample"}
SAMPLE_KEYS = {"method", "n", "seed", "parameters"}


class SweepSpecError(TirefrictionError):
    """A sweep spec that cannot be run: one line naming the file and the line."""


class Sweep(NamedTuple):
    system: Path
    master: str
    step: float
    stop: float
    rtol: float
    names: tuple  # the varied names, "component.variable" (a number) or "component" (an SSV file)
    runs: tuple  # per run, its values in the order of names
    text: str  # the spec as written (stored with the results)


class _Where:
    """Lines of a spec file for its messages."""

    def __init__(self, path: Path, text: str):
        self.path, self.lines = path, text.splitlines()

    def error(self, key: str, message: str) -> SweepSpecError:
        """An error at the first line that assigns or opens key."""
        pattern = re.compile(rf'^\s*(\[\s*)?"?{re.escape(key)}"?\s*(=|\])')
        line = next((i + 1 for i, text in enumerate(self.lines) if pattern.match(text)), 1)
        return SweepSpecError(f"{self.path}:{line}: {message}")


def read_spec(path, system=None) -> Sweep:
    """The sweep of a spec file (system: an .ssp in place of the spec's); SweepSpecError names the
    file and the line of what is wrong."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as error:
        raise SweepSpecError(f"{path}: cannot read it ({error})") from None
    try:
        spec = tomllib.loads(text)
    except tomllib.TOMLDecodeError as error:
        found = re.search(r"line (\d+)", str(error))
        raise SweepSpecError(f"{path}:{found.group(1) if found else 1}: not TOML ({error})") from None
    where = _Where(path, text)
    for key in spec:
        if key not in SPEC_KEYS:
            raise where.error(key, f"unknown key {key!r} (keys: {', '.join(sorted(SPEC_KEYS))})")
    for key in ("master", "step", "stop") + (("system",) if system is None else ()):
        if key not in spec:
            raise SweepSpecError(f"{path}:1: {key} is missing")
    if system is not None:
        system = Path(system).resolve()
        if not system.is_file():
            raise SweepSpecError(f"{system}: no such system file")
    else:
        if not isinstance(spec["system"], str):
            raise where.error("system", "system must be the path of an .ssp file")
        system = (path.parent / spec["system"]).resolve()
        if not system.is_file():
            raise where.error("system", f"system {spec['system']!r}: no such file {system}")
    if spec["master"] not in MASTERS:
        raise where.error("master", f"master {spec['master']!r} is not one of {', '.join(MASTERS)}")
    numbers = {}
    for key, default in (("step", None), ("stop", None), ("rtol", 1e-4)):
        value = spec.get(key, default)
        if not (_is_number(value) and value > 0.0):
            raise where.error(key, f"{key} = {value!r} must be a positive number")
        numbers[key] = float(value)
    try:
        step_count(0.0, numbers["stop"], numbers["step"])  # what simulate will accept
    except CosimulationError as error:
        raise where.error("stop", f"stop = {numbers['stop']!r}, step = {numbers['step']!r}: {error}") from None
    groups = spec.get("list", {})
    blocks = [
        _grid(spec.get("grid", {}), path, where),
        *(_list(group, path, where) for group in (groups if isinstance(groups, list) else [groups])),
        _sample(spec.get("sample"), where),
    ]
    names = tuple(name for block_names, _ in blocks for name in block_names)
    if len(set(names)) < len(names):
        twice = next(n for n in names if names.count(n) > 1)
        raise where.error(twice, f"{twice!r} is varied twice")
    _check_names(system, names, where)
    runs = tuple(
        tuple(v for part in combination for v in part)
        for combination in itertools.product(*(rows for _, rows in blocks))
    )
    return Sweep(system, spec["master"], numbers["step"], numbers["stop"], numbers["rtol"], names, runs, text)


def _check_names(system: Path, names: tuple, where: _Where) -> None:
    """Each varied name is a component of the system (its values: parameter sets) or one of a
    component's parameters and unconnected inputs (its values: numbers), what System._initialize
    accepts: checked on the SSP before any run."""
    try:
        settable = settable_variables(system)
    except (CosimulationFileError, OSError) as error:
        raise SweepSpecError(str(error)) from None
    for name in names:
        component, dot, variable = name.partition(".")
        if component not in settable:
            raise where.error(
                name, f"{name}: no component {component!r} in {system.name} (components: {', '.join(settable)})"
            )
        model, valid = settable[component]
        if dot and variable not in valid:
            raise where.error(
                name,
                f"{name}: {component} ({model}) has no parameter or unconnected input "
                f"{variable!r} (it has: {', '.join(valid)})",
            )


def _values(name: str, value, spec_path: Path, where: _Where) -> list:
    """The values of one varied name: a list, or {start, stop, num[, log]} of numbers."""
    if isinstance(value, dict):
        if set(value) - {"start", "stop", "num", "log"} or not {"start", "stop", "num"} <= set(value):
            raise where.error(name, f"{name}: a range is {{start, stop, num}} (log = true for geometric steps)")
        if "." not in name:
            raise where.error(name, f"{name}: a component's values are parameter set files (.ssv), not a range")
        start, stop, num = value["start"], value["stop"], value["num"]
        if not (_is_integer(num) and num >= 1 and all(_is_number(v) for v in (start, stop))):
            raise where.error(name, f"{name}: start and stop must be finite numbers and num an integer >= 1")
        if value.get("log") and not (start > 0 and stop > 0):
            raise where.error(name, f"{name}: a log range needs start, stop > 0")
        return list((np.geomspace if value.get("log") else np.linspace)(start, stop, num))
    if not isinstance(value, list) or not value:
        raise where.error(name, f"{name}: give a non-empty list of values or a range {{start, stop, num}}")
    if "." in name:
        if not all(_is_number(v) for v in value):
            raise where.error(name, f"{name}: every value must be a finite number")
        return [float(v) for v in value]
    if not all(isinstance(v, str) for v in value):
        raise where.error(name, f"{name}: a component's values are parameter set files (.ssv)")
    for v in value:
        if not (spec_path.parent / v).is_file():
            raise where.error(name, f"{name}: no such parameter set file {v!r}")
    return list(value)


def _is_number(value) -> bool:
    return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)


def _is_integer(value) -> bool:
    return isinstance(value, int) and not isinstance(value, bool)


def _grid(table: dict, path: Path, where: _Where) -> tuple:
    if not isinstance(table, dict):
        raise where.error("grid", "grid must be a table")
    names = tuple(table)
    return names, list(itertools.product(*(_values(n, table[n], path, where) for n in names)))


def _list(table: dict, path: Path, where: _Where) -> tuple:
    """One group of values varied together ([list], or each [[list]])."""
    if not isinstance(table, dict):
        raise where.error("list", "list must be a table, or tables [[list]] (each a group varied together)")
    names = tuple(table)
    columns = [_values(n, table[n], path, where) for n in names]
    if len({len(c) for c in columns}) > 1:
        raise where.error(
            names[0],
            "the values under [list] vary together and must all be of one length "
            f"(lengths {', '.join(str(len(c)) for c in columns)})",
        )
    return names, list(zip(*columns)) if names else [()]


def _sample(table, where: _Where) -> tuple:
    """n points of a Sobol, Latin hypercube or plain random sample, mapped to each distribution."""
    from scipy.stats import norm, qmc

    if table is None:
        return (), [()]
    if not isinstance(table, dict) or set(table) - SAMPLE_KEYS:
        raise where.error("sample", f"sample is a table of {', '.join(sorted(SAMPLE_KEYS))}")
    method, n, seed = table.get("method", "sobol"), table.get("n"), table.get("seed", 0)
    if method not in ("sobol", "lhs", "random"):
        raise where.error("method", f"method {method!r} is not one of sobol, lhs, random")
    if not (_is_integer(n) and n >= 1 and _is_integer(seed)):
        raise where.error("sample", "sample needs n, an integer >= 1, and an integer seed")
    distributions = table.get("parameters", {})
    if not isinstance(distributions, dict) or not distributions:
        raise where.error("sample", "sample needs [sample.parameters] with at least one parameter")
    names = tuple(distributions)
    columns = []
    for name in names:
        law = distributions[name]
        if (
            "." not in name
            or not isinstance(law, dict)
            or len(law) != 1
            or next(iter(law)) not in ("uniform", "normal", "loguniform")
        ):
            raise where.error(name, f"{name}: give component.variable = {{uniform | normal | loguniform = [a, b]}}")
        kind, bounds = next(iter(law.items()))
        if not (isinstance(bounds, list) and len(bounds) == 2 and all(_is_number(v) for v in bounds)):
            raise where.error(name, f"{name}: {kind} needs a list of two numbers")
        a, b = bounds
        if not (b > a if kind != "normal" else b > 0) or (kind == "loguniform" and a <= 0):
            raise where.error(
                name,
                f"{name}: uniform and loguniform need [low, high] with low < high (low > 0 "
                "for loguniform), normal [mean, sd] with sd > 0",
            )
        columns.append((kind, float(a), float(b)))
    engine = {
        "sobol": lambda: qmc.Sobol(len(names), seed=seed),
        "lhs": lambda: qmc.LatinHypercube(len(names), seed=seed),
        "random": lambda: None,
    }[method]()
    unit = engine.random(n) if engine is not None else np.random.default_rng(seed).random((n, len(names)))
    mapped = [
        a + (b - a) * unit[:, i]
        if kind == "uniform"
        else np.exp(math.log(a) + (math.log(b) - math.log(a)) * unit[:, i])
        if kind == "loguniform"
        else norm.ppf(unit[:, i], loc=a, scale=b)
        for i, (kind, a, b) in enumerate(columns)
    ]
    return names, [tuple(float(column[k]) for column in mapped) for k in range(n)]


def run_parameters(sweep: Sweep, values: tuple, spec_dir: Path, sets: dict | None = None) -> dict:
    """{"component.variable": value} of one run: the sets of its SSV files, then its numbers, which
    win (as --set wins over --parameters in cosim); sets: a cache {(component, file): values}."""
    parameters, numbers = {}, {}
    sets = {} if sets is None else sets
    for name, value in zip(sweep.names, values):
        if "." in name:
            numbers[name] = value
            continue
        if (name, value) not in sets:
            file = spec_dir / value
            values_of_set = read_ssv(file)
            component = component_of(sweep.system, values_of_set, str(file), name)
            sets[name, value] = {f"{component}.{k}": v for k, v in values_of_set.items()}
        parameters.update(sets[name, value])
    return {**parameters, **numbers}
