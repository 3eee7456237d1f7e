"""Wire protocol v1 (app/devices/udp/wire.py, docs/hardware.md): layouts, round trips, rejection."""

from __future__ import annotations

import random
import re
import struct
import zlib
from pathlib import Path

import pytest

from app.devices.udp import wire

ROOT = Path(__file__).resolve().parents[2]


def _sensor(**kw) -> wire.Sensor:
    base = dict(seq=7, ack=6, tick=123456, status=wire.ST_DRIVES_ENABLED | wire.ST_ESTOP, time_s=123.456,
                wrist_counts=-417, digit_counts=(100, -2, 2**31 - 1), drum_counts=(-(2**31), 0, 5),
                last_rtt_us=321, gauge_v=(0.125, -1.5, 9.999), aux_v=float("nan"), cmd_missed=3, cmd_late=2,
                rx_corrupt=1)
    base.update(kw)
    return wire.Sensor(**base)


def test_sizes_are_the_documented_ones():
    assert wire.SIZES == {wire.HELLO: 56, wire.HELLO_ACK: 68, wire.SENSOR: 112, wire.COMMAND: 112, wire.BYE: 20}


def test_crc_is_the_standard_crc32():
    assert wire.crc32(b"123456789") == 0xCBF43926


def test_sensor_round_trip():
    s = _sensor(aux_v=2.5)
    data = wire.encode_sensor(s)
    assert len(data) == 112 and data[:4] == b"WTLP"
    assert wire.decode(data) == s


def test_command_round_trip_and_reused_buffer():
    c = wire.Command(seq=2**32 - 1, ack=9, flags=wire.CMD_ENABLE | wire.CMD_CLEAR_FAULTS, wrist_v=-3.25,
                     drum_v=(1.0, 2.0, -10.0), display_target_deg=12.5, benchtop_reference=-1.0,
                     posture="walking", mode="position")
    assert wire.decode(wire.encode_command(c)) == c
    enc = wire.CommandEncoder()
    a = bytes(enc.encode(1, 0, 0, 0.0, (0.0, 0.0, 0.0), 0.0, 0.0, b"seated", b"torque"))
    b = bytes(enc.encode(2, 1, 1, 1.0, (0.0, 0.0, 0.0), 0.0, 0.0, b"seated", b"torque"))
    assert wire.decode(a).seq == 1 and wire.decode(b).seq == 2


def test_handshake_packets_round_trip():
    h = wire.Hello(seq=1, rig_id="loopback")
    assert wire.decode(wire.encode_hello(h)) == h
    a = wire.HelloAck(seq=1, ack=1, rig_id="loopback", tick_period_us=1000, watchdog_ms=50,
                      target_flags=wire.TF_LOCKSTEP, status=0)
    assert wire.decode(wire.encode_hello_ack(a)) == a
    assert wire.decode(wire.encode_bye(5)) == 5


def test_sensor_field_offsets_match_the_documented_table():
    """docs/hardware.md's SENSOR table: offset → field, read back from a packet of known values."""
    data = wire.encode_sensor(_sensor())
    assert struct.unpack_from("<I", data, 16)[0] == 123456          # tick
    assert struct.unpack_from("<d", data, 24)[0] == 123.456         # time_s
    assert struct.unpack_from("<i", data, 32)[0] == -417            # wrist_counts
    assert struct.unpack_from("<3i", data, 36) == (100, -2, 2**31 - 1)
    assert struct.unpack_from("<3i", data, 48) == (-(2**31), 0, 5)
    assert struct.unpack_from("<I", data, 60)[0] == 321
    assert struct.unpack_from("<3d", data, 64) == (0.125, -1.5, 9.999)
    assert struct.unpack_from("<3I", data, 96) == (3, 2, 1)
    assert struct.unpack_from("<I", data, 108)[0] == zlib.crc32(data[:108])


def test_every_single_bit_flip_is_rejected():
    data = bytearray(wire.encode_sensor(_sensor()))
    rng = random.Random(11)
    for _ in range(500):
        i, bit = rng.randrange(len(data)), rng.randrange(8)
        bad = bytearray(data)
        bad[i] ^= 1 << bit
        with pytest.raises(wire.WireError):
            wire.decode(bad)


@pytest.mark.parametrize("data, why", [
    (b"", "shorter"), (b"XXXX" + bytes(108), "magic"), (wire.encode_sensor(_sensor())[:-1], "CRC"),
])
def test_malformed_datagrams_are_rejected(data, why):
    with pytest.raises(wire.WireError, match=why):
        wire.decode(data)


def test_another_version_is_recognised_not_taken_for_noise():
    body = bytearray(wire.encode_hello_ack(wire.HelloAck(1, 1, "loopback", 1000, 50, 0, 0))[:-4])
    struct.pack_into("<H", body, 4, 2)
    data = bytes(body) + struct.pack("<I", zlib.crc32(body))
    with pytest.raises(wire.PeerVersion, match="v2.*v1") as exc:
        wire.decode(data)
    assert exc.value.version == 2
    assert wire.decode_peer_hello_ack(data).rig_id == "loopback"


def test_the_docs_c_structs_have_the_packet_sizes():
    """Every `_Static_assert(sizeof(...) == N)` in docs/hardware.md names a size this module uses."""
    text = (ROOT / "docs" / "hardware.md").read_text()
    found = dict(re.findall(r"_Static_assert\(sizeof\((\w+)\) == (\d+)", text))
    assert {k: int(v) for k, v in found.items()} == {"wtlp_hello": 56, "wtlp_hello_ack": 68, "wtlp_sensor": 112,
                                                     "wtlp_command": 112, "wtlp_bye": 20}


def test_the_docs_c_structs_compile_with_the_documented_offsets(tmp_path):
    """The C block of docs/hardware.md, compiled (when a C compiler exists): sizes and field offsets."""
    import shutil
    import subprocess

    cc = shutil.which("cc") or shutil.which("gcc")
    if cc is None:
        pytest.skip("no C compiler")
    text = (ROOT / "docs" / "hardware.md").read_text()
    block = re.search(r"```c\n(.*?)```", text, re.S).group(1)
    checks = {("wtlp_sensor", "tick"): 16, ("wtlp_sensor", "time_s"): 24, ("wtlp_sensor", "wrist_counts"): 32,
              ("wtlp_sensor", "digit_counts"): 36, ("wtlp_sensor", "drum_counts"): 48,
              ("wtlp_sensor", "last_rtt_us"): 60, ("wtlp_sensor", "gauge_v"): 64, ("wtlp_sensor", "aux_v"): 88,
              ("wtlp_sensor", "cmd_missed"): 96, ("wtlp_sensor", "crc32"): 108, ("wtlp_command", "flags"): 16,
              ("wtlp_command", "wrist_v"): 24, ("wtlp_command", "drum_v"): 32,
              ("wtlp_command", "display_target_deg"): 56, ("wtlp_command", "posture"): 72,
              ("wtlp_command", "mode"): 88, ("wtlp_command", "crc32"): 108, ("wtlp_hello", "rig_id"): 16,
              ("wtlp_hello_ack", "watchdog_ms"): 52, ("wtlp_hello_ack", "status"): 60}
    asserts = "\n".join(f'_Static_assert(offsetof({s}, {f}) == {o}, "{s}.{f}");' for (s, f), o in checks.items())
    src = tmp_path / "wtlp.c"
    src.write_text("#include <stddef.h>\n" + block + asserts + "\nint main(void) { return 0; }\n")
    out = subprocess.run([cc, "-std=c11", "-fsyntax-only", str(src)], capture_output=True, text=True)
    assert out.returncode == 0, out.stderr


def test_the_emulators_sensor_encoder_gives_the_same_bytes_as_encode_sensor() -> None:
    s = wire.Sensor(7, 6, 123456, 0b101, 123.456, -42, (1, -2, 3), (400, -500, 600), 170, (0.25, -0.5, 1.75),
                    float("nan"), 1, 2, 3)
    enc = wire.SensorEncoder()
    first = enc.encode(s.seq, s.ack, s.tick, s.status, s.time_s, s.wrist_counts, s.digit_counts, s.drum_counts,
                       s.last_rtt_us, s.gauge_v, s.aux_v, s.cmd_missed, s.cmd_late, s.rx_corrupt)
    assert first == wire.encode_sensor(s)
    again = enc.encode(8, 6, 123457, 0, 0.0, 0, (0, 0, 0), (0, 0, 0), 0, (0.0, 0.0, 0.0), 0.0, 0, 0, 0)
    assert first == wire.encode_sensor(s) and again != first  # each packet its own bytes (the outbox keeps them)
    assert wire.decode(again).seq == 8


def test_the_emulators_command_decoder_equals_decode_when_the_condition_texts_change() -> None:
    dec = wire.CommandDecoder()
    for posture, mode in (("walking", "position"), ("walking", "position"), ("seated", "torque"), ("", "")):
        c = wire.Command(5, 4, 3, 0.25, (0.5, -0.5, 1.5), 2.0, float("nan"), posture, mode)
        data = wire.encode_command(c)
        assert wire.peek_type(data) == wire.COMMAND
        got, want = dec.decode(data), wire.decode(data)
        assert repr(got) == repr(want) and (got.posture, got.mode) == (posture, mode)


def test_the_emulators_bound_sensor_raw_gives_the_calibrations_counts_and_volts_to_the_bit() -> None:
    from app.devices.rig_file import load_rig
    from app.devices.udp.emulator import sensor_raw_function

    cal = load_rig(Path(__file__).resolve().parents[2] / "rigs" / "loopback.yaml", zero=False).calibration
    fast = sensor_raw_function(cal)
    rng = random.Random(7)
    for _ in range(2000):
        args = (rng.uniform(-80, 80), tuple(rng.uniform(-5, 90) for _ in range(3)),
                tuple(rng.uniform(-40, 150) for _ in range(3)), tuple(rng.uniform(-3000, 3000) for _ in range(3)))
        assert fast(*args) == cal.sensor_raw(*args)
    edge = (0.09, (0.09, 0.27, -0.09), (0.0, 0.0, 0.0), (0.02197265625, 0.0, -0.02197265625))  # x.5 counts
    assert fast(*edge) == cal.sensor_raw(*edge)
