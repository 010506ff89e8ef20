"""The registry of the FMU models: every FMU's declaration, by name (MODELS).

Each family is declared in its own module: the types in tirefriction.fmi.variables, the variables
several families share in .wheel_variables, the friction laws in .friction_laws (the combined-slip ones in .friction_laws_2d), the wheels, the
vehicle and the ABS in .wheel_vehicle, the corner modules in .corners; they are all importable from
here.  The FMU adapters of both backends (the pythonfmu scripts, config.h), the parameter checks and
every modelDescription.xml are generated from these declarations.  A new model: its declaration in
its family's module and in MODELS below, its equations in tirefriction.models, its C model in
tirefriction/fmu_src/native/<Name>/model.c.
"""

from .corners import CORNER_MODELS, CORNER_RTOL, corner_model
from .friction_laws import (
    DAHL,
    FRICTION_MODELS,
    INPUTS,
    LUGRE_DISTRIBUTED,
    LUGRE_LUMPED,
    MAGIC_FORMULA,
    MAGIC_FORMULA_COEFFICIENTS,
    MAGIC_FORMULA_PARAMETERS,
    MU_C,
    OUTPUTS,
    SIGMA0,
    STRIBECK_PARAMETERS,
    friction_model,
)
from .friction_laws_2d import COMBINED_SLIP_MODELS, INPUTS_2D, LUGRE_DISTRIBUTED_2D, LUGRE_LUMPED_2D, OUTPUTS_2D
from .variables import FMUModel, Variable, finite_state, parameter
from .wheel_variables import (
    INITIAL_SLIP,
    INITIAL_SPEED,
    INITIAL_WHEEL_SPEED,
    TIRE_FORCE,
    WHEEL_INERTIA,
    WHEEL_START,
    WHEEL_TORQUES,
    G,
    R,
)
from .wheel_vehicle import (
    ABS,
    ABS_PARAMETERS,
    ABS_WHEELS,
    BRAKE_TORQUE,
    CORNER_FORCES,
    CORNER_LOADS,
    ONE_WHEEL,
    VEHICLE,
    VEHICLE_PARAMETERS,
    WHEEL,
    WHEEL_SPEEDS,
)

MODELS = {
    model.name: model
    for model in (
        *FRICTION_MODELS.values(),
        *COMBINED_SLIP_MODELS.values(),
        ONE_WHEEL,
        BRAKE_TORQUE,
        VEHICLE,
        WHEEL,
        ABS,
        *CORNER_MODELS.values(),
    )
}

__all__ = [
    "ABS",
    "ABS_PARAMETERS",
    "ABS_WHEELS",
    "BRAKE_TORQUE",
    "COMBINED_SLIP_MODELS",
    "CORNER_FORCES",
    "CORNER_LOADS",
    "CORNER_MODELS",
    "CORNER_RTOL",
    "DAHL",
    "FRICTION_MODELS",
    "INITIAL_SLIP",
    "INITIAL_SPEED",
    "INITIAL_WHEEL_SPEED",
    "INPUTS",
    "INPUTS_2D",
    "LUGRE_DISTRIBUTED",
    "LUGRE_DISTRIBUTED_2D",
    "LUGRE_LUMPED",
    "LUGRE_LUMPED_2D",
    "MAGIC_FORMULA",
    "MAGIC_FORMULA_COEFFICIENTS",
    "MAGIC_FORMULA_PARAMETERS",
    "MODELS",
    "MU_C",
    "ONE_WHEEL",
    "OUTPUTS",
    "OUTPUTS_2D",
    "SIGMA0",
    "STRIBECK_PARAMETERS",
    "TIRE_FORCE",
    "VEHICLE",
    "VEHICLE_PARAMETERS",
    "WHEEL",
    "WHEEL_INERTIA",
    "WHEEL_SPEEDS",
    "WHEEL_START",
    "WHEEL_TORQUES",
    "FMUModel",
    "G",
    "R",
    "Variable",
    "corner_model",
    "finite_state",
    "friction_model",
    "parameter",
]
