"""Corner modules: the wheel and tire solved together, against the monolithic Radau reference."""

import numpy as np
import pytest

from tirefriction.cosim.monolithic import one_wheel_braking
from tirefriction.fmi.interface import CORNER_MODELS, FRICTION_MODELS
from tirefriction.models import corner

V, LOAD, BRAKE, STEP = 20.0, 350.0 * 9.81, 1500.0, 0.01


def run_corner(name: str, rtol: float, steps: int, counted: list):
    """omega at each step of the corner module at held v, Fn and brake torque (counting substeps)."""
    model = CORNER_MODELS[name + "Corner"]
    p = dict(model.default_parameters(), v0=V, rtol=rtol)  # rolling freely: V/0.3
    state, omegas = model.initial_state(p), [V / 0.3]
    inputs = {"v": V, "Fn": LOAD, "T_drive": 0.0, "T_brake": BRAKE}
    for k in range(steps):
        state, _ = model.step(state, inputs, k * STEP, STEP, p)
        omegas.append(state.omega)
    return np.array(omegas)


@pytest.mark.parametrize(
    "name",
    [n for n in FRICTION_MODELS if n != "LuGreDistributed"]
    + [pytest.param("LuGreDistributed", marks=pytest.mark.slow)],
)
def test_a_locking_wheel_follows_the_reference_within_the_substep_tolerance(name, monkeypatch):
    """A brake torque beyond the grip locks the wheel in about 0.17 s; v held (a huge mass).  Step
    doubling keeps each substep's local error within rtol*max(|v|, |r*omega|)/3 in r*omega (order 2),
    the wheel loop is contractive, so the global error stays within the sum of the local ones."""
    accepted = []
    original = corner._midpoint_substep
    monkeypatch.setattr(corner, "_midpoint_substep", lambda *a: accepted.append(1) or original(*a))
    steps, rtol, mass = 40, 1e-6, 1e13
    times = np.arange(steps + 1) * STEP
    reference = one_wheel_braking(
        name,
        times[-1],
        times,
        rtol=1e-11,
        wheel_parameters={"m": mass, "J": 1.2, "v0": V, "g": LOAD / mass},
        brake_parameters={"t_start": 0.0, "t_ramp": 0.0, "T_max": BRAKE},
    )
    got = run_corner(name, rtol, steps, accepted)
    substeps = len(accepted) / 3  # three midpoint solves per substep tried
    bound = substeps * rtol * V / 3 / 0.3
    assert reference["omega"][-1] == 0.0 and got[-1] == 0.0  # locked
    assert np.max(np.abs(got - reference["omega"])) <= bound
    assert np.max(np.abs(got - reference["omega"])) <= 2e-3  # about 1e-5 of omega0


def test_the_error_falls_with_the_tolerance():
    """Second order: the error falls with rtol (about linearly: substeps grow as rtol^(-1/3))."""
    steps = 20
    times = np.arange(steps + 1) * STEP
    reference = one_wheel_braking(
        "LuGreLumped",
        times[-1],
        times,
        rtol=1e-12,
        wheel_parameters={"m": 1e13, "J": 1.2, "v0": V, "g": LOAD / 1e13},
        brake_parameters={"t_start": 0.0, "t_ramp": 0.0, "T_max": BRAKE},
    )
    errors = [np.max(np.abs(run_corner("LuGreLumped", rtol, steps, []) - reference["omega"])) for rtol in (1e-5, 1e-7)]
    assert errors[1] < errors[0] / 20


def test_a_locked_wheel_stays_locked_and_passes_the_brake_limit_force():
    model = CORNER_MODELS["LuGreLumpedCorner"]
    p = dict(model.default_parameters(), slip0=1.0)  # locked
    state = model.initial_state(p)
    for k in range(100):  # at rest, braked, pushed by a drive torque below the brake torque
        state, means = model.step(state, {"v": 0.0, "Fn": LOAD, "T_drive": 200.0, "T_brake": 500.0}, k * STEP, STEP, p)
    assert state.omega == 0.0
    assert abs(means["F_mean"]) < 1e-9


@pytest.mark.parametrize("share, taken_steps", [(0.4, 2), (0.3, 3), (1e-6, None)])
def test_a_law_step_that_would_pass_the_work_budget_refuses_the_step(share, taken_steps):
    """A law that reports `share` of the budget per step and no force (the wheel spins freely): the
    law steps are taken while the work so far plus that of the last law step stays within the budget
    (0.4: two, 0.3: three), then the step fails before the next one; a cheap law's step is taken
    (the free wheel keeps its speed)."""
    taken = []

    def advance(law_state, omega, delta, work):
        taken.append(omega)
        work.done += share * corner.MAX_STEP_WORK
        return law_state, 0.0

    state = corner.CornerState(None, 60.0, 0.0)
    if taken_steps is None:
        assert corner.corner_step(advance, state, V, LOAD, 0.0, 0.0, STEP, J=1.2, r=0.3, rtol=1e-6)[0].omega == 60.0
        return
    with pytest.raises(
        corner.CornerError,
        match=r"the step of 0\.01 s needs more than 2e\+06 units of the friction "
        r"law's work: a shorter communication step is needed",
    ):
        corner.corner_step(advance, state, V, LOAD, 0.0, 0.0, STEP, J=1.2, r=0.3, rtol=1e-6)
    assert len(taken) == taken_steps


def dahl_wheel_reference(omega0: float, z0: float, v: float, load: float, T_drive: float, h: float, p: dict):
    """(omega, F) after h of the wheel and a Dahl tire (beta = 1) written out and solved by Radau:
    dz/dt = vr - sigma0*|vr|*z/mu_c, F = Fn*sigma0*z, J*domega/dt = T_drive - r*F, vr = r*omega - v."""
    from scipy.integrate import solve_ivp

    def rates(t, y):
        omega, z = y
        vr = p["r"] * omega - v
        return [(T_drive - p["r"] * load * p["sigma0"] * z) / p["J"], vr - p["sigma0"] * abs(vr) * z / p["mu_c"]]

    end = solve_ivp(rates, (0.0, h), [omega0, z0], method="Radau", rtol=1e-12, atol=1e-14).y[:, -1]
    return end[0], load * p["sigma0"] * end[1]


def test_a_sign_change_of_the_slip_late_in_a_substep_is_resolved():
    """A wheel driven up from braking slip on a saturated Dahl tire (F = -mu_c*Fn, flat) crosses
    vr = 0 at 78 % of a 10 ms step: past the midpoints of the step and of its halves, where step
    doubling sees no difference (the law is flat there).  The substep is tried again shorter, and
    F at the end of the step follows the unsaturating bristles (a Radau solve of the written-out
    equations), to within the corner's tolerance of omega times the tire's stiffness."""
    model = CORNER_MODELS["DahlCorner"]
    p = dict(model.default_parameters(), v0=19.5)
    v, load, T_drive, h = 19.5, 3500.0, 400.0, 0.01
    spin_up = (T_drive + p["r"] * p["mu_c"] * load) / p["J"]  # rad/s^2 while saturated
    omega0, z_sat = v / p["r"] - spin_up * 0.78 * h, p["mu_c"] / p["sigma0"]
    state = model.initial_state(p)._replace(law=-z_sat, omega=omega0)
    state, _ = model.step(state, {"v": v, "Fn": load, "T_drive": T_drive, "T_brake": 0.0}, 0.0, h, p)
    F = model.evaluate(state, {"v": v, "Fn": load, "T_drive": T_drive, "T_brake": 0.0}, h, p)["F"]
    omega_ref, F_ref = dahl_wheel_reference(omega0, -z_sat, v, load, T_drive, h, p)
    assert abs(state.omega - omega_ref) <= 1e-4 * omega_ref
    assert F > -0.99 * p["mu_c"] * load  # no longer saturated
    assert abs(F - F_ref) <= 1e-3 * p["mu_c"] * load
