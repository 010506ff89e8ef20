"""Build the project's FMUs: python build_fmu.py [--out DIR] writes DIR/python/<Name>.fmu (default DIR: dist)."""
import argparse
import logging
import sys
from pathlib import Path

from pythonfmu.builder import FmuBuilder

ROOT = Path(__file__).resolve().parent
PACKAGE = ROOT / "src" / "tirefriction"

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
    sys.path.insert(0, str(PACKAGE.parent))  # the scripts import tirefriction at build time
    try:
        return [FmuBuilder.build_FMU(script, dest=destination / f"{name}.fmu", project_files=[PACKAGE])
                for name, script in PYTHON_FMU_SCRIPTS.items()]
    finally:
        sys.path.remove(str(PACKAGE.parent))


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--out", type=Path, default=ROOT / "dist", help="output folder (default: dist)")
    args = parser.parse_args(argv)
    logging.basicConfig(level=logging.WARNING)
    for path in build_python_fmus(args.out):
        print(path)
    return 0


if __name__ == "__main__":
    sys.exit(main())
