"""Kinematics: hand-computed values, sign conventions and round trips to 1e-9."""

import math
import random

import pytest

from app.core.kinematics import (
    ankle_to_digits_deg,
    ankle_torque_from_digits,
    digit_to_motor_deg,
    digit_torques_from_ankle,
    digits_to_ankle_deg,
    motor_to_digit_deg,
    wrist_to_ankle_deg,
)


def test_wrist_extension_drives_dorsiflexion_scaled_by_alpha_and_clamped():
    assert wrist_to_ankle_deg(10.0, 0.5, 19.0) == 5.0
    assert wrist_to_ankle_deg(-10.0, 0.5, 19.0) == -5.0  # flexion -> plantarflexion
    assert wrist_to_ankle_deg(50.0, 0.5, 19.0) == 19.0
    assert wrist_to_ankle_deg(-50.0, 0.5, 19.0) == -19.0


def test_neutral_pose_by_hand():
    # h = 0.08 m, heel 0.10 m: the heel meets the sole line at asin(h/L) below horizontal.
    heel, lat, med = ankle_to_digits_deg(0.0, 0.08, 3.0, 0.10, 0.18)
    assert heel == pytest.approx(math.degrees(math.asin(0.8)), abs=1e-12)  # 53.1301°
    toe = math.degrees(math.asin(0.08 / 0.18))  # 26.3878°
    assert lat == pytest.approx(toe + 1.5, abs=1e-12)
    assert med == pytest.approx(toe - 1.5, abs=1e-12)


def test_dorsiflexion_moves_heel_tip_down_and_toe_tip_up():
    h0, t0, _ = ankle_to_digits_deg(0.0, 0.08, 0.0, 0.10, 0.18)
    h1, t1, _ = ankle_to_digits_deg(7.0, 0.08, 0.0, 0.10, 0.18)
    assert h1 - h0 == pytest.approx(7.0, abs=1e-9)  # heel digit reels in (Fig. 4A)
    assert t1 - t0 == pytest.approx(-7.0, abs=1e-9)  # toes lift


def test_round_trip_to_1e_9_over_range_and_fits():
    rng = random.Random(1)
    for _ in range(2000):
        ankle = rng.uniform(-19.0, 19.0)
        h = rng.uniform(0.03, 0.09)
        off = rng.uniform(-10.0, 10.0)
        digits = ankle_to_digits_deg(ankle, h, off, 0.10, 0.18)
        a, hh, oo = digits_to_ankle_deg(digits, 0.10, 0.18)
        assert abs(a - ankle) < 1e-9 and abs(hh - h) < 1e-9 and abs(oo - off) < 1e-9
        assert ankle_to_digits_deg(a, hh, oo, 0.10, 0.18) == pytest.approx(digits, abs=1e-9)


def test_digit_motor_drum_round_trip_and_ratio():
    # r_d / r_pm = 2: one digit degree is two drum degrees of the same cable length
    assert digit_to_motor_deg(54.0, 53.0, 0.0, 2.0) == 2.0
    for psi in (10.0, 53.13, 70.0):
        m = digit_to_motor_deg(psi, 53.13, 4.0, 2.0)
        assert motor_to_digit_deg(m, 53.13, 4.0, 2.0) == pytest.approx(psi, abs=1e-12)


def test_ankle_torque_signs_and_split():
    assert ankle_torque_from_digits((10.0, 30.0, 30.0)) == 50.0  # toes plantarflex, heel dorsiflexes
    assert digit_torques_from_ankle(50.0) == (0.0, 25.0, 25.0)
    assert digit_torques_from_ankle(-20.0) == (20.0, 0.0, 0.0)
    for tau in (-80.0, -1.0, 0.0, 3.0, 120.0):
        assert ankle_torque_from_digits(digit_torques_from_ankle(tau)) == pytest.approx(tau)


def test_closed_form_inverse_equals_geometric_construction():
    from app.core.kinematics import neutral_digit_angles_deg

    bh, bt = neutral_digit_angles_deg(0.07, 0.10, 0.18)
    for ankle in (-19.0, -3.3, 0.0, 11.0, 19.0):
        heel, lat, med = ankle_to_digits_deg(ankle, 0.07, 4.0, 0.10, 0.18)
        assert heel == pytest.approx(bh + ankle, abs=1e-9)
        assert 0.5 * (lat + med) == pytest.approx(bt - ankle, abs=1e-9)


def test_sole_angle_matches_forward_map():
    from app.core.kinematics import sole_angle_deg

    rng = random.Random(7)
    for _ in range(200):
        d = (rng.uniform(20, 80), rng.uniform(5, 50), rng.uniform(5, 50))
        assert sole_angle_deg(d, 0.10, 0.18) == pytest.approx(digits_to_ankle_deg(d, 0.10, 0.18)[0], abs=1e-12)


def test_clamp_ankle_holds_the_range_and_passes_nan():
    from app.core.kinematics import clamp_ankle_deg

    assert clamp_ankle_deg(5.0, 19.0) == 5.0
    assert clamp_ankle_deg(25.0, 19.0) == 19.0
    assert clamp_ankle_deg(-25.0, 19.0) == -19.0
    assert math.isnan(clamp_ankle_deg(math.nan, 19.0))


def test_closed_form_map_is_the_geometric_one_and_keeps_the_hot_paths_operation_order():
    from app.core.kinematics import ankle_to_digits_closed_deg, neutral_digit_angles_deg

    rng = random.Random(3)
    for _ in range(200):
        h, off, ankle = rng.uniform(0.03, 0.09), rng.uniform(-10, 10), rng.uniform(-19, 19)
        bh, bt = neutral_digit_angles_deg(h, 0.10, 0.18)
        closed = ankle_to_digits_closed_deg(ankle, bh, bt, off)
        assert closed == pytest.approx(ankle_to_digits_deg(ankle, h, off, 0.10, 0.18), abs=1e-9)
        toe, half = bt - ankle, 0.5 * off
        assert closed == (bh + ankle, toe + half, toe - half)  # bit for bit: recorded runs depend on it
