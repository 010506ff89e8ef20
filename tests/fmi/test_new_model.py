"""A model added in one place: a toy friction law declared outside the package (its declaration,
its Python equations and its C model, all written here into a temporary folder) builds into a
pythonfmu and a native FMU that fmpy validates and simulates, with the force of the closed form,
without any file of the repository changed and without the registry knowing it."""

import math
import os
import subprocess
import sys
import zipfile
from pathlib import Path

import numpy as np
import pytest
from fmpy import simulate_fmu
from fmpy.validation import validate_fmu

from tirefriction.fmi.interface import MODELS

DECLARATION = '''"""Coulomb friction F/Fn = mu_k*sgn(vr), vr = r*omega - v: no state, the same force at any step."""
import math

from tirefriction.fmi.friction_laws import friction_model
from tirefriction.fmi.variables import parameter
from tirefriction.fmi.wheel_variables import R
from tirefriction.models.kinematics import relative_velocity


def coulomb_friction(state, v, omega, *, mu_k, r):
    vr = relative_velocity(v, omega, r)
    return 0.0, math.copysign(mu_k, vr) if vr != 0.0 else 0.0


def coulomb_step(state, v, omega, h, *, mu_k, r):
    return state, coulomb_friction(state, v, omega, mu_k=mu_k, r=r)[1]


def coulomb_steady_state(v, omega, *, mu_k, r):
    return coulomb_friction(0.0, v, omega, mu_k=mu_k, r=r)[1]


COULOMB = friction_model(
    name="Coulomb", description="Coulomb friction (a toy law declared outside the package)",
    parameters=(parameter("mu_k", "1", "Coulomb friction coefficient", 0.8, 1e-3, 10.0), R),
    step=coulomb_step, friction=coulomb_friction, steady_state=coulomb_steady_state,
    initial_force_dependencies=("v", "omega", "Fn", "mu_k", "r"))

MODELS = {COULOMB.name: COULOMB}
'''

C_MODEL = r"""/* Coulomb friction F/Fn = mu_k*sgn(vr), vr = r*omega - v (the toy law of the test). */
#include "config.h"
#include "friction.h"
#include "numerics.h"

#define P(name) values[VR_##name]

size_t law_state_size(const double *values) { (void)values; return 1; }

size_t law_work_size(const double *values) { (void)values; return 0; }

size_t law_state_used(const double *values, const double *state) { (void)values, (void)state; return 1; }

void law_initial_state(const double *values, double *state) { (void)values, (void)state; }

static double coulomb(const double *values) {
    double vr = relative_velocity(P(v), P(omega), P(r));
    return vr > 0.0 ? P(mu_k) : vr < 0.0 ? -P(mu_k) : 0.0;
}

double law_step(const double *values, double *state, double *work, double h, double *cost) {
    (void)state, (void)work, (void)h, (void)cost;
    return coulomb(values);
}

void law_friction(const double *values, const double *state, double *work, double *z, double *mu) {
    (void)state, (void)work;
    *z = 0.0;
    *mu = coulomb(values);
}
"""


# run in a fresh process: one that has loaded pythonfmu FMUs imports pythonfmu from their resources
BUILD = """import sys
from pathlib import Path

import coulomb_toy
from tirefriction.build import build_native_fmus, build_python_fmus
from tirefriction.fmi.interface import MODELS
from tirefriction.fmi.native import available_platforms

out = Path(sys.argv[1])
built = build_python_fmus(out, extra=(coulomb_toy,), registry=False)
if "linux64" in available_platforms():
    built += build_native_fmus(out, extra=(coulomb_toy,), registry=False)
print("Coulomb" in MODELS, *built, sep="\\n")
"""


@pytest.fixture(scope="module")
def toy_build(tmp_path_factory) -> tuple:
    """(whether the registry knew the toy after the build, {backend: FMU}): the declaration module
    and native/Coulomb/model.c written into a temporary folder, built there by the package's build."""
    folder = tmp_path_factory.mktemp("toy")
    (folder / "coulomb_toy.py").write_text(DECLARATION)
    (folder / "native" / "Coulomb").mkdir(parents=True)
    (folder / "native" / "Coulomb" / "model.c").write_text(C_MODEL)
    done = subprocess.run(
        [sys.executable, "-c", BUILD, str(folder / "fmus")],
        cwd=folder,
        capture_output=True,
        text=True,
        env=dict(os.environ, PYTHONPATH=str(folder)),
    )
    assert done.returncode == 0, done.stderr[-3000:]
    known, *paths = done.stdout.split()
    return known == "True", {Path(path).parent.name: Path(path) for path in paths}


@pytest.fixture(scope="module")
def toy_fmus(toy_build) -> dict:
    return toy_build[1]


def test_the_registry_does_not_know_the_toy(toy_build):
    assert toy_build[0] is False and "Coulomb" not in MODELS


def test_the_python_fmu_carries_the_declaration_on_its_own_package(toy_fmus):
    """The FMU does not need tirefriction in the host: the declaration imports the FMU's copy."""
    with zipfile.ZipFile(toy_fmus["python"]) as archive:
        declaration = archive.read("resources/coulomb_toy.py").decode()
        script = archive.read("resources/tirefriction_Coulomb_fmu.py").decode()
    assert "from tirefriction_fmu.fmi.friction_laws import friction_model" in declaration
    assert "from tirefriction." not in declaration and "from coulomb_toy import MODELS" in script


@pytest.mark.parametrize("backend", ["python", "native"])
@pytest.mark.parametrize("omega, Fn", [(70.0, 4000.0), (60.0, 4000.0), (20.0 / 0.3, 4000.0), (60.0, -100.0)])
def test_the_toy_builds_into_an_fmu_that_fmpy_validates_and_simulates(toy_fmus, backend, omega, Fn):
    if backend not in toy_fmus:
        pytest.skip(f"no {backend} FMU: no compiler here")
    path = toy_fmus[backend]
    assert path.name == "Coulomb.fmu" and validate_fmu(str(path)) == []
    v, r, mu_k = 20.0, 0.3, 0.8
    result = simulate_fmu(
        str(path),
        stop_time=0.1,
        output_interval=0.01,
        output=["F", "F_mean", "mu", "vr"],
        start_values={"v": v, "omega": omega, "Fn": Fn, "mu_k": mu_k, "r": r},
    )
    vr = r * omega - v
    expected = max(Fn, 0.0) * (math.copysign(mu_k, vr) if vr != 0.0 else 0.0)  # the closed form
    np.testing.assert_array_equal(result["vr"], vr)
    np.testing.assert_array_equal(result["F"], expected)
    np.testing.assert_array_equal(result["F_mean"][1:], expected)  # a step's mean: the force held over it
