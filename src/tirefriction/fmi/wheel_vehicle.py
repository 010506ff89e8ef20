"""The FMU declarations of the wheels, the brake, the vehicle and the ABS controller: OneWheel,
BrakeTorque, Vehicle, Wheel and ABS (their equations: tirefriction.models.wheel, .vehicle and
.abs_control)."""

import functools

from ..models.abs_control import ControllerState, WheelMemory, controller_at_rest, controller_step
from ..models.vehicle import (
    CORNERS,
    VehicleState,
    body_propagators,
    suspension_forces,
    vehicle_acceleration,
    vehicle_step,
    wheels_locked,
)
from ..models.wheel import brake_ramp, initial_wheel_speed, one_wheel_step, wheel_step
from ..scenarios import V0_ONE_WHEEL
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


def _wheel_step(state, inputs, t, h, p):
    v, omega = one_wheel_step(
        *state, inputs["F"], inputs["T_drive"], inputs["T_brake"], h, m=p["m"], J=p["J"], r=p["r"]
    )
    return (v, omega), {}


def _wheel_outputs(state, inputs, t, p):
    return {"v": state[0], "omega": state[1], "Fn": p["m"] * p["g"]}


ONE_WHEEL = FMUModel(
    name="OneWheel",
    description="One-wheel (quarter-car longitudinal) system with a Coulomb brake",
    inputs=(TIRE_FORCE,) + WHEEL_TORQUES,
    outputs=(
        Variable("v", "output", "m/s", "Vehicle speed"),
        Variable("omega", "output", "rad/s", "Wheel angular velocity"),
        Variable("Fn", "output", "N", "Normal load m*g"),
    ),
    parameters=(
        parameter("m", "kg", "Quarter-vehicle mass", 350.0, 0.1, 1e5),
        WHEEL_INERTIA.of_model(1.0),  # the quarter car's lighter wheel
        R,
        G,
        INITIAL_SPEED.of_model(V0_ONE_WHEEL, "Initial vehicle speed"),
        INITIAL_SLIP,
    ),
    step=_wheel_step,
    evaluate=_wheel_outputs,
    initial_state=lambda p: (p["v0"], initial_wheel_speed(p["v0"], p["slip0"], p["r"])),
    state_to_json=list,
    state_from_json=tuple,
    initial_dependencies={"v": ("v0",), "omega": INITIAL_WHEEL_SPEED, "Fn": ("m", "g")},
)


def _brake_outputs(state, inputs, t, p):
    return {"T_brake": brake_ramp(t, t_start=p["t_start"], t_ramp=p["t_ramp"], T_max=p["T_max"])}


BRAKE_TORQUE = FMUModel(
    name="BrakeTorque",
    description="Brake torque ramp from 0 at t_start to T_max at t_start + t_ramp, then held",
    inputs=(),
    outputs=(Variable("T_brake", "output", "N.m", "Brake torque"),),
    parameters=(
        Variable("t_start", "parameter", "s", "Start of the ramp", 0.0, min=0.0, max=1e6),
        Variable("t_ramp", "parameter", "s", "Duration of the ramp (0: a step)", 0.5, min=0.0, max=1e6),
        Variable("T_max", "parameter", "N.m", "Final brake torque", 1200.0, min=0.0, max=1e6),
    ),
    step=lambda state, inputs, t, h, p: (state, {}),
    evaluate=_brake_outputs,
    initial_dependencies={"T_brake": ("t_start", "t_ramp", "T_max")},
)

CORNER_FORCES = tuple(
    Variable(f"F_{c}", "input", "N", f"Longitudinal force of the {c} tire", 0.0, min=-1e7, max=1e7) for c in CORNERS
)
# a car at rest with every wheel locked is held (tirefriction.models.vehicle.held_at_rest); the ABS's inputs alike
WHEEL_SPEEDS = tuple(
    Variable(f"omega_{c}", "input", "rad/s", f"Speed of the {c} wheel", 0.0, min=-1e4, max=1e4) for c in CORNERS
)
CORNER_LOADS = tuple(
    Variable(
        f"Fn_{c}", "output", "N", f"Normal load of the {c} tire (its suspension force, 0 once the wheel would lift)"
    )
    for c in CORNERS
)
VEHICLE_PARAMETERS = (
    parameter("m", "kg", "Vehicle mass", 1500.0, 1.0, 1e6),
    parameter("wheelbase", "m", "Wheelbase l", 2.7, 0.1, 100.0),
    parameter("a", "m", "CG behind the front axle (< wheelbase)", 1.2, 0.01, 100.0),
    Variable("h_cg", "parameter", "m", "CG height above the road", 0.55, min=0.0, max=100.0),
    parameter("I_pitch", "kg.m2", "Pitch moment of inertia", 2500.0, 0.1, 1e8),
    parameter("k", "N/m", "Suspension stiffness per corner", 30000.0, 1.0, 1e9),
    Variable("d", "parameter", "N.s/m", "Suspension damping per corner", 3000.0, min=0.0, max=1e8),
    Variable(
        "c_air", "parameter", "N.s2/m2", "Aerodynamic drag rho*Cd*A/2 (0.4: Cd*A = 0.65 m2)", 0.4, min=0.0, max=1e4
    ),
    Variable(
        "f_roll",
        "parameter",
        "1",
        "Rolling resistance coefficient (force f_roll*m*g at the road)",
        0.01,
        min=0.0,
        max=1.0,
    ),
    G,
    INITIAL_SPEED.of_model(INITIAL_SPEED.start, "Initial speed (100 km/h), in static equilibrium"),
)


def _vehicle_checks(p: dict) -> list:
    if not p["a"] < p["wheelbase"]:
        return [f"a = {p['a']!r} must be < wheelbase = {p['wheelbase']!r} (the CG between the axles)"]
    return []


@functools.lru_cache(maxsize=8)
def _cached_propagators(h: float, m: float, I_pitch: float, k: float, d: float, a: float, wheelbase: float):
    return body_propagators({"m": m, "I_pitch": I_pitch, "k": k, "d": d, "a": a, "wheelbase": wheelbase}, h)


def _wheels_locked(inputs) -> bool:
    return wheels_locked(tuple(inputs[w.name] for w in WHEEL_SPEEDS))


def _vehicle_step(state, inputs, t, h, p):
    propagators = _cached_propagators(h, p["m"], p["I_pitch"], p["k"], p["d"], p["a"], p["wheelbase"])
    forces, locked = tuple(inputs[f.name] for f in CORNER_FORCES), _wheels_locked(inputs)
    end = vehicle_step(state, forces, h, propagators, locked=locked, **p)
    # the step mean; below 1 ns the difference quotient loses its digits: the acceleration at the start
    return end, {"a_x": (end.v - state.v) / h if h >= 1e-9 else vehicle_acceleration(state, forces, locked=locked, **p)}


def _vehicle_outputs(state, inputs, t, p):
    forces = tuple(inputs[f.name] for f in CORNER_FORCES)
    a_x = vehicle_acceleration(state, forces, locked=_wheels_locked(inputs), **p)
    outputs = {"x": state.x, "v": state.v, "a_x": a_x, "pitch": state.pitch, "heave": state.heave}
    outputs.update({load.name: max(force, 0.0) for load, force in zip(CORNER_LOADS, suspension_forces(state, p))})
    return outputs


VEHICLE = FMUModel(
    name="Vehicle",
    description="Longitudinal two-axle car with pitch and heave on four suspension spring/damper units",
    inputs=CORNER_FORCES + WHEEL_SPEEDS,
    outputs=(
        Variable("x", "output", "m", "Distance travelled"),
        Variable("v", "output", "m/s", "Speed (of the body and of every hub)"),
        Variable(
            "a_x",
            "output",
            "m/s2",
            "Mean longitudinal acceleration over the last step (at the start and "
            "for steps below 1 ns: the acceleration the inputs give)",
        ),
        Variable("pitch", "output", "rad", "Pitch angle, nose down positive"),
        Variable("heave", "output", "m", "CG height above its static equilibrium"),
    )
    + CORNER_LOADS,
    parameters=VEHICLE_PARAMETERS,
    step=_vehicle_step,
    evaluate=_vehicle_outputs,
    initial_state=lambda p: VehicleState(0.0, p["v0"], 0.0, 0.0, 0.0, 0.0),
    state_to_json=list,
    state_from_json=lambda data: VehicleState(*data),
    cross_checks=_vehicle_checks,
    initial_dependencies=dict(
        {
            "x": (),
            "v": ("v0",),
            "pitch": (),
            "heave": (),
            "a_x": tuple(f.name for f in CORNER_FORCES + WHEEL_SPEEDS) + ("m", "g", "f_roll", "c_air", "v0"),
        },
        **{load.name: ("m", "g", "wheelbase", "a") for load in CORNER_LOADS},
    ),
)

WHEEL = FMUModel(
    name="Wheel",
    description="Rotation of one wheel with a Coulomb brake: J*domega/dt = T_drive - T_brake*sgn(omega) - r*F",
    inputs=(TIRE_FORCE,) + WHEEL_TORQUES,
    outputs=(Variable("omega", "output", "rad/s", "Wheel angular velocity"),),
    parameters=(WHEEL_INERTIA, R) + WHEEL_START,
    step=lambda state, inputs, t, h, p: (
        wheel_step(state, inputs["F"], inputs["T_drive"], inputs["T_brake"], h, J=p["J"], r=p["r"]),
        {},
    ),
    evaluate=lambda state, inputs, t, p: {"omega": state},
    initial_state=lambda p: initial_wheel_speed(p["v0"], p["slip0"], p["r"]),
    state_to_json=float,
    state_from_json=float,
    initial_dependencies={"omega": INITIAL_WHEEL_SPEED},
)


ABS_WHEELS = tuple(f"omega_{c}" for c in CORNERS)
ABS_PARAMETERS = (
    parameter("T_s", "s", "Sample period of the controller (a step may span at most 10000)", 0.01, 1e-4, 1.0),
    Variable(
        "peak_drop",
        "parameter",
        "1",
        "Relative fall of the tire torque estimate below its peak that marks the peak as passed",
        0.05,
        min=0.0,
        max=0.9,
    ),
    Variable(
        "peak_slope",
        "parameter",
        "1",
        "Least relative fall of the estimate per unit slip past the peak",
        0.25,
        min=0.0,
        max=100.0,
    ),
    Variable("slip_min", "parameter", "1", "Slip below which no peak counts as passed", 0.02, min=0.0, max=1.0),
    parameter("decel_hold", "m/s2", "Wheel deceleration r*domega/dt beyond which the torque is held", 15.0, 1e-3, 1e4),
    Variable(
        "slip_reapply",
        "parameter",
        "1",
        "Least reapply threshold: slip below which the brake is applied again once a peak was passed",
        0.08,
        min=0.0,
        max=1.0,
    ),
    Variable(
        "reapply_fraction",
        "parameter",
        "1",
        "Reapply threshold as a fraction of the slip of the last peak passed (where above slip_reapply)",
        0.5,
        min=0.0,
        max=1.0,
    ),
    Variable(
        "slip_hold_min",
        "parameter",
        "1",
        "Slip up to which the wheel deceleration does not hold the torque",
        0.01,
        min=0.0,
        max=1.0,
    ),
    Variable("v_min", "parameter", "m/s", "Speed below which the controller is off", 2.0, min=0.0, max=1e3),
    Variable("tau", "parameter", "s", "Time constant of the hydraulic modulator", 0.02, min=0.0, max=10.0),
    parameter("rate_build", "N.m/s", "Largest rate of brake torque increase", 15000.0, 1.0, 1e9),
    parameter("rate_release", "N.m/s", "Largest rate of brake torque decrease", 30000.0, 1.0, 1e9),
    WHEEL_INERTIA,
    R,
)


def _abs_step(state, inputs, t, h, p):
    demands = (inputs["T_front"], inputs["T_front"], inputs["T_rear"], inputs["T_rear"])
    return controller_step(state, tuple(inputs[w] for w in ABS_WHEELS), inputs["v"], demands, t, h, **p), {}


def _abs_state_valid(data, parameters: dict) -> bool:
    """Finite, phases 0, 1 or 2, a whole sample count >= 0, a period > 0 once started (0 before), a
    WheelMemory of every entry for each wheel."""
    phase, *_, sample, _origin, started, memory, period = data
    return (
        finite_state(data)
        and all(x in (0, 1, 2) for x in phase)
        and sample >= 0
        and sample == int(sample)
        and started in (0, 1)
        and (period > 0.0 if started else period == 0.0)
        and len(memory) == len(phase)
        and all(len(wheel) == len(WheelMemory._fields) for wheel in memory)
    )


def _abs_state_from_json(data) -> ControllerState:
    phase, torque, angle, distance, elapsed, previous, sample, origin, started, memory, period = data
    return ControllerState(
        tuple(int(x) for x in phase),
        tuple(torque),
        tuple(angle),
        distance,
        elapsed,
        tuple(previous),
        int(sample),
        origin,
        int(started),
        tuple(WheelMemory(*wheel) for wheel in memory),
        period,
    )


ABS = FMUModel(
    name="ABS",
    description="ABS releasing each brake past the peak of its tire torque estimate, with a hydraulic modulator per wheel",
    inputs=tuple(
        Variable(w, "input", "rad/s", f"Speed of the {w[-2:]} wheel", 0.0, min=-1e4, max=1e4) for w in ABS_WHEELS
    )
    + (
        Variable("v", "input", "m/s", "Vehicle speed", 0.0, min=-1e3, max=1e3),
        Variable("T_front", "input", "N.m", "Brake demand of each front wheel", 0.0, min=0.0, max=1e6),
        Variable("T_rear", "input", "N.m", "Brake demand of each rear wheel", 0.0, min=0.0, max=1e6),
    ),
    outputs=tuple(Variable(f"T_{c}", "output", "N.m", f"Brake torque of the {c} wheel") for c in CORNERS)
    + tuple(
        Variable(f"phase_{c}", "output", "1", f"Phase of the {c} wheel: 0 build, 1 hold, 2 release") for c in CORNERS
    ),
    parameters=ABS_PARAMETERS,
    step=_abs_step,
    evaluate=lambda state, inputs, t, p: dict(
        zip(
            [f"T_{c}" for c in CORNERS] + [f"phase_{c}" for c in CORNERS],
            state.torque + tuple(float(x) for x in state.phase),
        )
    ),
    initial_state=lambda p: controller_at_rest(),
    state_to_json=lambda s: [
        list(s.phase),
        list(s.torque),
        list(s.angle),
        s.distance,
        s.elapsed,
        list(s.previous),
        s.sample,
        s.origin,
        s.started,
        [list(m) for m in s.memory],
        s.period,
    ],
    state_from_json=_abs_state_from_json,
    state_is_valid=_abs_state_valid,
    initial_dependencies=dict({f"T_{c}": () for c in CORNERS}, **{f"phase_{c}": () for c in CORNERS}),
)
