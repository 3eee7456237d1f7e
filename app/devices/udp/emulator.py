"""The target emulator (`teleop rig serve`): the simulated rig behind wire protocol v1, in its own process.

A stand-in for the real-time target in tests, demos and rehearsals (docs/hardware.md §9). It speaks raw
units through the inverse of the rig file's calibration (optionally with gauge offsets drawn anew at
every start, `--gauge-offset-sd-v`), free-runs at 1 kHz (one SENSOR per tick, the newest valid COMMAND
applied at the end of the tick) or, with `--lockstep`, advances one tick per command so a session runs
faster than real time. It implements the target's watchdog: no valid command for the watchdog period →
drives disabled, wrist torque 0, latched until a command clears it. Faults are injected from a seeded
generator: `--drop` (both directions), `--delay-ms`/`--jitter-ms` and `--duplicate`/`--corrupt` (sensor
packets), `--estop-at` (the hardware E-stop pressed at a target time, and held), `--amp-fault-at`.

Drives disabled in the simulation: wrist torque 0, the drums hold their last enabled command (the
simulated drives have no free-wheeling model; holding is the simulated safe state).

Each event is one line on stdout (`tick N (t s): ...`), flushed, for the tests and the operator.
"""

from __future__ import annotations

import argparse
import heapq
import math
import random
import select
import signal
import socket
import sys
import threading
import time
from dataclasses import dataclass, replace

from app.core.params import Fit
from app.core.samples import RigCommand
from app.devices.rig_file import Rig
from app.devices.udp import wire
from app.devices.udp.hot_calibration import command_si_function, sensor_raw_function

__all__ = ["Faults", "TargetEmulator", "sensor_raw_function", "serve_main"]

LOCKSTEP_WATCHDOG_S = 1.0
"""The watchdog in lockstep (wall time): the rig file's period, but at least this."""


@dataclass(frozen=True)
class Faults:
    drop: float = 0.0
    """Probability of dropping each packet, each direction."""
    delay_ms: float = 0.0
    jitter_ms: float = 0.0
    duplicate: float = 0.0
    corrupt: float = 0.0
    estop_at_s: float | None = None
    amp_fault_at_s: float | None = None

    def __post_init__(self) -> None:
        for name in ("drop", "duplicate", "corrupt"):
            v = getattr(self, name)
            if not 0.0 <= v <= 1.0:
                raise ValueError(f"--{name}: a probability within 0–1, got {v!r}")
        if self.delay_ms < 0 or self.jitter_ms < 0:
            raise ValueError("--delay-ms and --jitter-ms must not be negative")


class TargetEmulator:
    def __init__(self, rig: Rig, *, port: int | None = None, lockstep: bool = False, faults: Faults = Faults(),  # noqa: B008
                 seed: int = 0, fit: Fit | None = None, gauge_offset_sd_v: float = 0.0, gauge_offset_v: float = 0.0,
                 max_sessions: int = 0, log=None) -> None:  # noqa: ANN001
        from app.devices.factory import make_backend

        self.rig = rig
        self.lockstep = lockstep
        self.faults = faults
        self._injects_link_faults = bool(faults.drop or faults.corrupt or faults.duplicate or faults.delay_ms
                                         or faults.jitter_ms)
        """Sensor packets may be dropped, corrupted, duplicated or delayed (each draws from the seeded RNG)."""
        self.max_sessions = max_sessions
        self._log = log or _print
        self.dt_s = rig.device.dt_s
        self.watchdog_s = rig.link.target_watchdog_ms / 1000.0
        if lockstep:  # wall time, not ticks: a loaded machine may pause the host longer than a real one would
            self.watchdog_s = max(self.watchdog_s, LOCKSTEP_WATCHDOG_S)
        self.watchdog_ticks = max(1, int(round(self.watchdog_s / self.dt_s)))
        self._rng = random.Random(f"faults-{seed}")
        offsets = random.Random()  # unseeded on purpose: a new zero at every start
        cal = rig.calibration
        if gauge_offset_sd_v > 0 or gauge_offset_v:  # the gauges' zero drifts: only a tare finds it
            cal = replace(cal, strain_gauges=tuple(replace(g, offset_v=g.offset_v + gauge_offset_v + (
                offsets.gauss(0.0, gauge_offset_sd_v) if gauge_offset_sd_v > 0 else 0.0)) for g in cal.strain_gauges))
        self.cal = cal
        """The emulated hardware's true calibration (what the rig file's describes, plus drift)."""
        self._sensor_raw = sensor_raw_function(cal)
        self._command_si = command_si_function(cal)
        self.sim = make_backend("sim", seed=seed, device=rig.device, fit=fit or Fit())
        self.sim.open()
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        self.sock.bind((rig.link.target_address, rig.link.target_port if port is None else port))
        self.sock.setblocking(False)
        poller = select.poll()
        poller.register(self.sock, select.POLLIN)
        self._poll = poller.poll
        self.address = self.sock.getsockname()
        self._buf = bytearray(2048)
        self._encoder = wire.SensorEncoder()
        self._decoder = wire.CommandDecoder()
        self._t_sent = 0.0
        self._stop = threading.Event()
        self.sessions = 0
        self.peer: tuple[str, int] | None = None
        self.tick = 0
        self.seq = 0
        self._outbox: list[tuple[float, int, bytes]] = []
        self._reset_session()
        self.posture, self.mode = "", ""
        self.drives_enabled = False
        self.tripped = False
        self.estop_pressed = False
        self.amp_fault = False
        s = self.sim.read()
        self._drum_hold = s.motor_angle_deg
        self.disabled_at_tick: int | None = None
        """The tick the watchdog last disabled the drives (tests)."""

    # --- control --------------------------------------------------------------------------------
    def stop(self) -> None:
        self._stop.set()

    def close(self) -> None:
        self.sock.close()

    def _reset_session(self) -> None:
        self.cmd: wire.Command | None = None
        self.cmd_seq = 0
        self.cmd_tick = self.tick
        self.cmd_wall = time.perf_counter()
        self.cmd_missed = self.cmd_late = self.rx_corrupt = 0
        self.last_rtt_us = wire.RTT_NONE
        self._answered = False

    def _event(self, text: str) -> None:
        self._log(f"tick {self.tick} ({self.tick * self.dt_s:.3f} s): {text}")

    # --- the loop -------------------------------------------------------------------------------
    def serve(self) -> None:
        self._log(f"teleop rig serve: listening on {self.address[0]}:{self.address[1]} (rig {self.rig.name}, "
                  f"{'lockstep' if self.lockstep else 'free-run 1 kHz'}, watchdog {self.watchdog_s * 1000:g} ms)")
        period = self.dt_s
        t_tick = time.perf_counter()
        while not self._stop.is_set():
            if self.peer is None:
                self._receive_until(time.perf_counter() + 0.05)
                t_tick = time.perf_counter()
                continue
            self._send_sensor()
            if self.lockstep:
                self._wait_lockstep()
                if self.peer is None:
                    continue
            else:
                t_end = t_tick + period
                self._receive_until(t_end)
                now = time.perf_counter()
                t_tick = t_end if now - t_end < 5 * period else now  # far behind (a pause): resynchronise
            self._end_tick()

    def _wait_lockstep(self) -> None:
        """Until a new valid command arrives; past the watchdog period (wall time) the drives go off."""
        seq0 = self.cmd_seq
        while not self._stop.is_set() and self.peer is not None and self.cmd_seq == seq0:
            due = self.cmd_wall + self.watchdog_s
            now = time.perf_counter()
            if now >= due and not self.tripped:
                self._trip(f"no valid command for {self.watchdog_s * 1000:g} ms (wall; last at tick {self.cmd_tick})")
            self._receive_until(min(due, now + 0.05) if not self.tripped else now + 0.05, stop_on_command=True)

    def _receive_until(self, t_end: float, stop_on_command: bool = False) -> None:
        sock, buf, poll = self.sock, self._buf, self._poll
        seq0 = self.cmd_seq
        ready = bool(poll(0))  # poll, then recv only what is queued: no failing recv, no exception per tick
        while True:
            now = time.perf_counter()
            while self._outbox and self._outbox[0][0] <= now:
                _, _, data = heapq.heappop(self._outbox)
                self._sendto(data)
            while ready:
                try:
                    n, addr = sock.recvfrom_into(buf)
                except (BlockingIOError, ConnectionRefusedError):
                    ready = bool(poll(0))
                    continue
                except OSError:
                    return
                self._datagram(buf, n, addr, time.perf_counter())
                if stop_on_command and self.cmd_seq != seq0:
                    return  # lockstep: the tick's command is in; what else queued waits (one syscall less)
                ready = bool(poll(0))
            now = time.perf_counter()
            wake = min(t_end, self._outbox[0][0]) if self._outbox else t_end
            if now >= t_end:
                return
            ready = bool(select.select((sock,), (), (), max(0.0, wake - now))[0])  # µs timeout, unlike poll

    def _datagram(self, buf: bytearray, n: int, addr, now: float) -> None:  # noqa: ANN001
        f = _unpack_command(buf, 0) if n == _COMMAND_SIZE else None
        if f is not None and _is_valid(buf, n, f, _COMMAND):  # the common case: no second check, no isinstance
            if addr == self.peer and f[3] > self.cmd_seq:
                self._command(self._decoder.from_fields(f), now)
            return
        data = memoryview(buf)[:n]
        try:
            pkt = self._decoder.decode(data) if wire.peek_type(data) == wire.COMMAND else wire.decode(data)
        except wire.PeerVersion as exc:
            if exc.kind == wire.HELLO:
                self._event(f"HELLO from {addr[0]}:{addr[1]} in wire protocol v{exc.version}: refused (v{wire.VERSION})")
                self._sendto(wire.encode_hello_ack(self._hello_ack(0, wire.ST_REFUSED)), addr)
            else:
                self.rx_corrupt += 1
            return
        except wire.WireError:
            self.rx_corrupt += 1
            return
        if isinstance(pkt, wire.Command):
            if addr == self.peer and pkt.seq > self.cmd_seq:
                self._command(pkt, now)
        elif isinstance(pkt, wire.Hello):
            refused = pkt.rig_id != self.rig.name
            self._sendto(wire.encode_hello_ack(self._hello_ack(pkt.seq, wire.ST_REFUSED if refused else 0)), addr)
            if refused:
                self._event(f"HELLO from {addr[0]}:{addr[1]} for rig {pkt.rig_id!r}: refused (this is {self.rig.name!r})")
                return
            self.peer = addr
            self.sessions += 1
            self._reset_session()
            self._set_drives(False, "handshake")
            self._event(f"session {self.sessions}: host {addr[0]}:{addr[1]} connected; drives disabled until armed")
        elif isinstance(pkt, int) and addr == self.peer:  # BYE
            self.peer = None
            self._set_drives(False, "BYE")
            self._event(f"session {self.sessions}: host said BYE; drives disabled")
            if self.max_sessions and self.sessions >= self.max_sessions:
                self._stop.set()

    def _command(self, pkt: wire.Command, now: float) -> None:
        """A valid COMMAND from the peer, newer than the last: applied at the end of the tick (unless dropped)."""
        if self.faults.drop and self._rng.random() < self.faults.drop:
            return
        self.cmd, self.cmd_seq, self.cmd_tick, self.cmd_wall = pkt, pkt.seq, self.tick, now
        if pkt.ack == self.seq and not self._answered:
            self._answered = True
            self.last_rtt_us = min(int((now - self._t_sent) * 1e6), wire.RTT_NONE - 1)
        elif pkt.ack != self.seq:
            self.cmd_late += 1

    def _hello_ack(self, ack: int, status: int) -> wire.HelloAck:
        self.seq += 1
        flags = wire.TF_SIMULATED | (wire.TF_LOCKSTEP if self.lockstep else 0)
        return wire.HelloAck(self.seq, ack, self.rig.name, int(round(self.dt_s * 1e6)),
                             int(round(self.watchdog_s * 1000)), flags, self._status() | status)

    def _status(self) -> int:
        return ((wire.ST_DRIVES_ENABLED if self.drives_enabled else 0) | (wire.ST_ESTOP if self.estop_pressed else 0)
                | (wire.ST_AMP_FAULT if self.amp_fault else 0) | (wire.ST_WATCHDOG if self.tripped else 0))

    def _send_sensor(self) -> None:
        f = self.faults
        t = self.tick * self.dt_s
        if f.estop_at_s is not None and t >= f.estop_at_s and not self.estop_pressed:
            self.estop_pressed = True
            self._set_drives(False, "hardware E-stop pressed")
        if f.amp_fault_at_s is not None and t >= f.amp_fault_at_s and not self.amp_fault:
            self.amp_fault = True
            self._set_drives(False, "amplifier fault")
        s = self.sim.read()
        wc, dc, mc, gv = self._sensor_raw(s.wrist_angle_deg, s.digit_angle_deg, s.digit_torque_nm, s.motor_angle_deg)
        aux = self.sim.benchtop_measured()
        self.seq += 1
        data = self._encoder.encode(
            self.seq, self.cmd_seq, self.tick & 0xFFFFFFFF, self._status(), t, wc, dc, mc, self.last_rtt_us, gv,
            self.cal.aux.raw(aux) if aux == aux else math.nan, self.cmd_missed, self.cmd_late, self.rx_corrupt)
        self._answered = False
        self.last_rtt_us = wire.RTT_NONE
        self._t_sent = time.perf_counter()
        if not self._injects_link_faults:  # the common case: one packet, now
            self._sendto(data)
            return
        rng = self._rng
        if f.drop and rng.random() < f.drop:
            return
        if f.corrupt and rng.random() < f.corrupt:
            b = bytearray(data)
            b[rng.randrange(len(b))] ^= rng.randrange(1, 256)
            data = bytes(b)
        copies = 2 if f.duplicate and rng.random() < f.duplicate else 1
        delay = f.delay_ms / 1000.0 + (rng.uniform(0.0, f.jitter_ms / 1000.0) if f.jitter_ms else 0.0)
        for _ in range(copies):
            if delay > 0:
                heapq.heappush(self._outbox, (self._t_sent + delay, self.seq, data))
            else:
                self._sendto(data)

    def _sendto(self, data: bytes, addr=None) -> None:  # noqa: ANN001
        try:  # noqa: SIM105 - a context manager a tick costs more than try
            self.sock.sendto(data, addr or self.peer)
        except (OSError, TypeError):  # nobody listening (or no peer any more): the host's side notices
            pass

    def _trip(self, why: str) -> None:
        self.tripped = True
        self.disabled_at_tick = self.tick
        self._set_drives(False, f"watchdog: {why}")

    def _set_drives(self, on: bool, why: str) -> None:
        if on != self.drives_enabled:
            self.drives_enabled = on
            self._event(f"drives {'enabled' if on else 'disabled, wrist torque 0'} ({why})")

    def _end_tick(self) -> None:
        """The tick ends: watchdog, latches and enables, then the simulated rig advances one tick."""
        if not self.lockstep:
            if not self._answered:
                self.cmd_missed += 1
            if self.tick - self.cmd_tick >= self.watchdog_ticks and not self.tripped:
                self._trip(f"no valid command for {self.watchdog_ticks} ticks (last at tick {self.cmd_tick})")
        c = self.cmd
        sim = self.sim
        if c is not None:
            if c.flags & wire.CMD_CLEAR_FAULTS and not self.estop_pressed:
                self.tripped = False
                self.amp_fault = self.amp_fault and self.faults.amp_fault_at_s is not None
            enable = bool(c.flags & wire.CMD_ENABLE) and not (self.tripped or self.estop_pressed or self.amp_fault)
            if enable != self.drives_enabled:
                self._set_drives(enable, "armed by the host" if enable else "the host's command")
            if c.posture and (c.posture != self.posture or c.mode != self.mode):
                self.posture, self.mode = c.posture, c.mode
                sim.set_condition(c.posture, c.mode)
            sim.show_target(c.display_target_deg)
            if c.benchtop_reference == c.benchtop_reference:
                sim.set_benchtop_reference(c.benchtop_reference)
        if self.drives_enabled and c is not None:
            wrist_nm, drums = self._command_si(c.wrist_v, c.drum_v)
            self._drum_hold = drums
        else:
            wrist_nm, drums = 0.0, self._drum_hold
        sim.write(RigCommand(wrist_nm, drums, self.drives_enabled))
        self.tick += 1


_unpack_command = wire.COMMAND_FIELDS.unpack_from
_is_valid = wire.is_valid
_COMMAND_SIZE = wire.COMMAND_SIZE
_COMMAND = wire.COMMAND


def _print(line: str) -> None:
    print(line, flush=True)


def serve_main(args: argparse.Namespace) -> int:
    from app.devices.rig_file import RigError, load_rig, resolve_rig_path

    try:
        rig = load_rig(resolve_rig_path(args.rig), zero=False)  # the hardware's truth: a host's zero must find it
        faults = Faults(drop=args.drop, delay_ms=args.delay_ms, jitter_ms=args.jitter_ms, duplicate=args.duplicate,
                        corrupt=args.corrupt, estop_at_s=args.estop_at, amp_fault_at_s=args.amp_fault_at)
        fit = Fit(toe_offset_deg=args.toe_offset_deg if args.toe_offset_deg is not None else 0.0,
                  height_m=args.height_m if args.height_m is not None else 0.08)
        emu = TargetEmulator(rig, port=args.port, lockstep=args.lockstep, faults=faults, seed=args.seed, fit=fit,
                             gauge_offset_sd_v=args.gauge_offset_sd_v, gauge_offset_v=args.gauge_offset_v,
                             max_sessions=args.max_sessions)
    except RigError as err:
        print("\n".join(err.messages), file=sys.stderr)
        return 2
    except (ValueError, OSError) as err:
        print(f"teleop rig serve: {err}", file=sys.stderr)
        return 2

    def on_signal(signum, frame) -> None:  # noqa: ANN001, ARG001
        emu.stop()

    for s in (signal.SIGINT, signal.SIGTERM):
        signal.signal(s, on_signal)
    try:
        from app.runtime.gc_pause import collector_paused

        with collector_paused():
            emu.serve()
    finally:
        emu.close()
    return 0
