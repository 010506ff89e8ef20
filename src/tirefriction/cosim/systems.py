"""The systems of composed FMUs, declared: SystemDeclaration (components, connections, parameter
sets, system parameters) and the project's systems, the one-wheel and the vehicle braking systems
(written as SSP files by tirefriction.cosim.ssp)."""

import re
from dataclasses import dataclass, field

from ..fmi.interface import MODELS
from ..models.vehicle import CORNERS
from ..scenarios import BRAKE_RAMP, FRONT_SHARE, T_PEDAL, VEHICLE_STOP_TIME

IDENTIFIER = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")
SYSTEM = "system"  # parameters of the system itself are "system.<name>" among the "component.variable"


@dataclass(frozen=True)
class SystemDeclaration:
    """A system of FMUs: components {component name: FMU model name} in stepping order and
    connections (("component.output", "component.input"), ...); parameter_sets {component: (set
    name, {parameter: value})} are written as .ssv files under resources/ and bound to the component;
    system_parameters {name: (component, ...)}: one value of the system for the parameter of that
    name of each component listed, at the components' declared default, written as the system's
    start .ssv (the set start_set) and bound to the system and to each of those components; step
    [s]: the fixed step of an explicit master written for the tools that take it from the file
    (OMSimulator's command line; its --stepSize overrides it)."""

    name: str
    components: dict
    connections: tuple
    stop_time: float = 2.0
    parameter_sets: dict = field(default_factory=dict)
    system_parameters: dict = field(default_factory=dict)
    start_set: str = "start"
    step: float = 1e-4

    def __post_init__(self):
        for name in (self.name, *self.components, *self.system_parameters):
            if not IDENTIFIER.match(name):
                raise ValueError(f"system, component or system parameter name {name!r} is not an identifier")
        if SYSTEM in self.components:
            raise ValueError(f"system {self.name}: {SYSTEM!r} names the system's own parameters, not a component")
        for end in (end for connection in self.connections for end in connection):
            component, dot, variable = end.partition(".")
            if component not in self.components or not dot or not variable:
                raise ValueError(
                    f"system {self.name}: connection end {end!r} is not component.variable "
                    f"of a declared component ({', '.join(self.components)})"
                )
        for component, (_, values) in self.parameter_sets.items():
            if component not in self.components:
                raise ValueError(f"system {self.name}: parameter set for {component!r}, not a declared component")
            unknown = set(values) - {v.name for v in MODELS[self.components[component]].parameters}
            if unknown:
                raise ValueError(
                    f"system {self.name}: the parameter set of {component} names {sorted(unknown)}, "
                    "not parameters of its model"
                )
        for name in self.system_parameters:
            self.system_parameter(name)  # checks the targets

    def system_parameter(self, name: str):
        """The interface Variable of a system parameter: the one of that name its components share
        (ValueError if one lacks it or they differ in unit or default)."""
        found = set()
        for component in self.system_parameters[name]:
            variables = (
                {v.name: v for v in MODELS[self.components[component]].parameters}
                if component in self.components
                else {}
            )
            if name not in variables:
                raise ValueError(
                    f"system {self.name}: system parameter {name}: {component!r} is not a declared "
                    f"component with a parameter {name}"
                )
            found.add(variables[name])
        if len({(v.unit, v.start) for v in found}) != 1:
            raise ValueError(
                f"system {self.name}: system parameter {name}: its components' {name} differ in unit or default"
            )
        return found.pop()

    def start_file(self) -> str:
        """resources/<system>-start.ssv: the values of the system parameters."""
        return f"resources/{self.name}-start.ssv"

    def parameter_file(self, component: str) -> str:
        """resources/<component>-<set name>.ssv: the file of a component's parameter set in the SSP
        (components may share a set name: ecos applies every set of the name selected)."""
        return f"resources/{component}-{self.parameter_sets[component][0]}.ssv"


def one_wheel_braking(friction: str) -> SystemDeclaration:
    """A braked wheel carrying a quarter car on the tire `friction` (an FMU model name)."""
    return SystemDeclaration(
        f"OneWheelBraking_{friction}",
        {"brake": "BrakeTorque", "wheel": "OneWheel", "tire": friction},
        (
            ("brake.T_brake", "wheel.T_brake"),
            ("wheel.v", "tire.v"),
            ("wheel.omega", "tire.omega"),
            ("wheel.Fn", "tire.Fn"),
            ("tire.F_mean", "wheel.F"),
        ),
    )


BRAKE_SET = "emergency-stop"  # the name of every parameter set of the car (ecos applies the sets of a name selected)


def vehicle_braking(tire: str, abs_control: bool) -> SystemDeclaration:
    """The car of the Vehicle FMU braking on four tires: `tire` a friction model (each corner a
    Wheel and the tire) or a corner module <Friction>Corner; the brake demand from two BrakeTorque
    instances (per wheel: front FRONT_SHARE/2, rear (1 - FRONT_SHARE)/2 of T_PEDAL), through the ABS
    controller if abs_control."""
    corner_module = tire.endswith("Corner")
    components = {"brake_front": "BrakeTorque", "brake_rear": "BrakeTorque"}
    connections = []
    if abs_control:
        components["abs"] = "ABS"
        connections += [
            ("brake_front.T_brake", "abs.T_front"),
            ("brake_rear.T_brake", "abs.T_rear"),
            ("vehicle.v", "abs.v"),
        ]
    for corner in CORNERS:
        brake = f"abs.T_{corner}" if abs_control else f"brake_{'front' if corner[0] == 'F' else 'rear'}.T_brake"
        if corner_module:
            unit = f"corner_{corner}"
            components[unit] = tire
            connections += [
                (brake, f"{unit}.T_brake"),
                ("vehicle.v", f"{unit}.v"),
                (f"vehicle.Fn_{corner}", f"{unit}.Fn"),
                (f"{unit}.F_mean", f"vehicle.F_{corner}"),
            ]
            wheel_speed = f"{unit}.omega"
        else:
            wheel, unit = f"wheel_{corner}", f"tire_{corner}"
            components[wheel], components[unit] = "Wheel", tire
            connections += [
                (brake, f"{wheel}.T_brake"),
                (f"{wheel}.omega", f"{unit}.omega"),
                ("vehicle.v", f"{unit}.v"),
                (f"vehicle.Fn_{corner}", f"{unit}.Fn"),
                (f"{unit}.F_mean", f"{wheel}.F"),
                (f"{unit}.F_mean", f"vehicle.F_{corner}"),
            ]
            wheel_speed = f"{wheel}.omega"
        connections.append((wheel_speed, f"vehicle.omega_{corner}"))  # a car at rest on locked wheels is held
        if abs_control:
            connections.append((wheel_speed, f"abs.omega_{corner}"))
    components["vehicle"] = "Vehicle"
    per_wheel = {"front": FRONT_SHARE / 2 * T_PEDAL, "rear": (1.0 - FRONT_SHARE) / 2 * T_PEDAL}
    wheels = [f"{'corner' if corner_module else 'wheel'}_{corner}" for corner in CORNERS]
    return SystemDeclaration(
        f"VehicleBraking_{tire}{'_ABS' if abs_control else ''}",
        components,
        tuple(connections),
        VEHICLE_STOP_TIME,
        {
            f"brake_{axle}": (BRAKE_SET, {"T_max": torque, "t_ramp": BRAKE_RAMP, "t_start": 0.0})
            for axle, torque in per_wheel.items()
        },
        {"v0": ("vehicle", *wheels)},
        BRAKE_SET,  # one initial speed: the body's and every hub's
        1e-3 if corner_module else 1e-4,
    )  # Jacobi's step on the stiff tire/wheel loop, or on the mild loop left
