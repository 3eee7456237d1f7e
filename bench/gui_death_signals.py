"""Which notice of a GUI's death comes first: the GUI's pulse + /proc, EOF on a pipe it holds, or
the kernel's parent-death signal — for a GUI holding `--gui-mb` MB of touched memory, SIGKILLed.

A stand-in GUI (spawned, `--gui-mb` of ballast, `lifeline.GuiPulse` stamping shared memory every
2 ms) spawns a watcher child that arms PR_SET_PDEATHSIG, holds the read end of a pipe whose write
end only the GUI holds, and busy-polls all three (`lifeline.GuiWatch` for the pulse). The bench
kills the GUI and reports, per notice, the time from `os.kill` to the watcher seeing it (all on
CLOCK_MONOTONIC). This is the measurement behind `lifeline.GuiWatch` (README, "GUI").

    PYTHONPATH=. python bench/gui_death_signals.py --runs 10 --gui-mb 300
"""

from __future__ import annotations

import argparse
import multiprocessing as mp
import os
import random
import signal
import statistics
import time

from app.runtime.control.lifeline import GUI_DEATH_SIGNAL, GuiPulse, GuiWatch, arm_parent_death_signal

NOTICES = ("pulse + /proc", "pipe EOF", "parent-death signal")
READY, T0 = 3, 4  # slots of the shared block after the three notices' times


def watcher(times, conn, gui_pid: int, link) -> None:
    got: dict[int, float] = {}
    signal.signal(GUI_DEATH_SIGNAL, lambda *_: got.setdefault(2, time.perf_counter()))
    arm_parent_death_signal()
    watch = GuiWatch(link, gui_pid)
    times[READY] = 1.0
    deadline = time.monotonic() + 120.0
    while len(got) < 3 and time.monotonic() < deadline:
        now = time.perf_counter()
        if 0 not in got and watch.check(time.monotonic()) is not None:
            got[0] = now
        if 1 not in got and conn.poll(0):
            got[1] = now
        time.sleep(0.0001)
    for k, t in got.items():
        times[k] = t


def gui(times, link, gui_mb: int) -> None:
    ballast = bytearray(gui_mb << 20)
    for i in range(0, len(ballast), 4096):
        ballast[i] = 1
    pulse = GuiPulse(link)
    ctx = mp.get_context("spawn")
    r, w = ctx.Pipe(duplex=False)
    child = ctx.Process(target=watcher, args=(times, r, os.getpid(), link), daemon=False)
    child.start()
    r.close()
    held = (w, pulse, child)  # the pipe's write end and the pulse live until the kill
    while held:
        time.sleep(1.0)


def one_run(rng: random.Random, gui_mb: int) -> list[float]:
    ctx = mp.get_context("spawn")
    times = ctx.RawArray("d", 8)
    link = ctx.RawArray("d", 8)
    p = ctx.Process(target=gui, args=(times, link, gui_mb))
    p.start()
    deadline = time.monotonic() + 60
    while times[READY] == 0.0 and time.monotonic() < deadline:
        time.sleep(0.01)
    time.sleep(0.2 + 0.3 * rng.random())
    t_kill = time.perf_counter()
    os.kill(p.pid, signal.SIGKILL)
    p.join(30)
    deadline = time.monotonic() + 30
    while any(times[k] == 0.0 for k in range(3)) and time.monotonic() < deadline:
        time.sleep(0.01)
    return [1000.0 * (times[k] - t_kill) if times[k] else float("nan") for k in range(3)]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=10)
    ap.add_argument("--gui-mb", type=int, default=300)
    ap.add_argument("--seed", type=int, default=0)
    a = ap.parse_args()
    rng = random.Random(a.seed)
    runs = []
    for k in range(a.runs):
        runs.append(one_run(rng, a.gui_mb))
        print(f"run {k + 1:2d}: " + ", ".join(f"{n} {ms:6.2f} ms" for n, ms in zip(NOTICES, runs[-1], strict=True)))
    for i, name in enumerate(NOTICES):
        ok = [r[i] for r in runs if r[i] == r[i]]
        print(f"GUI {a.gui_mb} MB killed -> {name}: {len(ok)}/{a.runs} runs, median "
              f"{statistics.median(ok):.2f} ms, max {max(ok):.2f} ms" if ok else f"{name}: never")
    print(f"load {os.getloadavg()[0]:.1f}")


if __name__ == "__main__":
    main()
