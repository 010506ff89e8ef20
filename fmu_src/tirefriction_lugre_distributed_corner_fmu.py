"""FMU script of the distributed LuGre corner module (built by build_fmu.py with pythonfmu)."""
from tirefriction_fmu.fmi.fmu_slave import ModelSlave
from tirefriction_fmu.fmi.interface import CORNER_MODELS


class LuGreDistributedCorner(ModelSlave):
    model = CORNER_MODELS["LuGreDistributedCorner"]
