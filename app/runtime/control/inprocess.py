"""An in-process `ControlLink` on the simulated rig: the GUI's stand-in for the control process.

`run_trial` (the same trial code as headless runs and the control process) runs in a worker thread,
paced at `ControlConfig.speed` × real time (`speed` = inf: the virtual clock, as fast as it goes);
its records and rows queue up and `poll()` hands them over in stream order, rows grouped into
(n, len(ROW_FIELDS)) blocks — exactly the `ControlLink` contract. One simulated rig serves the whole
session (like `run_session`), so a session run through this link records the same ticks as
`teleop run` with the same seed.

Not for a real rig: a 1 kHz loop sharing the GUI's interpreter misses deadlines (docs/architecture.md). It is
for tests, screenshots and machines where the control process cannot be spawned. `kill()` simulates
the control process dying mid-trial (nothing more arrives, `alive()` turns False).
"""

from __future__ import annotations

import math
import os
import threading
from collections import deque
from dataclasses import replace

import numpy as np

from app.core.params import DeviceParams
from app.recording.schema import ROW_FIELDS
from app.runtime.clock import PacedClock, VirtualClock
from app.runtime.control.api import Abort, ControlConfig, ControlLink, ControlStatus, EStop, Quit, StartTrial
from app.runtime.control.rig_link import load_config_rig
from app.runtime.stream import Record, RowWriter, Safety, TrialEnd, TrialStart
from app.runtime.trial import StopRequest, run_trial


class _QueueSink:
    """The worker's subscriber: appends records and row tuples to one deque (thread-safe appends)."""

    def __init__(self, out: deque) -> None:
        self.out = out
        self.dead = False

    def rows_for(self, start: TrialStart) -> RowWriter:
        return self._push

    def _push(self, row: tuple) -> None:
        if not self.dead:
            self.out.append(row)

    def record(self, rec: Record) -> None:
        if not self.dead:
            self.out.append(rec)

    def silence(self) -> None:
        self.dead = True


class InProcessControl(ControlLink):
    """The simulated rig and the trial loop in a thread of this process."""

    def __init__(self, config: ControlConfig, device: DeviceParams | None = None) -> None:
        self.config = config
        self.device = device
        self._queue: deque = deque()
        self._sink = _QueueSink(self._queue)
        self._backend = None
        self._rig = None
        """The rig file `config.rig` names (loaded by `start`), or None."""
        self._thread: threading.Thread | None = None
        self._stop = StopRequest()
        self._dead = False
        self._started = False
        self.speed = config.speed
        """Pace of the next trial started (× real time; inf: virtual clock). Tests may change it."""

    # ---- ControlLink ------------------------------------------------------------------------------
    def start(self) -> ControlStatus:
        if self.config.backend != "sim":
            raise ValueError(f"backend {self.config.backend!r}: the in-process link drives only the simulated rig")
        import app.compiled

        status = ControlStatus(realtime_priority="none: in-process simulated rig (no control process)",
                               pid=os.getpid(), hot_path=app.compiled.STATUS[1])
        try:  # the rig file, as the control process loads it (its `sim:` parameters build the rig)
            self._rig = load_config_rig(self.config)
        except ValueError as err:
            return replace(status, rig_error=str(err))
        if self._rig is not None and self._rig.backend != "sim":
            raise ValueError(f"rig {self._rig.name!r} (backend {self._rig.backend}): the in-process link drives "
                             "only the simulated rig")
        self._started = True
        if self._rig is not None:
            status = replace(status, rig=self._rig.name, rig_arming=self._rig.arming)
        return status

    def send(self, command: StartTrial | Abort | EStop | Quit) -> None:
        if self._dead:
            return
        if isinstance(command, StartTrial):
            self._start_trial(command)
        elif isinstance(command, Abort):
            self._stop.abort(command.reason)
        elif isinstance(command, EStop):
            self._stop.emergency_stop(command.reason)
        elif isinstance(command, Quit):
            self._shutdown("quit")
        else:
            raise TypeError(f"unknown command {command!r}; send StartTrial, Abort, EStop or Quit")

    def poll(self) -> list[Record | np.ndarray]:
        if self._dead:
            return []
        q = self._queue
        n = len(q)
        out: list[Record | np.ndarray] = []
        rows: list[tuple] = []
        pop = q.popleft
        for _ in range(n):
            item = pop()
            if type(item) is tuple:
                rows.append(item)
                continue
            if rows:
                out.append(np.array(rows, dtype=float))
                rows = []
            out.append(item)
        if rows:
            out.append(np.array(rows, dtype=float).reshape(-1, len(ROW_FIELDS)))
        return out

    def alive(self) -> bool:
        return self._started and not self._dead

    def close(self) -> None:
        if not self._dead:
            self._shutdown("closed")

    # ---- test hooks ---------------------------------------------------------------------------------
    def kill(self) -> None:
        """Simulate the control process dying: nothing more arrives and `alive()` is False."""
        self._sink.silence()
        self._queue.clear()
        self._dead = True
        self._stop.interrupt("control process died")
        self._join()

    @property
    def busy(self) -> bool:
        return self._thread is not None and self._thread.is_alive()

    # ---- the worker ---------------------------------------------------------------------------------
    def _start_trial(self, cmd: StartTrial) -> None:
        if self.busy:
            raise RuntimeError("a trial is still running; wait for its TrialEnd before starting another")
        self._join()
        if self._backend is None:
            from app.devices.factory import make_backend

            device = self.device or cmd.spec.device  # the plan's device: the rig file's, as limited by the protocol
            self._backend = make_backend(self.config.backend, seed=self.config.seed, device=device,
                                         fit=self.config.fit, rig=self._rig, draw_participant=True)
            self._backend.open()
        self._stop = StopRequest()
        speed = self.speed
        clock = VirtualClock() if math.isinf(speed) else PacedClock(speed)
        self._thread = threading.Thread(target=self._run, args=(cmd, clock, self._stop),
                                        name=f"trial-{cmd.index}", daemon=True)
        self._thread.start()

    def _run(self, cmd: StartTrial, clock, stop: StopRequest) -> None:
        try:
            run_trial(cmd.index, cmd.spec, self._backend, self.config.fit, self._sink, clock, stop,
                      pause_gc=False)
        except Exception as exc:  # the loop crashed: report it as the control process would
            detail = f"{type(exc).__name__}: {exc}"
            self._sink.record(Safety(cmd.index, 0.0, "control_error", detail))
            self._sink.record(TrialEnd(cmd.index, cmd.spec, "interrupted", f"control loop error: {detail}",
                                       float("nan"), 0, 0))

    def _join(self) -> None:
        t = self._thread
        if t is not None and t is not threading.current_thread():
            t.join(timeout=10.0)
        self._thread = None

    def _shutdown(self, why: str) -> None:
        self._stop.abort(f"control {why} during the trial")
        self._join()
        if self._backend is not None:
            self._backend.close()
            self._backend = None
        self._dead = True
