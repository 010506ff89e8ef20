"""Longitudinal two-axle car with pitch and heave on four suspension spring/damper units.

x forward, z up; pitch theta positive nose down (ISO 8855).  The CG lies a behind the front axle
and b = l - a ahead of the rear axle, at height h above the road; the tire forces F_i act at the
road.  Suspension compression, from static equilibrium, front c_f = -z + a*theta, rear
c_r = -z - b*theta; each corner carries Fs = Fs0 + k*c + d*dc/dt, Fs0 = m*g*b/(2l) front and
m*g*a/(2l) rear (massless wheels: the normal load of a tire is its suspension force).

    m*dv/dt          = sum F_i - f_r*m*g*sgn(v) - c_air*v*|v|,   c_air = rho*CdA/2
    m*d2z/dt2        = sum (Fs_i - Fs0_i)
    I_y*d2theta/dt2  = -h*(sum F_i - f_r*m*g*sgn(v)) - a*(Fs_FL + Fs_FR) + b*(Fs_RL + Fs_RR)

Rolling resistance acts at the road (it pitches the body), drag at the CG (no aerodynamic pitch
moment or lift).  The stop is set-valued, like the Coulomb brake of a wheel: a car at rest whose
wheels are all locked (|omega_i| <= REST_SPEED) is held, the tire forces being static reactions
then (on a level road the reaction needed is 0, within what any brake and road can hold; the
tires' stored deflection does not push it back); with a wheel turning, a stopped car stays
stopped while |sum F_i| <= f_r*m*g.  A car that reaches v = 0 within a step on locked wheels is
held for the rest of the step (the held tire forces were the sliding friction of the moving car).
For held tire forces each piece is solved exactly: v and x in closed form (a Riccati equation),
heave and pitch by the matrix exponential of their linear equations (split where the car stops).
Sums run left to right, as in the C port (fmu_src/native/Vehicle), so that both round alike.
"""

import math
from typing import NamedTuple

from .kinematics import REST_SPEED

CORNERS = ("FL", "FR", "RL", "RR")


class VehicleState(NamedTuple):
    x: float  # [m] travelled
    v: float  # [m/s] hub speed
    heave: float  # [m] CG height above static equilibrium
    pitch: float  # [rad] nose down
    heave_rate: float  # [m/s]
    pitch_rate: float  # [rad/s]


def static_loads(*, m: float, wheelbase: float, a: float, g: float, **_) -> tuple[float, float]:
    """Static normal load of one front and one rear corner [N]."""
    return m * g * (wheelbase - a) / (2.0 * wheelbase), m * g * a / (2.0 * wheelbase)


def suspension_forces(state: VehicleState, p: dict) -> tuple:
    """Force of each suspension unit (FL, FR, RL, RR) [N] at a state."""
    front0, rear0 = static_loads(**p)
    a, b = p["a"], p["wheelbase"] - p["a"]
    front = front0 + p["k"] * (-state.heave + a * state.pitch) + p["d"] * (-state.heave_rate + a * state.pitch_rate)
    rear = rear0 + p["k"] * (-state.heave - b * state.pitch) + p["d"] * (-state.heave_rate - b * state.pitch_rate)
    return front, front, rear, rear


def body_matrix(p: dict) -> list:
    """A of d/dt [heave, pitch, heave_rate, pitch_rate] = A*y + (0, 0, 0, -h*F_road/I_y), rows."""
    m, I, k, d, a = p["m"], p["I_pitch"], p["k"], p["d"], p["a"]
    b = p["wheelbase"] - a

    def four_units(s):  # the heave/pitch stiffness (or damping) matrix of the four units
        return ((4 * s, 2 * s * (b - a)), (2 * s * (b - a), 2 * s * (a * a + b * b)))

    K, D = four_units(k), four_units(d)
    return [
        [0.0, 0.0, 1.0, 0.0],
        [0.0, 0.0, 0.0, 1.0],
        [-K[0][0] / m, -K[0][1] / m, -D[0][0] / m, -D[0][1] / m],
        [-K[1][0] / I, -K[1][1] / I, -D[1][0] / I, -D[1][1] / I],
    ]


def _multiply(A: list, B: list) -> list:
    n = len(A)
    return [[sum_in_order(A[i][k] * B[k][j] for k in range(n)) for j in range(n)] for i in range(n)]


def sum_in_order(terms) -> float:
    """A plain left-to-right sum (the C port adds in the same order, so both round alike)."""
    total = 0.0
    for term in terms:
        total += term
    return total


TAYLOR_TERMS = 18


def matrix_exponential(A: list) -> list:
    """exp(A) by scaling and squaring: A/2^s with infinity norm <= 1/2, Taylor to order 18
    (truncation below 1e-23), squared s times."""
    n = len(A)
    norm = max(sum_in_order(abs(x) for x in row) for row in A)
    scale, squarings = 1.0, 0
    while norm * scale > 0.5 and squarings < 1100:
        scale *= 0.5
        squarings += 1
    scaled = [[x * scale for x in row] for row in A]
    E = [[1.0 if i == j else 0.0 for j in range(n)] for i in range(n)]
    term = [row[:] for row in E]
    for k in range(1, TAYLOR_TERMS + 1):
        term = [[x / k for x in row] for row in _multiply(term, scaled)]
        E = [[e + t for e, t in zip(E_row, term_row)] for E_row, term_row in zip(E, term)]
    for _ in range(squarings):
        E = _multiply(E, E)
    return E


def body_propagators(p: dict, h: float) -> tuple[list, list]:
    """(exp(A*h), integral_0^h exp(A*s) ds) from the exponential of [[A*h, I*h], [0, 0]]:
    y(h) = E*y0 + G*forcing for a held forcing."""
    A = body_matrix(p)
    augmented = [
        [A[i][j] * h for j in range(4)] + [h if i == j else 0.0 for j in range(4)] if i < 4 else [0.0] * 8
        for i in range(8)
    ]
    exponential = matrix_exponential(augmented)
    return [row[:4] for row in exponential[:4]], [row[4:] for row in exponential[:4]]


def _riccati(v: float, B: float, c: float, t: float) -> tuple[float, float]:
    """(v(t), distance) of dv/dt = B - c*v*v from v >= 0 while v stays > 0 (c >= 0), in the forms
    that keep their precision for small c*v*t: s = sqrt(|B|/c), k = sqrt(|B|*c),
    B > 0: v(t) = s*(v + s*tanh(k*t))/(s + v*tanh(k*t)) (tanh and coth solutions alike),
    B < 0: v(t) = s*(v - s*tan(k*t))/(s + v*tan(k*t))."""
    if c == 0.0:
        return v + B * t, v * t + 0.5 * B * t * t
    if B == 0.0:
        return v / (1.0 + c * v * t), math.log1p(c * v * t) / c
    s, kt = math.sqrt(abs(B) / c), math.sqrt(abs(B) * c) * t
    if B > 0.0:
        T = math.tanh(kt)
        if kt > 20.0:  # log(cosh(kt) + v/s*sinh(kt)) without overflow
            ratio = v / s
            return s * (v + s * T) / (s + v * T), (
                kt + math.log(0.5 * (1.0 + ratio)) + math.log1p(math.exp(-2.0 * kt) * (1.0 - ratio) / (1.0 + ratio))
            ) / c
        half = math.sinh(0.5 * kt)
        return s * (v + s * T) / (s + v * T), math.log1p(2.0 * half * half + v / s * math.sinh(kt)) / c
    T, half = math.tan(kt), math.sin(0.5 * kt)
    return s * (v - s * T) / (s + v * T), math.log1p(v / s * math.sin(kt) - 2.0 * half * half) / c


def _stop_time(v: float, B: float, c: float) -> float:
    """Time for v > 0 to reach 0 under dv/dt = B - c*v*v with B < 0."""
    if c == 0.0:
        return -v / B
    return math.atan(v / math.sqrt(-B / c)) / math.sqrt(-B * c)


def wheels_locked(omegas: tuple) -> bool:
    """Every wheel speed [rad/s] within REST_SPEED of 0 (the wheels locked by their brakes)."""
    return all(abs(omega) <= REST_SPEED for omega in omegas)


def held_at_rest(v: float, F_tires: float, locked: bool, rolling: float) -> bool:
    """Whether a car at speed v [m/s] is held at rest: v = 0 and every wheel locked, or
    |F_tires| <= rolling resistance [N]."""
    return v == 0.0 and (locked or abs(F_tires) <= rolling)


def longitudinal_motion(
    v: float, F_tires: float, h: float, *, m: float, g: float, f_roll: float, c_air: float, locked: bool = False
) -> list:
    """Pieces [(duration, v at its end, distance, road force sum F_i - rolling resistance)] of the
    longitudinal motion over h with the tire force sum F_tires held: the car stops where v reaches
    0 and stays stopped if every wheel is locked (locked) or while |F_tires| <= f_roll*m*g (else it
    moves off with the excess)."""
    rolling, c = f_roll * m * g, c_air / m
    pieces, left = [], h
    while left > 0.0:
        if v == 0.0:
            if held_at_rest(v, F_tires, locked, rolling):
                pieces.append((left, 0.0, 0.0, 0.0))
                return pieces
            direction = math.copysign(1.0, F_tires)
        else:
            direction = math.copysign(1.0, v)
        road = F_tires - direction * rolling
        B = direction * road / m  # in the direction of motion
        speed = abs(v)
        if B < 0.0 and speed > 0.0:
            stop = _stop_time(speed, B, c)
            if stop < left:
                pieces.append((stop, 0.0, direction * _riccati(speed, B, c, stop)[1], road))
                v, left = 0.0, left - stop
                continue
        end, distance = _riccati(speed, B, c, left)
        pieces.append((left, direction * max(end, 0.0), direction * distance, road))
        return pieces
    return pieces


def vehicle_step(
    state: VehicleState, forces: tuple, h: float, propagators=None, *, locked: bool = False, **p
) -> VehicleState:
    """The state after h [s] with the tire forces (FL, FR, RL, RR) [N] held, locked: every wheel
    locked over the step; propagators: body_propagators(p, h), reused by the caller for repeated
    steps of one size."""
    y = list(state[2:])
    x, v = state.x, state.v
    for duration, v_end, distance, road in longitudinal_motion(
        state.v, sum_in_order(forces), h, m=p["m"], g=p["g"], f_roll=p["f_roll"], c_air=p["c_air"], locked=locked
    ):
        E, G = propagators if propagators is not None and duration == h else body_propagators(p, duration)
        pitching = -p["h_cg"] * road / p["I_pitch"]
        y = [sum_in_order(E[i][j] * y[j] for j in range(4)) + G[i][3] * pitching for i in range(4)]
        x, v = x + distance, v_end
    return VehicleState(x, v, *y)


def vehicle_acceleration(
    state: VehicleState, forces: tuple, *, m: float, g: float, f_roll: float, c_air: float, locked: bool = False, **_
) -> float:
    """dv/dt [m/s^2] at a state with the tire forces applied (0 for a car held at rest)."""
    total = sum_in_order(forces)
    if held_at_rest(state.v, total, locked, f_roll * m * g):
        return 0.0
    direction = math.copysign(1.0, state.v if state.v != 0.0 else total)
    return (total - direction * f_roll * m * g - c_air * state.v * abs(state.v)) / m
