"""FMU script of the brake-torque ramp (built by build_fmu.py with pythonfmu)."""
from tirefriction.fmu_slave import ModelSlave
from tirefriction.interface import BRAKE_TORQUE


class BrakeTorque(ModelSlave):
    model = BRAKE_TORQUE
