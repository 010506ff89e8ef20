"""A composed system exported as one FMU with fmpy's container_fmu (FMI 2.0, Jacobi master inside).

fmpy 0.3.32 writes the type of FMI 2.0 connections as "Real" where its container binary expects
"Float64" (it maps the names for variables, not for connections), so instantiation fails with
"unknown variant `Real`".  write_container_fmu rewrites the connection types in the generated
resources/container.json; fmpy's installed files are not touched.  fmpy also ships the container
binary for every platform it has: only those of the platforms that every inner FMU has are kept.
"""

import json
import tempfile
import zipfile
from pathlib import Path

from fmpy import read_model_description
from fmpy.container_fmu.cli import create_container_fmu
from fmpy.container_fmu.config import Component, Configuration, Connection
from fmpy.model_description import CoSimulation, DefaultExperiment, ModelDescription, ModelVariable, Unknown
from lxml import etree

from .ssp import NAMESPACES
from .ssp_reader import CosimulationFileError, read_system
from .system import CosimulationError

_FMI3_TYPE_NAMES = {"Real": "Float64", "Integer": "Int32", "Boolean": "Boolean"}
CONTAINER_PLATFORMS = {"linux64", "win64", "darwin64"}  # the FMI 2.0 platforms of fmpy 0.3.32's container binaries


def write_container_fmu(ssp: Path, out: Path, step: float) -> Path:
    """The SSP's system as one FMU at out, stepping its components with a fixed step [s] from the
    SSP's DefaultExperiment.  It exposes every component output as an output, every input that no
    connection drives as an input and every parameter as a parameter, each named
    "<component>.<variable>"; a parameter starts at the SSP's bound value, else at its FMU's start."""
    with tempfile.TemporaryDirectory() as work:
        work = Path(work)
        try:
            system = read_system(ssp)
            with zipfile.ZipFile(ssp) as archive:
                archive.extractall(work / "ssp")
                experiment = etree.fromstring(archive.read("SystemStructure.ssd")).find(
                    "ssd:DefaultExperiment", NAMESPACES
                )
        except CosimulationFileError as error:  # it names the file and line
            raise CosimulationError(str(error)) from None
        components, variables = {}, {}
        for name, source in system.elements:
            fmu = work / "ssp" / source
            description = read_model_description(str(fmu))
            components[name] = Component(name=name, filename=fmu, modelDescription=description)
            variables[name] = {v.name: v for v in description.modelVariables}
        platforms = set.intersection(*(_platforms(c.filename) for c in components.values())) & CONTAINER_PLATFORMS
        if not platforms:
            raise CosimulationError(
                f"{ssp}: its FMUs have no platform in common that fmpy's container has a "
                f"binary for ({', '.join(sorted(CONTAINER_PLATFORMS))})"
            )
        connected = {end for _, end in system.connections}
        mappings, exposed = {}, {}  # {container variable: [(component, its variable)]}, {(component, name): variable}
        for name, component_variables in variables.items():
            for variable in component_variables.values():
                if variable.causality == "input" and (name, variable.name) in connected:
                    continue
                container_variable = _exposed(name, variable, system.parameters.get(f"{name}.{variable.name}"))
                if container_variable is not None:
                    mappings[container_variable] = [(components[name], variable)]
                    exposed[name, variable.name] = container_variable
        units = {u.name: u for c in components.values() for u in c.modelDescription.unitDefinitions}
        # an output feeds through from the inputs of its own component that its FMU declares (all
        # of them where it declares none); the other components see it one step later
        outputs = [
            Unknown(
                variable=exposed[name, unknown.variable.name],
                dependencies=[
                    exposed[name, v.name]
                    for v in component.modelDescription.modelVariables
                    if v.causality == "input"
                    and (name, v.name) in exposed
                    and (unknown.dependencies is None or v in unknown.dependencies)
                ],
            )
            for name, component in components.items()
            for unknown in component.modelDescription.outputs
        ]
        description = ModelDescription(
            fmiVersion="2.0",
            modelName=system.name,
            instantiationToken="",
            defaultExperiment=_default_experiment(experiment, step),
            coSimulation=CoSimulation(fixedInternalStepSize=step),
            unitDefinitions=[units[u] for u in sorted(units)],
            modelVariables=[ModelVariable(type="Real", variability="continuous", causality="independent", name="time")]
            + list(mappings),
        )
        description.outputs = outputs
        description.initialUnknowns = [Unknown(variable=unknown.variable) for unknown in outputs]
        connections = [
            Connection(components[start], [variables[start][output]], components[end], [variables[end][input_]])
            for (start, output), (end, input_) in system.connections
        ]
        configuration = Configuration(
            parallelDoStep=False,
            modelDescription=description,
            components=list(components.values()),
            connections=connections,
            variableMappings=mappings,
        )
        build = work / "container"
        build.mkdir()
        create_container_fmu(configuration, build, work / "container.fmu")
        out.parent.mkdir(parents=True, exist_ok=True)
        _fix_container(work / "container.fmu", out, platforms)
    return out


def _exposed(component: str, variable: ModelVariable, bound) -> ModelVariable:
    """The container's variable "<component>.<name>" of a component's output, input or parameter
    (None for other variables), with the component's type, unit, bounds and description; a
    parameter's start is the SSP's bound value if it binds one, else the component's start."""
    if variable.causality not in ("output", "input", "parameter"):
        return None
    exposed = ModelVariable(
        type=variable.type,
        variability=variable.variability,
        causality=variable.causality,
        initial={"output": "calculated", "parameter": "exact"}.get(variable.causality),
        name=f"{component}.{variable.name}",
    )
    exposed.description = variable.description
    for attribute in ("unit", "min", "max", "nominal"):
        setattr(exposed, attribute, getattr(variable, attribute))
    if variable.causality != "output":  # an output is calculated (by its component)
        exposed.start = variable.start if bound is None else _literal(bound)
    return exposed


def _literal(value) -> str:
    """An SSP value as FMI start attribute text (the container binary parses it too)."""
    if isinstance(value, bool):
        return "true" if value else "false"
    return repr(value)


def _default_experiment(experiment, step: float) -> DefaultExperiment:
    """The SSP's DefaultExperiment (start and stop time, either may be missing) with the step [s]."""
    times = {} if experiment is None else {k: experiment.get(k) for k in ("startTime", "stopTime") if experiment.get(k)}
    return DefaultExperiment(**times, stepSize=repr(step))


def _platforms(fmu: Path) -> set:
    """The FMI 2.0 platforms (linux64, win64, ...) that an FMU has a binary for."""
    with zipfile.ZipFile(fmu) as archive:
        parts = [name.replace("\\", "/").split("/") for name in archive.namelist()]
    return {p[1] for p in parts if len(p) > 2 and p[0] == "binaries" and p[2]}


def _fix_container(source: Path, destination: Path, platforms: set):
    """Copy the FMU with FMI 3 type names for the connections in resources/container.json and the
    container binaries of the given platforms only."""
    with zipfile.ZipFile(source) as original, zipfile.ZipFile(destination, "w", zipfile.ZIP_DEFLATED) as fixed:
        for item in original.infolist():
            name = item.filename.replace("\\", "/")
            if name.startswith("binaries/") and name.split("/")[1] not in platforms:
                continue
            data = original.read(item.filename)
            if name == "resources/container.json":
                configuration = json.loads(data)
                for connection in configuration["connections"]:
                    connection["variableType"] = _FMI3_TYPE_NAMES.get(
                        connection["variableType"], connection["variableType"]
                    )
                data = json.dumps(configuration, indent=4).encode()
            fixed.writestr(item, data)
