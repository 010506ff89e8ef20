"""SSP 1.0 files (System Structure and Parameterization) of composed FMUs, written from system
declarations (tirefriction.cosim.systems; read back by tirefriction.cosim.ssp_reader).

The files use the prefixes of the standard's own examples (`ssd:`, `ssc:`): libcosim,
ecos and OMSimulator look elements up by their prefixed names, so any other prefix, although
valid XML, is refused by them.  System and element names are identifiers (letters, digits,
underscores), which OMSimulator requires.
"""

import dataclasses
import zipfile
from pathlib import Path

from fmpy import read_model_description
from lxml import etree

from ..fmi.interface import MODELS
from .ssv import ssv_bytes
from .systems import SystemDeclaration, one_wheel_braking, vehicle_braking

SSD = "http://ssp-standard.org/SSP1/SystemStructureDescription"
SSC = "http://ssp-standard.org/SSP1/SystemStructureCommon"
NAMESPACES = {"ssd": SSD, "ssc": SSC}
OMS = "https://raw.githubusercontent.com/OpenModelica/OMSimulator/master/schema/oms.xsd"


def _ssd(tag: str) -> str:
    return f"{{{SSD}}}{tag}"


def _oms_annotation(parent: etree._Element, step: float) -> etree._Element:
    """OMSimulator's annotation (ssd:Annotations/ssc:Annotation type="org.openmodelica", SSP's own
    extension mechanism that other tools ignore): its command line takes the system type from an
    oms:SimulationInformation with a FixedStepMaster (Jacobi at the step [s]) on the root system."""
    annotations = etree.SubElement(parent, _ssd("Annotations"))
    annotation = etree.SubElement(annotations, f"{{{SSC}}}Annotation", type="org.openmodelica")
    information = etree.SubElement(
        etree.SubElement(annotation, f"{{{OMS}}}Annotations", nsmap={"oms": OMS}), f"{{{OMS}}}SimulationInformation"
    )
    etree.SubElement(
        information, f"{{{OMS}}}FixedStepMaster", description="oms-ma", stepSize=repr(step), relativeTolerance="0.0001"
    )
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
            etree.SubElement(
                etree.SubElement(connectors, _ssd("Connector"), name=name, kind="parameter"), f"{{{SSC}}}Real"
            )
        etree.SubElement(
            etree.SubElement(structure, _ssd("ParameterBindings")), _ssd("ParameterBinding"), source=system.start_file()
        )
    elements = etree.SubElement(structure, _ssd("Elements"))
    for component, model in system.components.items():
        fmu = Path(fmus[model])
        element = etree.SubElement(
            elements,
            _ssd("Component"),
            name=component,
            type="application/x-fmu-sharedlibrary",
            source=f"resources/{fmu.name}",
        )
        connectors = etree.SubElement(element, _ssd("Connectors"))
        for variable in read_model_description(str(fmu)).modelVariables:
            if variable.causality == "output" or f"{component}.{variable.name}" in connected:
                connector = etree.SubElement(connectors, _ssd("Connector"), name=variable.name, kind=variable.causality)
                etree.SubElement(connector, f"{{{SSC}}}{variable.type}")
        sources = ([system.start_file()] if component in starting else []) + (
            [system.parameter_file(component)] if component in system.parameter_sets else []
        )
        if sources:
            bindings = etree.SubElement(element, _ssd("ParameterBindings"))
            for source in sources:
                etree.SubElement(bindings, _ssd("ParameterBinding"), source=source)
    links = etree.SubElement(structure, _ssd("Connections"))
    for start, end in system.connections:
        (start_element, start_connector), (end_element, end_connector) = start.split(".", 1), end.split(".", 1)
        etree.SubElement(
            links,
            _ssd("Connection"),
            startElement=start_element,
            startConnector=start_connector,
            endElement=end_element,
            endConnector=end_connector,
        )
    _oms_annotation(structure, system.step)
    experiment = etree.SubElement(root, _ssd("DefaultExperiment"), startTime="0.0", stopTime=repr(system.stop_time))
    _oms_annotation(experiment, system.step)
    return root


def write_ssp(path: Path, system: SystemDeclaration, fmus: dict) -> Path:
    """path (an .ssp) with the system's SystemStructure.ssd and its FMUs {model name: path}
    under resources/."""
    ssd = etree.tostring(system_structure(system, fmus), xml_declaration=True, encoding="UTF-8", pretty_print=True)
    path.parent.mkdir(parents=True, exist_ok=True)
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as archive:
        archive.writestr("SystemStructure.ssd", ssd)
        for fmu in {Path(fmus[model]) for model in system.components.values()}:
            archive.write(fmu, f"resources/{fmu.name}")
        if system.system_parameters:
            variables = {name: system.system_parameter(name) for name in system.system_parameters}
            archive.writestr(
                system.start_file(), ssv_bytes(system.start_set, {n: v.start for n, v in variables.items()}, variables)
            )
        for component, (name, values) in system.parameter_sets.items():
            variables = {v.name: v for v in MODELS[system.components[component]].parameters}
            archive.writestr(system.parameter_file(component), ssv_bytes(name, values, variables))
    return path


def write_one_wheel_braking(out: Path, fmus: dict, friction: str, variant: str = "", road: tuple | None = None) -> Path:
    """`out/OneWheelBraking-<friction>[-<road>][-<variant>].ssp` (system `OneWheelBraking_<friction>[_<road>][_<variant>]`)
    from the built FMUs {model name: path}; road = (name, {parameter: value}) binds a parameter set to the tire."""
    system = one_wheel_braking(friction)
    road_name = road[0] if road else ""
    suffix = "_".join(filter(None, (road_name.replace("-", "_"), variant)))
    system = dataclasses.replace(
        system,
        name="_".join(filter(None, (system.name, suffix))),
        parameter_sets={"tire": (f"{road_name}-{friction}", road[1])} if road else {},
    )
    stem = "-".join(filter(None, ("OneWheelBraking", friction, road_name, variant)))
    return write_ssp(out / f"{stem}.ssp", system, fmus)


def write_vehicle_braking(out: Path, fmus: dict, tire: str, abs_control: bool, variant: str = "") -> Path:
    """`out/VehicleBraking-<tire>[-ABS][-<variant>].ssp` from the built FMUs {model name: path}."""
    system = vehicle_braking(tire, abs_control)
    if variant:
        system = dataclasses.replace(system, name=f"{system.name}_{variant}")
    stem = "-".join(filter(None, ("VehicleBraking", tire, "ABS" if abs_control else "", variant)))
    return write_ssp(out / f"{stem}.ssp", system, fmus)
