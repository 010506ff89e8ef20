"""Fit a friction model's parameters to steady-state friction data (tirefriction fit).

Data: points (v [m/s], omega [rad/s], mu = F/Fn) at a normal load Fn [N], from a .tir file (the
Magic Formula at a load), Magic Formula B, C, D, E, a measured mu-slip CSV or a road preset.  The
slip s in [-1, 1] is the seed's with the sign of vr: s < 0 braking, |s| = (v - r*omega)/v; s > 0
driving, s = (r*omega - v)/(r*omega).  The model is the FMU's steady state (FMUModel.steady_state),
fitted by bounded least squares (scipy) from several starts; the parameters stay inside their FMU
ranges and mu_s >= mu_c.

What the steady state can tell: Dahl's is Coulomb friction mu_c*sgn(vr) (sigma0 and beta do not
enter); the lumped model's depends on sigma0 and kappa only through kappa/sigma0; the distributed
model's on sigma0 and L only through sigma0*L, and on theta only with the mu's.  Those are held at
their values (change them with fixed=).  The Stribeck function is a function of vr = -s*v, so a
fit at one speed determines v_s for that speed: fit several speeds jointly where the data has them.
"""

import csv
import itertools
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy.optimize import least_squares
from scipy.stats import qmc
from tqdm import tqdm

from ..errors import TirefrictionError
from ..fmi.interface import FRICTION_MODELS, FMUModel
from ..models.kinematics import speeds_from_slip
from ..models.magic_formula import coefficient_load, shape_factors
from .roads import ROADS
from .tir import TireData

# the parameters a fit frees by default (the rest are held, see the module docstring)
FREE = {
    "Dahl": ("mu_c",),
    "LuGreLumped": ("mu_c", "mu_s", "v_s", "alpha", "kappa", "sigma2"),
    "LuGreDistributed": ("sigma0", "mu_c", "mu_s", "v_s", "alpha", "sigma2"),
    "MagicFormula": ("PCX1", "PDX1", "PEX1", "PKX1", "PHX1", "PVX1"),
}
# the fits keep mu_c >= 0.05 (ice): unconstrained, a fit to a falling curve drives mu_c to 0
LOWER = {"mu_c": 0.05}
# a fit whose RMS of mu is above this share of the data's peak |mu| does not follow the curve
# (the LuGre fits of the road presets are under 1 %, Dahl's Coulomb friction to a Magic Formula curve 12 %)
RMS_WARNING = 0.05
DEFAULT_SLIPS = tuple(-np.linspace(0.0, 1.0, 41))  # braking, 0..1 (the road presets)
TIRE_SLIPS = tuple(np.linspace(-1.0, 1.0, 81))  # braking and driving (Magic Formula data)
PURE_SLIP_RANGE = 1e3  # the widest slip range [KPUMIN, KPUMAX] of the MagicFormula FMU: the pure formula's data


class FitError(TirefrictionError, ValueError):
    """Bad fit input (infeasible bounds, unknown names, bad data): one line."""


@dataclass
class Data:
    """Steady friction points: speeds (v, omega), mu = F/Fn at the load Fn [N], r [m] of the slips."""

    label: str
    v: np.ndarray
    omega: np.ndarray
    mu: np.ndarray
    slip: np.ndarray  # signed, for plots
    Fn: float = 4000.0
    r: float = 0.3

    @property
    def speeds(self) -> np.ndarray:
        """The reference speed of each point: v braking, r*omega driving."""
        return np.where(self.slip <= 0.0, self.v, self.r * self.omega)


def slip_speeds(slips, speed, r: float) -> tuple:
    """(v, omega) arrays of signed slips at a speed [m/s] (one, or one per slip)."""
    speeds = np.broadcast_to(speed, len(slips))
    pairs = [speeds_from_slip(abs(s), u, r, braking=s <= 0.0) for s, u in zip(slips, speeds)]
    return np.array([p[0] for p in pairs]), np.array([p[1] for p in pairs])


def _curve(label: str, mu_of, slips, speeds, r: float, Fn: float) -> Data:
    v, omega, mu, slip = [], [], [], []
    for speed in speeds:
        vs, ws = slip_speeds(slips, speed, r)
        v.append(vs), omega.append(ws), slip.append(np.asarray(slips, float))
        mu.append([mu_of(a, b, s) for a, b, s in zip(vs, ws, slips)])
    return Data(label, *(np.concatenate(x) for x in (v, omega, mu, slip)), Fn=Fn, r=r)


def magic_formula_data(parameters: dict, Fz: float, speeds=(20.0,), slips=TIRE_SLIPS, label="") -> Data:
    """The MagicFormula model's steady curve (parameters of the MagicFormula FMU) at the load Fz [N]."""
    p = dict(FRICTION_MODELS["MagicFormula"].default_parameters(), **parameters)
    model = FRICTION_MODELS["MagicFormula"]
    return _curve(
        label or f"Magic Formula at Fz = {Fz:g} N",
        lambda v, w, s: model.steady_state(v, w, Fz, p),
        slips,
        speeds,
        p["r"],
        Fz,
    )


def tir_slips(tire: TireData, count: int = 81) -> np.ndarray:
    """Signed slips s across the file's slip range [KPUMIN, KPUMAX] of kappa = vr/|v|: braking
    s = kappa >= max(KPUMIN, -1), driving s = kappa/(1 + kappa) <= KPUMAX/(1 + KPUMAX)."""
    low, high = tire.slip_range
    return np.linspace(max(low, -1.0), high / (1.0 + high), count)


def tir_slip_stiffness(tire: TireData, Fz: float) -> float:
    """The file's slip stiffness Kx/Fz = BCD [1] at the load Fz [N] (clamped to [0, FZMAX])."""
    p = dict(FRICTION_MODELS["MagicFormula"].default_parameters(), **tire.fmu_parameters())
    B, C, mux = shape_factors(coefficient_load(Fz, p["FZMAX"]), **p)
    return B * C * mux


def tir_data(tire: TireData, Fz: float, speeds=None, slips=None) -> Data:
    """The .tir's Magic Formula at the load Fz [N] (at LONGVL without speeds), at the slips (default
    tir_slips; slips outside the file's slip range raise FitError)."""
    slips = tir_slips(tire) if slips is None else np.asarray(slips, float)
    low, high = tire_slip_bounds(tire)
    outside = slips[(slips < low) | (slips > high)]
    if outside.size:
        raise FitError(
            f"{tire.path}: slip {outside[0]:g} is outside the file's slip range KPUMIN = "
            f"{tire.slip_range[0]:g}, KPUMAX = {tire.slip_range[1]:g} (slips s in [{low:g}, {high:.4g}])"
        )
    return magic_formula_data(
        tire.fmu_parameters(),
        Fz,
        speeds or (tire.measurement_speed,),
        slips,
        f"{Path(tire.path).name} at Fz = {Fz:g} N",
    )


def tire_slip_bounds(tire: TireData) -> tuple:
    """The signed slips s of the file's slip range (see tir_slips), with a rounding's margin."""
    slips = tir_slips(tire, 2)
    return slips[0] - 1e-12, slips[1] + 1e-12


def bcde_data(
    B: float, C: float, D: float, E: float, speeds=(20.0,), slips=TIRE_SLIPS, r: float = 0.3, Fz: float = 4000.0
) -> Data:
    """mu = D*sin(C*atan(B*k - E*(B*k - atan(B*k)))) at the longitudinal slip k = vr/|v|: the
    MagicFormula model at FNOMIN = Fz [N] with PCX1 = C, PDX1 = D, PEX1 = E, PKX1 = B*C*D, no shifts,
    the slip range +-PURE_SLIP_RANGE."""
    if not (B > 0.0 and C > 0.0 and D > 0.0 and E <= 1.0):
        raise FitError(f"Magic Formula B, C, D, E = {B!r}, {C!r}, {D!r}, {E!r}: need B, C, D > 0 and E <= 1")
    zero = dict.fromkeys(("PDX2", "PEX2", "PEX3", "PEX4", "PKX2", "PKX3", "PHX1", "PHX2", "PVX1", "PVX2"), 0.0)
    parameters = dict(
        zero,
        FNOMIN=Fz,
        FZMAX=max(Fz, 10000.0),
        PCX1=C,
        PDX1=D,
        PEX1=E,
        PKX1=B * C * D,
        r=r,
        KPUMIN=-PURE_SLIP_RANGE,
        KPUMAX=PURE_SLIP_RANGE,
    )
    return magic_formula_data(parameters, Fz, speeds, slips, f"Magic Formula B={B:g} C={C:g} D={D:g} E={E:g}")


def road_data(road: str, speeds=(20.0,), slips=DEFAULT_SLIPS, r: float = 0.3, Fn: float = 4000.0) -> Data:
    """The Burckhardt curve of a road preset (braking: mu = -curve(|s|); driving: +curve(s))."""
    if road not in ROADS:
        raise FitError(f"unknown road {road!r} (presets: {', '.join(ROADS)})")
    curve = ROADS[road]
    return _curve(
        f"{road} (Burckhardt)", lambda v, w, s: math.copysign(curve.mu(abs(s)), s) if s else 0.0, slips, speeds, r, Fn
    )


def csv_data(path, speed: float = 20.0, r: float = 0.3, Fn: float = 4000.0, braking: bool | None = None) -> Data:
    """A measured curve: CSV with a header and the columns slip, mu and optionally v [m/s] (the
    reference speed of each point; speed where there is no v column).  braking None: slip and mu
    are signed (s < 0 braking, mu with the sign of the force), and a file whose slips and mu are
    all >= 0 is refused as ambiguous; True: they are the magnitudes of a braking curve (read as
    s = -slip, mu = -mu); False: a driving curve (slip >= 0)."""
    path = Path(path)
    if not speed > 0.0:
        raise FitError(f"{path}: the speed of the rows without v, {speed!r}, must be > 0")
    try:
        text = path.read_text(encoding="utf-8-sig")
    except OSError as error:
        raise FitError(f"{path}: cannot read ({error.strerror})") from None
    rows = csv.reader(text.splitlines())
    header = [h.strip().lower() for h in next(rows, [])]
    if "slip" not in header or "mu" not in header:
        raise FitError(f"{path}:1: the header must name the columns slip and mu (and optionally v), got {header}")
    slips, mus, speeds = [], [], []
    for number, row in enumerate(rows, start=2):
        if not any(cell.strip() for cell in row):
            continue
        if len(row) != len(header):
            raise FitError(f"{path}:{number}: {len(row)} columns, the header has {len(header)}")
        try:
            values = {name: float(cell) for name, cell in zip(header, row)}
        except ValueError:
            raise FitError(f"{path}:{number}: not a number in {row}") from None
        bad = [name for name, value in values.items() if not math.isfinite(value)]
        if bad:
            raise FitError(f"{path}:{number}: {bad[0]} = {values[bad[0]]!r} must be finite")
        if not -1.0 <= values["slip"] <= 1.0:
            raise FitError(f"{path}:{number}: slip = {values['slip']!r} must be in [-1, 1]")
        if values.get("v", speed) <= 0.0:
            raise FitError(f"{path}:{number}: v = {values['v']!r} must be > 0")
        if braking and min(values["slip"], values["mu"]) < 0.0:
            raise FitError(
                f"{path}:{number}: slip = {values['slip']!r}, mu = {values['mu']!r}: with --braking "
                "slip and mu are the magnitudes (>= 0) of a braking curve"
            )
        if braking is False and values["slip"] < 0.0:
            raise FitError(f"{path}:{number}: slip = {values['slip']!r}: with --driving the slips are >= 0")
        slips.append(values["slip"]), mus.append(values["mu"]), speeds.append(values.get("v", speed))
    if len(slips) < 2:
        raise FitError(f"{path}: fewer than two data rows")
    if braking is None and min(slips) >= 0.0 and min(mus) >= 0.0:
        raise FitError(
            f"{path}: every slip and mu is >= 0: braking data with positive slip and mu? give --braking "
            "(slip and mu are then read as magnitudes of braking), or --driving for driving data "
            "(the signed convention: slip < 0 and mu < 0 braking)"
        )
    if braking:
        slips, mus = [-s for s in slips], [-m for m in mus]
    opposite = sum(1 for s, m in zip(slips, mus) if s * m < 0.0)
    if opposite > len(slips) // 2:
        raise FitError(
            f"{path}: mu has the opposite sign of slip in {opposite} of {len(slips)} rows: slip < 0 is "
            "braking and mu = F/Fn has the sign of the force (negative when braking)"
        )
    v, omega = slip_speeds(slips, speeds, r)
    return Data(path.name, v, omega, np.array(mus), np.array(slips), Fn=Fn, r=r)


@dataclass
class FitResult:
    model: str
    parameters: dict  # every parameter of the model: fitted and held
    free: tuple
    standard_errors: dict  # of the free parameters (inf where the data do not determine them)
    rms: float
    max_error: float
    residuals: np.ndarray
    data: Data
    held: dict = field(default_factory=dict)
    bounds: dict = field(default_factory=dict)  # {free parameter: (lower, upper)} of the fit

    def rms_warning(self) -> str:
        """A line when the RMS of mu is above RMS_WARNING of the data's peak |mu|, else ''."""
        peak = float(np.max(np.abs(self.data.mu)))
        if not self.rms > RMS_WARNING * peak:
            return ""
        return (
            f"warning: the {self.model} fit's RMS {self.rms:.3g} of mu is above {RMS_WARNING:.0%} of the data's "
            f"peak |mu| {peak:.3g} ({RMS_WARNING * peak:.3g}): the model does not follow this curve"
        )

    def at_bounds(self) -> dict:
        """{free parameter: the bound it ended at} (within 1e-9 of it)."""
        ends = {}
        for name in self.free:
            value = self.parameters[name]
            bound = next((b for b in self.bounds.get(name, ()) if abs(value - b) <= 1e-9 * max(abs(b), 1e-6)), None)
            if bound is not None:
                ends[name] = bound
        return ends

    def bound_warning(self) -> str:
        """A line naming the fitted parameters that ended at a bound of their range, else ''."""
        ends = self.at_bounds()
        if not ends:
            return ""
        return (
            f"warning: the {self.model} fit ended at the bound of {', '.join(f'{k} = {v:g}' for k, v in ends.items())}"
            ": the best fit may lie beyond (widen with --bound, or hold with --fix)"
        )

    def curve(self, v, omega) -> np.ndarray:
        model = FRICTION_MODELS[self.model]
        return np.array([model.steady_state(a, b, self.data.Fn, self.parameters) for a, b in zip(v, omega)])

    def table(self) -> str:
        lines = [
            f"{self.model} fitted to {self.data.label}: {len(self.residuals)} points, "
            f"RMS {self.rms:.4g}, max {self.max_error:.4g} (of mu)",
            "| parameter | value | standard error |",
            "|---|---|---|",
        ]
        ends = self.at_bounds()
        for name in self.free:
            error, value = self.standard_errors[name], self.parameters[name]
            bound = ends.get(name)
            note = (
                f"at its bound {bound:g}"
                if bound is not None
                else f"{error:.2g}"
                if math.isfinite(error)
                else "not determined by the data"
            )
            lines.append(f"| {name} | {value:.6g} | {note} |")
        lines.append("held: " + ", ".join(f"{k} = {v:g}" for k, v in self.held.items()))
        return "\n".join(lines)


def parameter_bounds(model: FMUModel, free: tuple, bounds: dict) -> tuple:
    """(lower, upper) arrays: the FMU ranges, LOWER, then the user's bounds {name: (lo, hi)}."""
    variables = {v.name: v for v in model.parameters}
    lower, upper = [], []
    for name in free:
        v = variables[name]
        low, high = max(v.min, LOWER.get(name, -math.inf)), v.max
        if name in bounds:
            user_low, user_high = bounds[name]
            if not user_low <= user_high:
                raise FitError(f"bound {name}={user_low:g}:{user_high:g}: the lower bound is above the upper")
            if user_high < v.min or user_low > v.max:
                raise FitError(
                    f"bound {name}={user_low:g}:{user_high:g} is outside the FMU range [{v.min:g}, {v.max:g}] of {name}"
                )
            low, high = max(user_low, v.min), min(user_high, v.max)
        if not low <= high:
            raise FitError(f"{name}: no value in [{low:g}, {high:g}]")
        lower.append(low), upper.append(high)
    return np.array(lower), np.array(upper)


class _Coordinates:
    """The fit's coordinates: log for positive ranges over decades, mu_s as mu_c + excess (>= 0)."""

    def __init__(self, free: tuple, lower: np.ndarray, upper: np.ndarray):
        self.free = free
        self.log = np.array([lo > 0.0 and hi / lo >= 1e3 for lo, hi in zip(lower, upper)])
        self.excess = "mu_s" in free and "mu_c" in free
        if self.excess:  # the excess mu_s - mu_c starts at 0: linear
            self.log[free.index("mu_s")] = False
        self.lower, self.upper = lower, upper

    def box(self) -> tuple:
        low, high = self.lower.copy(), self.upper.copy()
        if self.excess:
            i, c = self.free.index("mu_s"), self.free.index("mu_c")
            low[i], high[i] = 0.0, max(self.upper[i] - self.lower[c], 0.0)
        low[self.log], high[self.log] = np.log(low[self.log]), np.log(high[self.log])
        return low, high

    def physical(self, x: np.ndarray) -> np.ndarray:
        p = np.array(x, float)
        p[self.log] = np.exp(p[self.log])
        if self.excess:
            p[self.free.index("mu_s")] += p[self.free.index("mu_c")]
        return np.clip(p, self.lower, self.upper)


def _held_parameters(model: FMUModel, data: Data, fixed: dict) -> dict:
    """The model's defaults with the held values (each checked against its range) and r of the data."""
    variables = {v.name: v for v in model.parameters}
    fixed = model.own_parameters(fixed)
    for name, value in fixed.items():
        problem = variables[name].bound_violation(value)
        if problem:
            raise FitError(f"{model.name}: held {problem}")
    return dict(model.default_parameters(), **dict(fixed, r=data.r))  # r maps the slips of the data


def _stribeck_speed_in_data(data: Data, i: int, lower: np.ndarray, upper: np.ndarray) -> None:
    """v_s >= the data's smallest nonzero |vr|: far below every relative speed of the data the
    Stribeck term exp(-(|vr|/v_s)^alpha) is negligible at every point, so mu_s would be left to
    chance (a fit to the ice preset's flat curve found mu_s = 0.31 at v_s = 0.007 m/s, a grip no
    data showed)."""
    speeds = np.abs(data.r * data.omega - data.v)
    speeds = speeds[speeds > 0.0]
    if speeds.size:
        lower[i] = min(max(lower[i], float(speeds.min())), upper[i])


def _coupled_bounds(free: tuple, base: dict, lower: np.ndarray, upper: np.ndarray) -> None:
    """mu_s >= mu_c: when only one of them is free the held one bounds the other; when both are
    held they must meet it (refused before any fitting)."""
    if "mu_s" in base and "mu_c" in base and not {"mu_s", "mu_c"} & set(free) and base["mu_s"] < base["mu_c"]:
        raise FitError(f"held mu_s = {base['mu_s']!r} must be >= mu_c = {base['mu_c']!r}")
    if "mu_s" in free and "mu_c" not in free and "mu_c" in base:
        i = free.index("mu_s")
        lower[i] = max(lower[i], base["mu_c"])
    if "mu_c" in free and "mu_s" not in free and "mu_s" in base:
        i = free.index("mu_c")
        upper[i] = min(upper[i], base["mu_s"])
    if np.any(lower > upper):
        name = free[int(np.argmax(lower > upper))]
        raise FitError(
            f"{name}: no value in [{lower[free.index(name)]:g}, {upper[free.index(name)]:g}] with mu_s >= mu_c"
        )


def _starts(coordinates: "_Coordinates", base: dict, count: int, seed: int) -> list:
    """The fit's starts in its coordinates: the defaults (clipped into the box), then a Latin hypercube."""
    free, (box_low, box_high) = coordinates.free, coordinates.box()
    start = np.clip([base[n] for n in free], coordinates.lower, coordinates.upper)
    if coordinates.excess:
        start[free.index("mu_s")] = max(start[free.index("mu_s")], start[free.index("mu_c")])
    first = start.copy()
    first[coordinates.log] = np.log(start[coordinates.log])
    if coordinates.excess:
        first[free.index("mu_s")] = start[free.index("mu_s")] - start[free.index("mu_c")]
    starts = [np.clip(first, box_low, box_high)]
    if count > 1:
        for row in qmc.LatinHypercube(d=len(free), seed=seed).random(count - 1):
            starts.append(box_low + row * (box_high - box_low))
    return starts


def fit(
    model_name: str,
    data: Data,
    free: tuple | None = None,
    fixed: dict | None = None,
    bounds: dict | None = None,
    starts: int = 8,
    seed: int = 0,
    defaults: dict | None = None,
    progress: bool = False,
) -> FitResult:
    """Least-squares fit of the steady F/Fn of a friction model to data, from the default
    parameters (the model's, updated by defaults) and `starts` Latin-hypercube starts (a progress
    bar over them on stderr if progress); the parameters that are not free are held at those
    defaults or at fixed; standard errors from the Jacobian."""
    if model_name not in FRICTION_MODELS:
        raise FitError(f"unknown model {model_name!r} (models: {', '.join(FRICTION_MODELS)})")
    model = FRICTION_MODELS[model_name]
    names = {v.name for v in model.parameters}
    free, fixed, bounds = tuple(free or FREE[model_name]), dict(fixed or {}), dict(bounds or {})
    for name in (*free, *fixed, *bounds):
        if name not in names:
            raise FitError(f"{name} is not a parameter of {model_name} ({', '.join(sorted(names))})")
    if starts < 1:
        raise FitError(f"starts = {starts}: at least one start")
    both = sorted(set(fixed) & set(bounds))
    if both:
        raise FitError(f"{both[0]} is both held (fixed) and bounded: give one of them")
    free = tuple(n for n in free if n not in fixed)
    unused = sorted(set(bounds) - set(free))
    if unused:
        raise FitError(f"a bound for {unused[0]}, which is not fitted (free: {', '.join(free) or 'none'})")
    base = _held_parameters(model, data, dict(defaults or {}, **fixed))
    if model_name == "MagicFormula":  # the held slip range holds the data's slips (the FMU clamps beyond it)
        with np.errstate(divide="ignore", invalid="ignore"):  # v = 0: kappa = +-inf, or nan at rest
            kappa = (data.r * data.omega - data.v) / np.abs(data.v)
        kappa = kappa[~np.isnan(kappa)]
        given = set(defaults or {}) | set(fixed)
        for name, extreme in (("KPUMIN", np.min(kappa, initial=0.0)), ("KPUMAX", np.max(kappa, initial=0.0))):
            if name not in given and abs(extreme) > abs(base[name]):
                base[name] = float(np.clip(extreme, -PURE_SLIP_RANGE, PURE_SLIP_RANGE))
    lower, upper = parameter_bounds(model, free, bounds)
    if "v_s" in free and "v_s" not in bounds:
        _stribeck_speed_in_data(data, free.index("v_s"), lower, upper)
    _coupled_bounds(free, base, lower, upper)
    pinned = lower == upper  # a range of one value: held there
    base.update({name: float(lo) for name, lo, one in zip(free, lower, pinned) if one})
    free, lower, upper = tuple(n for n, one in zip(free, pinned) if not one), lower[~pinned], upper[~pinned]
    penalty = 10.0 * max(float(np.max(np.abs(data.mu))), 1.0)

    def parameters_at(p):
        return dict(base, **dict(zip(free, map(float, p))))

    def valid(p) -> bool:
        return bool(np.all(p >= lower) and np.all(p <= upper)) and not model.parameter_problems(parameters_at(p))

    points = list(zip(data.v.tolist(), data.omega.tolist()))  # floats: numpy scalars slow the scalar models
    load = float(data.Fn)

    def residuals_at(p):
        if not valid(p):  # outside the constraints between parameters (Magic Formula: mux > 0)
            return np.full(data.mu.size, penalty)
        q = parameters_at(p)
        return np.array(model.steady_curve(points, load, q)) - data.mu

    p = np.array([], float)
    if free:
        coordinates = _Coordinates(free, lower, upper)
        box = coordinates.box()
        best = None
        for x0 in tqdm(
            _starts(coordinates, base, starts, seed), disable=not progress, unit="start", desc=f"fit {model_name}"
        ):
            solution = least_squares(
                lambda x: residuals_at(coordinates.physical(x)),
                x0,
                bounds=box,
                method="trf",
                x_scale="jac",
                xtol=1e-15,
                ftol=1e-15,
                gtol=1e-15,
                max_nfev=2000,
            )
            if np.all(np.isfinite(solution.fun)) and (best is None or solution.cost < best.cost):
                best = solution
        if best is None:
            raise FitError(f"{model_name}: no start gave a finite steady state")
        p = coordinates.physical(best.x)
    fitted = parameters_at(p)
    problems = model.parameter_problems(fitted)
    if problems:
        raise FitError(f"{model_name}: the fitted and held parameters do not meet {'; '.join(problems)}")
    r = residuals_at(p)
    return FitResult(
        model_name,
        fitted,
        free,
        _standard_errors(residuals_at, valid, p, r, free),
        float(np.sqrt(np.mean(r * r))),
        float(np.max(np.abs(r))),
        r,
        data,
        {k: v for k, v in fitted.items() if k not in free},
        {name: (float(lo), float(hi)) for name, lo, hi in zip(free, lower, upper)},
    )


def _standard_errors(residuals_at, valid, p: np.ndarray, r: np.ndarray, free: tuple) -> dict:
    """sqrt(diag(s^2*(J^T J)^-1)), s^2 = RSS/(points - parameters), J by differences in the physical
    parameters (central inside, one-sided toward the interior at a bound or constraint), the SVD of J
    with its columns scaled by the parameters' magnitudes; infinite for a parameter with a part in
    a direction the data do not determine (singular value below 1e-10 of the largest)."""
    if not free:
        return {}
    scale = np.maximum(np.abs(p), 1e-6)
    columns = []
    for i in range(p.size):
        step = 1e-6 * scale[i]
        up, down = p.copy(), p.copy()
        up[i] += step
        down[i] -= step
        ends = [(point, sign) for point, sign in ((up, 1.0), (down, -1.0)) if valid(point)]
        if len(ends) == 2:
            columns.append((residuals_at(up) - residuals_at(down)) / (2.0 * step))
        elif ends:
            columns.append(ends[0][1] * (residuals_at(ends[0][0]) - r) / step)
        else:
            columns.append(np.zeros_like(r))
    J = np.array(columns).T * scale
    s2 = float(r @ r) / max(r.size - p.size, 1)
    _, singular, vt = np.linalg.svd(J, full_matrices=False)
    kept = singular > 1e-10 * singular[0] if singular[0] > 0.0 else np.zeros(singular.size, bool)
    variance = (vt[kept] ** 2).T @ (s2 / singular[kept] ** 2)
    undetermined = np.sum(vt[~kept] ** 2, axis=0) > 1e-6
    return {
        name: (math.inf if bad else float(scale[i] * np.sqrt(variance[i])))
        for i, (name, bad) in enumerate(zip(free, undetermined))
    }


def write_fit_ssv(result: FitResult, path) -> Path:
    """The fitted parameter set as an SSP 1.0 .ssv file: every parameter of the model but r, the
    wheel's radius, which belongs to the system the set is used in (the steady state depends on the
    slip and the speed, not on r)."""
    from ..cosim.ssv import write_ssv

    model = FRICTION_MODELS[result.model]
    values = {k: v for k, v in model.own_parameters(result.parameters).items() if k != "r"}
    return write_ssv(
        path,
        f"{result.model} fitted to {result.data.label}",
        values,
        {v.name: v for v in model.parameters},
        description=f"tirefriction fit: RMS {result.rms:.3g}, max {result.max_error:.3g} of mu",
    )


def speed_groups(speeds: np.ndarray, most: int = 4) -> list:
    """[(reference speed, mask of the points near it)]: the distinct speeds (to 1e-6 relative), or,
    for data with more of them (measured speeds that vary row by row), `most` bands of equal count."""
    distinct = np.unique(np.round(speeds, 6))
    if distinct.size <= most:
        return [(float(s), np.isclose(speeds, s, rtol=1e-6, atol=0.0)) for s in distinct]
    edges = np.quantile(speeds, np.linspace(0.0, 1.0, most + 1))
    groups = []
    for k, (low, high) in enumerate(itertools.pairwise(edges)):
        mask = (speeds >= low) & ((speeds < high) if k < most - 1 else (speeds <= high))
        if np.any(mask):
            groups.append((float(np.median(speeds[mask])), mask))
    return groups


def plot_fits(results: list, path) -> Path:
    """PNG: the data and each fitted steady-state curve against the slip (one colour per model, one
    line style and marker per speed, the RMS of each at that speed), and the residuals."""
    try:
        import matplotlib
    except ImportError:
        raise FitError("a PNG needs matplotlib: pip install tirefriction[examples]") from None
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    data = results[0].data
    figure, (top, bottom) = plt.subplots(2, 1, figsize=(8, 7), sharex=True, gridspec_kw={"height_ratios": [3, 1]})
    groups, styles, markers = speed_groups(data.speeds), ("-", "--", ":", "-."), ("o", "s", "^", "v")
    for k, (speed, at) in enumerate(groups):
        style, marker, at_speed = styles[k % len(styles)], markers[k % len(markers)], f" at {speed:.3g} m/s"
        top.plot(
            data.slip[at],
            data.mu[at],
            marker,
            color="0.2",
            markersize=3,
            alpha=0.7,
            linestyle="none",
            zorder=3,
            label=f"data{at_speed}",
        )
        fine = np.linspace(data.slip[at].min(), data.slip[at].max(), 201)
        v, omega = slip_speeds(fine, speed, data.r)
        for j, result in enumerate(results):
            # each model drawn narrower than the one before, so that curves that agree stay visible
            color, wider = f"C{j}", len(results) - 1 - j
            rms = float(np.sqrt(np.mean(result.residuals[at] ** 2)))
            top.plot(
                fine,
                result.curve(v, omega),
                style,
                color=color,
                linewidth=1.2 + wider,
                label=f"{result.model}{at_speed} (RMS {rms:.3f})",
            )
            bottom.plot(
                data.slip[at], result.residuals[at], marker, color=color, markersize=3 + 1.5 * wider, linestyle="none"
            )
    top.set_ylabel("F / Fn")
    top.set_title(f"Steady state fitted to {data.label}")
    top.grid(True)
    top.legend(fontsize=7)
    bottom.set_xlabel("slip s (< 0 braking)")
    bottom.set_ylabel("residual")
    bottom.grid(True)
    figure.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(path, dpi=110)
    plt.close(figure)
    return path
