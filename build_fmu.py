"""Build the project's FMUs and systems: python build_fmu.py [--out DIR] writes
DIR/python/<Name>.fmu (pythonfmu), DIR/native/<Name>.fmu (C, binaries for linux64 and, with
mingw-w64 installed, win64) and DIR/ssp/OneWheelBraking-<Friction>[-native].ssp (default DIR: dist).
The same as `tirefriction build --out DIR` of an installed package."""

import sys
from pathlib import Path

from tirefriction.cli import main

if __name__ == "__main__":
    sys.exit(main(["build", "--out", str(Path(__file__).resolve().parent / "dist"), *sys.argv[1:]]))
