"""Dead GUI → safe state: the time from the GUI's death (SIGKILL) to the control process's first safe row.

A stand-in GUI process runs a real-time (speed 1) torque trial with haptics through `ProcessControl`;
the bench kills it with SIGKILL at a random moment and finds the first row with `safe` = 1 in the
shared-memory ring (and which check caught it: the GUI's pulse + /proc, or the kernel's parent-death
signal). That row's wall time is `TRIAL_WALL0 + time_s + late_s` (the loop's trial time 0
on time.perf_counter, i.e. CLOCK_MONOTONIC, plus when that tick started); the kill's is taken just
before `os.kill`. Also reported: the control process's reason (its stderr).

    PYTHONPATH=. python bench/gui_death.py --runs 20 [--gui-mb 300]

`--gui-mb` makes the stand-in GUI hold that much touched memory (a Qt process holds a few hundred MB:
the kernel frees it before it reports the death, so a bigger GUI is told later).
"""

from __future__ import annotations

import argparse
import multiprocessing as mp
import os
import random
import signal
import statistics
import sys
import tempfile
import time

from app.compiled import use_fresh_build

use_fresh_build()

import numpy as np  # noqa: E402

from app.protocol.spec import SineTrajectory, TrialSpec  # noqa: E402
from app.recording.schema import ROW_FIELDS  # noqa: E402
from app.runtime.control.api import ControlConfig, StartTrial  # noqa: E402
from app.runtime.control.client import ProcessControl  # noqa: E402
from app.runtime.control.process import TRIAL_WALL0  # noqa: E402
from app.runtime.control.ring import TelemetryRing  # noqa: E402

SAFE, TIME, LATE = (ROW_FIELDS.index(n) for n in ("safe", "time_s", "late_s"))


def fake_gui(out, stderr_path: str, gui_mb: int) -> None:
    fd = os.open(stderr_path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC)
    os.dup2(fd, 2)
    ballast = bytearray(gui_mb << 20)
    for i in range(0, len(ballast), 4096):
        ballast[i] = 1
    trial = TrialSpec(block="b", trial="t", kind="training", posture="seated", mode="torque", haptics=True,
                      x_axis="time", trajectory=SineTrajectory(10.0, 0.5), duration_s=600.0)
    link = ProcessControl(ControlConfig(seed=1, speed=1.0, realtime_priority=False, heartbeat_timeout_s=10.0))
    link.start()
    link.send(StartTrial(0, trial))
    sent = False
    while True:
        link.poll()
        if not sent and link._link[TRIAL_WALL0] > 0:  # noqa: SLF001 - the bench reads the link's slot
            out.put((link.ring_name, link.pid, link._link[TRIAL_WALL0]))  # noqa: SLF001
            sent = True
        time.sleep(0.005)


def one_run(rng: random.Random, gui_mb: int) -> tuple[float, str]:
    ctx = mp.get_context("spawn")
    out = ctx.Queue()
    fd, log = tempfile.mkstemp(suffix=".txt")
    os.close(fd)
    gui = ctx.Process(target=fake_gui, args=(out, log, gui_mb))
    gui.start()
    ring_name, control_pid, wall0 = out.get(timeout=60)
    ring = TelemetryRing.attach(ring_name)
    try:
        time.sleep(0.5 + rng.random())
        t_kill = time.perf_counter()
        os.kill(gui.pid, signal.SIGKILL)
        gui.join(30)
        deadline = time.monotonic() + 30
        while os.path.exists(f"/proc/{control_pid}") and time.monotonic() < deadline:
            with open(f"/proc/{control_pid}/stat") as f:
                if f.read().rsplit(")", 1)[1].split()[0] in "ZX":
                    break
            time.sleep(0.002)
        rows = ring.last(ring.written)
        safe = np.flatnonzero(rows[:, SAFE] == 1.0)
        if not safe.size:
            return float("nan"), "no safe row"
        r = rows[safe[0]]
        t_safe = wall0 + r[TIME] + r[LATE]
        with open(log) as f:
            reason = f.read().strip().splitlines()[-1]
        return t_safe - t_kill, reason
    finally:
        ring.unlink()
        ring.close()
        os.unlink(log)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=20)
    ap.add_argument("--gui-mb", type=int, default=0)
    ap.add_argument("--seed", type=int, default=0)
    a = ap.parse_args()
    rng = random.Random(a.seed)
    ms = []
    by: dict[str, int] = {}
    for k in range(a.runs):
        dt, reason = one_run(rng, a.gui_mb)
        ms.append(1000.0 * dt)
        print(f"run {k + 1:2d}: {ms[-1]:6.2f} ms  ({reason})", file=sys.stderr)
        how = "parent-death signal" if "parent-death" in reason else "pulse + /proc" if "pulse" in reason else reason
        by[how] = by.get(how, 0) + 1
    ok = [m for m in ms if m == m]
    print(f"GUI killed -> first safe row, {len(ok)}/{a.runs} runs, GUI {a.gui_mb} MB: "
          f"median {statistics.median(ok):.2f} ms, max {max(ok):.2f} ms; caught by "
          + ", ".join(f"{how} {n}x" for how, n in sorted(by.items())) + f"; load {os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    main()
