"""FMU script of the Dahl friction model (built by build_fmu.py with pythonfmu)."""
from tirefriction.fmu_slave import ModelSlave
from tirefriction.interface import DAHL


class Dahl(ModelSlave):
    model = DAHL
