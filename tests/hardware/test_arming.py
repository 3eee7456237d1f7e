"""Arming: the pre-trial check with the drives disabled (a failed check moves nothing, exit 2), and
`teleop rig zero` taring the gauges from the live target so the check then passes."""

from __future__ import annotations

import math
import re
import time
from pathlib import Path

import h5py
import numpy as np
import pytest
import yaml

from app.cli import main
from app.core.params import DeviceParams
from app.core.samples import SensorSample
from app.devices.arming import GAUGE_ZERO_TOL_NM, check_samples
from app.devices.rig_file import load_rig
from app.devices.udp import wire

from .link_helpers import LOOPBACK, seated, write


def _run(capsys, protocol: Path, rig: Path, out: Path) -> tuple[int, str, str]:
    rc = main(["run", str(protocol), "--rig", str(rig), "--out", str(out), "--quiet", "--participant", "HW"])
    cap = capsys.readouterr()
    return rc, cap.out, cap.err


def _sample(k: int, torque=(0.5, -0.3, 0.2), digits=(53.1, 26.3, 26.3), wrist=0.0) -> SensorSample:
    return SensorSample(k * 0.001, k, wrist, digits, torque, (0.0, 0.0, 0.0))


def test_the_check_names_each_problem_and_passes_a_quiet_unloaded_rig() -> None:
    dev = DeviceParams()
    ok = [_sample(k) for k in range(20)]
    assert check_samples(ok, dev, "seated") == []
    loaded = [_sample(k, torque=(GAUGE_ZERO_TOL_NM + 1.0, 0.0, -GAUGE_ZERO_TOL_NM - 2.0)) for k in range(20)]
    problems = check_samples(loaded, dev, "seated")
    assert problems == [f"heel gauge reads +{GAUGE_ZERO_TOL_NM + 1:.1f} N·m unloaded (more than ±5 N·m)",
                        f"toe_medial gauge reads -{GAUGE_ZERO_TOL_NM + 2:.1f} N·m unloaded (more than ±5 N·m)"]
    assert check_samples(loaded, dev, "walking") == []  # a standing/walking participant loads the foot
    stuck = [_sample(3) for _ in range(20)]
    assert check_samples(stuck, dev, "seated") == ["the rig's tick counter does not advance (no sensor stream)"]
    wild = [_sample(k, digits=(53.1, 95.0, 26.3), wrist=-80.0) for k in range(20)]
    assert check_samples(wild, dev, "walking") == ["wrist encoder -80.0° outside ±75°",
                                                   "toe_lateral encoder 95.0° outside 0…85°"]
    nan = [_sample(k, torque=(math.nan, 0.0, 0.0)) for k in range(20)]
    assert check_samples(nan, dev, "seated") == ["a sensor reads NaN or infinity"]


def test_a_drifted_gauge_zero_refuses_the_trial_before_any_motion_then_rig_zero_tares_it(tmp_path, emulator, capsys):
    emu = emulator("--lockstep", "--gauge-offset-v", "0.4", "--seed", "11")  # heel +10 N·m, toes +7 N·m
    proto = write(tmp_path, "s.yaml", seated(2))
    rc, out, err = _run(capsys, proto, emu.rig, tmp_path / "before")
    assert rc == 2, err
    assert "drives not enabled, the pre-trial check failed" in err and "heel gauge reads +10" in err
    assert "teleop rig zero" in err
    emu.wait_for(r"session 1: host said BYE", 5.0)
    assert not any("drives enabled" in line for line in emu.lines)  # nothing moved
    with h5py.File(out.strip().splitlines()[-1], "r") as f:
        assert len(f["trials"]) == 0  # no trial was started

    rc = main(["rig", "zero", str(emu.rig)])
    cap = capsys.readouterr()
    assert rc == 0, cap.err
    zero_file = Path(cap.out.strip().splitlines()[-1])
    assert zero_file.parent == emu.rig.parent and re.fullmatch(r"rig\.zero-\d{8}-\d{6}\.yaml", zero_file.name)
    zero = yaml.safe_load(zero_file.read_text())
    truth = load_rig(LOOPBACK, zero=False).calibration
    for i, name in enumerate(("heel", "toe_lateral", "toe_medial")):
        # the emulator's gauge truly reads offset + 0.4 V unloaded (plus the simulated gauge error)
        assert abs(zero["gauge_offset_v"][name] - (truth.strain_gauges[i].offset_v + 0.4)) < 2.0 / truth.strain_gauges[i].nm_per_v
        assert abs(zero["digit_offset_deg"][name] - truth.digit_encoders[i].offset_deg) < 1.0
    assert load_rig(emu.rig).zero_file == str(zero_file)  # `zero: latest` applies it

    rc, out, err = _run(capsys, proto, emu.rig, tmp_path / "after")
    assert rc == 0, err
    emu.wait_for(r"drives enabled \(armed by the host\)", 5.0)
    with h5py.File(out.strip().splitlines()[-1], "r") as f:
        (g,) = f["trials"].values()
        assert g.attrs["status"] == "completed"
        tau = g["digit_torque_nm"][:200]
    assert np.abs(tau.mean(axis=0)).max() < 2.0  # tared: the unloaded gauges read near 0 N·m


def test_rig_zero_refuses_a_pose_far_from_the_zero_pose_and_writes_nothing(tmp_path, emulator, capsys):
    emu = emulator("--lockstep", "--seed", "12")
    rc = main(["rig", "zero", str(emu.rig), "--height-m", "0.05", "--ticks", "50"])  # the emulator: 0.08
    err = capsys.readouterr().err
    assert rc == 2
    assert "not at the zero pose" in err and "hold the prosthesis there" in err
    assert not list(emu.rig.parent.glob("rig.zero-*.yaml"))


def test_a_pressed_hardware_estop_refuses_arming_with_that_reason(tmp_path, emulator, capsys):
    emu = emulator("--lockstep", "--estop-at", "0", "--seed", "13")
    rc, out, err = _run(capsys, write(tmp_path, "s.yaml", seated(2)), emu.rig, tmp_path / "out")
    assert rc == 2, err
    assert "drives not enabled: hardware E-STOP pressed" in err
    assert not any("drives enabled" in line for line in emu.lines)


def test_after_a_lost_link_the_next_trial_reconnects_or_refuses_with_the_reason(tmp_path, emulator):
    from app.core.samples import RigCommand
    from app.devices.arming import ArmingRefused, pre_trial_check
    from app.devices.errors import LinkLost
    from app.devices.udp.backend import UdpBackend

    first = emulator("--lockstep", "--seed", "14")
    rig = load_rig(first.rig)
    b = UdpBackend(rig)
    b.open()
    try:
        b.set_condition("seated", "position")
        pre_trial_check(b, rig.device, "seated", rig.name)
        first.kill()
        with pytest.raises(LinkLost):
            for _ in range(10_000):  # the link timeout (lockstep: 250 ms) ends it
                b.write(RigCommand(0.0, b.read().motor_angle_deg, True))
        with pytest.raises(ArmingRefused, match="no answer from the target.*the drives stay disabled"):
            b.set_condition("seated", "position")  # nobody there: refused, nothing enabled
        second = emulator("--lockstep", "--seed", "15", "--port", str(first.port))
        b.set_condition("seated", "position")  # a new handshake with the target that came back
        samples = pre_trial_check(b, rig.device, "seated", rig.name)
        assert samples[-1].counter > samples[0].counter
        second.wait_for(r"session 1: host .* connected", 5.0)
    finally:
        b.close()


def test_a_watchdog_trip_between_the_check_and_the_first_tick_is_cleared_by_the_trials_arming(tmp_path, emulator):
    """Between the check and the trial's first tick the session file opens the trial group; a
    free-running target's watchdog (50 ms) may trip meanwhile. Before, the check had used up the
    arming (its commands had cleared the latches), so the trial's first sample raised TargetWatchdog:
    `teleop run` exited 3 with the drives never enabled (seen under load in test_link's host-killed test)."""
    from app.core.samples import RigCommand
    from app.devices.arming import pre_trial_check
    from app.devices.udp.backend import UdpBackend

    emu = emulator("--seed", "16")  # free-running at 1 kHz
    rig = load_rig(emu.rig)
    b = UdpBackend(rig)
    b.open()
    try:
        b.set_condition("seated", "position")
        pre_trial_check(b, rig.device, "seated", rig.name)
        deadline = time.monotonic() + 5.0
        while not b.status & wire.ST_WATCHDOG:  # no commands: the target's watchdog trips
            assert time.monotonic() < deadline, "the target's watchdog did not trip"
            b.read()
        for _ in range(200):  # the trial's ticks: no TargetWatchdog, the drives get enabled
            s = b.read()
            b.write(RigCommand(0.0, s.motor_angle_deg, True))
        emu.wait_for(r"drives enabled \(armed by the host\)", 5.0)
    finally:
        b.close()
