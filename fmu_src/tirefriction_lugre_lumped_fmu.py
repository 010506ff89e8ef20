"""FMU script of the lumped LuGre friction model (built by build_fmu.py with pythonfmu)."""
from tirefriction.fmu_slave import FrictionSlave
from tirefriction.interface import LUGRE_LUMPED


class LuGreLumped(FrictionSlave):
    model = LUGRE_LUMPED
