"""Rig files (app/devices/rig_file.py): the shipped ones, validation messages, the calibration."""

from __future__ import annotations

import random
from pathlib import Path

import pytest

from app.core.params import DeviceParams
from app.devices.rig_file import RigError, check_rig, load_rig, resolve_rig_path

ROOT = Path(__file__).resolve().parents[2]
RIGS = sorted((ROOT / "rigs").glob("*.yaml"))


@pytest.mark.parametrize("path", RIGS, ids=[p.stem for p in RIGS])
def test_shipped_rigs_are_valid(path):
    assert check_rig(path) == []


def test_the_shipped_rigs_carry_the_built_in_device():
    assert load_rig(ROOT / "rigs" / "sim.yaml").device == DeviceParams()
    loop = load_rig(ROOT / "rigs" / "loopback.yaml")
    assert loop.device == DeviceParams() and loop.backend == "udp" and loop.arming == "required"
    assert load_rig(ROOT / "rigs" / "sim.yaml").arming == "none"


def test_a_bare_name_is_a_shipped_rig():
    assert resolve_rig_path("loopback") == ROOT / "rigs" / "loopback.yaml"
    assert resolve_rig_path("x/y.yaml") == Path("x/y.yaml")


def test_calibration_round_trip_raw_si_raw():
    cal = load_rig(ROOT / "rigs" / "loopback.yaml").calibration
    rng = random.Random(5)
    for _ in range(2000):
        wc = rng.randrange(-2000, 2000)
        dc = tuple(rng.randrange(-50000, 50000) for _ in range(3))
        mc = tuple(rng.randrange(-2**31, 2**31) for _ in range(3))
        gv = tuple(rng.uniform(-10, 10) for _ in range(3))
        si = cal.sensor_si(wc, dc, mc, gv)
        w2, d2, m2, g2 = cal.sensor_raw(*si)
        assert (w2, d2, m2) == (wc, dc, mc)
        assert max(abs(a - b) for a, b in zip(g2, gv, strict=True)) <= 1e-9
        wv, dv = rng.uniform(-3, 3), tuple(rng.uniform(-8, 8) for _ in range(3))
        back = cal.command_raw(*cal.command_si(wv, dv))
        assert abs(back[0] - wv) <= 1e-9 and max(abs(a - b) for a, b in zip(back[1], dv, strict=True)) <= 1e-9


def test_si_to_raw_to_si_is_within_one_count():
    cal = load_rig(ROOT / "rigs" / "loopback.yaml").calibration
    for deg in (0.0, 12.34, -7.77, 84.9):
        wrist, digits, _, drums = cal.sensor_si(*cal.sensor_raw(deg, (deg,) * 3, (0.0,) * 3, (deg,) * 3))
        assert abs(wrist - deg) <= 0.09 + 1e-12 and all(abs(d - deg) <= 0.09 + 1e-12 for d in digits)
        assert all(abs(d - deg) <= 360 / 8192 / 2 + 1e-12 for d in drums)


def _messages(tmp_path, text: str) -> list[str]:
    p = tmp_path / "r.yaml"
    p.write_text(text)
    with pytest.raises(RigError) as exc:
        load_rig(p)
    return exc.value.messages


GOOD = (ROOT / "rigs" / "loopback.yaml").read_text()


@pytest.mark.parametrize("old, new, expected", [
    ("backend: udp", "backend: udpp", r"r\.yaml:\d+: backend: 'udpp' is not a valid backend; allowed: sim, udp"),
    ("target_port: 47011 ", "target_port: 70000 ", r":\d+: link\.target_port: 70000 is out of range; allowed: 1–65535"),
    ("link_timeout_ms: 20 ", "link_timout_ms: 20 ", r"link\.link_timout_ms: unknown field .*did you mean 'link_timeout_ms'"),
    ("heel: {deg_per_count: 0.18, sign: -1", "heel: {deg_per_count: 0.18, sign: 2",
     r"calibration\.digit_encoders\.heel\.sign: 2 is not a sign; allowed: 1 or -1"),
    ("v_per_nm: 3.17", "v_per_nm: 31.7",
     r"calibration\.wrist_amplifier\.v_per_nm: 31\.7 V at the device's 1 N·m exceeds the outputs' ±10 V; allowed"),
    ("heel: {nm_per_v: 25.0", "heel: {nm_per_v: 0", r"strain_gauges\.heel\.nm_per_v: 0 is out of range; allowed: nonzero"),
    ("capstan_ratio: 27.0", "capstan_ratio: -27", r"device\.capstan_ratio: must be positive"),
    ("rig: loopback", "rig: a-name-that-is-far-too-long-for-the-handshake", r":\d+: rig: .* must be 1–32 ASCII"),
    ("target_address: 127.0.0.1", "target_address: 127.0.0.300", r"link\.target_address: '127\.0\.0\.300' is not an IP"),
    ("sample_deadline_ms: 2.0", "sample_deadline_ms: 50", r"link\.sample_deadline_ms: 50 ms must be below link_timeout_ms"),
])
def test_validation_messages_name_file_line_field_and_what_is_allowed(tmp_path, old, new, expected):
    import re

    assert old in GOOD
    messages = _messages(tmp_path, GOOD.replace(old, new, 1))
    assert any(re.search(expected, m) for m in messages), messages
    line = int(messages[0].split(":")[1])
    assert new.split(":")[0].strip().split()[-1].strip("{") in GOOD.replace(old, new, 1).splitlines()[line - 1]


def test_a_missing_digit_and_a_missing_file(tmp_path):
    text = GOOD.replace("    toe_medial: {nm_per_v: 17.5, offset_v: 0.004}\n", "")
    assert any("strain_gauges.toe_medial: missing" in m for m in _messages(tmp_path, text))
    with pytest.raises(RigError, match="cannot read the file"):
        load_rig(tmp_path / "nope.yaml")


def test_rig_check_command(capsys):
    from app.cli import main

    assert main(["rig", "check", str(ROOT / "rigs" / "loopback.yaml"), "sim"]) == 0
    assert "OK  rig 'loopback'" in capsys.readouterr().out


def test_a_protocol_lowers_the_rigs_limits_and_never_sets_a_constant(tmp_path):
    from dataclasses import replace

    from app.protocol.loader import ProtocolError, load_plan

    rig_device = replace(DeviceParams(), heel_torque_max_nm=90.0, capstan_ratio=30.0)
    text = (ROOT / "protocols" / "demo.yaml").read_text()
    p = tmp_path / "p.yaml"
    p.write_text(text.replace("blocks:\n", "device: {heel_torque_max_nm: 95}\nblocks:\n", 1))
    with pytest.raises(ProtocolError, match="95 is above the device's rig's 90"):
        load_plan(p, rig_device)
    plan = load_plan(ROOT / "protocols" / "demo.yaml", rig_device)
    assert plan.trials[0].device == rig_device
