"""SSP 1.0 parameter sets (.ssv, SystemStructureParameterValues): written from and read into
{name: value} with the units of the FMU declarations (values read in another unit of the file's
Units block are converted to SI, the FMUs' units; the dimension is not checked).  A file that is
not a parameter set raises ParameterSetError: one line naming the file and the line."""

import math
from pathlib import Path

from lxml import etree

from ..errors import TirefrictionError
from ..fmi.model_description import UNIT_BASES

SSV = "http://ssp-standard.org/SSP1/SystemStructureParameterValues"
SSC = "http://ssp-standard.org/SSP1/SystemStructureCommon"
NAMESPACES = {"ssv": SSV, "ssc": SSC}


class ParameterSetError(TirefrictionError, ValueError):
    """A malformed parameter set (the message names the file and the line)."""


def parameter_set(name: str, values: dict, variables: dict, description: str = "") -> etree._Element:
    """<ssv:ParameterSet> of values {name: number}; variables {name: interface Variable} give the
    type and unit of each."""
    root = etree.Element(f"{{{SSV}}}ParameterSet", nsmap=NAMESPACES, version="1.0", name=name)
    if description:
        root.set("description", description)
    parameters = etree.SubElement(root, f"{{{SSV}}}Parameters")
    units = set()
    for key, value in values.items():
        variable = variables[key]
        parameter = etree.SubElement(parameters, f"{{{SSV}}}Parameter", name=key)
        if variable.type == "Integer":
            etree.SubElement(parameter, f"{{{SSV}}}Integer", value=str(int(value)))
        else:
            typed = etree.SubElement(parameter, f"{{{SSV}}}Real", value=repr(float(value)))
            if variable.unit != "1":
                typed.set("unit", variable.unit)
                units.add(variable.unit)
    if units:
        block = etree.SubElement(root, f"{{{SSV}}}Units")
        for unit in sorted(units):
            etree.SubElement(
                etree.SubElement(block, f"{{{SSC}}}Unit", name=unit), f"{{{SSC}}}BaseUnit", UNIT_BASES[unit]
            )
    return root


def write_ssv(path: Path, name: str, values: dict, variables: dict, description: str = "") -> Path:
    """path (.ssv) holding the parameter set (see parameter_set)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_bytes(ssv_bytes(name, values, variables, description))
    return path


def ssv_bytes(name: str, values: dict, variables: dict, description: str = "") -> bytes:
    return etree.tostring(
        parameter_set(name, values, variables, description), xml_declaration=True, encoding="UTF-8", pretty_print=True
    )


def parameters_of(root: etree._Element, where: str) -> dict:
    """{name: value} of an <ssv:ParameterSet> element (Real as float, Integer as int)."""
    if root.tag != f"{{{SSV}}}ParameterSet":
        raise ParameterSetError(
            f"{where}:{root.sourceline}: <{etree.QName(root).localname}> is not an ssv:ParameterSet (SSP 1.0)"
        )
    units = {
        unit.get("name"): unit.find("ssc:BaseUnit", NAMESPACES)
        for unit in root.iterfind("ssv:Units/ssc:Unit", NAMESPACES)
    }
    values = {}
    for parameter in root.iterfind("ssv:Parameters/ssv:Parameter", NAMESPACES):
        name, line = parameter.get("name"), parameter.sourceline
        typed = [child for child in parameter if etree.QName(child).localname in ("Real", "Integer")]
        if not name or len(typed) != 1 or typed[0].get("value") is None:
            raise ParameterSetError(f"{where}:{line}: a Parameter needs a name and one Real or Integer value")
        kind, text = etree.QName(typed[0]).localname, typed[0].get("value")
        try:
            value = int(text) if kind == "Integer" else float(text)
        except ValueError:
            raise ParameterSetError(f"{where}:{line}: {name} = {text!r} is not a {kind}") from None
        if not math.isfinite(value):
            raise ParameterSetError(f"{where}:{line}: {name} = {text!r} must be finite")
        unit = typed[0].get("unit")
        if kind == "Real" and unit is not None:
            value = _in_si(value, unit, units, f"{where}:{line}: {name}")
        if name in values:
            raise ParameterSetError(f"{where}:{line}: {name} is given twice")
        values[name] = value
    return values


def _in_si(value: float, unit: str, units: dict, where: str) -> float:
    """value [unit] in the coherent SI unit of its dimension (the FMUs' units): value*factor + offset
    of the file's ssc:Unit definition; a unit the file does not define must be one of the FMUs'."""
    base = units.get(unit)
    if base is None:
        if unit in UNIT_BASES:
            return value
        raise ParameterSetError(f"{where}: unit {unit!r} is defined neither in the file's Units nor by the FMUs")
    try:
        return value * float(base.get("factor", "1")) + float(base.get("offset", "0"))
    except ValueError:
        raise ParameterSetError(f"{where}: unit {unit!r} has a factor or offset that is not a number") from None


def read_ssv(path, data: bytes | None = None) -> dict:
    """{name: value} of a .ssv file (or of its bytes, with path naming them in messages)."""
    try:
        root = etree.fromstring(data if data is not None else Path(path).read_bytes())
    except OSError as error:
        raise ParameterSetError(f"{path}: cannot read ({error.strerror})") from None
    except etree.XMLSyntaxError as error:
        raise ParameterSetError(f"{path}:{error.lineno}: not XML ({error.msg})") from None
    return parameters_of(root, str(path))
