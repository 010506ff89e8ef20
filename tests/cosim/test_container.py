"""The container FMU of an SSP system (write_container_fmu, fmpy's container_fmu): its variables
against the system's declaration (fmi/, cosim/systems.py), and its results with a
parameter and an input set against the project's Jacobi master at the container's step."""

import zipfile

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu

from tirefriction.build import BOUND_ROAD
from tirefriction.cosim.container import write_container_fmu
from tirefriction.cosim.masters import simulate
from tirefriction.cosim.ssp_reader import read_system
from tirefriction.cosim.system import System
from tirefriction.cosim.systems import one_wheel_braking, vehicle_braking
from tirefriction.fmi.interface import MODELS

STEP, STOP = 1e-4, 0.5
RTOL = 1e-9  # the same Jacobi steps in the same order: equal to rounding
SYSTEMS = {
    "one-wheel": ("OneWheelBraking-Dahl-native.ssp", one_wheel_braking("Dahl")),
    "car": ("VehicleBraking-LuGreLumpedCorner-ABS-native.ssp", vehicle_braking("LuGreLumpedCorner", True)),
}
BOUND_SSP = f"roads/OneWheelBraking-{BOUND_ROAD[0]}-{BOUND_ROAD[1]}-native.ssp"


@pytest.fixture(scope="module")
def native(dist):
    if not (dist / "native").is_dir():
        pytest.skip("no native FMUs: build_fmu.py could not build them here")
    return dist / "ssp"


def platforms(fmu) -> set:
    """The platform folders under binaries/ of an FMU that hold a file."""
    with zipfile.ZipFile(fmu) as archive:
        return {
            name.split("/")[1]
            for name in archive.namelist()
            if name.startswith("binaries/") and name.count("/") == 2 and not name.endswith("/")
        }


@pytest.mark.parametrize("system", SYSTEMS)
def test_the_container_declares_every_output_unconnected_input_and_parameter(native, tmp_path, system):
    """Named <component>.<variable> with the declared unit, description and start (a parameter's
    from the system's parameter set where it has one), the SSP's stop time, and the binaries of
    the platforms that every inner FMU has."""
    file, declaration = SYSTEMS[system]
    container = write_container_fmu(native / file, tmp_path / "container.fmu", STEP)
    assert validate_fmu(str(container)) == []
    description = read_model_description(str(container))
    assert float(description.defaultExperiment.stopTime) == declaration.stop_time
    assert float(description.defaultExperiment.stepSize) == STEP
    got = {v.name: v for v in description.modelVariables if v.name != "time"}
    connected = {end for _, end in declaration.connections}
    expected = {}
    for component, model in declaration.components.items():
        bound = declaration.parameter_sets.get(component, (None, {}))[1]
        for v in MODELS[model].outputs + MODELS[model].parameters + MODELS[model].inputs:
            name = f"{component}.{v.name}"
            if name not in connected:
                expected[name] = (
                    v.causality,
                    None if v.unit == "1" else v.unit,
                    v.description,
                    None if v.causality == "output" else bound.get(v.name, v.start),
                )
    assert {
        name: (v.causality, v.unit, v.description, None if v.start is None else float(v.start))
        for name, v in got.items()
    } == expected
    with zipfile.ZipFile(native / file) as ssp:
        sources = [name for name in ssp.namelist() if name.endswith(".fmu")]
        ssp.extractall(tmp_path / "ssp", members=sources)
    assert platforms(container) == set.intersection(
        *(platforms(tmp_path / "ssp" / s) for s in sources)
    ) and "linux64" in platforms(container)


@pytest.mark.parametrize("file", [SYSTEMS["one-wheel"][0], BOUND_SSP])
def test_a_parameter_and_an_input_set_in_the_container_act_as_in_the_jacobi_master(native, tmp_path, file):
    """brake.T_max and wheel.T_drive set as start values in fmpy, against System.from_ssp with the
    same values; the tire of the bound system keeps the SSP's bound parameters in both."""
    container = write_container_fmu(native / file, tmp_path / "container.fmu", STEP)
    changed = {"brake.T_max": 900.0, "wheel.T_drive": 150.0}
    description = read_model_description(str(container))
    starts = {v.name: v.start for v in description.modelVariables}
    for name, value in read_system(native / file).parameters.items():
        assert float(starts[name]) == value
    outputs = [v.name for v in description.modelVariables if v.causality == "output"]
    system = System.from_ssp(native / file, parameters=changed)
    try:
        ours = simulate(system, "jacobi", STEP, STOP)
    finally:
        system.free()
    runs = {}
    for label, values in (("changed", changed), ("brake only", {"brake.T_max": 900.0})):
        runs[label] = simulate_fmu(
            str(container), stop_time=STOP, output_interval=STEP, start_values=values, output=outputs
        )
    got = runs["changed"]
    np.testing.assert_allclose(got["time"], ours["time"], rtol=0, atol=1e-12 * STOP)
    for name in outputs:
        error = np.max(np.abs(got[name] - ours[name]))
        assert error <= RTOL * np.max(np.abs(ours[name])), f"{name}: max difference {error:.3g}"
    # the brake's ramp reaches T_max at t_ramp = 0.5 s, and the drive torque turns the wheel faster
    assert got["brake.T_brake"][-1] == pytest.approx(900.0, rel=1e-12)
    assert np.max(got["wheel.omega"] - runs["brake only"]["wheel.omega"]) > 1e-3 * np.max(got["wheel.omega"])
