"""Tire property files (.tir, TNO/ADAMS format, Magic Formula 5.x and 6.x): the longitudinal pure-slip data.

The format: `[SECTION]` headers, `KEY = value` lines (numbers or quoted strings), comments after
`$` or `!` and whole-line comments starting with them, and table sections ([SHAPE], with or
without a `{...}` header, and rows of numbers).  Read as MFeval (the reference implementation of
MF-Tyre's equations) reads them: an empty value (`KEY =` or `KEY = ''`) is an absent one, and an
unquoted word where a number belongs (`MASS = kg`) is dropped with a warning where the
longitudinal force does not use it.  The [UNITS] block is honoured for the dimensional values read
here (FNOMIN, FZMIN, FZMAX, UNLOADED_RADIUS, LONGVL, LONGITUDINAL_STIFFNESS; pressures are in Pa);
the coefficients are dimensionless.

The version: FITTYP 5 (MF 5.1), 6 or 21 (MF 5.2), 60, 61, 62 (MF 6.0, 6.1, 6.2), as MFeval and
the teasit MF 6.1 library take them; without FITTYP, PROPERTY_FILE_FORMAT where it names the
format (PAC2002, MF_05, MF_52: MF 5.2; MF_61, MF_62); any other is refused.  The scaling factors
(LFZO, LCX, LMUX, LEX, LKX, LHX, LVX; in MF 6.x SVx scales with the degressive LMUX' =
10*LMUX/(1 + 9*LMUX)) are folded into the coefficients; the inflation-pressure terms PPX1..PPX4
(MF 6.1 and 6.2 only) and the ranges [LONG_SLIP_RANGE] KPUMIN/KPUMAX, [VERTICAL_FORCE_RANGE]
FZMIN/FZMAX, [INFLATION_PRESSURE_RANGE] PRESMIN/PRESMAX are parameters of the MagicFormula FMU,
so it gives the same force as the file at any pressure.  A range the file does not give is
MFeval's default (KPUMIN/KPUMAX = -1.5/1.5, PRESMIN/PRESMAX = 1e4/1e6 Pa), but FZMAX is 4*FNOMIN
and FZMIN 0, each with a warning.  The relaxation length: MF 5.x's PTX1*LSGKP*UNLOADED_RADIUS*LFZO
(Fz = FNOMIN*LFZO), or where PTX1 is absent or 0 MF 6.1's Kx/Cx (the slip stiffness over the
overall longitudinal stiffness LONGITUDINAL_STIFFNESS*(1 + PCFX3*dpi), at FNOMIN*LFZO and the
file's pressure: Besselink, Schmeitz, Pacejka, Vehicle System Dynamics 48 (2010), as MFeval's
calculateRelax computes it).  A malformed file raises TirError: one line naming the file and the
line; TireData.warnings lists what was dropped or defaulted, one line each.
"""

import math
import re
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import TirefrictionError
from ..models.magic_formula import COEFFICIENTS

# the units of the [UNITS] block, in SI
UNITS = {
    "LENGTH": {
        "meter": 1.0,
        "m": 1.0,
        "millimeter": 1e-3,
        "mm": 1e-3,
        "centimeter": 1e-2,
        "cm": 1e-2,
        "kilometer": 1e3,
        "km": 1e3,
        "inch": 0.0254,
        "in": 0.0254,
        "foot": 0.3048,
        "ft": 0.3048,
    },
    "FORCE": {
        "newton": 1.0,
        "n": 1.0,
        "kilonewton": 1e3,
        "kn": 1e3,
        "pound_force": 4.4482216152605,
        "lbf": 4.4482216152605,
        "kilogram_force": 9.80665,
        "kgf": 9.80665,
    },
    "TIME": {"second": 1.0, "s": 1.0, "sec": 1.0, "millisecond": 1e-3, "ms": 1e-3, "minute": 60.0, "hour": 3600.0},
    "ANGLE": {
        "radian": 1.0,
        "radians": 1.0,
        "rad": 1.0,
        "degree": math.pi / 180,
        "degrees": math.pi / 180,
        "deg": math.pi / 180,
    },
    "MASS": {
        "kg": 1.0,
        "kilogram": 1.0,
        "gram": 1e-3,
        "g": 1e-3,
        "pound_mass": 0.45359237,
        "lbm": 0.45359237,
        "tonne": 1e3,
    },
}
SCALING = {
    "FNOMIN": ("LFZO",),
    "PCX1": ("LCX",),
    "PDX1": ("LMUX",),
    "PDX2": ("LMUX",),
    "PEX1": ("LEX",),
    "PEX2": ("LEX",),
    "PEX3": ("LEX",),
    "PKX1": ("LKX",),
    "PKX2": ("LKX",),
    "PHX1": ("LHX",),
    "PHX2": ("LHX",),
    "PVX1": ("LVX", "LMUX"),
    "PVX2": ("LVX", "LMUX"),
}
_SECTION = re.compile(r"\[([A-Za-z0-9_]+)\]\Z")
_ENTRY = re.compile(r"([A-Za-z][A-Za-z0-9_]*)\s*=\s*(.*)\Z")
_NUMBER = re.compile(r"[-+]?(\d+\.?\d*|\.\d+)([eEdD][-+]?\d+)?\Z")


class TirError(TirefrictionError, ValueError):
    """A malformed or incomplete tire property file (the message names the file and the line)."""


# FITTYP: the Magic Formula version (the codes MFeval and the teasit library accept)
VERSIONS = {5: "MF 5.1", 6: "MF 5.2", 21: "MF 5.2", 60: "MF 6.0", 61: "MF 6.1", 62: "MF 6.2"}
PRESSURE_VERSIONS = (61, 62)  # the versions with the inflation-pressure terms PPX1..PPX4
# PROPERTY_FILE_FORMAT names that name the version, where FITTYP is absent
FORMATS = {"PAC2002": 6, "MF_05": 6, "MF_52": 6, "MF_61": 61, "MF_62": 62}
PRESSURE_TERMS = ("PPX1", "PPX2", "PPX3", "PPX4")
# MFeval's defaults of the ranges a file does not give
SLIP_RANGE = (-1.5, 1.5)
PRESSURE_RANGE = (1e4, 1e6)  # [Pa]


@dataclass(frozen=True)
class _Unreadable:
    """An unquoted word where a number belongs (`MASS = kg`): an error where it is used."""

    text: str


@dataclass(frozen=True)
class TireData:
    """The longitudinal pure-slip data of a .tir, in SI, scaling folded in."""

    path: str
    coefficients: dict  # the COEFFICIENTS of tirefriction.models.magic_formula
    unloaded_radius: float  # [m]
    measurement_speed: float  # LONGVL [m/s]
    max_load: float  # FZMAX [N] (4*FNOMIN when the file has none)
    fittyp: int = 6
    min_load: float = 0.0  # FZMIN [N]
    slip_range: tuple = SLIP_RANGE  # (KPUMIN, KPUMAX)
    pressure: dict = field(default_factory=dict)  # MF 6.1/6.2: INFLPRES, NOMPRES, PRESMIN, PRESMAX, PPX1..PPX4
    relaxation_length: float = None  # [m] at FNOMIN (see the module docstring), None where the file has no rule
    warnings: tuple = ()  # one line each: what was dropped or defaulted

    def fmu_parameters(self) -> dict:
        """The parameters of the MagicFormula FMU for this tire (r = the unloaded radius)."""
        parameters = dict(
            self.coefficients,
            **self.pressure,
            FZMIN=self.min_load,
            FZMAX=self.max_load,
            KPUMIN=self.slip_range[0],
            KPUMAX=self.slip_range[1],
            r=self.unloaded_radius,
        )
        if self.relaxation_length is not None:
            parameters["relaxation_length"] = self.relaxation_length
        return parameters


def _without_comment(line: str) -> str:
    """The line up to its first $ or ! outside a quoted string."""
    quoted = False
    for i, character in enumerate(line):
        if character == "'":
            quoted = not quoted
        elif character in "$!" and not quoted:
            return line[:i]
    return line


def _value(text: str):
    """A number, a quoted string, None (empty: absent) or _Unreadable."""
    text = text.strip()
    if len(text) >= 2 and text[0] == text[-1] == "'":
        return text[1:-1] or None
    if not text:
        return None
    if _NUMBER.match(text):
        return float(text.replace("d", "e").replace("D", "e"))
    return _Unreadable(text)


def read_sections(path) -> dict:
    """{section: {key: (value, line number)}} of a .tir file: a value is a number, a string, None
    (empty) or _Unreadable (an unquoted word)."""
    path = Path(path)
    try:
        lines = path.read_text(encoding="latin-1").splitlines()
    except OSError as error:
        raise TirError(f"{path}: cannot read ({error.strerror})") from None
    sections, section, table = {}, None, False
    for number, raw in enumerate(lines, start=1):
        where = f"{path}:{number}"
        line = _without_comment(raw).strip()
        if not line:
            continue
        if line.startswith("["):
            match = _SECTION.match(line)
            if not match:
                raise TirError(f"{where}: malformed section header {raw.strip()!r}")
            section = match.group(1).upper()
            table = section == "SHAPE"  # rows of numbers, with or without a {...} header
            sections.setdefault(section, {})
            continue
        if section is None:
            raise TirError(f"{where}: {raw.strip()!r} before the first [SECTION]")
        if line.startswith("{"):  # the header of a table section
            table = True
            continue
        entry = _ENTRY.match(line)
        if entry is None:
            if table and all(_NUMBER.match(x) for x in line.split()):
                continue
            raise TirError(f"{where}: expected KEY = value in [{section}], got {raw.strip()!r}")
        key = entry.group(1).upper()
        if key in sections[section]:
            raise TirError(f"{where}: {key} given twice in [{section}] (first on line {sections[section][key][1]})")
        sections[section][key] = (_value(entry.group(2)), number)
    return sections


def _unit(sections: dict, path: Path, quantity: str) -> float:
    value, line = sections.get("UNITS", {}).get(quantity, ("SI", 0))
    if value in ("SI", None):
        return 1.0
    factor = UNITS[quantity].get(str(getattr(value, "text", value)).strip().lower())
    if factor is None:
        raise TirError(f"{path}:{line}: unknown {quantity} unit {value!r} (known: {', '.join(UNITS[quantity])})")
    return factor


def _version(sections: dict, path: Path) -> int:
    """FITTYP, or the version PROPERTY_FILE_FORMAT names where FITTYP is absent."""
    model = sections.get("MODEL", {})
    value, line = model.get("FITTYP", (None, 0))
    if value is None:
        name, line = model.get("PROPERTY_FILE_FORMAT", (None, 0))
        if isinstance(name, str) and name.strip().upper() in FORMATS:
            return FORMATS[name.strip().upper()]
        where = f"{path}:{line}" if line else str(path)
        raise TirError(
            f"{where}: no FITTYP in [MODEL] and PROPERTY_FILE_FORMAT = {name!r} names no Magic Formula "
            f"version (FITTYP {', '.join(map(str, VERSIONS))}; formats {', '.join(FORMATS)})"
        )
    if isinstance(value, str) and _NUMBER.match(value.strip()):  # FITTYP = '61'
        value = float(value)
    if value not in VERSIONS:
        raise TirError(
            f"{path}:{line}: FITTYP = {getattr(value, 'text', value)!r} is not a Magic Formula version "
            f"({', '.join(f'{k}: {v}' for k, v in VERSIONS.items())})"
        )
    return int(value)


def read_tir(path) -> TireData:
    """The longitudinal pure-slip data of a .tir file (raises TirError naming the file and line)."""
    path = Path(path)
    sections = read_sections(path)
    length, force, time = (_unit(sections, path, q) for q in ("LENGTH", "FORCE", "TIME"))
    fittyp = _version(sections, path)
    used, warnings = {("UNITS", q) for q in ("LENGTH", "FORCE", "TIME")}, []

    def entry(section: str, key: str):
        """(value, line) or None where the file does not give it (absent or empty)."""
        used.add((section, key))
        found = sections.get(section, {}).get(key)
        return None if found is None or found[0] is None else found

    def number(section: str, key: str, default=None, why: str = "") -> float:
        """The value, or default (a warning naming why, where given) where the file does not give it."""
        found = entry(section, key)
        if found is None:
            if default is None:
                raise TirError(f"{path}: no {key} in [{section}] (needed for the longitudinal force)")
            if why:
                line = sections.get(section, {}).get(key, (None, 0))[1]
                warnings.append(
                    f"{path}:{line}: {key} is empty: {why}" if line else f"{path}: no {key} in [{section}]: {why}"
                )
            return default
        value, line = found
        if isinstance(value, _Unreadable):
            raise TirError(f"{path}:{line}: {key} = {value.text!r} is neither a number nor a quoted string")
        if not isinstance(value, float) or not math.isfinite(value):
            raise TirError(f"{path}:{line}: {key} = {getattr(value, 'text', value)!r} must be a finite number")
        return value

    def positive(section: str, key: str, scale: float, default=None, why: str = "") -> float:
        value = number(section, key, default, why)
        if not value > 0.0:
            raise TirError(f"{path}:{sections[section][key][1]}: {key} = {value!r} must be > 0")
        return value * scale

    raw = {key: number("LONGITUDINAL_COEFFICIENTS", key) for key in COEFFICIENTS if key != "FNOMIN"}
    raw["FNOMIN"] = positive("VERTICAL", "FNOMIN", force)
    scaling = {
        key: number("SCALING_COEFFICIENTS", key, 1.0) for key in ("LFZO", "LCX", "LMUX", "LEX", "LKX", "LHX", "LVX")
    }
    coefficients = {key: raw[key] * math.prod(scaling[s] for s in SCALING.get(key, ())) for key in COEFFICIENTS}
    if fittyp >= 60:  # MF 6.x: SVx scales with the degressive LMUX' (Aμ = 10)
        degressive = 10.0 * scaling["LMUX"] / (1.0 + 9.0 * scaling["LMUX"])
        for key in ("PVX1", "PVX2"):
            coefficients[key] = raw[key] * scaling["LVX"] * degressive
    terms = {key: number("LONGITUDINAL_COEFFICIENTS", key, 0.0) for key in PRESSURE_TERMS}
    pressure, dpi = {}, 0.0
    if fittyp in PRESSURE_VERSIONS:
        if any(terms.values()):
            nominal = positive("OPERATING_CONDITIONS", "NOMPRES", 1.0)
        else:
            nominal = positive("OPERATING_CONDITIONS", "NOMPRES", 1.0, 220000.0)
        inflation = number(
            "OPERATING_CONDITIONS", "INFLPRES", nominal, f"the nominal pressure NOMPRES = {nominal:g} Pa is used"
        )
        pressure_range = tuple(
            number("INFLATION_PRESSURE_RANGE", key, default, f"MFeval's default {default:g} Pa")
            for key, default in zip(("PRESMIN", "PRESMAX"), PRESSURE_RANGE)
        )
        pressure = dict(
            terms, INFLPRES=inflation, NOMPRES=nominal, PRESMIN=pressure_range[0], PRESMAX=pressure_range[1]
        )
        dpi = (min(max(inflation, pressure_range[0]), pressure_range[1]) - nominal) / nominal
    elif any(terms.values()):
        line = min(sections["LONGITUDINAL_COEFFICIENTS"][key][1] for key, value in terms.items() if value)
        warnings.append(
            f"{path}:{line}: FITTYP {fittyp} ({VERSIONS[fittyp]}) has no inflation-pressure terms: "
            "PPX1..PPX4 are not used"
        )
    radius = positive("DIMENSION", "UNLOADED_RADIUS", length)
    nominal_load = coefficients["FNOMIN"]
    ptx1 = number("LONGITUDINAL_COEFFICIENTS", "PTX1", 0.0)
    if ptx1 != 0.0:  # MF 5.x: (PTX1 + PTX2*dfz)*exp(-PTX3*dfz)*LSGKP*R0*Fz/FNOMIN at Fz = FNOMIN*LFZO
        relaxation = ptx1 * number("SCALING_COEFFICIENTS", "LSGKP", 1.0) * radius * scaling["LFZO"]
    else:  # MF 6.1: Kx/Cx at FNOMIN*LFZO
        stiffness = number("STRUCTURAL", "LONGITUDINAL_STIFFNESS", math.nan)
        if math.isnan(stiffness):
            relaxation = None
            warnings.append(
                f"{path}: neither PTX1 nor LONGITUDINAL_STIFFNESS: the relaxation length is the FMU's default"
            )
        else:
            slip_stiffness = (
                nominal_load
                * coefficients["PKX1"]
                * (1.0 + terms["PPX1"] * dpi + terms["PPX2"] * dpi * dpi if pressure else 1.0)
            )
            overall = stiffness * force / length * (1.0 + number("STRUCTURAL", "PCFX3", 0.0) * dpi)
            relaxation = abs(slip_stiffness / overall)
    max_load = positive(
        "VERTICAL_FORCE_RANGE",
        "FZMAX",
        force,
        4.0 * raw["FNOMIN"] / force,
        f"FZMAX = 4*FNOMIN = {4.0 * raw['FNOMIN']:g} N",
    )
    min_load = number("VERTICAL_FORCE_RANGE", "FZMIN", 0.0, "FZMIN = 0") * force
    slip_range = tuple(
        number("LONG_SLIP_RANGE", key, default, f"MFeval's default {default:g}")
        for key, default in zip(("KPUMIN", "KPUMAX"), SLIP_RANGE)
    )
    for section, entries in sections.items():
        for key, (value, line) in entries.items():
            if isinstance(value, _Unreadable) and (section, key) not in used:
                warnings.append(
                    f"{path}:{line}: {key} = {value.text} is neither a number nor a quoted string: "
                    "dropped (the longitudinal force does not use it)"
                )
    return TireData(
        str(path),
        coefficients,
        radius,
        measurement_speed=positive("MODEL", "LONGVL", length / time),
        max_load=max_load,
        fittyp=fittyp,
        min_load=min_load,
        slip_range=slip_range,
        pressure=pressure,
        relaxation_length=relaxation,
        warnings=tuple(warnings),
    )
