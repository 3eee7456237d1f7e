"""A stand-in GUI process for the dead-GUI tests: it starts the control process through ProcessControl,
runs a trial and polls until the test kills it. This module is the spawned child's entry point (no
conftest runs there), so it decides the hot path's build first."""

from __future__ import annotations

import os
import time

from app.compiled import use_fresh_build

use_fresh_build()

from app.protocol.spec import TrialSpec  # noqa: E402
from app.runtime.control.api import ControlConfig, StartTrial  # noqa: E402
from app.runtime.control.client import ProcessControl  # noqa: E402
from app.runtime.control.lifeline import GuiPulse  # noqa: E402
from app.runtime.control.process import TRIAL_WALL0  # noqa: E402


def fake_gui(cfg: ControlConfig, trial: TrialSpec, out, stderr_path: str | None = None, ballast_mb: int = 0,
             stall=None, stall_s: float = 0.0) -> None:
    """Runs `trial`, puts (ring name, control pid, trial wall time 0) on `out`, polls forever. With
    `stderr_path`, the control process inherits that file as its stderr; `ballast_mb` of touched memory
    makes it a real-size GUI (the kernel frees it before the parent-death signal). When the event `stall`
    is set, the GUI freezes for `stall_s` — no polls, no heartbeat, its pulse thread stopped (as a
    starved thread or a held GIL would) — then goes on and sets `stall` clear."""
    if stderr_path is not None:
        os.dup2(os.open(stderr_path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC), 2)
    ballast = bytearray(ballast_mb << 20)
    for i in range(0, len(ballast), 4096):
        ballast[i] = 1
    link = ProcessControl(cfg)
    link.start()
    link.send(StartTrial(0, trial))
    while link._link[TRIAL_WALL0] == 0.0:  # noqa: SLF001 - the loop's trial time 0, for tick counting
        link.poll()
        time.sleep(0.002)
    out.put((link.ring_name, link.pid, link._link[TRIAL_WALL0]))  # noqa: SLF001
    while True:
        link.poll()
        if stall is not None and stall.is_set():
            link._pulse.stop()  # noqa: SLF001
            time.sleep(stall_s)  # the stall itself is what is simulated
            link._pulse = GuiPulse(link._link)  # noqa: SLF001
            stall.clear()
        time.sleep(0.005)


def gone(pid: int) -> bool:
    """The process has exited (a zombie or dead counts)."""
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().rsplit(")", 1)[1].split()[0] in "ZX"
    except FileNotFoundError:
        return True


def gui_whose_main_thread_exits(cfg: ControlConfig, trial: TrialSpec, out, stderr_path: str, go) -> None:
    """A GUI whose main (Qt) thread ends while the process lives on: a worker thread starts the control
    process and polls; on `go` the main thread stops the pulse and calls pthread_exit. The kernel then
    shows the GUI's leader a zombie, while the parent-death signal (tied to the worker, the thread that
    spawned the control process) and `getppid()` say nothing — only the pulse check can act."""
    import ctypes
    import threading

    os.dup2(os.open(stderr_path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC), 2)
    links: list[ProcessControl] = []

    def worker() -> None:
        link = ProcessControl(cfg)
        link.start()
        link.send(StartTrial(0, trial))
        links.append(link)
        while link._link[TRIAL_WALL0] == 0.0:  # noqa: SLF001
            link.poll()
            time.sleep(0.002)
        out.put((link.ring_name, link.pid, link._link[TRIAL_WALL0]))  # noqa: SLF001
        while True:
            link.poll()
            time.sleep(0.005)

    threading.Thread(target=worker, daemon=True).start()
    go.wait()
    links[0]._pulse.stop()  # noqa: SLF001
    ctypes.CDLL(None).pthread_exit(None)
