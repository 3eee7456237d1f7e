"""`ProcessControl`: the GUI's `ControlLink` to the spawned real-time control process.

Usage (the GUI's side; the same calls as `app.runtime.control.inprocess.InProcessControl`)::

    from app.runtime.control.api import Abort, ControlConfig, EStop, StartTrial
    from app.runtime.control.client import ProcessControl

    link = ProcessControl(ControlConfig(backend="sim", seed=0, fit=fit, speed=1.0,
                                        realtime_priority=True, heartbeat_timeout_s=0.5))
    status = link.start()          # spawns the process, waits until it is ready (≈ 1 s)
    status.realtime_priority       # "SCHED_FIFO" or "none: <reason>": show it, record it
    link.send(StartTrial(i, spec)) # one trial at a time (RuntimeError while one runs)
    every frame (≥ 10 Hz, e.g. a 60 fps QTimer):
        for item in link.poll():   # records and (n, len(ROW_FIELDS)) row blocks, in stream order
            ...                    # Feeder(recorder_sink)(items) does the dispatch
        if not link.alive(): ...   # red banner; call poll() once more to get the last rows and the
                                   # synthetic TrialEnd(status="interrupted") of the running trial
    link.send(Abort("participant uncomfortable")); link.send(EStop())
    link.close()                   # Quit, wait for the process, free the ring

Heartbeats: `poll()` and `send()` stamp the GUI's heartbeat. If the GUI stops calling them for
`heartbeat_timeout_s` during a trial (the GUI hangs) or the GUI process dies (a thread of this
process pulses every 2 ms, `lifeline.GuiPulse`), the control process E-STOPs the trial (wrist torque
0 in the tick it notices) and exits. The other way round, `alive()` turns
False at once when the control process exits (`Process.is_alive`) and within `hang_timeout_s` (1 s)
when it stops stamping its heartbeat (then it is killed, so a stuck loop never comes back to life).

Stream guarantees: every row the loop emitted between a TrialStart and its TrialEnd arrives, in
order, between them; every StartTrial sent gets a TrialEnd — if the control process dies, `poll()`
makes one: `TrialEnd(status="interrupted", reason="control process died: <how>")` (with a TrialStart
first if the trial had not started yet).
"""

from __future__ import annotations

import contextlib
import dataclasses
import multiprocessing as mp
import os
import signal
import sys
import time
from collections import deque

import numpy as np

from app.core.params import DeviceParams
from app.core.vocabulary import TrialStatus
from app.protocol.spec import TrialSpec
from app.recording.schema import ROW_FIELDS
from app.runtime.control.api import Abort, ControlConfig, ControlLink, ControlStatus, EStop, Quit, StartTrial
from app.runtime.control.feeder import Feeder  # noqa: F401 - re-exported
from app.runtime.control.lifeline import GuiPulse
from app.runtime.control.process import (
    CMD_SENT,
    CTRL_BEAT,
    EXIT_ERROR,
    EXIT_GUI_LOST,
    GUI_BEAT,
    LINK_SLOTS,
    REC_SENT,
    control_main,
)
from app.runtime.control.realtime import LATE_TICK_S, keep_off_cpu
from app.runtime.control.ring import DEFAULT_SECONDS, TelemetryRing, capacity_for
from app.runtime.stream import Record, TrialEnd, TrialStart, trial_start

_LATE = ROW_FIELDS.index("late_s")


class ControlProcessError(RuntimeError):
    """The control process could not be started or is gone; the message says what to do."""


def describe_exit(exitcode: int | None) -> str:
    if exitcode is None:
        return "it is still running"
    if exitcode < 0:
        try:
            return f"killed by {signal.Signals(-exitcode).name}"
        except ValueError:
            return f"killed by signal {-exitcode}"
    if exitcode == EXIT_GUI_LOST:
        return "it exited after losing the GUI's heartbeat"
    if exitcode == EXIT_ERROR:
        return "it exited with an error (its traceback is on stderr)"
    return "it exited" if exitcode == 0 else f"it exited with code {exitcode}"


@contextlib.contextmanager
def _main_not_reimported():
    """Keep `spawn` from re-running the GUI's main script in the control process.

    The child needs only `app.runtime.control.process`; re-running a script as `__mp_main__` would
    import Qt and the GUI into the real-time process (and fail for scripts without a `__main__`
    guard). `python -m app` is never re-run anyway; a script's `__file__` is hidden while spawning.
    """
    main = sys.modules.get("__main__")
    path = getattr(main, "__file__", None)
    hide = main is not None and getattr(main, "__spec__", None) is None and path is not None
    if hide:
        del main.__file__
    try:
        yield
    finally:
        if hide:
            main.__file__ = path


class ProcessControl(ControlLink):
    """The control process, seen from the GUI: commands in, records and telemetry rows out."""

    def __init__(self, config: ControlConfig, device: DeviceParams | None = None, *,
                 ring_seconds: float = DEFAULT_SECONDS, start_timeout_s: float = 60.0,
                 hang_timeout_s: float = 1.0) -> None:
        self.config = config
        self.device = device
        """The rig's device parameters; None: the first trial's `spec.device`."""
        self.ring_seconds = ring_seconds
        self.start_timeout_s = start_timeout_s
        self.hang_timeout_s = hang_timeout_s
        self.heartbeat_enabled = True
        """Tests set False to simulate a hung GUI (poll() then reads without beating)."""
        self.status: ControlStatus | None = None
        self.gui_affinity = "not changed"
        """What `start()` did to this (the GUI) process's CPU affinity: `cpus …` or `not changed: …`."""
        self.death: str | None = None
        """Why the control process is gone (None while it runs)."""
        self._proc = None
        self._ring: TelemetryRing | None = None
        self._link = None
        self._cmd = None
        self._rec = None
        self._pulse: GuiPulse | None = None
        self._closed = False
        self._specs: dict[int, TrialSpec] = {}
        self._recs: deque[tuple[int, Record]] = deque()
        self._rows: deque[tuple[int, np.ndarray]] = deque()
        self._received = 0
        self._last_stamp = 0
        self._delivered = 0
        self._pending: int | None = None   # StartTrial sent, its TrialEnd not yet delivered
        self._open: TrialStart | None = None
        self._open_rows = 0
        self._open_late = 0

    # ------------------------------------------------------------------ ControlLink
    def start(self) -> ControlStatus:
        if self._proc is not None:
            raise ControlProcessError("this link was already started; make a new ProcessControl")
        ctx = mp.get_context("spawn")
        self._ring = TelemetryRing.create(len(ROW_FIELDS), capacity_for(self.ring_seconds))
        self._link = ctx.RawArray("d", LINK_SLOTS)
        cmd_r, self._cmd = ctx.Pipe(duplex=False)
        self._rec, rec_w = ctx.Pipe(duplex=False)
        self.beat()
        self._pulse = GuiPulse(self._link)  # the loop's fast dead-GUI check (lifeline.GuiWatch)
        self._proc = ctx.Process(target=control_main, name="teleop-control", daemon=True,
                                 args=(self.config, self.device, cmd_r, rec_w, self._ring.name, self._link,
                                       os.getpid()))
        try:
            with _main_not_reimported():
                self._proc.start()
        except BaseException:
            self._dispose()
            cmd_r.close()
            rec_w.close()
            self._proc = None
            raise
        cmd_r.close()
        rec_w.close()
        deadline = time.monotonic() + self.start_timeout_s
        while self.status is None:
            self.beat()
            if self._rec.poll(0.05):
                try:
                    _, item = self._rec.recv()
                except (EOFError, OSError):
                    item = None
                if isinstance(item, ControlStatus):
                    self._received += 1
                    self.status = item
                    continue
            if not self._proc.is_alive():
                self._proc.join()
                code = self._proc.exitcode
                self._dispose()
                raise ControlProcessError(f"the control process did not start: {describe_exit(code)}; "
                                          "its error is on stderr above")
            if time.monotonic() > deadline:
                self._proc.kill()
                self._proc.join(2.0)
                self._dispose()
                raise ControlProcessError(f"the control process was not ready within {self.start_timeout_s:g} s; "
                                          "the machine may be overloaded — close other programs and retry")
        if self.config.gui_off_loop_cpu:
            self.gui_affinity = keep_off_cpu(self.status.affinity)
        return self.status

    def send(self, command: StartTrial | Abort | EStop | Quit) -> None:
        """Send a command. StartTrial raises if the process is gone or a trial runs; Abort, E-STOP and
        Quit to a dead process are dropped (its rig already holds the safe state)."""
        if isinstance(command, StartTrial):
            if not self.alive():
                raise ControlProcessError(f"cannot start trial {command.index}: the control process is not "
                                          f"running ({self.death or 'call start() first'})")
            if self._pending is not None:
                raise RuntimeError(f"trial {self._pending} is still running; wait for its TrialEnd "
                                   "before starting another")
            self._specs[command.index] = command.spec
            self._pending = command.index
        elif not isinstance(command, Abort | EStop | Quit):
            raise TypeError(f"unknown command {command!r}; send StartTrial, Abort, EStop or Quit")
        if self._proc is None or self.death is not None or self._closed:
            return
        try:
            self._cmd.send(command)
        except OSError:
            return  # the process is gone: alive() says so
        self._link[CMD_SENT] += 1
        self.beat()

    def poll(self) -> list[Record | np.ndarray]:
        if self._proc is None:
            return []
        if not self._closed:
            self.beat()
            self._collect()
            self._check_death()
        out = self._emit()
        if self.death is not None and not self._recs and not self._rows:
            self._end_orphan(out)
        return out

    def alive(self) -> bool:
        if self._proc is None or self._closed:
            return False
        if self.death is None:
            self._check_death()
        return self.death is None

    def close(self, timeout_s: float = 5.0) -> None:
        """Quit the control process (a running trial ends `aborted`), wait for it, free the ring.
        What arrived meanwhile stays available to one more `poll()`."""
        if self._proc is None or self._closed:
            return
        proc = self._proc
        if self.death is None:
            try:
                self._cmd.send(Quit())
                self._link[CMD_SENT] += 1
            except OSError:
                pass
            deadline = time.monotonic() + timeout_s
            while proc.is_alive() and time.monotonic() < deadline:
                self.beat()
                self._collect()
                proc.join(0.02)
        if proc.is_alive():
            proc.kill()
            proc.join(2.0)
        self._collect(final=True)
        if self.death is None:
            self.death = f"closed ({describe_exit(proc.exitcode)})"
        self._closed = True
        self._dispose()

    # ------------------------------------------------------------------ extras
    def beat(self) -> None:
        """Stamp the GUI's heartbeat (poll() and send() do it)."""
        if self.heartbeat_enabled and self._link is not None:
            self._link[GUI_BEAT] = time.monotonic()

    @property
    def pid(self) -> int | None:
        return None if self._proc is None else self._proc.pid

    @property
    def ring_name(self) -> str | None:
        """The shared-memory name of the telemetry ring (None before start / after close)."""
        return None if self._ring is None else self._ring.name

    @property
    def overflows(self) -> int:
        """Rows the control process dropped because the ring was full (must stay 0)."""
        return 0 if self._ring is None else self._ring.overflows

    # ------------------------------------------------------------------ internals
    def _collect(self, final: bool = False) -> None:
        """Move what arrived (records from the pipe, rows from the ring) into the pending buffers."""
        ring = self._ring
        if ring is None:
            return
        written = ring.written
        emitted = int(self._link[REC_SENT])
        self._drain_records()
        # while a record is on its way, rows after the newest record we have wait for it
        limit = written if final or self._received >= emitted else max(self._last_stamp, ring.read_count)
        start, block = ring.read(limit)
        if len(block):
            self._rows.append((start, block))

    def _drain_records(self) -> None:
        conn = self._rec
        try:
            while conn.poll(0):
                stamp, rec = conn.recv()
                self._received += 1
                self._last_stamp = stamp
                if isinstance(rec, TrialStart | TrialEnd) and rec.spec is None:
                    rec = dataclasses.replace(rec, spec=self._specs.get(rec.index))
                self._recs.append((stamp, rec))
        except (EOFError, OSError):
            pass  # the process closed its end (it exits); Process.is_alive() tells

    def _check_death(self) -> None:
        if self.death is not None or self._proc is None:
            return
        proc = self._proc
        if not proc.is_alive():
            why = describe_exit(proc.exitcode)
        else:
            silent = time.monotonic() - self._link[CTRL_BEAT]
            if silent <= self.hang_timeout_s:
                return
            proc.kill()
            proc.join(2.0)
            why = f"it stopped responding (no heartbeat for {silent:.1f} s) and was killed"
        self.death = why
        self._collect(final=True)

    def _emit(self) -> list[Record | np.ndarray]:
        """Records and rows in stream order: a record stamped n comes after row n − 1."""
        out: list[Record | np.ndarray] = []
        recs, rows = self._recs, self._rows
        pos = self._delivered
        while True:
            if recs and recs[0][0] <= pos:
                rec = recs.popleft()[1]
                self._track(rec)
                out.append(rec)
                continue
            if not rows:
                break
            start, block = rows[0]
            end = start + len(block)
            cut = min(recs[0][0], end) if recs else end
            part = block[:cut - start]
            if cut >= end:
                rows.popleft()
            else:
                rows[0] = (cut, block[cut - start:])
            if self._open is not None:
                self._open_rows += len(part)
                self._open_late += int(np.count_nonzero(part[:, _LATE] > LATE_TICK_S))
            out.append(part)
            pos = cut
        self._delivered = pos
        return out

    def _track(self, rec: Record) -> None:
        if isinstance(rec, TrialStart):
            self._open = rec
            self._open_rows = self._open_late = 0
        elif isinstance(rec, TrialEnd):
            self._open = None
            if rec.index == self._pending:
                self._pending = None

    def _end_orphan(self, out: list) -> None:
        """The process is gone with a trial open (or requested): end it as interrupted."""
        if self._open is None and self._pending is None:
            return
        reason = f"control process died: {self.death}"
        if self._open is None:
            index = self._pending
            start = trial_start(index, self._specs[index])
            self._track(start)
            out.append(start)
        rec = self._open
        dt = rec.spec.device.dt_s if rec.spec is not None else 0.001
        end = TrialEnd(rec.index, rec.spec, TrialStatus.INTERRUPTED, reason, self._open_rows * dt, self._open_late,
                       self._open_rows)
        self._track(end)
        out.append(end)

    def _dispose(self) -> None:
        if self._pulse is not None:
            self._pulse.stop()
            self._pulse = None
        if self._ring is not None:
            self._ring.close()
            self._ring = None
        for conn in (self._cmd, self._rec):
            if conn is not None:
                conn.close()
