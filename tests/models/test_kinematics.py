"""Slip and relative velocity as defined in the seed."""

import pytest

from tirefriction.models.kinematics import relative_velocity, slip_ratio, speeds_from_slip, stribeck


def test_braking_and_driving_slip():
    r = 0.3
    assert slip_ratio(20.0, 18.0 / r, r) == pytest.approx((20.0 - 18.0) / 20.0, rel=1e-15)
    assert slip_ratio(18.0, 20.0 / r, r) == pytest.approx((20.0 - 18.0) / 20.0, rel=1e-15)
    assert slip_ratio(20.0, 0.0, r) == 1.0  # locked wheel
    assert slip_ratio(0.0, 10.0, r) == 1.0  # spinning at standstill
    assert slip_ratio(0.0, 0.0, r) == 0.0
    assert slip_ratio(-20.0, -18.0 / r, r) == pytest.approx(0.1, rel=1e-14)  # reversing, braking


def test_speeds_from_slip_round_trip():
    r = 0.3
    for braking in (True, False):
        for slip in (0.0, 0.05, 0.5, 0.9):
            v, omega = speeds_from_slip(slip, 25.0, r, braking)
            assert slip_ratio(v, omega, r) == pytest.approx(slip, abs=1e-15)
            assert (relative_velocity(v, omega, r) <= 0.0) == braking or slip == 0.0


def test_stribeck_limits():
    assert stribeck(0.0, 0.5, 0.9, 12.5, 0.5) == 0.9
    assert stribeck(1e9, 0.5, 0.9, 12.5, 0.5) == pytest.approx(0.5, rel=1e-12)
    assert stribeck(-12.5, 0.5, 0.9, 12.5, 0.5) == pytest.approx(0.5 + 0.4 / 2.718281828459045, rel=1e-15)
