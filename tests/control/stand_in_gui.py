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


def fake_gui(cfg: ControlConfig, trial: TrialSpec, out, stderr_path: str | None = None) -> None:
    """Runs `trial`, puts (ring name, control pid) on `out`, polls forever. With `stderr_path`, the
    control process inherits that file as its stderr."""
    if stderr_path is not None:
        os.dup2(os.open(stderr_path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC), 2)
    link = ProcessControl(cfg)
    link.start()
    link.send(StartTrial(0, trial))
    out.put((link.ring_name, link.pid))
    while True:
        link.poll()
        time.sleep(0.005)


def gone(pid: int) -> bool:
    """The process has exited (a zombie or dead counts)."""
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().rsplit(")", 1)[1].split()[0] in "ZX"
    except FileNotFoundError:
        return True
