"""modelDescription.xml (FMI 2.0 Co-Simulation) generated from the interface declarations."""

import uuid
from datetime import datetime, timezone
from xml.etree.ElementTree import Element, SubElement

from .. import __version__
from .variables import FMUModel

# SI base-unit exponents of every unit the interface uses
UNIT_BASES = {
    "m": {"m": "1"},
    "m/s": {"m": "1", "s": "-1"},
    "rad/s": {"rad": "1", "s": "-1"},
    "N": {"kg": "1", "m": "1", "s": "-2"},
    "1/m": {"m": "-1"},
    "s/m": {"s": "1", "m": "-1"},
    "s": {"s": "1"},
    "kg": {"kg": "1"},
    "m/s2": {"m": "1", "s": "-2"},
    "N.m": {"kg": "1", "m": "2", "s": "-2"},
    "kg.m2": {"kg": "1", "m": "2"},
    "rad": {"rad": "1"},
    "N/m": {"kg": "1", "s": "-2"},
    "Pa": {"kg": "1", "m": "-1", "s": "-2"},
    "N.s/m": {"kg": "1", "s": "-1"},
    "N.s2/m2": {"kg": "1", "m": "-1"},
    "N.m/s": {"kg": "1", "m": "2", "s": "-3"},
}

LOG_CATEGORIES = {
    "logStatusWarning": "Warnings (e.g. negative normal load)",
    "logStatusDiscard": "Messages with status fmi2Discard (refused steps: non-finite input, bad step size)",
    "logStatusError": "Messages with status fmi2Error (invalid parameters)",
    "logStatusFatal": "Messages with status fmi2Fatal",
    "logAll": "All messages",
}


def _xml_number(value) -> str:
    return repr(value) if isinstance(value, float) else str(value)


def model_description(model: FMUModel, generation_tool: str, source_files: tuple = (), **cosimulation) -> Element:
    """The <fmiModelDescription> element.

    source_files: the C sources of a native FMU (<SourceFiles>, relative to sources/);
    cosimulation: extra <CoSimulation> attributes.
    """
    variables = model.variables
    guid = uuid.uuid5(
        uuid.NAMESPACE_URL,
        f"tirefriction/{__version__}/{model.name}/{generation_tool}/"
        + repr([(v.name, v.causality, v.start, v.min, v.max) for v in variables]),
    )
    root = Element(
        "fmiModelDescription",
        {
            "fmiVersion": "2.0",
            "modelName": model.name,
            "guid": f"{{{guid}}}",
            "description": model.description,
            "version": __version__,
            "generationTool": generation_tool,
            "generationDateAndTime": datetime.now(timezone.utc).isoformat(timespec="seconds"),
            "variableNamingConvention": "structured",
            "numberOfEventIndicators": "0",
        },
    )
    capabilities = SubElement(
        root,
        "CoSimulation",
        {
            "modelIdentifier": model.name,
            "canHandleVariableCommunicationStepSize": "true",
            "canGetAndSetFMUstate": "true",
            "canSerializeFMUstate": "true",
            "canNotUseMemoryManagementFunctions": "true",
            **cosimulation,
        },
    )
    if source_files:
        files = SubElement(capabilities, "SourceFiles")
        for name in source_files:
            SubElement(files, "File", name=name)

    units = SubElement(root, "UnitDefinitions")
    for unit in sorted({v.unit for v in variables if v.unit != "1"}):
        SubElement(SubElement(units, "Unit", name=unit), "BaseUnit", UNIT_BASES[unit])

    categories = SubElement(root, "LogCategories")
    for name, description in LOG_CATEGORIES.items():
        SubElement(categories, "Category", name=name, description=description)

    SubElement(root, "DefaultExperiment", startTime="0.0", stopTime="1.0", stepSize="0.001")

    scalars = SubElement(root, "ModelVariables")
    for reference, v in enumerate(variables):
        attributes = {
            "name": v.name,
            "valueReference": str(reference),
            "description": v.description,
            "causality": v.causality,
            "variability": v.variability,
        }
        if v.causality == "parameter":
            attributes["initial"] = "exact"
        elif v.causality == "output":
            attributes["initial"] = "calculated"
        scalar = SubElement(scalars, "ScalarVariable", attributes)
        typed = {}
        if v.type == "Real" and v.unit != "1":
            typed["unit"] = v.unit
        if v.min is not None:
            typed["min"] = _xml_number(v.min)
        if v.max is not None:
            typed["max"] = _xml_number(v.max)
        if v.causality != "output":
            typed["start"] = _xml_number(v.start)
        SubElement(scalar, v.type, typed)

    # Outputs are values of the last completed step: none feeds through from an input.  In
    # initialization mode they depend on the knowns (inputs, parameters) the model declares.
    index = {v.name: str(reference + 1) for reference, v in enumerate(variables)}
    structure = SubElement(root, "ModelStructure")
    outputs = SubElement(structure, "Outputs")
    initial = SubElement(structure, "InitialUnknowns")
    for v in model.outputs:
        SubElement(outputs, "Unknown", index=index[v.name], dependencies="")
        knowns = sorted(model.initial_dependencies[v.name], key=lambda name: int(index[name]))
        SubElement(initial, "Unknown", index=index[v.name], dependencies=" ".join(index[k] for k in knowns))
    return root
