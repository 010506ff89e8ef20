"""Property tests (Hypothesis) of the model functions over their whole declared ranges.

- Exactness of held-input stepping: the steps solve the held-input equations exactly (the
  semi-discrete patch too), so one step of h equals two steps of h/2 up to rounding.
- Finiteness: any parameters and inputs inside their bounds and any step from 1 us to 1000 s give
  finite states and outputs.
- Symmetry: driving and braking mirror each other, (v, omega, z) -> (-v, -omega, -z) flips F; a
  combined-slip tire's lateral speed mirrored mirrors Fy, Mz and alpha and leaves Fx.
"""

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from tirefriction.fmi.interface import COMBINED_SLIP_MODELS, FRICTION_MODELS, ONE_WHEEL
from tirefriction.models.distributed import PatchState, patch_profile
from tirefriction.models.distributed2d import Patch2DState
from tirefriction.models.magic_formula import pressure_change, pressure_factors

# derandomized: every run draws the same examples (reproducible in CI)
SETTINGS = settings(max_examples=150, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow])
MAX_CELLS = 40  # N up to 40 of its 100000: the properties do not depend on N


def parameter_values(model):
    """Every parameter of the model inside its declared bounds, with mu_s >= mu_c, meeting the
    model's constraints between parameters (the Magic Formula's mux > 0 and Kx > 0 over its load range)."""

    def value(variable):
        if variable.type == "Integer":
            return st.integers(int(variable.min), min(int(variable.max), MAX_CELLS))
        return st.floats(variable.min, variable.max, allow_nan=False)

    parameters = st.fixed_dictionaries({p.name: value(p) for p in model.parameters})
    parameters = parameters.map(lambda p: dict(p, mu_s=max(p["mu_s"], p["mu_c"])) if "mu_s" in p else p)
    parameters = parameters.map(lambda p: dict(p, mu_s_y=max(p["mu_s_y"], p["mu_c_y"])) if "mu_s_y" in p else p)
    return parameters.map(_tire_data_ranges).filter(lambda p: not model.parameter_problems(p))


def _tire_data_ranges(p: dict) -> dict:
    """The Magic Formula's ranges ordered (FZMIN < FZMAX, PRESMIN < PRESMAX, KPUMIN < KPUMAX: each
    pair swapped, a range of one value [0, 0] of the slip widened to [0, 1]), and its pressure
    terms dropped where they make a factor of Kx or mux <= 0: as mu_s >= mu_c above, so that the
    filter keeps most draws."""
    if "KPUMIN" not in p:
        return p
    p = dict(p)
    for low, high in (("FZMIN", "FZMAX"), ("PRESMIN", "PRESMAX")):
        if p[low] > p[high]:
            p[low], p[high] = p[high], p[low]
    if p["KPUMIN"] == p["KPUMAX"]:
        p["KPUMAX"] = 1.0
    dpi = pressure_change(p["INFLPRES"], p["NOMPRES"], p["PRESMIN"], p["PRESMAX"])
    if min(pressure_factors(dpi, p["PPX1"], p["PPX2"], p["PPX3"], p["PPX4"])) <= 0.0:
        p.update(PPX1=0.0, PPX2=0.0, PPX3=0.0, PPX4=0.0)
    return p


def inputs_of(model):
    return st.fixed_dictionaries({v.name: st.floats(v.min, v.max, allow_nan=False) for v in model.inputs})


def drawn(data, model) -> tuple:
    """(parameters, held inputs) of a model, drawn inside their declared bounds."""
    return data.draw(parameter_values(model)), data.draw(inputs_of(model))


STEPS = st.floats(1e-6, 1e3)


def deflections(state, p: dict) -> np.ndarray:
    """The bristle state; of a patch, its profile at 11 points of [0, L] (of a 2D patch, one row
    per field)."""
    if isinstance(state, PatchState):
        return np.array(patch_profile(state, np.linspace(0.0, p["L"], 11)))
    if isinstance(state, Patch2DState):
        return np.array([deflections(field, p) for field in state])
    return np.atleast_1d(np.asarray(state, dtype=float))


def bristle_scale(p: dict) -> float:
    """The largest steady |z| [m]: mu_s/(theta*sigma0) (mu_c/sigma0 for Dahl); the Magic Formula's
    deflection at kappa' = 1, its relaxation length; a combined-slip tire's largest in either
    direction, and times (1 + L) for its moment state [m^2]."""
    if "relaxation_length" in p:
        return p["relaxation_length"]
    scale = p.get("mu_s", p["mu_c"]) / (p.get("theta", 1.0) * p["sigma0"])
    if "sigma0_y" in p:
        scale = max(scale, p["mu_s_y"] / (p["theta"] * p["sigma0_y"])) * (1.0 + p["L"])
    return scale


def stepped(model, p, inputs, h, steps=1, state=None):
    state = model.initial_state(p) if state is None else state
    for k in range(steps):
        state, means = model.step(state, inputs, k * h, h, p)
    return state, dict(model.evaluate(state, inputs, steps * h, p), **means)


TIRES = {**FRICTION_MODELS, **COMBINED_SLIP_MODELS}


@pytest.mark.parametrize("name", TIRES)
@SETTINGS
@given(data=st.data(), h=STEPS)
def test_two_half_steps_equal_one_step(name, data, h):
    model = TIRES[name]
    p, inputs = drawn(data, model)
    start, _ = stepped(model, p, inputs, 0.37 * h)  # a state away from rest
    whole, _ = stepped(model, p, inputs, h, state=start)
    halves, _ = stepped(model, p, inputs, h / 2, steps=2, state=start)
    # exact solutions composed: the difference is rounding, a few ulp of the deflection scale per
    # operation (the patch: the same profile whether its material entered in one segment or two)
    assert np.allclose(deflections(whole, p), deflections(halves, p), rtol=1e-12, atol=1e-12 * bristle_scale(p))


@SETTINGS
@given(data=st.data(), h=st.floats(1e-6, 1.0))
def test_two_half_steps_of_the_wheel_equal_one_step(data, h):
    """The wheel's held step is exact too, locking and unlocking inside the step included."""
    p, inputs = drawn(data, ONE_WHEEL)
    (v, omega), _ = stepped(ONE_WHEEL, p, inputs, h)
    (v2, omega2), _ = stepped(ONE_WHEEL, p, inputs, h / 2, steps=2)
    # piecewise linear: rounding of a few operations relative to the speeds' scale
    torque = abs(inputs["T_drive"]) + p["r"] * abs(inputs["F"]) + inputs["T_brake"]
    scale = abs(p["v0"]) + abs(p["v0"] / p["r"]) + (abs(inputs["F"]) / p["m"] + torque / p["J"]) * h
    assert abs(v - v2) <= 1e-13 * scale and abs(omega - omega2) <= 1e-13 * scale


@pytest.mark.parametrize("model", list(TIRES.values()) + [ONE_WHEEL], ids=lambda m: m.name)
@SETTINGS
@given(data=st.data(), h=STEPS)
def test_states_and_outputs_are_finite_inside_the_declared_ranges(model, data, h):
    p, inputs = drawn(data, model)
    state, outputs = stepped(model, p, inputs, h, steps=3)
    assert all(math.isfinite(x) for x in outputs.values()), outputs
    assert np.all(np.isfinite(deflections(state, p)))


@pytest.mark.parametrize("name", FRICTION_MODELS)
@SETTINGS
@given(data=st.data(), h=STEPS)
def test_driving_and_braking_mirror_each_other(name, data, h):
    model = FRICTION_MODELS[name]
    p, inputs = drawn(data, model)
    if name == "MagicFormula":  # its shifts, PEX4 and slip range make the tire asymmetric by design
        limit = max(-p["KPUMIN"], p["KPUMAX"])
        p.update(PHX1=0.0, PHX2=0.0, PVX1=0.0, PVX2=0.0, PEX4=0.0, KPUMIN=-limit, KPUMAX=limit)
    mirrored = dict(inputs, v=-inputs["v"], omega=-inputs["omega"])
    state, outputs = stepped(model, p, inputs, h, steps=2)
    mirror_state, mirror_outputs = stepped(model, p, mirrored, h, steps=2)
    assert np.array_equal(deflections(mirror_state, p), -deflections(state, p))
    for output in ("F", "F_mean", "mu", "vr", "z"):
        assert mirror_outputs[output] == -outputs[output], output


# (inputs -> the transformed inputs, the sign each output and state (z_x, z_y, z_m; of a 2D patch its
# fields x, y) takes): the lateral speed
# mirrored mirrors Fy, Mz and alpha; -(v, v_y, omega) is the same motion of a wheel turned by 180 deg
# about z, where Fx and Fy flip and Mz stays
COMBINED_SLIP_SYMMETRIES = {
    "lateral mirror": (
        lambda i: dict(i, v_y=-i["v_y"]),
        {"Fx": 1, "Fx_mean": 1, "slip": 1, "Fy": -1, "Fy_mean": -1, "Mz": -1, "Mz_mean": -1, "alpha": -1},
        [1.0, -1.0, -1.0],
    ),
    "turned round": (
        lambda i: dict(i, v=-i["v"], v_y=-i["v_y"], omega=-i["omega"]),
        {"Fx": -1, "Fx_mean": -1, "Fy": -1, "Fy_mean": -1, "Mz": 1, "Mz_mean": 1},
        [-1.0, -1.0, 1.0],
    ),
}


@pytest.mark.parametrize("name", COMBINED_SLIP_MODELS)
@pytest.mark.parametrize("symmetry", COMBINED_SLIP_SYMMETRIES)
@SETTINGS
@given(data=st.data(), h=STEPS)
def test_combined_slip_symmetries_hold_bit_for_bit(name, symmetry, data, h):
    model = COMBINED_SLIP_MODELS[name]
    transformed, signs, state_signs = COMBINED_SLIP_SYMMETRIES[symmetry]
    p, inputs = drawn(data, model)
    state, outputs = stepped(model, p, inputs, h, steps=2)
    other_state, other = stepped(model, p, transformed(inputs), h, steps=2)
    field_signs = np.array(state_signs[:2])[:, None] if isinstance(state, Patch2DState) else state_signs  # x, y
    assert np.array_equal(deflections(other_state, p), deflections(state, p) * field_signs)
    for output, sign in signs.items():
        assert other[output] == sign * outputs[output], output
