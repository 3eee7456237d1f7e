"""The real-time clock of the GUI's control process, and asking the OS for real-time priority.

`RealTimeClock` paces the trial loop with absolute deadlines (docs/architecture.md, "Processes"): tick k is due
at `wall0 + t_k / speed` on `time.perf_counter()` (CLOCK_MONOTONIC), so an early or late tick never
shifts the ones after it. It sleeps until `spin_s` (0.3 ms) before the deadline, then spins — a
plain `time.sleep` wakes 50–100 µs late on Linux, the spin absorbs that. A loop that falls behind
runs the overdue ticks back to back until it is on time again (no tick is skipped: the recording
holds every tick).

`speed` is for the simulated rig only: trial time runs at `speed` × wall time (1.0 = real time).
Lateness is returned in trial seconds (wall lateness × speed), so `late_s > 1 ms` means the same
thing — one trial tick late — at every speed; at a high speed that happens often and is not an error.

`apply_realtime_priority` asks for SCHED_FIFO and a pinned core and reports what it got; a refusal is
caught and reported as `none: <reason>`, and the loop runs anyway (the caller shows and records it).
`CoreKeeper` keeps that core busy during a trial so the virtual CPU never halts between ticks (on this
VM the host wakes a halted vCPU 1–20 ms late); `TickTrace` records per-tick wait timing for diagnosis.
"""

from __future__ import annotations

import contextlib
import os
import signal
import subprocess
import sys
import time
from array import array
from dataclasses import dataclass

LATE_TICK_S = 0.001
"""A tick that starts more than this late (trial seconds) is a late tick, counted and recorded."""


class RealTimeClock:
    """Absolute-deadline pacing at `speed` × wall time; `wait_until(t_s)` returns lateness in trial s."""

    def __init__(self, speed: float = 1.0, spin_s: float = 0.0003, late_tick_s: float = LATE_TICK_S) -> None:
        if not speed > 0 or speed != speed or speed == float("inf"):
            raise ValueError(f"speed must be a positive, finite multiple of real time, got {speed!r}")
        if not 0.0 <= spin_s < 0.01:
            raise ValueError(f"spin_s must be within 0–10 ms, got {spin_s!r}")
        self.speed = float(speed)
        self.spin_s = float(spin_s)
        self.late_tick_s = float(late_tick_s)
        self.name = "realtime" if self.speed == 1.0 else f"realtime x{self.speed:g}"
        self._wall0 = 0.0
        self.ticks = 0
        """Ticks waited for since `start()`."""
        self.late_ticks = 0
        """Ticks that started more than `late_tick_s` (trial seconds) late since `start()`."""
        self.max_late_s = 0.0
        """The worst lateness since `start()`, trial seconds."""
        self.trace: TickTrace | None = None
        """Per-tick timing for diagnosis (bench/gui_loop.py --trace); None in normal runs."""

    def start(self) -> None:
        """Trial time 0 is now."""
        self._wall0 = time.perf_counter()
        self.ticks = 0
        self.late_ticks = 0
        self.max_late_s = 0.0

    def deadline(self, t_s: float) -> float:
        """The `time.perf_counter()` instant at which trial time `t_s` is due."""
        return self._wall0 + t_s / self.speed

    def wait_until(self, t_s: float) -> float:
        """Block until trial time `t_s` is due; return how late this tick starts, in trial seconds."""
        due = self._wall0 + t_s / self.speed
        clock = time.perf_counter
        now = clock()
        early = due - now
        if early > self.spin_s:
            time.sleep(early - self.spin_s)
            if self.trace is not None:
                self.trace.add(early, clock() - (due - self.spin_s))
        elif self.trace is not None:
            self.trace.add(early, 0.0)
        while now < due:
            now = clock()
        self.ticks += 1
        late = (now - due) * self.speed
        if late > self.late_tick_s:
            self.late_ticks += 1
        if late > self.max_late_s:
            self.max_late_s = late
        return late


class TickTrace:
    """Preallocated per-tick timing of `RealTimeClock.wait_until`, wall seconds: `entry_early` (how
    early the loop came back for the tick: negative when the previous tick's work overran it) and
    `wake_late` (how late `time.sleep` returned against the spin's start; 0 when there was no sleep).
    A diagnostic only: it tells a late wake-up (the CPU was taken while we slept) from a long tick."""

    def __init__(self, capacity: int) -> None:
        self.capacity = capacity
        self.entry_early = array("d", bytes(8 * capacity))
        self.wake_late = array("d", bytes(8 * capacity))
        self.n = 0

    def add(self, entry_early: float, wake_late: float) -> None:
        n = self.n
        if n < self.capacity:
            self.entry_early[n] = entry_early
            self.wake_late[n] = wake_late
            self.n = n + 1


@dataclass(frozen=True)
class PriorityResult:
    """What the OS granted: recorded in the session file and shown in the GUI."""

    scheduler: str
    """`SCHED_FIFO` or `none: <reason>` (ControlStatus.realtime_priority)."""
    affinity: str
    """`cpu N` or `none: <reason>`."""

    @property
    def granted(self) -> bool:
        return self.scheduler == "SCHED_FIFO"


def _why(err: BaseException) -> str:
    if isinstance(err, PermissionError):
        return "not permitted (run as root or grant CAP_SYS_NICE, e.g. `setcap cap_sys_nice+ep` on python)"
    return f"{type(err).__name__}: {err}"


def apply_realtime_priority(priority: int = 50, cpu: int | None = -1) -> PriorityResult:
    """Ask for SCHED_FIFO at `priority` and pin this process to `cpu` (-1: the last allowed CPU;
    None: do not pin). Never raises for a refusal: the refusal is the result."""
    scheduler = "none: SCHED_FIFO is not available on this platform"
    if hasattr(os, "sched_setscheduler") and hasattr(os, "SCHED_FIFO"):
        try:
            lo, hi = os.sched_get_priority_min(os.SCHED_FIFO), os.sched_get_priority_max(os.SCHED_FIFO)
            os.sched_setscheduler(0, os.SCHED_FIFO, os.sched_param(min(max(priority, lo), hi)))
            scheduler = "SCHED_FIFO"
        except OSError as err:
            scheduler = f"none: {_why(err)}"
    affinity = "none: not asked"
    if cpu is not None:
        affinity = "none: CPU affinity is not available on this platform"
        if hasattr(os, "sched_setaffinity"):
            try:
                allowed = sorted(os.sched_getaffinity(0))
                if len(allowed) < 2:
                    affinity = "none: only one CPU is available (pinning would share it with the GUI)"
                else:
                    target = allowed[-1] if cpu == -1 else cpu
                    os.sched_setaffinity(0, {target})
                    affinity = f"cpu {target}"
            except OSError as err:
                affinity = f"none: {_why(err)}"
    return PriorityResult(scheduler, affinity)


_KEEPER_CODE = """
import ctypes, os, signal, sys
signal.signal(signal.SIGINT, signal.SIG_IGN)  # like the control process: Ctrl+C in a terminal is the GUI's
cpu, parent = int(sys.argv[1]), int(sys.argv[2])
try:
    ctypes.CDLL(None).prctl(1, 9)  # PR_SET_PDEATHSIG, SIGKILL: never outlive the control process
except Exception:
    pass
try:
    os.sched_setaffinity(0, {cpu})
    os.sched_setscheduler(0, os.SCHED_IDLE, os.sched_param(0))
except OSError as err:
    sys.stdout.write(f"none: {type(err).__name__}: {err}\\n")
    sys.exit(1)
sys.stdout.write("ok\\n")
sys.stdout.flush()
while os.getppid() == parent:
    for _ in range(100000):
        pass
"""


class CoreKeeper:
    """Keeps the loop's core busy while the loop sleeps, so the virtual CPU never halts between ticks.

    Measured on this VM (README, Benchmarks): when the loop's vCPU goes idle between ticks the guest
    halts it, the host runs something else on that physical core, and the timer that should wake the
    loop 0.3 ms before its deadline wakes it 1–20 ms late — counted as steal time in /proc/stat (the
    vCPU is runnable on the host but not running). 60 s with both windows drawing: 1.2 s of steal on
    the loop's vCPU, 0.9 % of ticks > 1 ms late; with the core kept busy, 0.01 s of steal and none.

    The keeper is a separate, tiny interpreter (no shared GIL) pinned to the loop's core at
    SCHED_IDLE: it only ever runs when nothing else on that core wants to, so the SCHED_FIFO loop
    preempts it the moment its timer fires (no RT throttling either: the keeper is not an RT task).
    `resume()` at trial start, `pause()` (SIGSTOP) between trials, `close()` at exit; it dies with
    the control process (PR_SET_PDEATHSIG). It burns the loop's core for the length of a trial —
    on a real rig's dedicated machine that core is the loop's anyway. (`idle=poll` on the kernel
    command line, or the cpuidle-haltpoll driver, would do the same system-wide.)
    """

    def __init__(self, cpu: int) -> None:
        self.cpu = cpu
        self._proc: subprocess.Popen | None = None
        self.running = False

    def start(self) -> str:
        """Start it (pinned and at SCHED_IDLE when this returns) and pause it; returns what was done:
        `cpu N at SCHED_IDLE` or `none: <reason>`."""
        try:
            proc = subprocess.Popen([sys.executable, "-S", "-c", _KEEPER_CODE, str(self.cpu), str(os.getpid())],
                                    stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, close_fds=True, text=True)
        except OSError as err:
            return f"none: {_why(err)}"
        answer = proc.stdout.readline().strip()  # the keeper says when it is set up (or why it is not)
        proc.stdout.close()
        if answer != "ok":
            proc.kill()
            proc.wait()
            return answer if answer.startswith("none: ") else f"none: the keeper process failed ({answer!r})"
        self._proc = proc
        self.pause()
        return f"cpu {self.cpu} at SCHED_IDLE"

    def resume(self) -> None:
        if self._proc is not None and not self.running:
            self._signal(signal.SIGCONT)
            self.running = True

    def pause(self) -> None:
        if self._proc is not None:
            self._signal(signal.SIGSTOP)
            self.running = False

    def close(self) -> None:
        if self._proc is not None:
            self._signal(signal.SIGKILL)
            self._proc.wait()
            self._proc = None
            self.running = False

    @property
    def pid(self) -> int | None:
        return None if self._proc is None else self._proc.pid

    def _signal(self, sig: int) -> None:
        with contextlib.suppress(OSError):  # already gone (ProcessLookupError is an OSError)
            self._proc.send_signal(sig)


def keep_off_cpu(loop_affinity: str) -> str:
    """Move every thread of this process off the loop's pinned core (`loop_affinity` = `cpu N`).

    `sched_setaffinity` acts on one thread, so each task in /proc/self/task is moved (threads started
    later inherit it from the thread that starts them). Returns what was done, for the record."""
    if not loop_affinity.startswith("cpu ") or not hasattr(os, "sched_setaffinity"):
        return f"not changed: the loop is not pinned ({loop_affinity or 'unknown'})"
    loop_cpu = int(loop_affinity.split()[1])
    others = os.sched_getaffinity(0) - {loop_cpu}
    if not others:
        return f"not changed: no CPU other than the loop's (cpu {loop_cpu}) is allowed"
    try:
        tids = [int(t) for t in os.listdir("/proc/self/task")]
    except OSError:
        tids = [0]
    for tid in tids:
        with contextlib.suppress(OSError):  # a thread that just ended
            os.sched_setaffinity(tid, others)
    return "cpus " + ",".join(str(c) for c in sorted(others))
