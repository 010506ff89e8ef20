"""FMU script of the brake-torque ramp (built by build_fmu.py with pythonfmu)."""
from tirefriction_fmu.fmu_slave import ModelSlave
from tirefriction_fmu.interface import BRAKE_TORQUE


class BrakeTorque(ModelSlave):
    model = BRAKE_TORQUE
