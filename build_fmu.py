"""Build the project's FMUs and systems: python build_fmu.py [--out DIR] writes
DIR/python/<Name>.fmu (pythonfmu), DIR/native/<Name>.fmu (C, binaries for linux64 and, with
mingw-w64 installed, win64) and DIR/ssp/OneWheelBraking-<Friction>[-native].ssp (default DIR: dist)."""
import argparse
import logging
import shutil
import sys
import tempfile
from pathlib import Path

from pythonfmu.builder import FmuBuilder

ROOT = Path(__file__).resolve().parent
PACKAGE = ROOT / "src" / "tirefriction"
NATIVE_SOURCES = ROOT / "fmu_src" / "native"
# Inside the FMUs the package has its own name, so that it never shadows (or is shadowed by) an
# installed tirefriction of another version in the host process.
FMU_PACKAGE = "tirefriction_fmu"

PYTHON_FMU_SCRIPTS = {
    "Dahl": ROOT / "fmu_src" / "tirefriction_dahl_fmu.py",
    "LuGreLumped": ROOT / "fmu_src" / "tirefriction_lugre_lumped_fmu.py",
    "LuGreDistributed": ROOT / "fmu_src" / "tirefriction_lugre_distributed_fmu.py",
    "OneWheel": ROOT / "fmu_src" / "tirefriction_one_wheel_fmu.py",
    "BrakeTorque": ROOT / "fmu_src" / "tirefriction_brake_torque_fmu.py",
}


def build_python_fmus(out: Path) -> list[Path]:
    """Build every pythonfmu FMU into out/python/ and return their paths."""
    destination = out / "python"
    destination.mkdir(parents=True, exist_ok=True)
    with tempfile.TemporaryDirectory() as staging:
        package = Path(staging) / FMU_PACKAGE
        shutil.copytree(PACKAGE, package, ignore=shutil.ignore_patterns("__pycache__"))
        sys.path.insert(0, staging)  # the scripts import the package at build time
        try:
            return [FmuBuilder.build_FMU(script, dest=destination / f"{name}.fmu", project_files=[package])
                    for name, script in PYTHON_FMU_SCRIPTS.items()]
        finally:
            sys.path.remove(staging)


def build_native_fmus(out: Path) -> list[Path]:
    """Build every native FMU into out/native/ for every platform with a compiler; none, with a
    warning, when there is no compiler for this machine's platform."""
    from tirefriction.interface import MODELS
    from tirefriction.native import HOST_PLATFORM, PLATFORMS, available_platforms, build_native_fmu
    platforms = available_platforms()
    if HOST_PLATFORM not in platforms:
        logging.warning("native FMUs not built: no %s compiler (%s) on this machine", HOST_PLATFORM,
                        PLATFORMS[HOST_PLATFORM][0])
        return []
    return [build_native_fmu(model, NATIVE_SOURCES, out / "native", platforms) for model in MODELS.values()]


def build_systems(out: Path, fmus: list[Path], suffix: str = "") -> list[Path]:
    """The one-wheel braking system with each friction model, as SSP files in out/ssp/ (none
    without FMUs)."""
    from tirefriction.interface import FRICTION_MODELS
    from tirefriction.ssp import write_one_wheel_braking
    if not fmus:
        return []
    by_name = {path.stem: path for path in fmus}
    return [write_one_wheel_braking(out / "ssp", by_name, friction, suffix) for friction in FRICTION_MODELS]


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--out", type=Path, default=ROOT / "dist", help="output folder (default: dist)")
    args = parser.parse_args(argv)
    logging.basicConfig(level=logging.WARNING)
    python, native = build_python_fmus(args.out), build_native_fmus(args.out)
    for path in python + native + build_systems(args.out, python) + build_systems(args.out, native, "-native"):
        print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
