"""The UDP backend against the target emulator, end to end on 127.0.0.1 (ephemeral ports), and faults.

Every test is seeded; waits are on sockets and pipes with timeouts, never sleeps.
"""

from __future__ import annotations

import re
import signal
import socket
import struct
import threading
import time
import zlib
from pathlib import Path

import h5py
import numpy as np
import pytest

from app.cli import main
from app.core.samples import RigCommand
from app.devices.errors import HandshakeError, HardwareEstop
from app.devices.rig_file import load_rig
from app.devices.udp import wire
from app.devices.udp.backend import UdpBackend

from .link_helpers import LOOPBACK, MIXED, host, seated, write


def _run(capsys, protocol: Path, rig: Path, out: Path) -> tuple[int, Path | None, str]:
    rc = main(["run", str(protocol), "--rig", str(rig), "--out", str(out), "--quiet", "--participant", "HW"])
    cap = capsys.readouterr()
    lines = cap.out.strip().splitlines()
    return rc, Path(lines[-1]) if lines else None, cap.err


def _trials(path: Path) -> list[dict]:
    with h5py.File(path, "r") as f:
        out = []
        for k in sorted(f["trials"]):
            g = f["trials"][k]
            out.append({"attrs": dict(g.attrs), "time_s": g["time_s"][:], "events": [
                (float(e[0]), e[1].decode() if isinstance(e[1], bytes) else str(e[1]),
                 e[2].decode() if isinstance(e[2], bytes) else str(e[2])) for e in g["events"][:]],
                **{c: g[c][:] for c in ("safe", "heel_strike", "ilc_on", "haptics_on", "ankle_angle_deg",
                                         "ankle_desired_deg")}})
        return out


def test_mixed_protocol_over_udp_keeps_the_recording_contract(tmp_path, emulator, capsys):
    emu = emulator("--lockstep", "--seed", "3")
    proto = write(tmp_path, "mixed.yaml", MIXED)
    rc, path, err = _run(capsys, proto, emu.rig, tmp_path / "udp")
    assert rc == 0, err
    rc_sim = main(["run", str(proto), "--backend", "sim", "--seed", "3", "--out", str(tmp_path / "sim"), "--quiet",
                   "--participant", "HW"])
    sim_path = Path(capsys.readouterr().out.strip().splitlines()[-1])
    assert rc_sim == 0
    udp, sim = _trials(path), _trials(sim_path)
    with h5py.File(path, "r") as f:
        assert f.attrs["backend"] == "udp" and f.attrs["session_status"] == "completed"
    for u, s in zip(udp, sim, strict=True):
        a = u["attrs"]
        assert a["status"] == "completed", a["reason"]
        assert len(u["time_s"]) == len(s["time_s"]) == round(a["planned_duration_s"] * 1000)
        assert np.allclose(np.diff(u["time_s"]), 0.001)
        for key in ("link_packets_lost", "link_packets_late", "link_packets_corrupt", "link_rtt_p99_ms"):
            assert key in a
        assert a["link_packets_lost"] == 0 and a["link_packets_corrupt"] == 0
        assert bool(u["haptics_on"].any()) == bool(s["haptics_on"].any())
    walk_u, walk_s = udp[1], sim[1]
    hs_u, hs_s = int(walk_u["heel_strike"].sum()), int(walk_s["heel_strike"].sum())
    assert hs_u >= 8 and abs(hs_u - hs_s) <= 1
    assert any(k == "ilc_on" for _, k, _ in walk_u["events"])
    assert walk_u["ilc_on"][-1] == 1 and walk_u["ilc_on"][0] == 0
    err_u = walk_u["ankle_angle_deg"] - walk_u["ankle_desired_deg"]
    err_s = walk_s["ankle_angle_deg"] - walk_s["ankle_desired_deg"]
    rms_u, rms_s = float(np.sqrt(np.nanmean(err_u ** 2))), float(np.sqrt(np.nanmean(err_s ** 2)))
    assert rms_u < 5.0 and abs(rms_u - rms_s) < 0.25 * rms_s + 0.1, (rms_u, rms_s)


def test_one_percent_drop_completes_and_counts_the_losses(tmp_path, emulator, capsys):
    emu = emulator("--lockstep", "--drop", "0.01", "--seed", "1")
    rc, path, err = _run(capsys, write(tmp_path, "s.yaml", seated(4)), emu.rig, tmp_path / "out")
    assert rc == 0, err
    (t,) = _trials(path)
    a = t["attrs"]
    assert a["status"] == "completed" and len(t["time_s"]) == 4000
    assert 10 <= a["link_packets_lost"] <= 80  # ~1 % of 4000 sensor packets
    assert a["link_stale_ticks"] >= 1


def test_corrupt_packets_are_counted_never_used(tmp_path, emulator, capsys):
    emu = emulator("--lockstep", "--corrupt", "0.02", "--seed", "2")
    rc, path, err = _run(capsys, write(tmp_path, "s.yaml", seated(3)), emu.rig, tmp_path / "out")
    assert rc == 0, err
    (t,) = _trials(path)
    assert t["attrs"]["status"] == "completed"
    assert 20 <= t["attrs"]["link_packets_corrupt"] <= 150
    assert np.isfinite(t["ankle_angle_deg"]).all() and np.abs(t["ankle_angle_deg"]).max() < 30


def test_estop_at_reaches_the_controller_in_the_same_tick_and_latches(tmp_path, emulator, capsys):
    emu = emulator("--lockstep", "--estop-at", "1.5", "--seed", "4")
    rc, path, err = _run(capsys, write(tmp_path, "s.yaml", seated(4)), emu.rig, tmp_path / "out")
    assert rc == 3, err
    (t,) = _trials(path)
    a = t["attrs"]
    assert a["status"] == "aborted" and "hardware E-STOP" in a["reason"]
    estop = [ts for ts, k, _ in t["events"] if k == "safety:estop"]
    with h5py.File(path, "r") as f:  # --estop-at is the target's time; the trial starts after the arming check
        (g,) = f["trials"].values()
        target_time_s = g["target_time_s"][:]
    assert len(estop) == 1 and estop[0] == t["time_s"][-1]
    assert abs(target_time_s[-1] - 1.5) <= 0.003  # the tick whose sample carries the bit
    first_safe = float(t["time_s"][np.argmax(t["safe"] > 0.5)])
    assert first_safe == estop[0]  # safe state in that same tick's command
    assert t["time_s"][-1] == estop[0]  # and the trial ended there
    emu.wait_for(r"drives disabled.*hardware E-stop", 5.0)
    # the latch holds: a new trial's arming cannot clear it while the E-stop stays pressed
    b = UdpBackend(load_rig(emu.rig))
    b.open()
    try:
        b.set_condition("seated", "position")
        with pytest.raises(HardwareEstop):
            for _ in range(20):
                b.read()
                b.write(RigCommand(0.0, (0.0, 0.0, 0.0), True))
        assert not b.status & wire.ST_DRIVES_ENABLED
    finally:
        b.close()


def test_amplifier_fault_aborts_with_that_reason(tmp_path, emulator, capsys):
    emu = emulator("--lockstep", "--amp-fault-at", "1.0")
    rc, path, err = _run(capsys, write(tmp_path, "s.yaml", seated(3)), emu.rig, tmp_path / "out")
    assert rc == 3, err
    (t,) = _trials(path)
    assert t["attrs"]["status"] == "aborted" and "amplifier fault" in t["attrs"]["reason"]


def test_emulator_killed_ends_the_trial_interrupted_within_50_ms(tmp_path, emulator):
    emu = emulator("--seed", "5")  # free-running at 1 kHz
    proc = host(write(tmp_path, "s.yaml", seated(30)), emu.rig, tmp_path / "out")
    try:
        emu.wait_for(r"drives enabled", 30.0)
        emu.kill()
        out, err = proc.communicate(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
    assert proc.returncode == 3, err
    path = Path(out.strip().splitlines()[-1])
    (t,) = _trials(path)  # the file is intact
    a = t["attrs"]
    assert a["status"] == "interrupted" and a["reason"].startswith("link lost")
    gap_ms = float(re.search(r"for (\d+) ms", a["reason"]).group(1))
    assert 20 <= gap_ms <= 50
    assert t["safe"][-1] == 1


def test_host_killed_the_emulator_disables_its_drives_within_its_watchdog(tmp_path, emulator):
    emu = emulator("--seed", "6")  # free-running: the watchdog counts the target's ticks
    proc = host(write(tmp_path, "s.yaml", seated(30)), emu.rig, tmp_path / "out")
    try:
        try:
            emu.wait_for(r"drives enabled", 30.0)
        except AssertionError as err:  # say why the host stopped before arming
            if proc.poll() is None:
                proc.kill()
            _, errs = proc.communicate(timeout=30)
            raise AssertionError(f"{err}\nhost exit {proc.returncode}:\n{errs[-2000:]}") from None
        proc.send_signal(signal.SIGKILL)
        proc.wait(10)
        line = emu.wait_for(r"drives disabled.*watchdog", 5.0)
    finally:
        if proc.poll() is None:
            proc.kill()
        proc.communicate()
    m = re.search(r"tick (\d+) .*last at tick (\d+)", line)
    disabled, last = int(m.group(1)), int(m.group(2))
    watchdog_ticks = int(load_rig(LOOPBACK).link.target_watchdog_ms)
    assert 0 < disabled - last <= watchdog_ticks


# --- the handshake, with a fake target -------------------------------------------------------------
class FakeTarget:
    """A socket on 127.0.0.1 that answers HELLO with `reply(hello_seq) -> bytes` and then sends `then`."""

    def __init__(self, reply, then: list[bytes] = (), first_after_s: float = 0.0):
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.bind(("127.0.0.1", 0))
        self.sock.settimeout(0.2)
        self.closed = False
        self.port = self.sock.getsockname()[1]
        self.reply, self.then = reply, list(then)
        self.first_after_s = first_after_s
        """A slow target: its stream starts this long after the host's first command."""
        self.commands: list[bytes] = []
        self.thread = threading.Thread(target=self._serve, daemon=True)
        self.thread.start()

    def _serve(self):
        addr = None
        while not self.closed:
            try:
                data, frm = self.sock.recvfrom(2048)
            except TimeoutError:
                continue
            except OSError:
                return
            if addr is None:
                addr = frm
                self.sock.sendto(self.reply(wire.decode(data).seq), addr)
                continue
            self.commands.append(data)
            if len(self.commands) == 1:  # the stream starts when the host is listening for it
                time.sleep(self.first_after_s)
                for pkt in self.then:
                    self.sock.sendto(pkt, addr)

    def rig(self, tmp_path: Path) -> Path:
        p = tmp_path / "fake.yaml"
        p.write_text(LOOPBACK.read_text().replace("target_port: 47011", f"target_port: {self.port}")
                     .replace("handshake_timeout_ms: 2000", "handshake_timeout_ms: 1000"))
        return p

    def close(self):
        self.closed = True
        self.thread.join(5)
        self.sock.close()


def _ack(version=1, rig_id="loopback", flags=0):
    def reply(seq):
        body = bytearray(wire.encode_hello_ack(wire.HelloAck(1, seq, rig_id, 1000, 50, flags, 0))[:-4])
        struct.pack_into("<H", body, 4, version)
        return bytes(body) + struct.pack("<I", zlib.crc32(body))
    return reply


def test_version_mismatch_is_a_clear_error_before_any_motion(tmp_path, capsys):
    fake = FakeTarget(_ack(version=2))
    try:
        rc, _, err = _run(capsys, write(tmp_path, "s.yaml", seated(2)), fake.rig(tmp_path), tmp_path / "out")
    finally:
        fake.close()
    assert rc == 2
    assert "speaks wire protocol v2, this software v1" in err
    assert not fake.commands  # nothing was commanded (the first command would be its second datagram)
    assert not (tmp_path / "out").exists() or not list((tmp_path / "out").glob("*.h5"))


def test_rig_identity_mismatch_is_refused(tmp_path, emulator):
    emu = emulator(rig_text=LOOPBACK.read_text().replace("rig: loopback", "rig: bench-2"))
    with pytest.raises(HandshakeError, match="answers as rig 'bench-2'"):
        UdpBackend(load_rig(emu.rig)).open()
    emu.wait_for(r"refused", 5.0)


def test_no_target_is_a_clear_error(tmp_path):
    s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    rig = tmp_path / "r.yaml"
    rig.write_text(LOOPBACK.read_text().replace("target_port: 47011", f"target_port: {port}")
                   .replace("handshake_timeout_ms: 2000", "handshake_timeout_ms: 300"))
    with pytest.raises(HandshakeError, match="no answer from the target"):
        UdpBackend(load_rig(rig)).open()


def _sensor(seq, tick, wrist_counts=100, status=0, ack=0):
    return wire.encode_sensor(wire.Sensor(seq, ack, tick, status, tick / 1000, wrist_counts, (0, 0, 0), (0, 0, 0),
                                          wire.RTT_NONE, (0.0, 0.0, 0.0), float("nan"), 0, 0, 0))


def test_a_target_slower_than_the_link_timeout_to_send_its_first_packet_is_not_a_lost_link(tmp_path):
    """Before the session's first sample nothing moves (the drives are off), so the host waits up to the
    handshake timeout for it; the link timeout (20 ms) applies from then on. Before, a free-running
    target that started its stream 21 ms after the handshake ended the trial `interrupted` at tick 1
    (3 runs in 6 of `bench/udp_link.py --seconds 1`)."""
    fake = FakeTarget(_ack(), then=[_sensor(1, 10, wrist_counts=100)], first_after_s=0.1)
    b = UdpBackend(load_rig(fake.rig(tmp_path)))
    try:
        b.open()
        b.set_condition("seated", "position")
        s = b.read()
    finally:
        b.close()
        fake.close()
    assert s.counter == 10


def test_corrupt_duplicate_and_out_of_order_packets_are_counted_and_never_used(tmp_path):
    good1 = _sensor(1, 10, wrist_counts=100)
    bad = bytearray(_sensor(2, 11, wrist_counts=200))
    bad[32] ^= 0x40  # the wrist counts, after the CRC was computed
    good3 = _sensor(3, 12, wrist_counts=300)
    fake = FakeTarget(_ack(), then=[good1, bytes(bad), good1, good3, _sensor(2, 11, wrist_counts=999)])
    b = UdpBackend(load_rig(fake.rig(tmp_path)))
    try:
        b.open()
        b.set_condition("seated", "position")
        seen = []
        for _ in range(4):
            s = b.read()
            seen.append((s.counter, round(s.wrist_angle_deg, 6)))
            b.write(RigCommand(0.0, (0.0, 0.0, 0.0), True))
        stats = b.link_stats()
    finally:
        b.close()
        fake.close()
    assert 200 * 0.18 not in [w for _, w in seen] and 999 * 0.18 not in [w for _, w in seen]
    assert seen[-1] == (12, 54.0)
    assert stats["link_packets_corrupt"] == 1 and stats["link_packets_duplicate"] == 1
    assert stats["link_packets_late"] >= 1  # seq 2 after 3: out of order


def test_a_session_on_a_rig_is_recorded_as_a_real_time_one_whatever_speed_says(tmp_path, emulator):
    """The target paces the loop at 1 kHz, so a rig's session gets the real-time recorder: blocks of a
    second, fsync, no pool (a crash loses at most a second). Before, `teleop run --rig` with the default
    `--speed max` recorded like a dry run: 16-s blocks, no fsync."""
    from app.cli import build_parser
    from app.runtime.headless import prepare

    emu = emulator("--lockstep", "--seed", "3")
    proto = write(tmp_path, "seated.yaml", seated(2.0))
    args = build_parser().parse_args(["run", str(proto), "--rig", str(emu.rig), "--out", str(tmp_path / "out"),
                                      "--participant", "HW"])
    _, _, recorder, _, _, _, backend = prepare(args)
    try:
        assert (recorder.min_block_rows, recorder.fsync, recorder._pool) == (1000, True, None)
    finally:
        recorder.close()
        backend.close()
