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

from ..errors import TirefrictionError
from ..fmi.interface import MODELS
from ..models.vehicle import CORNERS
from ..scenarios import BRAKE_RAMP, FRONT_SHARE, T_PEDAL, VEHICLE_STOP_TIME
from .ssv import SSV, ParameterSetError, parameters_of, ssv_bytes

SSD = "http://ssp-standard.org/SSP1/SystemStructureDescription"
SSC = "http://ssp-standard.org/SSP1/SystemStructureCommon"
NAMESPACES = {"ssd": SSD, "ssc": SSC}
OMS = "https://raw.githubusercontent.com/OpenModelica/OMSimulator/master/schema/oms.xsd"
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
                raise ValueError(f"system {self.name}: connection end {end!r} is not component.variable "
                                 f"of a declared component ({', '.join(self.components)})")
        for component, (_, values) in self.parameter_sets.items():
            if component not in self.components:
                raise ValueError(f"system {self.name}: parameter set for {component!r}, not a declared component")
            unknown = set(values) - {v.name for v in MODELS[self.components[component]].parameters}
            if unknown:
                raise ValueError(f"system {self.name}: the parameter set of {component} names {sorted(unknown)}, "
                                 "not parameters of its model")
        for name in self.system_parameters:
            self.system_parameter(name)  # checks the targets

    def system_parameter(self, name: str):
        """The interface Variable of a system parameter: the one of that name its components share
        (ValueError if one lacks it or they differ in unit or default)."""
        found = set()
        for component in self.system_parameters[name]:
            variables = {v.name: v for v in MODELS[self.components[component]].parameters} \
                if component in self.components else {}
            if name not in variables:
                raise ValueError(f"system {self.name}: system parameter {name}: {component!r} is not a declared "
                                 f"component with a parameter {name}")
            found.add(variables[name])
        if len({(v.unit, v.start) for v in found}) != 1:
            raise ValueError(f"system {self.name}: system parameter {name}: its components' {name} differ in unit "
                             "or default")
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
        (("brake.T_brake", "wheel.T_brake"),
         ("wheel.v", "tire.v"), ("wheel.omega", "tire.omega"), ("wheel.Fn", "tire.Fn"),
         ("tire.F_mean", "wheel.F")))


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
    wheels = [f"{'corner' if corner_module else 'wheel'}_{corner}" for corner in CORNERS]
    return SystemDeclaration(
        f"VehicleBraking_{tire}{'_ABS' if abs_control else ''}", components, tuple(connections), VEHICLE_STOP_TIME,
        {f"brake_{axle}": (BRAKE_SET, {"T_max": torque, "t_ramp": BRAKE_RAMP, "t_start": 0.0})
         for axle, torque in per_wheel.items()},
        {"v0": ("vehicle", *wheels)}, BRAKE_SET,  # one initial speed: the body's and every hub's
        1e-3 if corner_module else 1e-4)  # Jacobi's step on the stiff tire/wheel loop, or on the mild loop left


def _ssd(tag: str) -> str:
    return f"{{{SSD}}}{tag}"


def _oms_annotation(parent: etree._Element, step: float) -> etree._Element:
    """OMSimulator's annotation (ssd:Annotations/ssc:Annotation type="org.openmodelica", SSP's own
    extension mechanism that other tools ignore): its command line takes the system type from an
    oms:SimulationInformation with a FixedStepMaster (Jacobi at the step [s]) on the root system."""
    annotations = etree.SubElement(parent, _ssd("Annotations"))
    annotation = etree.SubElement(annotations, f"{{{SSC}}}Annotation", type="org.openmodelica")
    information = etree.SubElement(etree.SubElement(annotation, f"{{{OMS}}}Annotations", nsmap={"oms": OMS}),
                                   f"{{{OMS}}}SimulationInformation")
    etree.SubElement(information, f"{{{OMS}}}FixedStepMaster", description="oms-ma", stepSize=repr(step),
                     relativeTolerance="0.0001")
    return information


def system_structure(system: SystemDeclaration, fmus: dict) -> etree._Element:
    """The <ssd:SystemStructureDescription> of the system with the FMUs {model name: path}.

    Connectors: every output and every connected input of each component.  Unconnected inputs
    (a wheel's T_drive) and parameters are not connectors: fmpy 0.3.32's get_connections feeds
    an unconnected input connector from the previous connection it resolved (it would drive
    wheel.T_drive with tire.F_mean); parameters are set by name in every host.  A system parameter
    is a parameter connector of the system; its one value, the system's start .ssv, is bound to
    the system and to each of its components (not a connection from the system's connector:
    libcosim and ecos refuse a connection without a startElement, and neither applies a system's
    own bindings)."""
    connected = {end for _, end in system.connections}
    starting = {component for components in system.system_parameters.values() for component in components}
    root = etree.Element(_ssd("SystemStructureDescription"), nsmap=NAMESPACES, version="1.0", name=system.name)
    structure = etree.SubElement(root, _ssd("System"), name=system.name)
    if system.system_parameters:
        connectors = etree.SubElement(structure, _ssd("Connectors"))
        for name in system.system_parameters:
            etree.SubElement(etree.SubElement(connectors, _ssd("Connector"), name=name, kind="parameter"),
                             f"{{{SSC}}}Real")
        etree.SubElement(etree.SubElement(structure, _ssd("ParameterBindings")), _ssd("ParameterBinding"),
                         source=system.start_file())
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
        sources = ([system.start_file()] if component in starting else []) + \
            ([system.parameter_file(component)] if component in system.parameter_sets else [])
        if sources:
            bindings = etree.SubElement(element, _ssd("ParameterBindings"))
            for source in sources:
                etree.SubElement(bindings, _ssd("ParameterBinding"), source=source)
    links = etree.SubElement(structure, _ssd("Connections"))
    for start, end in system.connections:
        (start_element, start_connector), (end_element, end_connector) = start.split(".", 1), end.split(".", 1)
        etree.SubElement(links, _ssd("Connection"), startElement=start_element, startConnector=start_connector,
                         endElement=end_element, endConnector=end_connector)
    _oms_annotation(structure, system.step)
    experiment = etree.SubElement(root, _ssd("DefaultExperiment"), startTime="0.0", stopTime=repr(system.stop_time))
    _oms_annotation(experiment, system.step)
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
        if system.system_parameters:
            variables = {name: system.system_parameter(name) for name in system.system_parameters}
            archive.writestr(system.start_file(), ssv_bytes(system.start_set, {n: v.start for n, v in variables.items()},
                                                            variables))
        for component, (name, values) in system.parameter_sets.items():
            variables = {v.name: v for v in MODELS[system.components[component]].parameters}
            archive.writestr(system.parameter_file(component), ssv_bytes(name, values, variables))
    return path


class SystemFile(NamedTuple):
    """What an SSP holds: the system name, its elements [(name, FMU path in the archive)],
    connections [((element, connector), (element, connector))], the values of its parameter
    bindings {"component.variable": value} (later bindings win; a system parameter, a parameter
    connector of the system, as "system.<name>") and the system parameters {name: [(element,
    parameter), ...]}: the parameters of that name of the components that bind the file that
    gives the system its value."""
    name: str
    elements: list
    connections: list
    parameters: dict
    system_parameters: dict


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


class CosimulationFileError(TirefrictionError, ValueError):
    """An SSP file that cannot be read (one line naming the file and, where known, the line)."""


def _bound_values(archive: zipfile.ZipFile, ssp: Path, element: etree._Element, sources: dict | None = None) -> dict:
    """{name: value} of an element's ParameterBindings, later ones winning, each binding's prefix
    prepended to the names of its source (SSP 1.0); sources, if given, gets {source: {names}} of
    the bindings with a source file."""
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
        for k, (where, parameter_set) in enumerate(sets):
            read = {prefix + name: value for name, value in parameters_of(parameter_set, where).items()}
            if k == 0 and binding.get("source") and sources is not None:
                sources.setdefault(posixpath.normpath(binding.get("source")), set()).update(read)
            values.update(read)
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
            bound = {c.get("name"): {} for c in components}  # component: {source: {names}}
            parameters = {f"{c.get('name')}.{name}": value for c in components
                          for name, value in _bound_values(archive, path, c, bound[c.get("name")]).items()}
            own = [c.get("name") for c in system.iterfind("ssd:Connectors/ssd:Connector[@kind='parameter']",
                                                          NAMESPACES)]
            system_sources = {}
            # a system's bindings take precedence (SSP 1.0); its own parameters' values as "system.<name>"
            parameters.update({f"{SYSTEM}.{k}" if k in own else k: v
                               for k, v in _bound_values(archive, path, system, system_sources).items()})
            system_parameters = {name: [(component, name) for component, sources in bound.items()
                                        if any(name in names and name in system_sources.get(source, ())
                                               for source, names in sources.items())]
                                 for name in own}
            if system_parameters and SYSTEM in bound:
                raise CosimulationFileError(f"{path}: a component named {SYSTEM!r} beside system parameters "
                                            f"(addressed as {SYSTEM}.<name>): rename the component")
            connections = [((c.get("startElement"), c.get("startConnector")),
                            (c.get("endElement"), c.get("endConnector")))
                           for c in system.iterfind("ssd:Connections/ssd:Connection", NAMESPACES)]
            outside = next((c for c in system.iterfind("ssd:Connections/ssd:Connection", NAMESPACES)
                            if c.get("startElement") is None or c.get("endElement") is None), None)
            if outside is not None:
                raise CosimulationFileError(f"{path}: SystemStructure.ssd:{outside.sourceline}: a connection to the "
                                            "system's own connectors: not supported")
    except (CosimulationFileError, ParameterSetError) as error:  # they name the file and line
        raise CosimulationFileError(str(error)) from None
    except Exception as error:  # zip, XML and schema errors (fmpy's check raises Exception with the schema's messages)
        raise CosimulationFileError(f"{path}: not a valid SSP ({' '.join(str(error).split())})") from error
    return SystemFile(root.get("name") or path.stem, elements, connections, parameters, system_parameters)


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
    --set, a parameter set or a sweep may give a value (System._initialize accepts the same), and
    the system's own parameters as the component SYSTEM."""
    settable = {name: (model, sorted(v for v, causality in variables.items() if causality in ("parameter", "input")))
                for name, (model, variables) in component_variables(ssp).items()}
    system_parameters = read_system(Path(ssp)).system_parameters
    if system_parameters:
        settable[SYSTEM] = ("the system", sorted(system_parameters))
    return settable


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
