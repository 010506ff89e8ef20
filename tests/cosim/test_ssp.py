"""The SSP files build_fmu.py writes, checked by a third party's reader and the standard's schema."""

import copy
import os
import shutil
import zipfile
from pathlib import Path

import pytest
from lxml import etree

from tirefriction.cosim.ssp import NAMESPACES, OMS, SSC, SSD
from tirefriction.cosim.ssp_reader import CosimulationFileError, read_system
from tirefriction.cosim.ssv import read_ssv
from tirefriction.cosim.systems import BRAKE_SET, IDENTIFIER, SystemDeclaration, one_wheel_braking, vehicle_braking
from tirefriction.fmi.interface import FRICTION_MODELS
from tirefriction.models.vehicle import CORNERS
from tirefriction.scenarios import FRONT_SHARE, T_PEDAL, V0_VEHICLE, VEHICLE_STOP_TIME

pyssp = pytest.importorskip("pyssp_standard.ssd", reason="pyssp-standard (the test extra) is not installed")


def ssp_files(dist):
    """Every system built, per backend: a one-wheel system per friction model and the one with a road
    preset bound; the vehicle on each tire and each corner module, with and without ABS."""
    files = sorted((dist / "ssp").glob("*.ssp")) + sorted((dist / "ssp" / "roads").glob("*.ssp"))
    per_backend = len(FRICTION_MODELS) + 1 + 4 * len(FRICTION_MODELS)
    assert len(files) == 2 * per_backend or (not (dist / "native").is_dir() and len(files) == per_backend)
    return files


def extracted_ssd(ssp, tmp_path):
    with zipfile.ZipFile(ssp) as archive:
        path = tmp_path / f"{ssp.stem}.ssd"
        path.write_bytes(archive.read("SystemStructure.ssd"))
    return path


def test_every_ssp_is_schema_valid_with_the_standard_prefixes(dist, tmp_path):
    for ssp in ssp_files(dist):
        path = extracted_ssd(ssp, tmp_path)
        with pyssp.SSD(path) as ssd:
            ssd.__check_compliance__()  # the SSP 1.0 XSD shipped by pyssp-standard (xmlschema)
            assert ssd.version == "1.0"
            assert IDENTIFIER.match(ssd.name) and IDENTIFIER.match(ssd.system.name), ssp.name
            assert ssd.check_connections(unconnected_inputs=False, connector_not_in_system=True) == []
            assert float(ssd.default_experiment.stop_time) == (VEHICLE_STOP_TIME if "Vehicle" in ssp.name else 2.0)
        # the literal names libcosim, ecos and OMSimulator look up
        text = path.read_text()
        assert text.count("<ssd:SystemStructureDescription ") == 1 and "<ssd:System " in text
        assert f'xmlns:ssd="{SSD}"' in text and f'xmlns:ssc="{SSC}"' in text
        assert "ns0:" not in text and "ns1:" not in text


@pytest.mark.parametrize(
    "stem, declaration",
    [
        ("OneWheelBraking-LuGreLumped", one_wheel_braking("LuGreLumped")),
        ("VehicleBraking-LuGreLumped-ABS", vehicle_braking("LuGreLumped", True)),
        ("VehicleBraking-MagicFormulaCorner", vehicle_braking("MagicFormulaCorner", False)),
    ],
)
def test_the_system_is_what_the_declaration_says(dist, tmp_path, stem, declaration):
    with pyssp.SSD(extracted_ssd(dist / "ssp" / f"{stem}.ssp", tmp_path)) as ssd:
        assert ssd.name == declaration.name
        assert [e.name for e in ssd.system.elements] == list(declaration.components)
        links = {
            (f"{c.start_element}.{c.start_connector}", f"{c.end_element}.{c.end_connector}") for c in ssd.connections()
        }
        assert links == set(declaration.connections)
        if stem.startswith("OneWheel"):  # every output and every connected input is a connector, not T_drive
            wheel = {c.name: c.kind for c in next(e for e in ssd.system.elements if e.name == "wheel").connectors}
            assert wheel == {"F": "input", "T_brake": "input", "v": "output", "omega": "output", "Fn": "output"}


def test_the_vehicle_systems_brake_70_30_and_bind_the_brake_sets(dist):
    system = read_system(dist / "ssp" / "VehicleBraking-LuGreDistributedCorner-ABS.ssp")
    front, rear = system.parameters["brake_front.T_max"], system.parameters["brake_rear.T_max"]
    assert front / (front + rear) == pytest.approx(FRONT_SHARE, rel=1e-15)
    assert 2 * (front + rear) == pytest.approx(T_PEDAL, rel=1e-15)


def test_names_that_are_not_identifiers_are_refused():
    with pytest.raises(ValueError, match="'One-Wheel' is not an identifier"):
        SystemDeclaration("One-Wheel", {"wheel": "OneWheel"}, ())


@pytest.mark.parametrize("tire, wheel", [("LuGreLumped", "wheel"), ("MagicFormulaCorner", "corner")])
def test_the_car_has_one_initial_speed_bound_to_the_system_the_body_and_every_wheel(dist, tmp_path, tire, wheel):
    """The system's parameter connector v0 and one .ssv with its value, bound to the system and to
    each component that starts at it; the reader maps system.v0 to exactly those."""
    ssp = dist / "ssp" / f"VehicleBraking-{tire}-ABS.ssp"
    declaration = vehicle_braking(tire, True)
    system = read_system(ssp)
    targets = {"vehicle"} | {f"{wheel}_{c}" for c in CORNERS}
    assert set(declaration.system_parameters["v0"]) == targets
    assert {component for component, _ in system.system_parameters["v0"]} == targets
    assert {name for _, name in system.system_parameters["v0"]} == {"v0"}
    assert system.parameters["system.v0"] == V0_VEHICLE
    assert all(system.parameters[f"{t}.v0"] == V0_VEHICLE for t in targets)
    root = etree.parse(str(extracted_ssd(ssp, tmp_path)))
    structure = root.find("ssd:System", NAMESPACES)
    assert [(c.get("name"), c.get("kind")) for c in structure.iterfind("ssd:Connectors/ssd:Connector", NAMESPACES)] == [
        ("v0", "parameter")
    ]
    start = declaration.start_file()
    binding = f"ssd:ParameterBindings/ssd:ParameterBinding[@source='{start}']"
    assert structure.find(binding, NAMESPACES) is not None
    assert {
        e.get("name")
        for e in structure.iterfind("ssd:Elements/ssd:Component", NAMESPACES)
        if e.find(binding, NAMESPACES) is not None
    } == targets
    with zipfile.ZipFile(ssp) as archive:  # one value, and the car's one set name (ecos applies sets by name)
        assert read_ssv(start, archive.read(start)) == {"v0": V0_VEHICLE}
        assert etree.fromstring(archive.read(start)).get("name") == BRAKE_SET


def test_a_connection_of_the_systems_own_connectors_is_refused_with_its_line(dist, tmp_path):
    ssp = dist / "ssp" / "VehicleBraking-LuGreLumped.ssp"
    text = (
        extracted_ssd(ssp, tmp_path)
        .read_text()
        .replace(
            "</ssd:Connections>",
            '<ssd:Connection startConnector="v0" endElement="vehicle" endConnector="v0"/></ssd:Connections>',
        )
    )
    changed = tmp_path / "changed.ssp"
    with zipfile.ZipFile(ssp) as source, zipfile.ZipFile(changed, "w") as copy:
        for item in source.infolist():
            copy.writestr(item, text if item.filename == "SystemStructure.ssd" else source.read(item.filename))
    with pytest.raises(CosimulationFileError, match=r"SystemStructure.ssd:\d+: a connection to the system's own"):
        read_system(changed)


def oms_schema():
    """OMSimulator's oms.xsd: $TIREFRICTION_OMS_XSD or the schema of an OMSimulator on the PATH (its
    license, OSMC-PL/AGPL-3.0, keeps it out of this repository), or None."""
    candidates = [os.environ.get("TIREFRICTION_OMS_XSD", "")]
    program = shutil.which("OMSimulator")
    if program:
        prefix = Path(program).resolve().parents[1]
        candidates += [
            prefix / "share" / "OMSimulator" / "schema" / "oms.xsd",
            *sorted(prefix.glob("lib/*/OMSimulator/schema/oms.xsd")),
        ]
    return next((Path(c) for c in candidates if c and Path(c).is_file()), None)


def oms_information(ssp, tmp_path) -> dict:
    """{parent: [oms:SimulationInformation]} of the annotations on the root system and the default experiment."""
    root = etree.parse(str(extracted_ssd(ssp, tmp_path)))
    path = "ssd:Annotations/ssc:Annotation[@type='org.openmodelica']/oms:Annotations/oms:SimulationInformation"
    return {
        parent: root.find(parent, NAMESPACES).findall(path, dict(NAMESPACES, oms=OMS))
        for parent in ("ssd:System", "ssd:DefaultExperiment")
    }


def test_every_system_carries_omsimulators_fixed_step_master(dist, tmp_path):
    """OMSimulator's command line takes the system type from the root system's
    oms:SimulationInformation (the SSP schema accepts the annotation: checked above for every file)."""
    for ssp in ssp_files(dist):
        for parent, found in oms_information(ssp, tmp_path).items():
            assert len(found) == 1, (ssp.name, parent)
            master = found[0].find("oms:FixedStepMaster", {"oms": OMS})
            assert float(master.get("stepSize")) > 0.0 and float(master.get("relativeTolerance")) > 0.0


def test_the_omsimulator_annotation_is_valid_against_oms_xsd(dist, tmp_path):
    schema = oms_schema()
    if schema is None:
        pytest.skip("OMSimulator's oms.xsd not found (install OMSimulator or set TIREFRICTION_OMS_XSD)")
    validator = etree.XMLSchema(etree.parse(str(schema)))
    for ssp in ssp_files(dist):
        for found in oms_information(ssp, tmp_path).values():
            validator.assertValid(etree.ElementTree(copy.deepcopy(found[0])))


def test_a_system_parameter_needs_the_parameter_in_each_of_its_components():
    with pytest.raises(
        ValueError, match="system parameter v0: 'brake' is not a declared component with a parameter v0"
    ):
        SystemDeclaration(
            "S", {"brake": "BrakeTorque", "wheel": "Wheel"}, (), system_parameters={"v0": ("wheel", "brake")}
        )
