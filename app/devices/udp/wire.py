"""Wire protocol v1 between the host (this software) and the real-time I/O target (docs/hardware.md).

Fixed-size, little-endian datagrams, one each way per 1 ms tick. Every packet starts with the same
16-byte header (magic, version, type, sequence number, echo of the last sequence received from the
other side) and ends with a CRC-32 (IEEE 802.3, the one zlib computes) of all bytes before it.

    HELLO      host → target   56 B   rig identity; asks the target to stream to the sender
    HELLO_ACK  target → host   68 B   the target's version, rig identity, tick period, watchdog
    SENSOR     target → host  112 B   tick counter and time, raw sensor values, status bits
    COMMAND    host → target  112 B   drive enable, wrist and drum commands (volts)
    BYE        host → target   20 B   stop streaming, drives off

Raw units only (encoder counts, volts): the host's rig file holds the calibration (rig_file.py).
`decode` raises `WireError` for anything that is not a valid v1 packet; the caller counts it and
never uses it. The header is laid out the same in every version, so a peer of another version is
recognised (`PeerVersion`) and reported instead of being taken for noise.
"""

from __future__ import annotations

import struct
import zlib
from dataclasses import dataclass

MAGIC = b"WTLP"
"""The first four bytes of every packet ("wrist teleop link protocol")."""
VERSION = 1

HELLO, HELLO_ACK, SENSOR, COMMAND, BYE = 1, 2, 3, 4, 5
TYPE_NAMES = {HELLO: "HELLO", HELLO_ACK: "HELLO_ACK", SENSOR: "SENSOR", COMMAND: "COMMAND", BYE: "BYE"}

# status bits (SENSOR.status, HELLO_ACK.status)
ST_DRIVES_ENABLED = 1 << 0
"""The drum drives and the wrist amplifier are enabled (their enable lines are high)."""
ST_ESTOP = 1 << 1
"""The hardware E-stop is pressed (read on the target's digital input, whatever the host says)."""
ST_AMP_FAULT = 1 << 2
"""A drive or the wrist amplifier reports a fault on its fault output."""
ST_WATCHDOG = 1 << 3
"""The target's watchdog tripped: no valid command for its period; latched until CMD_CLEAR_FAULTS."""
ST_REFUSED = 1 << 4
"""HELLO_ACK only: the target refused the HELLO (version or rig identity differs); it will not stream."""

# command flags (COMMAND.flags)
CMD_ENABLE = 1 << 0
"""Enable the drives (the target enables them only if no latch is set and the E-stop is released)."""
CMD_CLEAR_FAULTS = 1 << 1
"""Clear the latched watchdog and E-stop flags (the re-arm step; ignored while the E-stop is pressed)."""

# target flags (HELLO_ACK.target_flags)
TF_LOCKSTEP = 1 << 0
"""The target advances one tick per command (the emulator's --lockstep), instead of free-running."""
TF_SIMULATED = 1 << 1
"""The target is a simulation (`teleop rig serve`): it uses the COMMAND fields marked simulation-only."""

RTT_NONE = 0xFFFFFFFF
"""SENSOR.last_rtt_us when no command answered the previous sensor packet."""
RIG_ID_BYTES = 32
CONDITION_BYTES = 16

HEADER = struct.Struct("<4sHHII")
"""magic, version, type, seq, ack: 16 bytes, the same in every version."""
_HELLO = struct.Struct("<4sHHII32sI")
_HELLO_ACK = struct.Struct("<4sHHII32sIIII")
_SENSOR = struct.Struct("<4sHHII" "IId" "i3i3iI" "3dd" "III")
_COMMAND = struct.Struct("<4sHHII" "II" "d3d" "dd" "16s16s" "I")
_BYE = struct.Struct("<4sHHII")
_CRC = struct.Struct("<I")

SIZES = {HELLO: _HELLO.size + 4, HELLO_ACK: _HELLO_ACK.size + 4, SENSOR: _SENSOR.size + 4,
         COMMAND: _COMMAND.size + 4, BYE: _BYE.size + 4}
"""Total size of each packet type, CRC included."""
assert SIZES == {HELLO: 56, HELLO_ACK: 68, SENSOR: 112, COMMAND: 112, BYE: 20}, SIZES


class WireError(ValueError):
    """Not a valid v1 packet (length, magic, CRC, type); counted as corrupt, never used."""


class PeerVersion(WireError):
    """A well-formed header of another protocol version."""

    def __init__(self, version: int, kind: int) -> None:
        super().__init__(f"the peer speaks wire protocol v{version}, this software v{VERSION}")
        self.version = version
        self.kind = kind


@dataclass(frozen=True, slots=True)
class Hello:
    seq: int
    rig_id: str
    ack: int = 0


@dataclass(frozen=True, slots=True)
class HelloAck:
    seq: int
    ack: int
    rig_id: str
    tick_period_us: int
    watchdog_ms: int
    target_flags: int
    status: int
    version: int = VERSION


@dataclass(slots=True)
class Sensor:
    """One tick of raw sensor values from the target."""

    seq: int
    ack: int
    tick: int
    status: int
    time_s: float
    wrist_counts: int
    digit_counts: tuple[int, int, int]
    drum_counts: tuple[int, int, int]
    last_rtt_us: int
    gauge_v: tuple[float, float, float]
    aux_v: float
    cmd_missed: int
    """Ticks since the handshake whose command did not arrive within the tick (cumulative)."""
    cmd_late: int
    """Commands that arrived after their tick had ended (cumulative)."""
    rx_corrupt: int
    """Datagrams the target rejected (length, magic, version, CRC) since the handshake (cumulative)."""


@dataclass(slots=True)
class Command:
    """One tick's command to the target, raw units (volts)."""

    seq: int
    ack: int
    flags: int
    wrist_v: float
    drum_v: tuple[float, float, float]
    display_target_deg: float = float("nan")
    """Simulation only: what the participant's screen shows (the simulated participant follows it)."""
    benchtop_reference: float = float("nan")
    """Simulation only: a benchtop test's reference (the simulated benchtop rig applies it)."""
    posture: str = ""
    """Simulation only: the trial's posture (seated, standing, walking, benchtop)."""
    mode: str = ""
    """Simulation only: the trial's control mode."""


def _text(raw: bytes) -> str:
    return raw.split(b"\0", 1)[0].decode("ascii", "replace")


def _fixed(text: str, n: int) -> bytes:
    raw = text.encode("ascii")
    if len(raw) > n:
        raise ValueError(f"{text!r} is longer than {n} ASCII characters")
    return raw


def _seal(body: bytearray | bytes) -> bytes:
    return bytes(body) + _CRC.pack(zlib.crc32(body))


def crc32(data: bytes) -> int:
    """CRC-32/IEEE 802.3 (reflected, polynomial 0xEDB88320, init and final XOR 0xFFFFFFFF)."""
    return zlib.crc32(data)


def encode_hello(h: Hello) -> bytes:
    return _seal(_HELLO.pack(MAGIC, VERSION, HELLO, h.seq, h.ack, _fixed(h.rig_id, RIG_ID_BYTES), 0))


def encode_hello_ack(a: HelloAck) -> bytes:
    return _seal(_HELLO_ACK.pack(MAGIC, a.version, HELLO_ACK, a.seq, a.ack, _fixed(a.rig_id, RIG_ID_BYTES),
                                 a.tick_period_us, a.watchdog_ms, a.target_flags, a.status))


def encode_sensor(s: Sensor) -> bytes:
    d, m, g = s.digit_counts, s.drum_counts, s.gauge_v
    return _seal(_SENSOR.pack(MAGIC, VERSION, SENSOR, s.seq, s.ack, s.tick, s.status, s.time_s, s.wrist_counts,
                              d[0], d[1], d[2], m[0], m[1], m[2], s.last_rtt_us, g[0], g[1], g[2], s.aux_v,
                              s.cmd_missed, s.cmd_late, s.rx_corrupt))


class SensorEncoder:
    """Encodes SENSOR packets into one reused buffer (the target emulator's hot path: one pack, one CRC)."""

    def __init__(self) -> None:
        self.buf = bytearray(SIZES[SENSOR])
        self._body = memoryview(self.buf)[:_SENSOR.size]

    def encode(self, seq: int, ack: int, tick: int, status: int, time_s: float, wrist_counts: int,
               digit_counts: tuple[int, int, int], drum_counts: tuple[int, int, int], last_rtt_us: int,
               gauge_v: tuple[float, float, float], aux_v: float, cmd_missed: int, cmd_late: int,
               rx_corrupt: int) -> bytes:
        buf, d, m, g = self.buf, digit_counts, drum_counts, gauge_v
        _SENSOR.pack_into(buf, 0, MAGIC, VERSION, SENSOR, seq, ack, tick, status, time_s, wrist_counts, d[0], d[1],
                          d[2], m[0], m[1], m[2], last_rtt_us, g[0], g[1], g[2], aux_v, cmd_missed, cmd_late, rx_corrupt)
        _CRC.pack_into(buf, _SENSOR.size, zlib.crc32(self._body))
        return bytes(buf)  # a copy: a delayed packet waits in the emulator's outbox


class CommandEncoder:
    """Encodes COMMAND packets into one reused buffer (the host's hot path: one pack, one CRC)."""

    def __init__(self) -> None:
        self.buf = bytearray(SIZES[COMMAND])
        self._body = memoryview(self.buf)[:_COMMAND.size]

    def encode(self, seq: int, ack: int, flags: int, wrist_v: float, drum_v: tuple[float, float, float],
               display_target_deg: float, benchtop_reference: float, posture: bytes, mode: bytes) -> bytearray:
        buf = self.buf
        _COMMAND.pack_into(buf, 0, MAGIC, VERSION, COMMAND, seq, ack, flags, 0, wrist_v, drum_v[0], drum_v[1],
                           drum_v[2], display_target_deg, benchtop_reference, posture, mode, 0)
        _CRC.pack_into(buf, _COMMAND.size, zlib.crc32(self._body))
        return buf


class CommandDecoder:
    """Decodes checked COMMAND packets (the target emulator's hot path): the posture and mode texts are
    decoded only when their bytes change."""

    def __init__(self) -> None:
        self._raw: tuple[bytes, bytes] = (b"", b"")
        self._texts: tuple[str, str] = ("", "")

    def decode(self, data: bytes | bytearray | memoryview) -> Command:
        """The COMMAND in `data` (call `peek_type` first: it checks length, magic, version and CRC)."""
        return self.from_fields(_COMMAND.unpack_from(data, 0))

    def from_fields(self, f: tuple) -> Command:
        """The COMMAND of checked fields `COMMAND_FIELDS.unpack_from` gave (`is_valid` or `peek_type`)."""
        raw = (f[13], f[14])
        if raw != self._raw:
            self._raw, self._texts = raw, (_text(f[13]), _text(f[14]))
        posture, mode = self._texts
        return Command(f[3], f[4], f[5], f[7], (f[8], f[9], f[10]), f[11], f[12], posture, mode)


def encode_command(c: Command) -> bytes:
    return bytes(CommandEncoder().encode(c.seq, c.ack, c.flags, c.wrist_v, c.drum_v, c.display_target_deg,
                                         c.benchtop_reference, _fixed(c.posture, CONDITION_BYTES),
                                         _fixed(c.mode, CONDITION_BYTES)))


def encode_bye(seq: int, ack: int = 0) -> bytes:
    return _seal(_BYE.pack(MAGIC, VERSION, BYE, seq, ack))


def peek_type(data: bytes | bytearray | memoryview) -> int:
    """The packet type of a datagram after checking length, magic, version and CRC. Raises WireError."""
    n = len(data)
    if n < HEADER.size + 4:
        raise WireError(f"{n} bytes is shorter than any packet")
    magic, version, kind, _, _ = HEADER.unpack_from(data, 0)
    if magic != MAGIC:
        raise WireError(f"bad magic {bytes(magic)!r} (expected {MAGIC!r})")
    if _CRC.unpack_from(data, n - 4)[0] != zlib.crc32(memoryview(data)[:n - 4]):
        raise WireError("CRC-32 mismatch")
    if version != VERSION:
        raise PeerVersion(version, kind)
    size = SIZES.get(kind)
    if size is None:
        raise WireError(f"unknown packet type {kind}")
    if n != size:
        raise WireError(f"{TYPE_NAMES[kind]} of {n} bytes (v{VERSION}: {size})")
    return kind


def decode_peer_hello_ack(data: bytes | bytearray | memoryview) -> HelloAck:
    """A HELLO_ACK of any version, as far as its v1 layout goes (to report a peer's version and identity)."""
    f = _HELLO_ACK.unpack_from(data, 0)
    return HelloAck(f[3], f[4], _text(f[5]), f[6], f[7], f[8], f[9], version=f[1])


def decode(data: bytes | bytearray | memoryview) -> Hello | HelloAck | Sensor | Command | int:
    """A validated packet: Hello, HelloAck, Sensor or Command, or the sequence number of a BYE (int).
    Raises WireError (PeerVersion for another version)."""
    kind = peek_type(data)
    if kind == SENSOR:
        return decode_sensor_unchecked(data)
    if kind == COMMAND:
        f = _COMMAND.unpack_from(data, 0)
        return Command(f[3], f[4], f[5], f[7], (f[8], f[9], f[10]), f[11], f[12], _text(f[13]), _text(f[14]))
    if kind == HELLO:
        f = _HELLO.unpack_from(data, 0)
        return Hello(f[3], _text(f[5]), f[4])
    if kind == HELLO_ACK:
        return decode_peer_hello_ack(data)
    return HEADER.unpack_from(data, 0)[3]


def decode_sensor_unchecked(data: bytes | bytearray | memoryview) -> Sensor:
    """A SENSOR packet's fields, without checks (call `peek_type` first)."""
    f = _SENSOR.unpack_from(data, 0)
    return Sensor(f[3], f[4], f[5], f[6], f[7], f[8], (f[9], f[10], f[11]), (f[12], f[13], f[14]), f[15],
                  (f[16], f[17], f[18]), f[19], f[20], f[21], f[22])


SENSOR_FIELDS = _SENSOR
"""The SENSOR layout without its CRC (for the host's hot path: `unpack_from` into a tuple)."""
COMMAND_FIELDS = _COMMAND
"""The COMMAND layout without its CRC (the emulator's hot path)."""
SENSOR_SIZE = SIZES[SENSOR]
COMMAND_SIZE = SIZES[COMMAND]


def is_valid(data: bytes | bytearray | memoryview, n: int, fields: tuple, kind: int) -> bool:
    """The hot paths' check of one expected packet type: `fields` (its layout's `unpack_from` of the first
    `n` bytes of `data`, n being that type's size) are a v1 header of `kind` and the CRC-32 matches.
    True exactly when `peek_type(data[:n]) == kind`; on False, `peek_type` says what is wrong."""
    return (fields[0] == MAGIC and fields[1] == VERSION and fields[2] == kind
            and _CRC.unpack_from(data, n - 4)[0] == zlib.crc32(memoryview(data)[:n - 4]))
