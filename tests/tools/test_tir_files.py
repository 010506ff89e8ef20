"""The public .tir files of MFeval, the teasit MF 6.1 library and Project Chrono (tests/data/tir,
sources and licences in its README): each read, and the MagicFormula FMU's pure-slip Fx on it
compared with two separate transcriptions of the MF 6.1 equations (Pacejka 2012, 4.E9-4.E18):
MFeval's (its Julia port's read_tir, parse_inputs, calc_basic_vars and calc_Fx0, with its range
clamps) and teasit's (+magicformula/+v61/Fx0.m)."""

import math
from pathlib import Path

import numpy as np
import pytest

from tirefriction.fmi.interface import MAGIC_FORMULA
from tirefriction.tools.tir import read_tir

DATA = Path(__file__).resolve().parents[1] / "data" / "tir"
FILES = sorted(path.name for path in DATA.glob("*.tir"))

# MFeval's defaults (TireParams via _build_tireparams) of the keys its Fx0 uses
MFEVAL_DEFAULTS = {
    "FITTYP": None,
    "LONGVL": 16.7,
    "UNLOADED_RADIUS": 0.3135,
    "INFLPRES": 220000.0,
    "NOMPRES": 220000.0,
    "FNOMIN": 4000.0,
    "PRESMIN": 10000.0,
    "PRESMAX": 1000000.0,
    "FZMIN": 100.0,
    "FZMAX": 10000.0,
    "KPUMIN": -1.5,
    "KPUMAX": 1.5,
    "LFZO": 1.0,
    "LCX": 1.0,
    "LMUX": 1.0,
    "LEX": 1.0,
    "LKX": 1.0,
    "LHX": 1.0,
    "LVX": 1.0,
    "PCX1": 1.65,
    "PDX1": 1.3,
    "PDX2": -0.15,
    "PDX3": 0.0,
    "PEX1": 0.0,
    "PEX2": 0.0,
    "PEX3": 0.0,
    "PEX4": 0.0,
    "PKX1": 20.0,
    "PKX2": 0.0,
    "PKX3": 0.0,
    "PHX1": 0.0,
    "PHX2": 0.0,
    "PVX1": 0.0,
    "PVX2": 0.0,
    "PPX1": 0.0,
    "PPX2": 0.0,
    "PPX3": 0.0,
    "PPX4": 0.0,
    "VXLOW": 1.0,
}


def mfeval_read(path: Path) -> dict:
    """MFeval's _parse_tir_file: key = value lines, [SHAPE] skipped, '$' comments, empty values
    skipped, the first MASS the unit; then the defaults of the keys not given."""
    d, skip = {}, False
    for line in path.read_text(encoding="latin-1").splitlines():
        line = line.strip()
        if not line:
            continue
        if line.startswith("["):
            skip = line == "[SHAPE]"
            continue
        if line.startswith(("$", "!")) or skip or "=" not in line:
            continue
        key, value = line.split("=", 1)
        key, value = key.strip(), value.split("$", 1)[0].strip()
        if not key or not value or key == "MASS":
            continue
        try:
            d[key] = float(value)
        except ValueError:
            d[key] = value.strip("'\" ")
    return {key: d.get(key, default) for key, default in MFEVAL_DEFAULTS.items()}


def mfeval_fx0(p: dict, kappa: float, Fz: float, pressure: float, epsilonx: float = 1e-6) -> float:
    """MFeval's Fx0 at Vx > VXLOW (no low-speed reduction), camber 0, no turn slip."""
    uFz = max(Fz, 0.0)
    press = pressure if pressure != 0.0 else p["INFLPRES"]
    Fz = min(max(uFz, 0.0), p["FZMAX"])  # clamp(uFz, 0, FZMAX)
    press = min(max(press, p["PRESMIN"]), p["PRESMAX"])
    kappa = min(max(kappa, p["KPUMIN"]), p["KPUMAX"])
    Fz0_prime = p["LFZO"] * p["FNOMIN"]
    dfz = (Fz - Fz0_prime) / Fz0_prime
    dpi = (press - p["NOMPRES"]) / p["NOMPRES"]
    LMUX_star = p["LMUX"] / (1.0 + 0.0)  # LMUV = 0
    Amu = 1.0
    LMUX_prime = Amu * LMUX_star / (1.0 + (Amu - 1.0) * LMUX_star)
    Cx = p["PCX1"] * p["LCX"]
    mux = (p["PDX1"] + p["PDX2"] * dfz) * (1.0 + p["PPX3"] * dpi + p["PPX4"] * dpi**2) * (1.0 - 0.0) * LMUX_star
    mux = 0.0 if Fz == 0.0 else mux
    Dx = mux * Fz
    Kxk = (
        Fz
        * (p["PKX1"] + p["PKX2"] * dfz)
        * math.exp(p["PKX3"] * dfz)
        * (1.0 + p["PPX1"] * dpi + p["PPX2"] * dpi**2)
        * p["LKX"]
    )
    signDx = 1.0 if Dx >= 0.0 else -1.0
    Bx = Kxk / (Cx * Dx + epsilonx * signDx)
    SHx = (p["PHX1"] + p["PHX2"] * dfz) * p["LHX"]
    SVx = Fz * (p["PVX1"] + p["PVX2"] * dfz) * p["LVX"] * LMUX_prime
    kappax = kappa + SHx
    Ex = (
        (p["PEX1"] + p["PEX2"] * dfz + p["PEX3"] * dfz**2)
        * (1.0 - p["PEX4"] * (1.0 if kappax >= 0.0 else -1.0))
        * p["LEX"]
    )
    Ex = min(Ex, 1.0)
    return Dx * math.sin(Cx * math.atan(Bx * kappax - Ex * (Bx * kappax - math.atan(Bx * kappax)))) + SVx


def teasit_fx0(p: dict, longslip: float, Fz: float, pressure: float) -> tuple[float, float]:
    """(Fx0, Ex) of teasit's +magicformula/+v61/Fx0.m, camber 0, ZETA1 = 1 (no clamps, and no Ex <= 1)."""
    Fz0_ = p["FNOMIN"] * p["LFZO"]
    dfz = (Fz - Fz0_) / Fz0_
    dpi = (pressure - p["NOMPRES"]) / p["NOMPRES"]
    Cx = p["PCX1"] * p["LCX"]
    mux = p["LMUX"] * (p["PDX1"] + p["PDX2"] * dfz) * (1 + p["PPX3"] * dpi + p["PPX4"] * dpi**2)
    Dx = mux * Fz
    SHx = p["LHX"] * (p["PHX1"] + p["PHX2"] * dfz)
    AMU = 10
    LMUX_ = AMU * p["LMUX"] / (1 + (AMU - 1) * p["LMUX"])
    SVx = LMUX_ * p["LVX"] * Fz * (p["PVX1"] + p["PVX2"] * dfz)
    kappax = longslip + SHx
    Ex = p["LEX"] * (p["PEX1"] + p["PEX2"] * dfz + p["PEX3"] * dfz**2) * (1 - p["PEX4"] * np.sign(kappax))
    Kxk = (
        p["LKX"]
        * Fz
        * (p["PKX1"] + p["PKX2"] * dfz)
        * math.exp(p["PKX3"] * dfz)
        * (1 + p["PPX1"] * dpi + p["PPX2"] * dpi**2)
    )
    Bx = Kxk / (Cx * Dx + np.spacing(Kxk))
    return Dx * math.sin(Cx * math.atan(Bx * kappax - Ex * (Bx * kappax - math.atan(Bx * kappax)))) + SVx, Ex


def project_fx(parameters: dict, kappa: float, Fz: float, speed: float) -> float:
    """The MagicFormula FMU's steady force [N] at the slip kappa = vr/v, v = speed > 0."""
    omega = speed * (1.0 + kappa) / parameters["r"]
    return Fz * MAGIC_FORMULA.steady_state(speed, omega, Fz, parameters)


def fmu_parameters(name: str) -> dict:
    return dict(MAGIC_FORMULA.default_parameters(), **read_tir(DATA / name).fmu_parameters())


def reference_pressure(name: str) -> float:
    """The pressure both sides evaluate at: the file's INFLPRES, NOMPRES where it has none (MFeval
    takes its default 220000 Pa there, a user would pass the pressure)."""
    p = mfeval_read(DATA / name)
    text = (DATA / name).read_text(encoding="latin-1")
    given = any(
        line.split("=")[0].strip() == "INFLPRES" and line.split("=", 1)[1].split("$")[0].strip()
        for line in text.splitlines()
        if "=" in line
    )
    return p["INFLPRES"] if given else p["NOMPRES"]


def test_the_eight_files_are_there_with_their_readme():
    assert len(FILES) == 8
    readme = (DATA / "README.md").read_text()
    assert all(name in readme for name in FILES)


@pytest.mark.parametrize("name", FILES)
def test_every_file_is_read_and_its_ranges_are_fmu_parameters(name):
    tire, reference = read_tir(DATA / name), mfeval_read(DATA / name)
    p = tire.fmu_parameters()
    given = {k: reference[k] for k in ("KPUMIN", "KPUMAX", "FZMIN", "FZMAX") if f"{k} " in _given_keys(name)}
    assert all(p[k] == value for k, value in given.items())
    assert p["KPUMIN"] < p["KPUMAX"] and p["FZMIN"] < p["FZMAX"]
    assert all("\n" not in w and w.startswith(str(DATA / name)) for w in tire.warnings)


def _given_keys(name: str) -> str:
    """The keys the file gives a value, each followed by a space."""
    keys = []
    for line in (DATA / name).read_text(encoding="latin-1").splitlines():
        if "=" in line and not line.lstrip().startswith(("$", "!")):
            key, value = line.split("=", 1)
            if value.split("$")[0].strip().strip("'"):
                keys.append(key.strip() + " ")
    return "".join(keys)


def _slips(p: dict) -> np.ndarray:
    """Slips across the file's range and 0.3 beyond each end (the clamp), and the shifted zero."""
    return np.concatenate([np.linspace(p["KPUMIN"] - 0.3, p["KPUMAX"] + 0.3, 121), [0.0, -p["PHX1"]]])


def _loads(p: dict, reference: dict) -> list:
    """Loads across the range both give (MFeval's FZMAX default is 10 kN, the reader's 4*FNOMIN)."""
    top = min(p["FZMAX"], reference["FZMAX"])
    return list(np.linspace(max(p["FZMIN"], 0.05 * top), top, 5))


@pytest.mark.parametrize("name", FILES)
def test_fx_is_mfevals_on_every_file(name):
    """Within the load range, the slips across the slip range and beyond it (clamped): to 1e-10 of
    the peak plus MFeval's regularization epsilonx = 1e-6 in Bx = Kx/(Cx*Dx + epsilonx), which moves
    Fx by at most Cx*max|d sin(Cx*atan(.))/d ln Bx|*epsilonx < 2*epsilonx N (against the same
    transcription at epsilonx = 0: 1e-10 of the peak)."""
    parameters, reference = fmu_parameters(name), mfeval_read(DATA / name)
    pressure = reference_pressure(name)
    if not read_tir(DATA / name).pressure:
        pressure = reference["NOMPRES"]  # MF 5.x: no pressure terms (dpi = 0 on both sides)
    for Fz in _loads(parameters, reference):
        ours = np.array([project_fx(parameters, k, Fz, reference["LONGVL"]) for k in _slips(parameters)])
        exact = np.array([mfeval_fx0(reference, k, Fz, pressure, epsilonx=0.0) for k in _slips(parameters)])
        regularized = np.array([mfeval_fx0(reference, k, Fz, pressure) for k in _slips(parameters)])
        peak = np.max(np.abs(exact))
        assert np.max(np.abs(ours - exact)) <= 1e-10 * peak, (name, Fz)
        assert np.max(np.abs(ours - regularized)) <= 1e-10 * peak + 2e-6, (name, Fz)


@pytest.mark.parametrize("name", FILES)
def test_above_fzmax_the_force_is_mfevals_at_fzmax(name):
    """MFeval clamps the load to [0, FZMAX]: the force stays at its FZMAX value, with a warning."""
    parameters, reference = fmu_parameters(name), mfeval_read(DATA / name)
    # a file without FZMAX: MFeval's default (10 kN) is not the reader's (4*FNOMIN); MFeval's clamp
    # compared at the reader's
    reference = dict(reference, FZMAX=parameters["FZMAX"])
    pressure = reference_pressure(name) if read_tir(DATA / name).pressure else reference["NOMPRES"]
    Fz = 1.5 * parameters["FZMAX"]
    ours = np.array([project_fx(parameters, k, Fz, reference["LONGVL"]) for k in _slips(parameters)])
    exact = np.array([mfeval_fx0(reference, k, Fz, pressure, epsilonx=0.0) for k in _slips(parameters)])
    assert np.max(np.abs(ours - exact)) <= 1e-10 * np.max(np.abs(exact))
    inputs = {"v": 20.0, "omega": 20.0 / parameters["r"], "Fn": Fz}
    assert "the force is that at FZMAX" in MAGIC_FORMULA.input_warning(inputs, parameters)


@pytest.mark.parametrize("name", FILES)
def test_fx_is_teasits_inside_the_ranges_where_ex_is_at_most_1(name):
    """teasit's Fx0 does not limit Ex to 1 (4.E14's condition, which MFeval applies): compared
    where its Ex <= 1 (MF52_Parameters near FZMAX has Ex > 1 at braking slips)."""
    parameters, reference = fmu_parameters(name), mfeval_read(DATA / name)
    pressure = reference_pressure(name) if read_tir(DATA / name).pressure else reference["NOMPRES"]
    slips = np.linspace(parameters["KPUMIN"], parameters["KPUMAX"], 81)
    compared = 0
    for Fz in _loads(parameters, reference):
        theirs = [teasit_fx0(reference, k, Fz, pressure) for k in slips]
        kept = [(k, fx) for k, (fx, Ex) in zip(slips, theirs) if Ex <= 1.0]
        ours = np.array([project_fx(parameters, k, Fz, reference["LONGVL"]) for k, _ in kept])
        expected = np.array([fx for _, fx in kept])
        peak = np.max(np.abs([fx for fx, _ in theirs]))
        assert np.max(np.abs(ours - expected), initial=0.0) <= 1e-10 * peak, (name, Fz)
        compared += len(kept)
    assert compared >= 0.5 * 5 * len(slips)


@pytest.mark.parametrize("name", [n for n in FILES if "MagicFormula6" in n])
def test_the_inflation_pressure_as_a_parameter_is_mfevals_with_its_clamp(name):
    """MF 6.1/6.2: across and beyond [PRESMIN, PRESMAX] (clamped), the load FNOMIN."""
    base, reference = fmu_parameters(name), mfeval_read(DATA / name)
    Fz = reference["FNOMIN"]
    for pressure in np.linspace(reference["PRESMIN"] - 5e4, reference["PRESMAX"] + 5e4, 7):
        parameters = dict(base, INFLPRES=float(pressure))
        ours = np.array([project_fx(parameters, k, Fz, reference["LONGVL"]) for k in _slips(base)])
        exact = np.array([mfeval_fx0(reference, k, Fz, pressure, epsilonx=0.0) for k in _slips(base)])
        assert np.max(np.abs(ours - exact)) <= 1e-10 * np.max(np.abs(exact)), pressure
    outside = dict(base, INFLPRES=reference["PRESMAX"] + 1.0)
    inputs = {"v": 20.0, "omega": 20.0 / base["r"], "Fn": Fz}
    assert "outside [PRESMIN, PRESMAX]" in MAGIC_FORMULA.input_warning(inputs, outside)
    assert MAGIC_FORMULA.input_warning(inputs, base) is None


def test_fedas_kpumax_0_gives_no_driving_force_beyond_the_free_rolling_one():
    """FEDA's [LONG_SLIP_RANGE] KPUMAX = 0: MFeval returns Fx(0) at any driving slip (without the
    clamp the formula gives up to 20.2 kN at FNOMIN for kappa <= 1.5), with a warning."""
    name = "335_65R22_5_G275MSA_60psi.tir"
    parameters, reference = fmu_parameters(name), mfeval_read(DATA / name)
    assert parameters["KPUMAX"] == 0.0
    Fz = reference["FNOMIN"]
    free_rolling = mfeval_fx0(reference, 0.0, Fz, reference["NOMPRES"])
    for kappa in (0.05, 0.3, 2.0):
        assert project_fx(parameters, kappa, Fz, 20.0) == pytest.approx(free_rolling, rel=1e-12, abs=1e-9)
    assert project_fx(dict(parameters, KPUMAX=1.5), 0.3, Fz, 20.0) > 1.5e4  # what the clamp takes away
    inputs = {"v": 20.0, "omega": 20.0 * 1.1 / parameters["r"], "Fn": Fz}
    assert "the force is that at KPUMAX = 0.0" in MAGIC_FORMULA.input_warning(inputs, parameters)
