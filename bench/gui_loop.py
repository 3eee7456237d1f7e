"""Benchmark: the 1 kHz loop in its control process while both GUI windows draw at 60 fps.

    QT_QPA_PLATFORM=offscreen python bench/gui_loop.py [--seconds 300] [--no-realtime] [--speed 1]
        [--cpu N] [--no-keeper] [--gui-anywhere] [--trace DIR] [--floor]

Runs one walking trial (position control, haptics, ILC for the last 90 s — the paper's testing trial)
through the real GUI wiring of `teleop gui` (`app.ui.main.build_gui`: session runner polling the
`ProcessControl` link at 60 fps, recording into a session file, experimenter and participant windows,
the participant's at 1920×1080). Prints, from the recorded file: the loop's lateness (median, p99,
p99.9, max in ms), the share of ticks more than 1 ms late, the rows recorded vs expected; and the
frame times of both windows (update + paint of their plots) and of the runner's poll-and-record step.
The budget (README, "Benchmarks"): p99.9 ≤ 0.5 ms and < 0.01 % of ticks > 1 ms late over 5 minutes. Timing lives
here, never in tests.

Also printed: the steal time of each vCPU during the run (/proc/stat: the host running something else
while the vCPU wanted to run). `--no-keeper` lets the loop's core go idle between ticks (no
`realtime.CoreKeeper`), `--gui-anywhere` lets the GUI's threads share the loop's core, `--trace DIR`
saves the control process's per-tick wait timing (how early it came back for each tick, how late its
sleep woke) to tell a late wake-up from a long tick, and `--floor` runs only the real-time clock in a
SCHED_FIFO process — no trial, no GUI — to show what the machine itself gives a 1 kHz loop.
"""

from __future__ import annotations

import argparse
import os
import resource
import sys
import tempfile
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from app.compiled import use_fresh_build  # noqa: E402

use_fresh_build()  # an entry point: compiled hot path when its build matches the sources
os.environ.setdefault("QT_QPA_PLATFORM", "offscreen")

import numpy as np  # noqa: E402


class FrameMeter:
    """Per window: the time of each frame's update call plus the paints of its plots that follow."""

    def __init__(self) -> None:
        self.frames: dict[str, list[float]] = {}
        self.paints: dict[str, list[float]] = {}
        self._update: dict[str, float] = {}
        self._paint: dict[str, float] = {}

    def updated(self, name: str, seconds: float) -> None:
        if name in self._update:  # close the previous frame of this window
            self.frames.setdefault(name, []).append(self._update[name] + self._paint.get(name, 0.0))
            self.paints.setdefault(name, []).append(self._paint.get(name, 0.0))
        self._update[name] = seconds
        self._paint[name] = 0.0

    def painted(self, name: str, seconds: float) -> None:
        if name in self._paint:
            self._paint[name] += seconds


def instrument(meter: FrameMeter) -> None:
    """Wrap the windows' per-frame methods and pyqtgraph's paint (before the windows are built)."""
    import pyqtgraph as pg

    from app.ui.experimenter import ExperimenterWindow
    from app.ui.live_plots import LivePlots
    from app.ui.participant import ParticipantWindow
    from app.ui.runner import SessionRunner

    clock = time.perf_counter

    def timed(cls, method: str, name: str):
        original = getattr(cls, method)

        def wrapper(self, *args):
            t0 = clock()
            out = original(self, *args)
            meter.updated(name, clock() - t0)
            return out

        setattr(cls, method, wrapper)

    timed(ExperimenterWindow, "_frame", "experimenter")
    timed(LivePlots, "refresh", "experimenter plots")  # the frames that redraw the plots (30 fps)
    timed(ParticipantWindow, "refresh", "participant")
    timed(SessionRunner, "frame", "runner")

    paint = pg.GraphicsView.paintEvent

    def paint_event(self, ev):
        t0 = clock()
        out = paint(self, ev)
        win = self.window()
        spent = clock() - t0
        if isinstance(win, ParticipantWindow):
            meter.painted("participant", spent)
        else:
            meter.painted("experimenter", spent)
            meter.painted("experimenter plots", spent)
        return out

    pg.GraphicsView.paintEvent = paint_event


def cpu_times() -> list[tuple[float, float]]:
    """Per CPU (/proc/stat), seconds: (idle, steal — the host ran something else while the vCPU wanted to)."""
    try:
        with open("/proc/stat") as f:
            lines = [ln.split() for ln in f if ln.startswith("cpu") and ln[3].isdigit()]
    except OSError:
        return []
    hz = os.sysconf("SC_CLK_TCK")
    return [(int(ln[4]) / hz, int(ln[8]) / hz) for ln in lines]


def cpu_line(before: list[tuple[float, float]], wall: float) -> str:
    after = cpu_times()
    return "per CPU during the run: " + "; ".join(
        f"cpu{i} idle {100.0 * (b[0] - a[0]) / wall:.0f} %, steal {b[1] - a[1]:.2f} s"
        for i, (a, b) in enumerate(zip(before, after, strict=False)))


def ms_stats(x_s: np.ndarray) -> str:
    if len(x_s) == 0:
        return "no samples"
    ms = 1000.0 * np.asarray(x_s)
    return (f"median {np.median(ms):.3f}  p99 {np.percentile(ms, 99):.3f}  p99.9 {np.percentile(ms, 99.9):.3f}  "
            f"max {ms.max():.3f} ms")


def _floor_loop(seconds: float, cpu: int, keep_awake: bool, out_path: str) -> None:
    """The control process's clock alone (no trial, no GUI): SCHED_FIFO, pinned, sleep then spin."""
    import gc
    from array import array

    from app.runtime.control.realtime import CoreKeeper, RealTimeClock, apply_realtime_priority

    pr = apply_realtime_priority(cpu=cpu)
    keeper = None
    what = "none: not asked"
    if keep_awake and pr.granted and pr.affinity.startswith("cpu "):
        keeper = CoreKeeper(int(pr.affinity.split()[1]))
        what = keeper.start()
        keeper.resume()
    n = int(round(seconds * 1000))
    late = array("d", bytes(8 * n))
    clock = RealTimeClock(1.0)
    gc.disable()
    clock.start()
    for k in range(n):
        late[k] = clock.wait_until(k * 0.001)
    if keeper is not None:
        keeper.close()
    np.save(out_path, np.frombuffer(late, dtype=float))
    with open(out_path + ".txt", "w") as f:
        f.write(f"{pr.scheduler}; affinity {pr.affinity}; core keeper {what}")


def floor(args) -> int:
    """`--floor`: what this machine gives a 1 kHz loop that does nothing, GUI or not."""
    import multiprocessing as mp

    out = os.path.join(tempfile.mkdtemp(prefix="gui_loop_floor_"), "late.npy")
    cpu0 = cpu_times()
    t0 = time.monotonic()
    proc = mp.get_context("spawn").Process(target=_floor_loop, args=(args.seconds, args.cpu, not args.no_keeper, out))
    proc.start()
    proc.join()
    wall = time.monotonic() - t0
    cpus = cpu_line(cpu0, wall)
    late = np.load(out)
    with open(out + ".txt") as f:
        got = f.read()
    print(f"gui_loop --floor: the real-time clock alone for {args.seconds:g} s (no trial work, no GUI), "
          f"wall {wall:.1f} s, load average {os.getloadavg()[0]:.2f}")
    print(f"loop: {got}")
    print(cpus)
    print(f"lateness: {ms_stats(late)}")
    n_late = int(np.count_nonzero(late > 0.001))
    print(f"ticks > 1 ms late: {n_late} ({100.0 * n_late / max(1, len(late)):.4f} %)")
    return 0


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=300.0, help="trial duration (default 300)")
    ap.add_argument("--speed", type=float, default=1.0, help="multiple of real time (default 1)")
    ap.add_argument("--no-realtime", action="store_true", help="do not ask for SCHED_FIFO / a pinned core")
    ap.add_argument("--no-pin", action="store_true", help="SCHED_FIFO without pinning the loop to a CPU")
    ap.add_argument("--cpu", type=int, default=-1, help="the loop's core (default -1: the last one)")
    ap.add_argument("--gui-anywhere", action="store_true",
                    help="let the GUI's threads share the loop's core (default: kept off it)")
    ap.add_argument("--no-keeper", action="store_true",
                    help="let the loop's core go idle between ticks (no SCHED_IDLE keeper process)")
    ap.add_argument("--trace", default="", help="folder for the control process's per-tick trace (npz)")
    ap.add_argument("--heartbeat-timeout", type=float, default=None,
                    help="GUI heartbeat timeout of the control process, s (default: ControlConfig's)")
    ap.add_argument("--out", default="", help="where the session file goes (default: a temporary folder)")
    ap.add_argument("--floor", action="store_true",
                    help="measure the clock alone in a SCHED_FIFO process (no trial, no GUI): the machine's floor")
    args = ap.parse_args()
    if args.floor:
        return floor(args)

    from PySide6.QtWidgets import QApplication

    from app.core.params import Fit
    from app.protocol.spec import Plan
    from app.recording.reader import read_session, read_trial
    from app.runtime.control.api import ControlConfig
    from app.runtime.control.client import ProcessControl
    from app.runtime.control.process import TRIAL_WALL0
    from app.runtime.dryrun import walking_spec
    from app.runtime.setup import ResolvedSession, SessionSetup
    from app.ui.main import build_gui

    app = QApplication.instance() or QApplication(["gui_loop"])
    meter = FrameMeter()
    instrument(meter)
    out_dir = args.out or tempfile.mkdtemp(prefix="gui_loop_")
    spec = walking_spec(mode="position", duration_s=args.seconds, ilc_last_s=min(90.0, args.seconds / 2))
    plan = Plan(name="bench_gui_loop", description="bench/gui_loop.py", source_path="", yaml_text="",
                trials=(spec,))
    fit = Fit()
    setup = SessionSetup(participant="BENCH", out_dir=out_dir, speed=args.speed, seed=1)
    session = ResolvedSession(setup, plan, fit, 1, "BENCH", 0)
    hb = {} if args.heartbeat_timeout is None else {"heartbeat_timeout_s": args.heartbeat_timeout}
    config = ControlConfig(seed=1, fit=fit, speed=args.speed, realtime_priority=not args.no_realtime,
                           pin_cpu=None if args.no_pin else args.cpu, gui_off_loop_cpu=not args.gui_anywhere,
                           keep_core_awake=not args.no_keeper,
                           **hb)
    if args.trace:
        os.environ["TELEOP_TICK_TRACE"] = args.trace  # inherited by the spawned control process
    link = ProcessControl(config, device=spec.device)
    gui = build_gui(session, link, autostart=True, autostart_gap_ms=100)
    gui.participant.resize(1920, 1080)
    status = link.status
    gui.runner.finished.connect(lambda code: app.quit())  # noqa: ARG005
    t0 = time.monotonic()
    cpu0 = cpu_times()
    ru0 = resource.getrusage(resource.RUSAGE_SELF)
    gui.runner.begin()
    if not gui.runner.closed:
        app.exec()
    wall = time.monotonic() - t0
    ru1 = resource.getrusage(resource.RUSAGE_SELF)
    gui_cpu_pct = 100.0 * (ru1.ru_utime - ru0.ru_utime + ru1.ru_stime - ru0.ru_stime) / wall if wall > 0 else 0.0
    cpus = cpu_line(cpu0, wall)
    trial_wall0 = float(link._link[TRIAL_WALL0]) if link._link is not None else 0.0  # noqa: SLF001
    gui.runner.finish()
    link.close()

    path = gui.runner.recorder.path
    info = read_session(path)
    trial = info.trials[-1]
    data, _ = read_trial(path, trial.group)
    late = np.asarray(data["late_s"])
    expected = int(round(args.seconds * 1000))
    print(f"gui_loop: {args.seconds:g} s trial at x{args.speed:g}, wall {wall:.1f} s, "
          f"{os.cpu_count()} CPUs, load average {os.getloadavg()[0]:.2f}")
    print(f"control process: priority {status.realtime_priority}; affinity {status.affinity}; "
          f"clock {status.clock}; GUI heartbeat timeout {config.heartbeat_timeout_s:g} s; "
          f"GUI process affinity {link.gui_affinity}; core keeper {status.core_keeper}")
    print(f"trial: {trial.status} {trial.reason}".rstrip())
    print(cpus)
    print(f"rows recorded {len(late)} of {expected} expected; ring overflows {link.overflows}")
    print(f"lateness: {ms_stats(late)}")
    n_late = int(np.count_nonzero(late > 0.001))
    share = 100.0 * n_late / max(1, len(late))
    print(f"ticks > 1 ms late: {n_late} ({share:.4f} %)")
    for name in ("experimenter", "experimenter plots", "participant", "runner"):
        frames = np.asarray(meter.frames.get(name, []))
        fps = len(frames) / wall if wall > 0 else 0.0
        what = "poll + record" if name == "runner" else "update + paint"
        print(f"{name} frame ({what}), {len(frames)} frames, {fps:.1f} fps: {ms_stats(frames)}")
        if name != "runner":
            print(f"  of which paint: {ms_stats(np.asarray(meter.paints.get(name, [])))}")
    print(f"GUI process (windows, runner, recorder thread; not the control process): {gui_cpu_pct:.0f} % "
          "of a core over the run")
    print(f"session file: {path}")
    print(f"trial time 0 at perf_counter {trial_wall0:.6f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
