"""Writing SSP 1.0 files (System Structure and Parameterization) of composed FMUs."""
import zipfile
from pathlib import Path
from xml.etree.ElementTree import Element, SubElement, tostring

from fmpy import read_model_description

SSD = "http://ssp-standard.org/SSP1/SystemStructureDescription"
SSC = "http://ssp-standard.org/SSP1/SystemStructureCommon"

ONE_WHEEL_BRAKING_CONNECTIONS = (
    ("brake.T_brake", "wheel.T_brake"),
    ("wheel.v", "tire.v"), ("wheel.omega", "tire.omega"), ("wheel.Fn", "tire.Fn"),
    ("tire.F_mean", "wheel.F"),
)


def write_ssp(path: Path, name: str, components: dict, connections, stop_time: float = 2.0) -> Path:
    """An SSP with the FMUs {component name: FMU path} under resources/ and the connections
    [("component.output", "component.input"), ...].  Every output and every connected input is
    a connector: fmpy 0.3.32's get_connections feeds an unconnected input connector from the
    previous connection it resolved (it would drive wheel.T_drive with tire.F_mean)."""
    connected = {end for _, end in connections}
    root = Element(f"{{{SSD}}}SystemStructureDescription", version="1.0", name=name)
    system = SubElement(root, f"{{{SSD}}}System", name=name)
    elements = SubElement(system, f"{{{SSD}}}Elements")
    for component, fmu in components.items():
        element = SubElement(elements, f"{{{SSD}}}Component", name=component,
                             type="application/x-fmu-sharedlibrary", source=f"resources/{Path(fmu).name}")
        connectors = SubElement(element, f"{{{SSD}}}Connectors")
        for variable in read_model_description(str(fmu)).modelVariables:
            if variable.causality == "output" or f"{component}.{variable.name}" in connected:
                connector = SubElement(connectors, f"{{{SSD}}}Connector", name=variable.name,
                                       kind=variable.causality)
                SubElement(connector, f"{{{SSC}}}{variable.type}")
    links = SubElement(system, f"{{{SSD}}}Connections")
    for start, end in connections:
        (start_element, start_connector), (end_element, end_connector) = start.split("."), end.split(".")
        SubElement(links, f"{{{SSD}}}Connection", startElement=start_element, startConnector=start_connector,
                   endElement=end_element, endConnector=end_connector)
    SubElement(root, f"{{{SSD}}}DefaultExperiment", startTime="0.0", stopTime=repr(stop_time))
    path.parent.mkdir(parents=True, exist_ok=True)
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as archive:
        archive.writestr("SystemStructure.ssd", tostring(root, encoding="unicode", xml_declaration=True))
        for fmu in {Path(f) for f in components.values()}:
            archive.write(fmu, f"resources/{fmu.name}")
    return path


def write_one_wheel_braking(out: Path, fmus: dict, friction: str, suffix: str = "") -> Path:
    """out/OneWheelBraking-<friction><suffix>.ssp from the built FMUs {name: path}."""
    name = f"OneWheelBraking-{friction}{suffix}"
    return write_ssp(out / f"{name}.ssp", name,
                     {"brake": fmus["BrakeTorque"], "wheel": fmus["OneWheel"], "tire": fmus[friction]},
                     ONE_WHEEL_BRAKING_CONNECTIONS)
