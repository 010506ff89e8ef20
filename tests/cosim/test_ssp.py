"""The SSP files build_fmu.py writes, checked by a third party's reader and the standard's schema."""
import zipfile

import pytest

from tirefriction.cosim.ssp import (FRONT_SHARE, IDENTIFIER, SSC, SSD, T_PEDAL, VEHICLE_STOP_TIME, SystemDeclaration,
                                    one_wheel_braking, read_system, vehicle_braking)
from tirefriction.fmi.interface import FRICTION_MODELS

pyssp = pytest.importorskip("pyssp_standard.ssd", reason="pyssp-standard (the test extra) is not installed")


def ssp_files(dist):
    """Every system built, per backend: a one-wheel system per friction model and the one with a road
    preset bound; the vehicle on each tire and each corner module, with and without ABS."""
    files = sorted((dist / "ssp").glob("*.ssp")) + sorted((dist / "ssp" / "roads").glob("*.ssp"))
    per_backend = len(FRICTION_MODELS) + 1 + 4 * len(FRICTION_MODELS)
    assert len(files) == 2 * per_backend or not (dist / "native").is_dir() and len(files) == per_backend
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


@pytest.mark.parametrize("stem, declaration", [
    ("OneWheelBraking-LuGreLumped", one_wheel_braking("LuGreLumped")),
    ("VehicleBraking-LuGreLumped-ABS", vehicle_braking("LuGreLumped", True)),
    ("VehicleBraking-MagicFormulaCorner", vehicle_braking("MagicFormulaCorner", False))])
def test_the_system_is_what_the_declaration_says(dist, tmp_path, stem, declaration):
    with pyssp.SSD(extracted_ssd(dist / "ssp" / f"{stem}.ssp", tmp_path)) as ssd:
        assert ssd.name == declaration.name
        assert [e.name for e in ssd.system.elements] == list(declaration.components)
        links = {(f"{c.start_element}.{c.start_connector}", f"{c.end_element}.{c.end_connector}")
                 for c in ssd.connections()}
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
