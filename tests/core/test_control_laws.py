"""Equations 1-5 with hand-computed numbers and the sign conventions of the paper (Sec. III)."""

import pytest

from app.core.position_control import motor_command_eq1, wrist_torque_eq2
from app.core.torque_control import ankle_torque_eq3, motor_velocity_eq4, wrist_torque_eq5


def test_eq1_desired_drum_plus_cable_compensation_plus_learning():
    d0 = (53.0, 26.0, 26.0)
    # +1° digit through r_d/r_pm = 2 → +2° drum; k_c = 0.9 °/N·m at 10 N·m → +9°; ILC +0.5° digit → +1° drum
    cmd = motor_command_eq1((54.0, 26.0, 25.0), d0, 2.0, 0.9, (10.0, 0.0, 20.0), (0.5, 0.0, 0.0))
    assert cmd == pytest.approx((2.0 + 9.0 + 1.0, 0.0, -2.0 + 18.0))


def test_eq2_plantarflexion_torque_is_felt_as_wrist_extension():
    assert wrist_torque_eq2(0.006, 100.0) == pytest.approx(0.6)
    assert wrist_torque_eq2(0.006, -50.0) == pytest.approx(-0.3)  # heel load → flexion


def test_eq3_wrist_flexion_adds_plantarflexion_torque_with_default_sign():
    from app.core.params import Gains

    g = Gains()
    assert g.k_a_nm_per_deg < 0
    assert ankle_torque_eq3(6.0, -1.5, 10.0, 0.0) == pytest.approx(60.0)
    assert ankle_torque_eq3(6.0, -1.5, 10.0, -10.0) == pytest.approx(75.0)  # flexion: more plantarflexion
    assert ankle_torque_eq3(6.0, -1.5, 10.0, 10.0) == pytest.approx(45.0)


def test_eq4_velocity_is_proportional_to_torque_error():
    assert motor_velocity_eq4(25.0, (0.0, 30.0, 30.0), (2.0, 20.0, 35.0)) == pytest.approx((-50.0, 250.0, -125.0))


def test_eq5_virtual_spring_pulls_back_to_zero():
    assert wrist_torque_eq5(0.02, 20.0) == pytest.approx(-0.4)
    assert wrist_torque_eq5(0.02, -10.0) == pytest.approx(0.2)
