"""SSP files read back: the system of an SSP (read_system: its elements, connections and resolved
parameter bindings) and its components' variables, without loading the FMUs."""

import io
import posixpath
import zipfile
from pathlib import Path
from typing import NamedTuple

from fmpy import read_model_description
from lxml import etree

from ..errors import TirefrictionError
from .ssp import NAMESPACES
from .ssv import SSV, ParameterSetError, parameters_of
from .systems import SYSTEM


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
    raise CosimulationFileError(
        f"{ssp}: SystemStructure.ssd:{line}: parameter binding source {source!r} is neither in the SSP nor beside it"
    )


class CosimulationFileError(TirefrictionError, ValueError):
    """An SSP file that cannot be read (one line naming the file and, where known, the line)."""


def _bound_values(archive: zipfile.ZipFile, ssp: Path, element: etree._Element, sources: dict | None = None) -> dict:
    """{name: value} of an element's ParameterBindings, later ones winning, each binding's prefix
    prepended to the names of its source (SSP 1.0); sources, if given, gets {source: {names}} of
    the bindings with a source file."""
    values = {}
    for binding in element.iterfind("ssd:ParameterBindings/ssd:ParameterBinding", NAMESPACES):
        prefix = binding.get("prefix") or ""
        unsupported = [
            what
            for what, found in (
                ('sourceBase="component"', binding.get("sourceBase") == "component"),
                ("a ParameterMapping", binding.find("ssd:ParameterMapping", NAMESPACES) is not None),
            )
            if found
        ]
        if unsupported:
            raise CosimulationFileError(
                f"{ssp}: SystemStructure.ssd:{binding.sourceline}: parameter binding with "
                f"{unsupported[0]}: not supported"
            )
        sets = [
            (f"{ssp}: SystemStructure.ssd", s)
            for s in binding.iterfind(f"ssd:ParameterValues/{{{SSV}}}ParameterSet", NAMESPACES)
        ]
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
            parameters = {
                f"{c.get('name')}.{name}": value
                for c in components
                for name, value in _bound_values(archive, path, c, bound[c.get("name")]).items()
            }
            own = [
                c.get("name") for c in system.iterfind("ssd:Connectors/ssd:Connector[@kind='parameter']", NAMESPACES)
            ]
            system_sources = {}
            # a system's bindings take precedence (SSP 1.0); its own parameters' values as "system.<name>"
            parameters.update(
                {
                    f"{SYSTEM}.{k}" if k in own else k: v
                    for k, v in _bound_values(archive, path, system, system_sources).items()
                }
            )
            system_parameters = {
                name: [
                    (component, name)
                    for component, sources in bound.items()
                    if any(
                        name in names and name in system_sources.get(source, ()) for source, names in sources.items()
                    )
                ]
                for name in own
            }
            if system_parameters and SYSTEM in bound:
                raise CosimulationFileError(
                    f"{path}: a component named {SYSTEM!r} beside system parameters "
                    f"(addressed as {SYSTEM}.<name>): rename the component"
                )
            connections = [
                ((c.get("startElement"), c.get("startConnector")), (c.get("endElement"), c.get("endConnector")))
                for c in system.iterfind("ssd:Connections/ssd:Connection", NAMESPACES)
            ]
            outside = next(
                (
                    c
                    for c in system.iterfind("ssd:Connections/ssd:Connection", NAMESPACES)
                    if c.get("startElement") is None or c.get("endElement") is None
                ),
                None,
            )
            if outside is not None:
                raise CosimulationFileError(
                    f"{path}: SystemStructure.ssd:{outside.sourceline}: a connection to the "
                    "system's own connectors: not supported"
                )
    except (CosimulationFileError, ParameterSetError) as error:  # they name the file and line
        raise CosimulationFileError(str(error)) from None
    except Exception as error:  # zip, XML and schema errors (fmpy's check raises Exception with the schema's messages)
        raise CosimulationFileError(f"{path}: not a valid SSP ({' '.join(str(error).split())})") from error
    return SystemFile(root.get("name") or path.stem, elements, connections, parameters, system_parameters)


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
            components[name] = (
                description.modelName,
                {
                    v.name: "connected input" if (name, v.name) in connected else v.causality
                    for v in description.modelVariables
                },
            )
    return components


def settable_variables(ssp) -> dict:
    """{component: (model name, sorted names of its parameters and unconnected inputs)}: what a
    --set, a parameter set or a sweep may give a value (System._initialize accepts the same), and
    the system's own parameters as the component SYSTEM."""
    settable = {
        name: (model, sorted(v for v, causality in variables.items() if causality in ("parameter", "input")))
        for name, (model, variables) in component_variables(ssp).items()
    }
    system_parameters = read_system(Path(ssp)).system_parameters
    if system_parameters:
        settable[SYSTEM] = ("the system", sorted(system_parameters))
    return settable


def component_parameters(ssp) -> dict:
    """{component: (model name, names of its parameters)} of an SSP's components."""
    return {
        name: (model, {v for v, causality in variables.items() if causality == "parameter"})
        for name, (model, variables) in component_variables(ssp).items()
    }


def component_of(ssp, parameters: dict, where: str, component: str | None = None) -> str:
    """The component a parameter set applies to: the one named (checked to have every parameter
    of the set), or else the one component of the SSP that has them all."""
    components = component_parameters(ssp)
    listing = ", ".join(f"{name} ({model})" for name, (model, _) in components.items())
    if component is not None:
        if component not in components:
            raise CosimulationFileError(
                f"{where}: no component {component!r} in {Path(ssp).name} (components: {listing})"
            )
        model, names = components[component]
        unknown = sorted(set(parameters) - names)
        if unknown:
            verb = "is not a parameter" if len(unknown) == 1 else "are not parameters"
            raise CosimulationFileError(
                f"{where}: {', '.join(unknown)} {verb} of {component} ({model}): a set for another model?"
            )
        return component
    matching = [name for name, (_, names) in components.items() if set(parameters) <= names]
    if len(matching) != 1:
        which = "no component" if not matching else "the components " + ", ".join(matching)
        raise CosimulationFileError(
            f"{where}: {which} of {Path(ssp).name} {'has' if not matching else 'have'} every "
            f"parameter of the set (components: {listing}); name one with --parameters "
            "COMPONENT=FILE if the set is for its model"
        )
    return matching[0]
