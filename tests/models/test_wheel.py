"""One-wheel dynamics and brake ramp: exact piecewise-linear motion, locking without chatter."""

import pytest

from tirefriction.fmi.interface import ONE_WHEEL
from tirefriction.models.wheel import brake_ramp, one_wheel_step

P = {k: v for k, v in ONE_WHEEL.default_parameters().items() if k in ("m", "J", "r")}


def test_free_rolling_is_linear():
    v, omega = one_wheel_step(20.0, 60.0, -1000.0, 50.0, 0.0, 0.01, **P)
    assert v == pytest.approx(20.0 - 1000.0 * 0.01 / 350.0, rel=1e-15)
    assert omega == pytest.approx(60.0 + (50.0 + 0.3 * 1000.0) * 0.01 / 1.0, rel=1e-15)


def test_brake_opposes_rotation_both_ways():
    _, forward = one_wheel_step(20.0, 60.0, 0.0, 0.0, 100.0, 0.01, **P)
    _, backward = one_wheel_step(-20.0, -60.0, 0.0, 0.0, 100.0, 0.01, **P)
    assert forward == pytest.approx(60.0 - 1.0) and backward == pytest.approx(-60.0 + 1.0)


def test_wheel_locks_within_the_step_and_stays_locked():
    # omega = 1 rad/s, deceleration (1200 - 0.3*1000)/1 = 900 rad/s^2: stops after 1.1 ms
    v, omega = one_wheel_step(20.0, 1.0, 1000.0 * -1.0, 0.0, 1200.0, 0.01, **P)
    assert omega == 0.0
    assert v == pytest.approx(20.0 - 1000.0 * 0.01 / 350.0, rel=1e-15)
    for _ in range(100):  # held: no chatter around zero
        v, omega = one_wheel_step(v, omega, -1000.0, 0.0, 1200.0, 0.01, **P)
        assert omega == 0.0


def test_wheel_unlocks_when_the_torque_exceeds_the_brake():
    # |T_drive - r*F| = |0 - 0.3*(-3000)| = 900 > T_brake = 600: the wheel spins up with 300 N*m
    _, omega = one_wheel_step(20.0, 0.0, -3000.0, 0.0, 600.0, 0.01, **P)
    assert omega == pytest.approx(300.0 * 0.01 / 1.0, rel=1e-15)
    # stopping and restarting in one step: 0.5 rad/s stops in 0.5/1500 s, then 300 rad/s^2
    _, omega = one_wheel_step(20.0, -0.5, -3000.0, 0.0, 600.0, 0.01, **P)
    assert omega == pytest.approx(300.0 * (0.01 - 0.5 / 1500.0), rel=1e-14)


def test_brake_ramp():
    ramp = {"t_start": 0.1, "t_ramp": 0.5, "T_max": 1200.0}
    assert [brake_ramp(t, **ramp) for t in (0.0, 0.1, 0.35, 0.6, 5.0)] == pytest.approx([0, 0, 600, 1200, 1200])
    assert brake_ramp(0.2, t_start=0.1, t_ramp=0.0, T_max=5.0) == 5.0


def test_a_quarter_car_stopping_on_a_locked_wheel_is_held_at_rest():
    # v = 0.1 m/s braked at 10 m/s^2 over 0.1 s: it reaches v = 0 at 0.01 s, where the locked wheel
    # holds it (the sliding force cannot reverse it); at rest it stays; with the wheel turning the
    # body moves on as m*dv/dt = F says
    m, J, r = 350.0, 1.0, 0.3
    assert one_wheel_step(0.1, 0.0, -m * 10.0, 0.0, 5000.0, 0.1, m=m, J=J, r=r) == (0.0, 0.0)
    assert one_wheel_step(0.0, 0.0, 500.0, 0.0, 5000.0, 0.1, m=m, J=J, r=r) == (0.0, 0.0)
    v, omega = one_wheel_step(0.1, 50.0, -m * 10.0, 0.0, 0.0, 0.1, m=m, J=J, r=r)
    assert omega != 0.0 and v == pytest.approx(0.1 - 1.0, rel=1e-15)
