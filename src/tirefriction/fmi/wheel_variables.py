"""The variables that several families of FMUs share (the friction laws, the wheels, the vehicle,
the ABS and the corner modules), each declared once."""

from ..scenarios import V0_VEHICLE, WHEEL_RADIUS
from .variables import Variable, parameter

# the kinematic inputs of a tire
SPEED = Variable("v", "input", "m/s", "Vehicle (hub) longitudinal speed", 0.0, min=-1e3, max=1e3)
WHEEL_SPEED = Variable("omega", "input", "rad/s", "Wheel angular velocity", 0.0, min=-1e4, max=1e4)
LOAD = Variable("Fn", "input", "N", "Normal load (F = 0 with a warning when negative)", 0.0, min=-1e7, max=1e7)

R = parameter("r", "m", "Effective tire radius", WHEEL_RADIUS, 1e-2, 10.0)
G = parameter("g", "m/s2", "Gravitational acceleration", 9.81, 0.1, 100.0)
WHEEL_INERTIA = parameter("J", "kg.m2", "Wheel moment of inertia", 1.2, 1e-3, 1e3)
INITIAL_SPEED = Variable(
    "v0", "parameter", "m/s", "Initial hub speed (100 km/h: the car's v0)", V0_VEHICLE, min=-1e3, max=1e3, tunable=False
)

TIRE_FORCE = Variable("F", "input", "N", "Longitudinal tire force on the wheel", 0.0, min=-1e7, max=1e7)
WHEEL_TORQUES = (
    Variable("T_drive", "input", "N.m", "Drive torque", 0.0, min=-1e6, max=1e6),
    Variable(
        "T_brake",
        "input",
        "N.m",
        "Brake torque magnitude; opposes rotation, holds a stopped wheel",
        0.0,
        min=0.0,
        max=1e6,
    ),
)

# A start that is not given follows the one that is: the wheel at slip0 of the speed v0
INITIAL_SLIP = Variable(
    "slip0",
    "parameter",
    "1",
    "Initial braking slip (v0 - r*omega0)/v0: the wheel starts at "
    "omega0 = v0*(1 - slip0)/r (0: rolling freely at v0, 1: locked)",
    0.0,
    min=0.0,
    max=1.0,
    tunable=False,
)
INITIAL_WHEEL_SPEED = ("v0", "slip0", "r")  # what omega0 depends on
WHEEL_START = (INITIAL_SPEED, INITIAL_SLIP)
