"""The control process's small OS-facing helpers (app/runtime/control/process.py uses them).

- `GuiPulse` (the GUI's side) and `GuiWatch` (the loop's side): the fast dead-GUI check. A thread
  of the GUI stamps `LINK[PULSE]` every `PULSE_PERIOD_S`; every tick the loop compares it with the
  clock, and when it is older than `PULSE_BUDGET_S` it asks the kernel whether the GUI is exiting
  (`/proc/<pid>/stat`: the task flag PF_EXITING, set the moment a SIGKILL is acted on, or the state
  Z/X). Both facts come before the kernel frees the dying process's memory — the parent-death
  signal and EOF on its pipes come after it (20–45 ms for a 300 MB GUI, bench/gui_death.py). A
  live GUI whose pulse stalls (its thread starved, the GIL held, a modal dialog) is *not* stopped:
  its process is not exiting; a GUI hung for `heartbeat_timeout_s` is (the slower heartbeat);
- `arm_parent_death_signal`: the kernel's own notice (Linux `prctl(PR_SET_PDEATHSIG)`), the
  backstop where /proc cannot be read;
- `save_trace`: a tick trace (`realtime.TickTrace`) as an .npz file (TELEOP_TICK_TRACE).
"""

from __future__ import annotations

import os
import signal
import threading
import time

from app.runtime.control.realtime import TickTrace

PULSE = 6
"""The link slot (process.py's shared float64 block) the GUI's pulse thread stamps (time.monotonic)."""
PULSE_PERIOD_S = 0.002
"""The GUI's pulse: every 2 ms (500 Hz, ~1 % of a core in the GUI process)."""
PULSE_BUDGET_S = 0.004
"""A pulse older than this makes the loop ask the kernel whether the GUI is exiting (one /proc read
per tick while it stays stale; nothing is stopped on staleness alone)."""
_PF_EXITING = 0x4

GUI_DEATH_SIGNAL = signal.SIGRTMIN + 2
"""The signal the kernel sends the control process when the GUI dies (PR_SET_PDEATHSIG)."""
_PR_SET_PDEATHSIG = 1


def arm_parent_death_signal(sig: int = GUI_DEATH_SIGNAL) -> bool:
    """Ask the kernel to send `sig` when our parent dies (Linux prctl PR_SET_PDEATHSIG): the signal comes
    as the GUI's exit reaches the kernel, with no polling; False where there is no such call."""
    try:
        import ctypes

        libc = ctypes.CDLL(None, use_errno=True)
        return libc.prctl(_PR_SET_PDEATHSIG, int(sig), 0, 0, 0) == 0
    except (OSError, AttributeError):
        return False



class GuiPulse:
    """The GUI's side: a daemon thread stamping `link[PULSE]` every `PULSE_PERIOD_S` until `stop()`."""

    def __init__(self, link, period_s: float = PULSE_PERIOD_S) -> None:
        self._link = link
        self._period_s = period_s
        self._stop = threading.Event()
        link[PULSE] = time.monotonic()
        self._thread = threading.Thread(target=self._run, name="teleop-gui-pulse", daemon=True)
        self._thread.start()

    def _run(self) -> None:
        link, wait, period = self._link, self._stop.wait, self._period_s
        while not wait(period):
            link[PULSE] = time.monotonic()

    def stop(self) -> None:
        self._stop.set()
        self._thread.join(1.0)


class GuiWatch:
    """The loop's side: `check(now)` every tick; a reason string once the GUI process is exiting."""

    def __init__(self, link, gui_pid: int, budget_s: float = PULSE_BUDGET_S) -> None:
        self._link = link
        self.budget_s = budget_s
        self.proc_checks = 0
        """How many times the pulse was stale and /proc was read (a live GUI's stalls)."""
        try:
            self._fd: int | None = os.open(f"/proc/{gui_pid}/stat", os.O_RDONLY)
        except OSError:
            self._fd = None  # no /proc: the parent-death signal and getppid() remain

    def check(self, now: float) -> str | None:
        if self._fd is None or now - self._link[PULSE] <= self.budget_s:
            return None
        self.proc_checks += 1
        return self.exiting()

    def exiting(self) -> str | None:
        """Why the GUI counts as dead (its /proc entry says exiting, zombie or gone), else None."""
        try:
            stat = os.pread(self._fd, 1024, 0).decode("ascii", "replace")
        except OSError:  # ESRCH: reaped
            return "the GUI process is gone (its pulse stopped, /proc entry gone)"
        fields = stat[stat.rfind(")") + 2:].split()
        if fields and fields[0] in ("Z", "X"):
            return "the GUI process died (its pulse stopped, the kernel shows it a zombie)"
        if len(fields) > 6 and int(fields[6]) & _PF_EXITING:
            return "the GUI process died (its pulse stopped, the kernel shows it exiting)"
        return None

    def close(self) -> None:
        if self._fd is not None:
            os.close(self._fd)
            self._fd = None


def save_trace(trace: TickTrace, path: str) -> None:
    import numpy as np

    n = trace.n
    np.savez(path, entry_early_s=np.frombuffer(trace.entry_early, dtype=float)[:n].copy(),
             wake_late_s=np.frombuffer(trace.wake_late, dtype=float)[:n].copy())
