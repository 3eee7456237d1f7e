"""The link's per-tick fast paths give what the full checks give: the one-check packet test (`wire.is_valid`)
agrees with `peek_type`, the bound calibration closures with the `Calibration` methods to the bit, and the
host's and the emulator's receive paths count and use packets as the protocol says (docs/hardware.md)."""

from __future__ import annotations

import math
import random
import struct
import time
import zlib
from pathlib import Path

import pytest

from app.core.samples import RigCommand
from app.devices.rig_file import load_rig
from app.devices.udp import wire
from app.devices.udp.backend import UdpBackend
from app.devices.udp.emulator import TargetEmulator
from app.devices.udp.hot_calibration import command_raw_function, command_si_function, sensor_si_function

from .test_link import FakeTarget, _ack, _sensor

LOOPBACK = Path(__file__).resolve().parents[2] / "rigs" / "loopback.yaml"


def _peek(data: bytes) -> int | None:
    try:
        return wire.peek_type(data)
    except wire.WireError:
        return None


def _reseal(body: bytearray) -> bytes:
    return bytes(body[:-4]) + struct.pack("<I", zlib.crc32(bytes(body[:-4])))


@pytest.mark.parametrize("kind", [wire.SENSOR, wire.COMMAND])
def test_the_one_check_test_agrees_with_peek_type_on_every_bit_flip_and_header(kind: int) -> None:
    layout, size = ((wire.SENSOR_FIELDS, wire.SENSOR_SIZE) if kind == wire.SENSOR
                    else (wire.COMMAND_FIELDS, wire.COMMAND_SIZE))
    good = bytearray(_sensor(7, 70) if kind == wire.SENSOR else wire.encode_command(
        wire.Command(7, 6, 1, 0.5, (1.0, -1.0, 2.0), 3.0, math.nan, "walking", "position")))
    cases = [bytes(good)]
    for i in range(size):  # every byte, one bit each (CRC caught), and a resealed header change (CRC fine)
        bad = bytearray(good)
        bad[i] ^= 1 << (i % 8)
        cases.append(bytes(bad))
    for offset, fmt, value in ((0, "<4s", b"WTLQ"), (4, "<H", 2), (6, "<H", wire.HELLO), (6, "<H", 9),
                               (6, "<H", wire.COMMAND if kind == wire.SENSOR else wire.SENSOR)):
        bad = bytearray(good)
        struct.pack_into(fmt, bad, offset, value)
        cases.append(_reseal(bad))
    valid = 0
    for data in cases:
        buf = bytearray(2048)
        buf[:size] = data
        fast = wire.is_valid(buf, size, layout.unpack_from(buf, 0), kind)
        assert fast == (_peek(data) == kind), data
        valid += fast
    assert valid == 1  # only the good packet (the other type of the same size is not taken for this one)


def test_the_bound_calibration_closures_equal_the_calibration_methods_to_the_bit() -> None:
    cal = load_rig(LOOPBACK, zero=False).calibration
    si, raw, back = sensor_si_function(cal), command_raw_function(cal), command_si_function(cal)
    rng = random.Random(5)
    for _ in range(2000):
        wc, dc, mc = rng.randrange(-500, 500), tuple(rng.randrange(-600, 600) for _ in range(3)), tuple(
            rng.randrange(-70000, 70000) for _ in range(3))
        gv = tuple(rng.uniform(-10, 10) for _ in range(3))
        assert si(wc, *dc, *mc, *gv) == cal.sensor_si(wc, dc, mc, gv)
        wrist_nm, drums = rng.uniform(-4, 4), tuple(rng.uniform(-400, 400) for _ in range(3))  # some clip at ±10 V
        assert raw(wrist_nm, drums) == cal.command_raw(wrist_nm, drums)
        v = raw(wrist_nm, drums)
        assert back(*v) == cal.command_si(*v)
    nan = raw(math.nan, (math.nan, 0.0, 1e9))
    assert math.isnan(nan[0]) and math.isnan(nan[1][0]) and nan[1][2] == cal.output_range_v


def test_the_host_takes_the_newest_queued_sample_then_waits_its_deadline_for_the_next(tmp_path) -> None:
    fake = FakeTarget(_ack())
    b = UdpBackend(load_rig(fake.rig(tmp_path)))
    try:
        b.open()
        b.set_condition("seated", "position")
        host = b._sock.getsockname()
        for seq, tick, counts in ((1, 10, 100), (2, 11, 200), (2, 11, 200), (4, 13, 400)):
            fake.sock.sendto(_sensor(seq, tick, wrist_counts=counts), host)
        bad = bytearray(_sensor(5, 14, wrist_counts=500))
        bad[40] ^= 1
        fake.sock.sendto(bytes(bad), host)
        first = b.read()  # loopback delivers in the sender's call: all five are queued already
        due = b._next_deadline  # the sample deadline: 2 ms after the sample arrived
        b.write(RigCommand(0.0, (0.0, 0.0, 0.0), False))
        second = b.read()  # nothing more comes: the same sample, not before the deadline
        returned = time.perf_counter()
        fake.sock.sendto(_sensor(6, 15, wrist_counts=600), host)
        third = b.read()
        stats = b.link_stats()
    finally:
        b.close()
        fake.close()
    assert (first.counter, round(first.wrist_angle_deg, 6)) == (13, 72.0)  # seq 4: the newest valid
    assert second is first and returned >= due and due - b._deadline_s > 0
    assert (third.counter, round(third.wrist_angle_deg, 6)) == (15, 108.0)
    assert stats["link_packets_duplicate"] == 1 and stats["link_packets_corrupt"] == 1
    assert stats["link_packets_lost"] == 2  # seq 3 and 5 never arrived valid
    assert stats["link_stale_ticks"] == 1 and stats["link_packets_late"] == 2  # seq 1, 2 superseded by 4


def test_the_emulator_applies_only_valid_newer_commands_from_its_host() -> None:
    emu = TargetEmulator(load_rig(LOOPBACK, zero=False), port=0, lockstep=True, log=lambda line: None)
    try:
        peer, stranger = ("127.0.0.1", 40001), ("127.0.0.1", 40002)
        emu.peer = peer
        buf = bytearray(2048)

        def send(data: bytes, addr: tuple[str, int] = peer) -> None:
            buf[:len(data)] = data
            emu._datagram(buf, len(data), addr, time.perf_counter())

        def command(seq: int, ack: int, wrist_v: float) -> bytes:
            return wire.encode_command(wire.Command(seq, ack, wire.CMD_ENABLE, wrist_v, (0.1, 0.2, 0.3), 1.5,
                                                    math.nan, "walking", "position"))

        emu.seq = 9
        send(command(1, 9, 0.5))
        assert (emu.cmd_seq, emu.cmd.wrist_v, emu.cmd.posture, emu.cmd_late) == (1, 0.5, "walking", 0)
        send(command(2, 9, 0.7), stranger)  # not the connected host
        send(command(1, 9, 0.9))  # a duplicate
        assert (emu.cmd_seq, emu.cmd.wrist_v) == (1, 0.5)
        flipped = bytearray(command(3, 9, 0.9))
        flipped[30] ^= 4
        send(bytes(flipped))
        other_version = bytearray(command(3, 9, 0.9))
        struct.pack_into("<H", other_version, 4, 2)
        send(_reseal(other_version))
        assert (emu.cmd_seq, emu.rx_corrupt) == (1, 2)
        send(command(3, 8, 0.25))  # acks an older sensor packet: applied, counted late
        assert (emu.cmd_seq, emu.cmd.wrist_v, emu.cmd_late) == (3, 0.25, 1)
    finally:
        emu.close()
