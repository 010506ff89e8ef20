"""Build the project's FMUs and systems into a folder (`tirefriction build`, `python build_fmu.py`).

OUT/python/<Name>.fmu (pythonfmu), OUT/native/<Name>.fmu (C: binaries for linux64 and, with
mingw-w64 installed, win64), OUT/ssp/OneWheelBraking-<Friction>[-native].ssp,
OUT/ssp/VehicleBraking-<Friction>[Corner][-ABS][-native].ssp, the road presets
fitted to the Burckhardt curves OUT/roads/<road>-<Model>.ssv, the named sets
OUT/sets/<name>-<Model>.ssv (the sigma0 = 181.54 set: stiff-LuGreLumped.ssv,
stiff-LuGreDistributed.ssv) and the systems with a preset bound,
OUT/ssp/roads/OneWheelBraking-LuGreDistributed-<road>[-native].ssp (wet-asphalt unless
`--bind ROAD` is given).  The FMU sources
(fmu_src/ of the repository) are installed with the package as tirefriction.fmu_src, so an
installed package builds the same FMUs as a checkout.
"""
import importlib.util
import logging
import shutil
import sys
import tempfile
from pathlib import Path

from .fmi.interface import FRICTION_MODELS, MODELS, STIFF_TIRE
from .fmi.native import HOST_PLATFORM, PLATFORMS, BuildError, available_platforms, build_native_fmu
from .cosim.ssp import write_one_wheel_braking, write_vehicle_braking
from .cosim.ssv import write_ssv
from .tools.fit import fit, road_data, write_fit_ssv
from .tools.roads import ROADS

PACKAGE = Path(__file__).resolve().parent
# Inside the FMUs the package has its own name, so that it never shadows (or is shadowed by) an
# installed tirefriction of another version in the host process.
FMU_PACKAGE = "tirefriction_fmu"
# the pythonfmu script of each model (it only names the model)
PYTHON_FMU_SCRIPTS = {
    "Dahl": "tirefriction_dahl_fmu.py",
    "LuGreLumped": "tirefriction_lugre_lumped_fmu.py",
    "LuGreDistributed": "tirefriction_lugre_distributed_fmu.py",
    "MagicFormula": "tirefriction_magic_formula_fmu.py",
    "OneWheel": "tirefriction_one_wheel_fmu.py",
    "BrakeTorque": "tirefriction_brake_torque_fmu.py",
    "Vehicle": "tirefriction_vehicle_fmu.py",
    "Wheel": "tirefriction_wheel_fmu.py",
    "ABS": "tirefriction_abs_fmu.py",
    "DahlCorner": "tirefriction_dahl_corner_fmu.py",
    "LuGreLumpedCorner": "tirefriction_lugre_lumped_corner_fmu.py",
    "LuGreDistributedCorner": "tirefriction_lugre_distributed_corner_fmu.py",
    "MagicFormulaCorner": "tirefriction_magic_formula_corner_fmu.py",
}


def fmu_sources() -> Path:
    """The folder of the FMU sources: fmu_src/ of the checkout (editable install) or of the
    installed package."""
    spec = importlib.util.find_spec("tirefriction.fmu_src")
    return Path(next(iter(spec.submodule_search_locations)))


def _counted(items, bar, label=str):
    """The items, each shown (label(item)) while it is made and counted once it is done on the progress
    bar (a tqdm, or None)."""
    for item in items:
        if bar is not None:
            bar.set_postfix_str(label(item))
        yield item
        if bar is not None:
            bar.update()


def build_python_fmus(out: Path, bar=None) -> list[Path]:
    """Build every pythonfmu FMU into out/python/ and return their paths (each counted on bar)."""
    from pythonfmu.builder import FmuBuilder
    destination = out / "python"
    destination.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as staging:
        package = Path(staging) / FMU_PACKAGE
        shutil.copytree(PACKAGE, package, ignore=shutil.ignore_patterns("__pycache__", "fmu_src"))
        sys.path.insert(0, staging)  # the scripts import the package at build time
        try:
            return [FmuBuilder.build_FMU(fmu_sources() / PYTHON_FMU_SCRIPTS[name], dest=destination / f"{name}.fmu",
                                         project_files=[package])
                    for name in _counted(PYTHON_FMU_SCRIPTS, bar, lambda name: f"python/{name}.fmu")]
        finally:
            sys.path.remove(staging)


def build_native_fmus(out: Path, bar=None) -> list[Path]:
    """Build every native FMU into out/native/ for every platform with a compiler (each counted on
    bar); none, with a warning, when there is no compiler for this machine's platform, and a
    warning for each other platform without one."""
    platforms = available_platforms()
    if HOST_PLATFORM not in platforms:
        logging.warning("native FMUs not built: no %s compiler (%s) on this machine", HOST_PLATFORM,
                        PLATFORMS[HOST_PLATFORM][0])
        return []
    for missing in (name for name in PLATFORMS if name not in platforms):
        logging.warning("native FMUs without %s binaries: no %s on this machine", missing,
                        PLATFORMS[missing][0])
    return [build_native_fmu(MODELS[name], fmu_sources() / "native", out / "native", platforms)
            for name in _counted(MODELS, bar, lambda name: f"native/{name}.fmu")]


def build_systems(out: Path, fmus: list[Path], variant: str = "") -> list[Path]:
    """The one-wheel braking system with each friction model and the vehicle braking systems on each
    tire and each corner module, with and without ABS, as SSP files in out/ssp/ (none without FMUs)."""
    if not fmus:
        return []
    by_name = {path.stem: path for path in fmus}
    return ([write_one_wheel_braking(out / "ssp", by_name, friction, variant) for friction in FRICTION_MODELS]
            + [write_vehicle_braking(out / "ssp", by_name, tire, abs_control, variant)
               for friction in FRICTION_MODELS for tire in (friction, f"{friction}Corner")
               for abs_control in (False, True)])


PRESET_MODELS = ("Dahl", "LuGreLumped", "LuGreDistributed")
PRESET_SPEED = 20.0  # [m/s] the speed the road presets are fitted at
BOUND_ROAD = ("LuGreDistributed", "wet-asphalt")  # the tire and road of the system built with a preset bound


def fit_road_presets(roads=tuple(ROADS), models=PRESET_MODELS, bar=None) -> dict:
    """{(road, model): FitResult} of the Burckhardt roads at PRESET_SPEED (each counted on bar)."""
    return {(road, model): fit(model, road_data(road, speeds=(PRESET_SPEED,)))
            for road, model in _counted([(r, m) for r in roads for m in models], bar, lambda item: "-".join(item))}


def build_road_presets(out: Path, fits: dict) -> list[Path]:
    """out/roads/<road>-<Model>.ssv: the fitted parameter sets."""
    return [write_fit_ssv(result, out / "roads" / f"{road}-{model}.ssv") for (road, model), result in fits.items()]


NAMED_SETS = {"stiff": ("sigma0 = 181.54 set", STIFF_TIRE)}  # name: (description, values)
NAMED_SET_MODELS = ("LuGreLumped", "LuGreDistributed")


def build_named_sets(out: Path) -> list[Path]:
    """out/sets/<name>-<Model>.ssv: the named parameter sets, every model's other parameters at their
    defaults (r excluded: it belongs to the system)."""
    paths = []
    for name, (description, values) in NAMED_SETS.items():
        for model in map(FRICTION_MODELS.get, NAMED_SET_MODELS):
            own = {k: v for k, v in dict(model.default_parameters(), **model.own_parameters(values)).items() if k != "r"}
            paths.append(write_ssv(out / "sets" / f"{name}-{model.name}.ssv", f"{name}-{model.name}", own,
                                   {v.name: v for v in model.parameters}, description=description))
    return paths


def build_bound_systems(out: Path, fmus: list[Path], fits: dict, variant: str = "",
                        roads=(BOUND_ROAD[1],)) -> list[Path]:
    """out/ssp/roads/OneWheelBraking-<Friction>-<road>[-<variant>].ssp for each road: the one-wheel
    system with the road's preset bound to the tire (an .ssv inside the SSP, applied by
    ParameterBindings)."""
    if not fmus:
        return []
    friction, by_name = BOUND_ROAD[0], {p.stem: p for p in fmus}
    sets = {road: FRICTION_MODELS[friction].own_parameters(fits[road, friction].parameters) for road in roads}
    return [write_one_wheel_braking(out / "ssp" / "roads", by_name, friction, variant, road=(road, values))
            for road, values in sets.items()]


def build_all(out: Path, bound_roads=(BOUND_ROAD[1],), progress: bool = False) -> list[Path]:
    """Every FMU, system and road preset into out, and the systems with the bound_roads' presets
    bound to the tire (a progress bar on stderr over the FMUs, the preset fits and the systems if
    progress); the paths written."""
    from tqdm import tqdm
    from tqdm.contrib.logging import logging_redirect_tqdm
    unknown = set(bound_roads) - set(ROADS)
    if unknown:
        raise BuildError(f"unknown road {sorted(unknown)[0]!r} (presets: {', '.join(ROADS)})")
    out.mkdir(parents=True, exist_ok=True)  # a bad --out fails here, before any work
    total = len(PYTHON_FMU_SCRIPTS) + len(MODELS) + len(ROADS) * len(PRESET_MODELS) + 1
    with tqdm(total=total, disable=not progress, unit="item", desc="build") as bar, logging_redirect_tqdm():
        python, native = build_python_fmus(out, bar), build_native_fmus(out, bar)
        fits = fit_road_presets(bar=bar)
        bar.set_postfix_str("systems")
        written = (python + native + build_systems(out, python) + build_systems(out, native, "native")
                   + build_road_presets(out, fits) + build_named_sets(out)
                   + build_bound_systems(out, python, fits, roads=bound_roads)
                   + build_bound_systems(out, native, fits, "native", roads=bound_roads))
        bar.update(bar.total - bar.n)  # the systems, and the native FMUs when there is no compiler for them
    return written
