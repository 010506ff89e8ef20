"""FMU script of one wheel's rotation (built by build_fmu.py with pythonfmu)."""
from tirefriction_fmu.fmi.fmu_slave import ModelSlave
from tirefriction_fmu.fmi.interface import WHEEL


class Wheel(ModelSlave):
    model = WHEEL
