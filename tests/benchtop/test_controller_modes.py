"""The benchtop test modes of the controller (app/core/benchtop.py; their laws: app/core/laws/benchtop.py):
the reference replaces the wrist, the paper's control laws act on it, and the safety layer limits it as
in walking."""

from __future__ import annotations

import pytest

from app.core import benchtop as bt
from app.core.controller import Controller
from app.core.kinematics import ankle_to_digits
from app.core.params import DeviceParams, Fit, Gains
from app.core.samples import SensorSample

DEV, FIT = DeviceParams(), Fit()
D0 = ankle_to_digits(0.0, FIT, DEV)


def sample(k: int, wrist_deg: float = 0.0, torque=(0.0, 0.0, 0.0), digits=D0) -> SensorSample:
    return SensorSample(k * 0.001, k, wrist_deg, digits, torque, (0.0, 0.0, 0.0))


def running(mode: str, gains: Gains | None = None) -> Controller:
    """A controller past its 0.5 s soft ramp in."""
    c = Controller(DEV, gains or Gains(), FIT, mode=mode)
    c.start(0.0)
    for k in range(600):
        c.step(k * 0.001, sample(k))
    return c


def test_every_benchtop_mode_is_a_controller_mode_and_unknown_names_are_refused():
    for mode in bt.BENCHTOP_MODES:
        Controller(DEV, mode=mode)
    with pytest.raises(ValueError, match="ankle_torque_response"):
        Controller(DEV, mode="ankle_torque")


def test_position_test_commands_the_reference_angle_through_the_position_chain():
    c = running(bt.ANKLE_POSITION_RESPONSE)
    c.set_reference(7.5)
    for k in range(600, 650):  # the drums get there within their rate limit
        cmd = c.step(k * 0.001, sample(k, wrist_deg=40.0))  # the wrist is not the input any more
    assert cmd.ankle_desired_deg == pytest.approx(7.5)
    assert cmd.digit_desired_deg == pytest.approx(ankle_to_digits(7.5, FIT, DEV))
    # Eq. 1 with no load: drum = (r_d/r_pm)·(digit − digit0), dorsiflexion lowers the heel digit's tip
    assert cmd.command.motor_angle_cmd_deg[0] == pytest.approx(2.0 * (cmd.digit_desired_deg[0] - D0[0]), abs=1e-6)
    assert cmd.command.wrist_torque_cmd_nm == 0.0 and not cmd.ilc_on


def test_position_test_reference_is_clamped_to_the_ankle_range_and_reported():
    c = running(bt.ANKLE_POSITION_RESPONSE)
    c.drain_events()
    c.set_reference(30.0)
    cmd = c.step(0.6, sample(600))
    assert cmd.ankle_desired_deg == pytest.approx(DEV.ankle_range_deg)
    assert any(e.kind == "saturation" and "ankle" in e.detail for e in c.drain_events())


def test_torque_test_drives_every_digit_by_eq4_toward_the_reference():
    g = Gains()
    c = running(bt.ANKLE_TORQUE_RESPONSE, g)
    c.set_reference(10.0)
    before = c._prev_motor
    cmd = c.step(0.6, sample(600, torque=(4.0, 10.0, 12.0)))
    assert cmd.digit_torque_desired_nm == (10.0, 10.0, 10.0)
    step = [cmd.command.motor_angle_cmd_deg[i] - before[i] for i in range(3)]
    # θ̇ = k_p·(τ_des − τ): too little torque reels in, too much pays out, on target holds
    assert step == pytest.approx([g.k_p_deg_s_per_nm * e * 0.001 for e in (6.0, 0.0, -2.0)])
    assert cmd.command.wrist_torque_cmd_nm == 0.0


def test_torque_test_never_asks_a_cable_to_push():
    c = running(bt.ANKLE_TORQUE_RESPONSE)
    c.set_reference(-5.0)
    assert c.step(0.6, sample(600)).digit_torque_desired_nm == (0.0, 0.0, 0.0)


def test_wrist_torque_test_is_open_loop_and_still_saturates_at_the_limit():
    c = running(bt.WRIST_TORQUE_RESPONSE)
    c.set_reference(0.02)
    assert c.step(0.6, sample(600, wrist_deg=10.0)).command.wrist_torque_cmd_nm == pytest.approx(0.02)
    c.set_reference(3.0)
    out = [c.step(0.6 + k * 0.001, sample(601 + k)).command.wrist_torque_cmd_nm for k in range(100)]
    assert max(out) == pytest.approx(1.0)  # ±1 N·m saturation, reached through the rate limit
    assert out[0] == pytest.approx(0.02 + 0.04)  # 40 N·m/s rate limit: 0.04 N·m per tick


def test_static_wrist_test_is_the_eq5_virtual_spring():
    g = Gains()
    c = running(bt.WRIST_STATIC_TORQUE, g)
    c.set_reference(0.5)  # the hanging mass (kg): the rig's input, not the controller's
    for k in range(600, 650):  # the torque gets there within its rate limit
        cmd = c.step(k * 0.001, sample(k, wrist_deg=-5.0))
    assert cmd.command.wrist_torque_cmd_nm == pytest.approx(g.k_w_nm_per_deg * 5.0)
    assert cmd.ankle_desired_deg == 0.0  # the prosthesis holds its neutral pose
