"""FMU script of the vehicle (two axles, pitch and heave) (built by build_fmu.py with pythonfmu)."""
from tirefriction_fmu.fmi.fmu_slave import ModelSlave
from tirefriction_fmu.fmi.interface import VEHICLE


class Vehicle(ModelSlave):
    model = VEHICLE
