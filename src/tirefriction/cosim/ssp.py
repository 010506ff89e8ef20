"""SSP 1.0 files (System Structure and Parameterization) of composed FMUs, from system declarations.

The files use the prefixes of the standard's own examples (`ssd:`, `ssc:`): libcosim,
ecos and OMSimulator look elements up by their prefixed names, so any other prefix, although
valid XML, is refused by them.  System and element names are identifiers (letters, digits,
underscores), which OMSimulator requires.
"""
import dataclasses
import io
import posixpath
import re
import zipfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import NamedTuple

from fmpy import read_model_description
from lxml import etree

from ..fmi.interface import MODELS
from ..models.vehicle import CORNERS
from .ssv import SSV, ParameterSetError, parameters_of, ssv_bytes

SSD = "http://ssp-standard.org/SSP1/SystemStructureDescription"
SSC = "http://ssp-standard.org/SSP1/SystemStructureCommon"
NAMESPACES = {"ssd": SSD, "ssc": SSC}
IDENTIFIER = re.compile(r"[A-Za-z_][A-Za-z0-9_]*\Z")


@dataclass(frozen=True)
class SystemDeclaration:
    """A system of FMUs: components {component name: FMU model name} in stepping order and
    connections (("component.output", "component.input"), ...); parameter_sets {component: (set
    name, {parameter: value})} are written as .ssv files under resources/ and bound to the component."""
    name: str
    components: dict
    connections: tuple
    stop_time: float = 2.0
    parameter_sets: dict = field(default_factory=dict)

    def __post_init__(self):
        for name in (self.name, *self.components):
            if not IDENTIFIER.match(name):
                raise ValueError(f"system or component name {name!r} is not an identifier")
        for end in (end for connection in self.connections for end in connection):
            component, dot, variable = end.partition(".")
            if component not in self.components or not dot or not variable:
                raise ValueError(f"system {self.name}: connection end {end!r} is not component.variable "
                                 f"of a declared component ({', '.join(self.components)})")
        for component, (_, values) in self.parameter_sets.items():
            if component not in self.components:
                raise ValueError(f"system {self.name}: parameter set for {component!r}, not a declared component")
            unknown = set(values) - {v.name for v in MODELS[self.components[component]].parameters}
            if unknown:
                raise ValueError(f"system {self.name}: the parameter set of {component} names {sorted(unknown)}, "
                                 "not parameters of its model")

    def parameter_file(self, component: str) -> str:
        """resources/<component>-<set name>.ssv: the file of a component's parameter set in the SSP
        (components may share a set name: ecos applies every set of the name selected)."""
        return f"resources/{component}-{self.parameter_sets[component][0]}.ssv"


def one_wheel_braking(friction: str) -> SystemDeclaration:
    """A braked wheel carrying a quarter car on the tire `friction` (an FMU model name)."""
    return SystemDeclaration(
        f"OneWheelBraking_{friction}",
        {"brake": "BrakeTorque", "wheel": "OneWheel", "tire": friction},
        (("brake.T_brake", "wheel.T_brake"),
         ("wheel.v", "tire.v"), ("wheel.omega", "tire.omega"), ("wheel.Fn", "tire.Fn"),
         ("tire.F_mean", "wheel.F")))


# The emergency stop of the vehicle systems: a pedal torque of T_PEDAL [N*m] over the four brakes,
# 70 % front and 30 % rear, ramped in over BRAKE_RAMP [s]
T_PEDAL = 8000.0
FRONT_SHARE = 0.7
BRAKE_RAMP = 0.2
VEHICLE_STOP_TIME = 5.0
BRAKE_SET = "emergency-stop"  # the name of both brakes' parameter sets (ecos selects sets by name)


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
        connections += [("brake_front.T_brake", "abs.T_front"), ("brake_rear.T_brake", "abs.T_rear"),
                        ("vehicle.v", "abs.v")]
    for corner in CORNERS:
        brake = f"abs.T_{corner}" if abs_control else f"brake_{'front' if corner[0] == 'F' else 'rear'}.T_brake"
        if corner_module:
            unit = f"corner_{corner}"
            components[unit] = tire
            connections += [(brake, f"{unit}.T_brake"), ("vehicle.v", f"{unit}.v"),
                            (f"vehicle.Fn_{corner}", f"{unit}.Fn"), (f"{unit}.F_mean", f"vehicle.F_{corner}")]
            wheel_speed = f"{unit}.omega"
        else:
            wheel, unit = f"wheel_{corner}", f"tire_{corner}"
            components[wheel], components[unit] = "Wheel", tire
            connections += [(brake, f"{wheel}.T_brake"), (f"{wheel}.omega", f"{unit}.omega"), ("vehicle.v", f"{unit}.v"),
                            (f"vehicle.Fn_{corner}", f"{unit}.Fn"), (f"{unit}.F_mean", f"{wheel}.F"),
                            (f"{unit}.F_mean", f"vehicle.F_{corner}")]
            wheel_speed = f"{wheel}.omega"
        connections.append((wheel_speed, f"vehicle.omega_{corner}"))  # a car at rest on locked wheels is held
        if abs_control:
            connections.append((wheel_speed, f"abs.omega_{corner}"))
    components["vehicle"] = "Vehicle"
    per_wheel = {"front": FRONT_SHARE / 2 * T_PEDAL, "rear": (1.0 - FRONT_SHARE) / 2 * T_PEDAL}
    return SystemDeclaration(
        f"VehicleBraking_{tire}{'_ABS' if abs_control else ''}", components, tuple(connections), VEHICLE_STOP_TIME,
        {f"brake_{axle}": (BRAKE_SET, {"T_max": torque, "t_ramp": BRAKE_RAMP, "t_start": 0.0})
         for axle, torque in per_wheel.items()})


def _ssd(tag: str) -> str:
    return f"{{{SSD}}}{tag}"


def system_structure(system: SystemDeclaration, fmus: dict) -> etree._Element:
    """The <ssd:SystemStructureDescription> of the system with the FMUs {model name: path}.

    Connectors: every output and every connected input of each component.  Unconnected inputs
    (a wheel's T_drive) and parameters are not connectors: fmpy 0.3.32's get_connections feeds
    an unconnected input connector from the previous connection it resolved (it would drive
    wheel.T_drive with tire.F_mean); parameters are set by name in every host."""
    connected = {end for _, end in system.connections}
    root = etree.Element(_ssd("SystemStructureDescription"), nsmap=NAMESPACES, version="1.0", name=system.name)
    structure = etree.SubElement(root, _ssd("System"), name=system.name)
    elements = etree.SubElement(structure, _ssd("Elements"))
    for component, model in system.components.items():
        fmu = Path(fmus[model])
        element = etree.SubElement(elements, _ssd("Component"), name=component,
                                   type="application/x-fmu-sharedlibrary", source=f"resources/{fmu.name}")
        connectors = etree.SubElement(element, _ssd("Connectors"))
        for variable in read_model_description(str(fmu)).modelVariables:
            if variable.causality == "output" or f"{component}.{variable.name}" in connected:
                connector = etree.SubElement(connectors, _ssd("Connector"), name=variable.name,
                                             kind=variable.causality)
                etree.SubElement(connector, f"{{{SSC}}}{variable.type}")
        if component in system.parameter_sets:
            bindings = etree.SubElement(element, _ssd("ParameterBindings"))
            etree.SubElement(bindings, _ssd("ParameterBinding"), source=system.parameter_file(component))
    links = etree.SubElement(structure, _ssd("Connections"))
    for start, end in system.connections:
        (start_element, start_connector), (end_element, end_connector) = start.split(".", 1), end.split(".", 1)
        etree.SubElement(links, _ssd("Connection"), startElement=start_element, startConnector=start_connector,
                         endElement=end_element, endConnector=end_connector)
    etree.SubElement(root, _ssd("DefaultExperiment"), startTime="0.0", stopTime=repr(system.stop_time))
    return root


def write_ssp(path: Path, system: SystemDeclaration, fmus: dict) -> Path:
    """path (an .ssp) with the system's SystemStructure.ssd and its FMUs {model name: path}
    under resources/."""
    ssd = etree.tostring(system_structure(system, fmus), xml_declaration=True, encoding="UTF-8",
                         pretty_print=True)
    path.parent.mkdir(parents=True, exist_ok=True)
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as archive:
        archive.writestr("SystemStructure.ssd", ssd)
        for fmu in {Path(fmus[model]) for model in system.components.values()}:
            archive.write(fmu, f"resources/{fmu.name}")
        for component, (name, values) in system.parameter_sets.items():
            variables = {v.name: v for v in MODELS[system.components[component]].parameters}
            archive.writestr(system.parameter_file(component), ssv_bytes(name, values, variables))
    return path


class SystemFile(NamedTuple):
    """What an SSP holds: the system name, its elements [(name, FMU path in the archive)],
    connections [((element, connector), (element, connector))] and the values of its parameter
    bindings {"component.variable": value} (later bindings win)."""
    name: str
    elements: list
    connections: list
    parameters: dict


def _binding_source(archive: zipfile.ZipFile, ssp: Path, source: str, line: int) -> tuple:
    """(name for messages, bytes) of a binding's .ssv: inside the archive (relative to the SSD at its
    root) or, if it is not there, beside the .ssp file."""
    member = posixpath.normpath(source)
    if member in archive.namelist():
        return f"{ssp}!{member}", archive.read(member)
    beside = ssp.parent / source
    if beside.is_file():
        return str(beside), beside.read_bytes()
    raise CosimulationFileError(f"{ssp}: SystemStructure.ssd:{line}: parameter binding source {source!r} is neither "
                                f"in the SSP nor beside it")


class CosimulationFileError(ValueError):
    """An SSP file that cannot be read (one line naming the file and, where known, the line)."""


def _bound_values(archive: zipfile.ZipFile, ssp: Path, element: etree._Element) -> dict:
    """{name: value} of an element's ParameterBindings, later ones winning, each binding's prefix
    prepended to the names of its source (SSP 1.0)."""
    values = {}
    for binding in element.iterfind("ssd:ParameterBindings/ssd:ParameterBinding", NAMESPACES):
        prefix = binding.get("prefix") or ""
        unsupported = [what for what, found in (("sourceBase=\"component\"", binding.get("sourceBase") == "component"),
                                                ("a ParameterMapping", binding.find("ssd:ParameterMapping", NAMESPACES)
                                                 is not None)) if found]
        if unsupported:
            raise CosimulationFileError(f"{ssp}: SystemStructure.ssd:{binding.sourceline}: parameter binding with "
                                        f"{unsupported[0]}: not supported")
        sets = [(f"{ssp}: SystemStructure.ssd", s)
                for s in binding.iterfind(f"ssd:ParameterValues/{{{SSV}}}ParameterSet", NAMESPACES)]
        if binding.get("source"):
            where, data = _binding_source(archive, ssp, binding.get("source"), binding.sourceline)
            sets.insert(0, (where, etree.fromstring(data)))
        for where, parameter_set in sets:
            for name, value in parameters_of(parameter_set, where).items():
                values[prefix + name] = value
    return values


def read_system(path: Path) -> SystemFile:
    """The system of an SSP file, schema-checked, with its ParameterBindings resolved (.ssv inside
    the SSP or beside it, and inline ssv:ParameterSets; within a level later bindings win, and the
    system's win over its components'); CosimulationFileError if malformed."""
    from fmpy.ssp.ssd import validate_tree
    path = Path(path)
    try:
        with zipfile.ZipFile(path) as archive:
            root = etree.fromstring(archive.read("SystemStructure.ssd"))
            validate_tree(root, "SystemStructureDescription.xsd")
            system = root.find("ssd:System", NAMESPACES)
            components = system.findall("ssd:Elements/ssd:Component", NAMESPACES)
            elements = [(c.get("name"), c.get("source")) for c in components]
            parameters = {f"{c.get('name')}.{name}": value for c in components
                          for name, value in _bound_values(archive, path, c).items()}
            parameters.update(_bound_values(archive, path, system))  # a system's bindings take precedence (SSP 1.0)
            connections = [((c.get("startElement"), c.get("startConnector")),
                            (c.get("endElement"), c.get("endConnector")))
                           for c in system.iterfind("ssd:Connections/ssd:Connection", NAMESPACES)]
    except (CosimulationFileError, ParameterSetError) as error:  # they name the file and line
        raise CosimulationFileError(str(error)) from None
    except Exception as error:  # zip, XML and schema errors (fmpy's check raises Exception with the schema's messages)
        raise CosimulationFileError(f"{path}: not a valid SSP ({' '.join(str(error).split())})") from error
    return SystemFile(root.get("name") or path.stem, elements, connections, parameters)


def write_one_wheel_braking(out: Path, fmus: dict, friction: str, variant: str = "", road: tuple = None) -> Path:
    """out/OneWheelBraking-<friction>[-<road>][-<variant>].ssp (system OneWheelBraking_<friction>[_<road>][_<variant>])
    from the built FMUs {model name: path}; road = (name, {parameter: value}) binds a parameter set to the tire."""
    system = one_wheel_braking(friction)
    road_name = road[0] if road else ""
    suffix = "_".join(filter(None, (road_name.replace("-", "_"), variant)))
    system = dataclasses.replace(system, name="_".join(filter(None, (system.name, suffix))),
                                 parameter_sets={"tire": (f"{road_name}-{friction}", road[1])} if road else {})
    stem = "-".join(filter(None, ("OneWheelBraking", friction, road_name, variant)))
    return write_ssp(out / f"{stem}.ssp", system, fmus)


def write_vehicle_braking(out: Path, fmus: dict, tire: str, abs_control: bool, variant: str = "") -> Path:
    """out/VehicleBraking-<tire>[-ABS][-<variant>].ssp from the built FMUs {model name: path}."""
    system = vehicle_braking(tire, abs_control)
    if variant:
        system = dataclasses.replace(system, name=f"{system.name}_{variant}")
    stem = "-".join(filter(None, ("VehicleBraking", tire, "ABS" if abs_control else "", variant)))
    return write_ssp(out / f"{stem}.ssp", system, fmus)


def component_variables(ssp) -> dict:
    """{component: (model name, {variable: causality})} of an SSP's components, read from the
    modelDescription.xml of each FMU without loading it; a connected input's causality is
    "connected input"."""
    path = Path(ssp)
    system = read_system(path)
    connected = {target for _, target in system.connections}
    components = {}
    with zipfile.ZipFile(path) as archive:
        for name, source in system.elements:
            member = posixpath.normpath(source)
            if member not in archive.namelist():
                raise CosimulationFileError(f"{path}: component {name}: FMU {source} is missing from the SSP")
            description = read_model_description(io.BytesIO(archive.read(member)))
            components[name] = (description.modelName, {
                v.name: "connected input" if (name, v.name) in connected else v.causality
                for v in description.modelVariables})
    return components


def settable_variables(ssp) -> dict:
    """{component: (model name, sorted names of its parameters and unconnected inputs)}: what a
    --set, a parameter set or a sweep may give a value (System._initialize accepts the same)."""
    return {name: (model, sorted(v for v, causality in variables.items() if causality in ("parameter", "input")))
            for name, (model, variables) in component_variables(ssp).items()}


def component_parameters(ssp) -> dict:
    """{component: (model name, names of its parameters)} of an SSP's components."""
    return {name: (model, {v for v, causality in variables.items() if causality == "parameter"})
            for name, (model, variables) in component_variables(ssp).items()}


def component_of(ssp, parameters: dict, where: str, component: str = None) -> str:
    """The component a parameter set applies to: the one named (checked to have every parameter
    of the set), or else the one component of the SSP that has them all."""
    components = component_parameters(ssp)
    listing = ", ".join(f"{name} ({model})" for name, (model, _) in components.items())
    if component is not None:
        if component not in components:
            raise CosimulationFileError(f"{where}: no component {component!r} in {Path(ssp).name} "
                                        f"(components: {listing})")
        model, names = components[component]
        unknown = sorted(set(parameters) - names)
        if unknown:
            verb = "is not a parameter" if len(unknown) == 1 else "are not parameters"
            raise CosimulationFileError(f"{where}: {', '.join(unknown)} {verb} of {component} ({model}): "
                                        "a set for another model?")
        return component
    matching = [name for name, (_, names) in components.items() if set(parameters) <= names]
    if len(matching) != 1:
        which = "no component" if not matching else "the components " + ", ".join(matching)
        raise CosimulationFileError(f"{where}: {which} of {Path(ssp).name} {'has' if not matching else 'have'} every "
                                    f"parameter of the set (components: {listing}); name one with --parameters "
                                    "COMPONENT=FILE if the set is for its model")
    return matching[0]
