"""UdpBackend: the host's side of wire protocol v1 (docs/hardware.md). The target paces the loop.

`open()` binds the host's port and does the handshake (version and rig identity; `HandshakeError`).
Per tick `read()` waits for the next SENSOR packet (until `sample_deadline_ms` after the previous
one), takes the newest valid one and converts it to SI through the rig file's calibration; `write()`
answers with one COMMAND acking it. A packet missing at its deadline repeats the previous sample (its
counter does not advance: the controller's watchdog counts it stale); corrupt, duplicate and
out-of-order packets are counted, never used. The status bits reach the trial loop in the same tick
as `RigFault`s (hardware E-stop, amplifier fault, target watchdog), and so does the loss of the link
(no packet for `link_timeout_ms`: `LinkLost`, the trial ends `interrupted`).

`link_stats()` gives the trial's link figures (counters reset at each trial's `set_condition`).
"""

from __future__ import annotations

import contextlib
import math
import select
import socket
import time

from app.core.params import DeviceParams
from app.core.samples import RigCommand, SensorSample
from app.devices.arming import ArmingRefused
from app.devices.backend import POSTURES, Backend
from app.devices.errors import AmplifierFault, HandshakeError, HardwareEstop, LinkLost, TargetWatchdog
from app.devices.rig_file import Rig
from app.devices.udp import wire
from app.devices.udp.hot_calibration import command_raw_function, sensor_si_function
from app.devices.udp.link_figures import RTT_BIN_US, RTT_BINS, LinkFigures

LOCKSTEP_LINK_TIMEOUT_S = 0.25
"""The link timeout against a lockstep emulator (not real time: a loaded machine may pause either side)."""


class UdpBackend(LinkFigures, Backend):
    def __init__(self, rig: Rig, device: DeviceParams | None = None) -> None:
        self.rig = rig
        self.device = device or rig.device
        self.requires_arming = rig.arming == "required"
        link = rig.link
        self.target = (link.target_address, link.target_port)
        self._deadline_s = link.sample_deadline_ms / 1000.0
        self._timeout_s = link.link_timeout_ms / 1000.0
        self._first_wait_s = max(self._timeout_s, link.handshake_timeout_ms / 1000.0)
        """How long the session's first sensor packet may take (nothing moves before it: the drives are
        off); after it, `link_timeout_ms` without a packet is a lost link."""
        self._cal = rig.calibration
        self._sensor_si = sensor_si_function(rig.calibration)
        self._command_raw = command_raw_function(rig.calibration)
        self._poll = _no_poll
        self._sock: socket.socket | None = None
        self._buf = bytearray(2048)
        self._enc = wire.CommandEncoder()
        self._tx_seq = 0
        self._rx_seq = 0
        self._sample: SensorSample | None = None
        self._last_rx = 0.0
        self._next_deadline = 0.0
        self._lost_at: float | None = None
        self._lost_reason = ""
        self._pending = None
        self._target_deg = math.nan
        self._bench_ref = math.nan
        self._aux_v = math.nan
        self._posture = b""
        self._mode = b""
        self._arm_seq = 0
        self._clearing = False
        self.target_flags = 0
        self.target_watchdog_ms = 0
        self.status = 0
        """The latest SENSOR's status bits."""
        self.last_rtt_us = -1
        self._reset_stats((0, 0, 0))

    # --- connect ----------------------------------------------------------------------------
    @property
    def connected(self) -> bool:
        return self._sock is not None

    def open(self) -> None:
        if self._sock is None:
            self.connect()

    def connect(self) -> None:
        """Bind, handshake, and leave the target streaming with its drives disabled. Raises HandshakeError."""
        link, name = self.rig.link, self.rig.name
        where = f"{self.target[0]}:{self.target[1]}"
        sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        try:
            sock.bind((link.host_address, link.host_port))
            sock.connect(self.target)
        except OSError as exc:
            sock.close()
            raise HandshakeError(f"rig {name}: cannot open the link {link.host_address}:{link.host_port} → "
                                 f"{where}: {exc.strerror or exc}") from None
        sock.setblocking(False)
        with _suppress_os():
            sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 1 << 20)
        give_up = time.perf_counter() + link.handshake_timeout_ms / 1000.0
        next_hello = 0.0
        ack: wire.HelloAck | None = None
        while ack is None:
            now = time.perf_counter()
            if now >= give_up:
                sock.close()
                raise HandshakeError(f"rig {name}: no answer from the target at {where} within "
                                     f"{link.handshake_timeout_ms:g} ms; is it running and on this address "
                                     "(for the emulator: teleop rig serve --rig RIG.yaml)?")
            if now >= next_hello:
                self._tx_seq += 1
                with _suppress_os():
                    sock.send(wire.encode_hello(wire.Hello(self._tx_seq, name)))
                next_hello = now + 0.1
            select.select([sock], [], [], max(0.0, min(next_hello, give_up) - now))
            while True:
                try:
                    n = sock.recv_into(self._buf)
                except (BlockingIOError, ConnectionRefusedError):
                    break
                data = memoryview(self._buf)[:n]
                try:
                    kind = wire.peek_type(data)
                except wire.PeerVersion as exc:
                    sock.close()
                    peer = wire.decode_peer_hello_ack(data) if exc.kind == wire.HELLO_ACK and n >= 68 else None
                    who = f" (rig {peer.rig_id!r})" if peer else ""
                    raise HandshakeError(f"rig {name}: the target at {where}{who} speaks wire protocol "
                                         f"v{exc.version}, this software v{wire.VERSION}; update the target's "
                                         "model or firmware, or this software, so both speak the same") from None
                except wire.WireError:
                    continue
                if kind == wire.HELLO_ACK:
                    a = wire.decode(data)
                    assert isinstance(a, wire.HelloAck)
                    if a.ack == self._tx_seq or ack is None:
                        ack = a
                        break  # what follows is the stream: leave it queued
        if ack.rig_id != name:
            sock.close()
            raise HandshakeError(f"rig {name}: the target at {where} answers as rig {ack.rig_id!r}; connect to "
                                 "the right target, or use its rig file")
        if ack.status & wire.ST_REFUSED:
            sock.close()
            raise HandshakeError(f"rig {name}: the target at {where} refused the connection")
        if ack.tick_period_us != round(1e6 * self.device.dt_s):
            sock.close()
            raise HandshakeError(f"rig {name}: the target ticks every {ack.tick_period_us} µs, the rig file's "
                                 f"device every {1e6 * self.device.dt_s:g} µs; make them agree")
        self.target_flags, self.target_watchdog_ms, self.status = ack.target_flags, ack.watchdog_ms, ack.status
        if ack.target_flags & wire.TF_LOCKSTEP:  # not real time: either side may be descheduled a while
            self._timeout_s = max(self._timeout_s, LOCKSTEP_LINK_TIMEOUT_S)
            # it moves only when commanded: a "late" sample is this machine's load, not the target's, and
            # answering it anyway makes the emulator skip a tick; wait longer before reusing the last
            self._deadline_s = min(10 * self._deadline_s, self._timeout_s / 2)
        self._sock = sock
        poller = select.poll()
        poller.register(sock, select.POLLIN)
        self._poll = poller.poll
        self._rx_seq = 0
        now = time.perf_counter()
        self._last_rx = now
        self._next_deadline = now + self._deadline_s
        self._lost_at = None
        nan3 = (math.nan, math.nan, math.nan)
        self._sample = SensorSample(math.nan, -1, math.nan, nan3, nan3, nan3)

    def close(self) -> None:
        sock, self._sock = self._sock, None
        if sock is not None:
            self._tx_seq += 1
            with _suppress_os():
                sock.send(wire.encode_bye(self._tx_seq, self._rx_seq))
            sock.close()

    # --- per trial --------------------------------------------------------------------------
    def set_condition(self, posture: str, mode: str) -> None:
        """A trial starts: drop what queued up between trials, reset the trial's link figures, and arm
        (the first commands clear the target's latches and enable the drives)."""
        if posture not in POSTURES:
            raise ValueError(f"UdpBackend.set_condition: posture must be one of {POSTURES}, got {posture!r}")
        self._posture = posture.encode("ascii")[:wire.CONDITION_BYTES]
        self._mode = mode.encode("ascii")[:wire.CONDITION_BYTES]
        if self._lost_at is not None:  # the link was lost in an earlier trial: a new session (handshake)
            self.close()
            try:
                self.connect()
            except HandshakeError as err:
                raise ArmingRefused(f"{err}; the drives stay disabled") from None
        elif self._sock is None:
            self.connect()
        self._pending = self._drain()
        self._reset_stats(self._target_counters)
        self._arm_seq = self._tx_seq + 1
        self._clearing = True
        now = time.perf_counter()
        self._last_rx = now
        self._next_deadline = now + self._deadline_s

    def show_target(self, wrist_target_deg: float) -> None:
        self._target_deg = wrist_target_deg

    def set_benchtop_reference(self, value: float) -> None:
        self._bench_ref = value

    def benchtop_measured(self) -> float:
        aux = self._aux_v
        return self._cal.aux.si(aux) if aux == aux else math.nan

    # --- the tick ---------------------------------------------------------------------------
    def read(self) -> SensorSample:
        sock = self._sock
        if sock is None:
            raise RuntimeError("UdpBackend.read(): not connected; call open() first")
        prev = self._sample
        assert prev is not None
        if self._lost_at is not None:
            raise LinkLost(self._lost_reason, prev)
        buf, recv_into, poll = self._buf, sock.recv_into, self._poll
        best, self._pending = self._pending, None
        # wait with select (µs timeout, unlike poll's ms) only while there is no sample; after one, poll(0)
        # says whether more are queued: no recv that fails, no exception raised per tick
        while True:
            if best is None:
                wait_s = self._next_deadline - time.perf_counter()
                if not select.select((sock,), (), (), wait_s if wait_s > 0.0 else 0.0)[0]:
                    if wait_s > 0.0:
                        continue  # timed out: look once more (select with 0), then it is stale
                    break  # the deadline passed with nothing queued: stale
            elif not poll(0):
                break
            try:
                n = recv_into(buf)
            except (BlockingIOError, ConnectionRefusedError):  # refused: ICMP port unreachable (target down)
                continue
            f = _unpack_sensor(buf, 0) if n == _SENSOR_SIZE else None
            if f is not None and _is_valid(buf, n, f, _SENSOR) and f[3] == self._rx_seq + 1:
                self._rx_seq = f[3]  # the common case, checked as `_datagram` would
            else:
                f = self._datagram(n)
            if f is not None:
                if best is not None:
                    self.superseded += 1
                best = f
        now = time.perf_counter()
        if best is None:
            self._next_deadline = now + self._deadline_s
            if now - self._last_rx < self._first_wait_s and prev.counter < 0:
                # no sample yet this session: never hand out the placeholder; a command with the drives
                # off makes a lockstep target send its next packet (a free-running one just keeps going)
                self._tx_seq += 1
                with contextlib.suppress(BlockingIOError, ConnectionRefusedError):
                    sock.send(self._enc.encode(self._tx_seq, self._rx_seq, 0, 0.0, (0.0, 0.0, 0.0), math.nan,
                                               math.nan, self._posture, self._mode))
                return self.read()
            self.stale += 1
            limit_s = self._first_wait_s if prev.counter < 0 else self._timeout_s
            if now - self._last_rx >= limit_s:
                self._lost_at = now
                self._lost_reason = (f"link lost: no packet from the target {self.target[0]}:{self.target[1]} "
                                     f"for {1000 * (now - self._last_rx):.0f} ms (link timeout {1000 * self._timeout_s:g} ms"
                                     f"{'; the first packet may take ' + format(1000 * limit_s, 'g') + ' ms' if prev.counter < 0 else ''})")
                raise LinkLost(self._lost_reason, prev)
            return prev
        self._last_rx = now
        self._next_deadline = now + self._deadline_s
        (_, _, _, _, ack, tick, status, time_s, wc, d0, d1, d2, m0, m1, m2, rtt, g0, g1, g2, aux, missed, late,
         rxc) = best
        wrist, digits, torques, drums = self._sensor_si(wc, d0, d1, d2, m0, m1, m2, g0, g1, g2)
        s = SensorSample(time_s, tick, wrist, digits, torques, drums)
        self._sample = s
        self._aux_v = aux
        self.status = status
        self._target_counters = (missed, late, rxc)
        if rtt != wire.RTT_NONE:
            self.last_rtt_us = rtt
            self.rtt_hist[min(rtt // RTT_BIN_US, RTT_BINS - 1)] += 1
            self.rtt_n += 1
            if rtt > self.rtt_max_us:
                self.rtt_max_us = rtt
        if ack >= self._arm_seq:  # the target has applied this trial's arming command
            self._clearing = False
            if status & (wire.ST_ESTOP | wire.ST_AMP_FAULT | wire.ST_WATCHDOG):
                if status & wire.ST_ESTOP:
                    raise HardwareEstop("hardware E-STOP pressed (the target's E-stop input)", s)
                if status & wire.ST_AMP_FAULT:
                    raise AmplifierFault("amplifier fault: a drive or the wrist amplifier reports a fault; "
                                         "check the drives before re-arming", s)
                raise TargetWatchdog(f"the target's watchdog disabled the drives (no command for "
                                     f"{self.target_watchdog_ms} ms)", s)
        return s

    def _drain(self):  # noqa: ANN202
        """What queued up between trials: the newest SENSOR (kept for the first read), the rest dropped."""
        sock, newest = self._sock, None
        assert sock is not None
        while True:
            try:
                n = sock.recv_into(self._buf)
            except BlockingIOError:
                return newest
            except ConnectionRefusedError:
                continue
            f = self._datagram(n)
            if f is not None:
                newest = f
                self._target_counters = (f[20], f[21], f[22])

    def _datagram(self, n: int):  # noqa: ANN202 - the SENSOR fields as a tuple, or None
        data = memoryview(self._buf)[:n]
        try:
            kind = wire.peek_type(data)
        except wire.WireError:
            self.corrupt += 1
            return None
        if kind != wire.SENSOR:
            return None  # a late HELLO_ACK
        return self._sequenced(wire.SENSOR_FIELDS.unpack_from(data, 0))

    def _sequenced(self, f: tuple):  # noqa: ANN202 - f, or None when it is a duplicate or out of order
        seq = f[3]
        last = self._rx_seq
        if seq <= last:
            if seq == last:
                self.duplicate += 1
            else:
                self.out_of_order += 1
                if self.lost > 0:
                    self.lost -= 1  # counted lost at the gap; it came after all
            return None
        if last and seq > last + 1:
            self.lost += seq - last - 1
        self._rx_seq = seq
        return f

    def write(self, command: RigCommand) -> None:
        sock = self._sock
        if sock is None:
            raise RuntimeError("UdpBackend.write(): not connected; call open() first")
        seq = self._tx_seq = self._tx_seq + 1
        flags = wire.CMD_ENABLE if command.drives_enabled and self._lost_at is None else 0
        if self._clearing:
            flags |= wire.CMD_CLEAR_FAULTS
        wv, dv = self._command_raw(command.wrist_torque_cmd_nm, command.motor_angle_cmd_deg)
        pkt = self._enc.encode(seq, self._rx_seq, flags, wv, dv, self._target_deg, self._bench_ref,
                               self._posture, self._mode)
        try:  # noqa: SIM105 - a context manager a tick costs more than try
            sock.send(pkt)
        except (BlockingIOError, ConnectionRefusedError):  # the target is down: read() notices
            pass

    # --- figures ----------------------------------------------------------------------------
    def link_state(self) -> tuple[bool, float, int, bool, bool, str]:
        """(up, latest round trip ms, sensor packets lost this trial, drives enabled, hardware E-stop,
        detail): cheap, for the GUI's link panel (app/runtime/control/rig_link.py)."""
        up = self._sock is not None and self._lost_at is None
        where = f"target {self.target[0]}:{self.target[1]}"
        detail = where if up else (self._lost_reason or f"not connected to the {where}")
        rtt_ms = self.last_rtt_us / 1000.0 if self.last_rtt_us >= 0 else math.nan
        return (up, rtt_ms, self.lost, bool(self.status & wire.ST_DRIVES_ENABLED), bool(self.status & wire.ST_ESTOP),
                detail)

    def reset_link_stats(self) -> None:
        """After the pre-trial check: start the trial's link figures now, and have the trial's first
        commands clear the target's latches again (between the check and the trial's first tick the
        session file opens the trial; a free-running target's watchdog may trip meanwhile)."""
        self._reset_stats(self._target_counters)
        self._arm_seq = self._tx_seq + 1
        self._clearing = True


_unpack_sensor = wire.SENSOR_FIELDS.unpack_from
_is_valid = wire.is_valid
_SENSOR_SIZE = wire.SENSOR_SIZE
_SENSOR = wire.SENSOR


def _no_poll(timeout_ms: int = 0) -> list:  # noqa: ARG001 - before connect(): nothing to read
    return []


def _suppress_os() -> contextlib.suppress:
    return contextlib.suppress(OSError)
