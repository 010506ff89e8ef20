"""ModelStructure of every FMU against its behaviour (tirefriction.tools.validation.structure:
perturb each known and see which outputs move).

FMI 2.0: an output in <InitialUnknowns> may depend (in initialization mode) only on the knowns
(inputs, parameters) its `dependencies` list; an output in <Outputs> with dependencies="" does
not feed through from any input after initialization.  The declared dependencies must also be
real (each one moves the output, at the generic operating point or at rest), so that hosts see no
algebraic loop that is not there.  That the check finds a missing dependency is tested in
tests/tools/test_validation.py.
"""

import pytest
from fmpy import read_model_description

from tirefriction.fmi.interface import MODELS
from tirefriction.tools.validation.runner import FMU
from tirefriction.tools.validation.structure import declared_dependencies, structure_problems


@pytest.mark.parametrize("name", MODELS)
def test_the_dependencies_declared_are_the_ones_the_fmu_has(fmu_paths, name):
    fmu = FMU(fmu_paths[name])
    assert set(declared_dependencies(fmu)) == {v.name for v in MODELS[name].outputs}
    assert all(outputs == set() for _, outputs in declared_dependencies(fmu).values())
    assert structure_problems(fmu, MODELS[name]) == []


def test_the_wheel_breaks_the_loop_at_initialization(fmu_paths):
    """OneWheel's outputs start from its parameters: the tire/wheel loop is no algebraic loop."""
    description = read_model_description(str(fmu_paths["OneWheel"]))
    assert description.initialUnknowns
    assert all(d.causality == "parameter" for u in description.initialUnknowns for d in u.dependencies)
