"""FMU script of the ABS controller (built by build_fmu.py with pythonfmu)."""
from tirefriction_fmu.fmi.fmu_slave import ModelSlave
from tirefriction_fmu.fmi.interface import ABS


class ABS(ModelSlave):
    model = ABS
