"""Issue 12, item 5: a dead GUI puts the control process in the safe state at once — the GUI's pulse
(a GUI thread stamps shared memory every 2 ms; when it is stale the loop asks /proc whether the GUI
is exiting), before the kernel has freed the dead GUI's memory (the parent-death signal comes only
after that, 20–100 ms for a real-size GUI). A live GUI whose pulse stalls is not stopped: its
process is not exiting. Latencies are counted in ticks from the telemetry with a generous bound;
bench/gui_death.py measures the real figure."""

import multiprocessing as mp
import os
import signal
import subprocess
import sys
import time

import numpy as np

from app.protocol.spec import SineTrajectory, TrialSpec
from app.recording.schema import ROW_FIELDS
from app.runtime.control.api import ControlConfig
from app.runtime.control.lifeline import PULSE, GuiWatch
from app.runtime.control.ring import TelemetryRing
from tests.control.stand_in_gui import fake_gui, gone, gui_whose_main_thread_exits

TIMEOUT_S = 30.0
SAFE, WRIST, TIME, LATE = (ROW_FIELDS.index(n) for n in ("safe", "wrist_torque_cmd_nm", "time_s", "late_s"))
GENEROUS_TICKS = 100
"""10 ms is the goal (bench/gui_death.py); a test on a shared, loaded machine allows 100 ticks."""


def _trial() -> TrialSpec:
    return TrialSpec(block="b", trial="t", kind="training", posture="seated", mode="torque", haptics=True,
                     x_axis="time", trajectory=SineTrajectory(10.0, 0.5), duration_s=120.0)


def _start_gui(tmp_path, target=fake_gui, **kw):
    ctx = mp.get_context("spawn")
    out = ctx.Queue()
    cfg = ControlConfig(seed=3, speed=1.0, realtime_priority=False, heartbeat_timeout_s=10.0)
    log = tmp_path / "control_stderr.txt"
    gui = ctx.Process(target=target, args=(cfg, _trial(), out, str(log)), kwargs=kw)
    gui.start()
    ring_name, control_pid, wall0 = out.get(timeout=TIMEOUT_S)
    return gui, TelemetryRing.attach(ring_name), control_pid, wall0, log


def _wait_rows(ring, gui, n: int) -> None:
    deadline = time.monotonic() + TIMEOUT_S
    while ring.written < n:
        assert time.monotonic() < deadline and gui.is_alive(), "the stand-in GUI's trial did not run"
        time.sleep(0.005)


def _first_safe_ticks_after(ring, control_pid: int, wall0: float, t_event: float) -> tuple[np.ndarray, int, float]:
    """Wait for the control process to exit; the rows, the first safe row, and how many ticks after
    `t_event` (perf_counter) that row's tick started on the loop's clock."""
    deadline = time.monotonic() + TIMEOUT_S
    while not gone(control_pid):
        assert time.monotonic() < deadline, "the control process outlived the GUI"
        time.sleep(0.005)
    rows = ring.last(ring.written)
    safe = np.flatnonzero(rows[:, SAFE] == 1.0)
    assert safe.size, "no safe row"
    first = rows[safe[0]]
    ticks = (wall0 + first[TIME] + first[LATE] - t_event) / 0.001
    assert np.all(rows[safe[0]:, SAFE] == 1.0) and np.all(rows[safe[0]:, WRIST] == 0.0)  # and it stays
    assert np.any(np.abs(rows[:safe[0], WRIST]) > 0.01)  # it was pushing the wrist before
    return rows, int(safe[0]), ticks


def test_a_killed_real_size_gui_reaches_the_safe_state_within_a_bounded_number_of_ticks(tmp_path):
    """SIGKILL of a GUI holding 200 MB: whichever notice comes first (the pulse, or the parent-death
    signal when the dying GUI's main thread is not the one freeing its memory) — within 100 ticks."""
    gui, ring, control_pid, wall0, log = _start_gui(tmp_path, ballast_mb=200)
    try:
        _wait_rows(ring, gui, 1000)
        t_kill = time.perf_counter()
        os.kill(gui.pid, signal.SIGKILL)
        gui.join(TIMEOUT_S)
        _, _, ticks = _first_safe_ticks_after(ring, control_pid, wall0, t_kill)
        assert -1.0 <= ticks <= GENEROUS_TICKS, f"safe {ticks:.1f} ticks after the kill"
        assert "the GUI process died" in log.read_text()
    finally:
        if gui.is_alive():
            gui.kill()
        ring.unlink()
        ring.close()


def test_the_loop_acts_on_the_pulse_alone_when_no_other_notice_comes(tmp_path):
    """The GUI's main thread ends (pthread_exit) and its pulse stops; the kernel shows the leader a
    zombie, but neither the parent-death signal nor getppid() changes: before the pulse check the trial
    ran on with wrist torque; now the loop E-STOPs within the bound."""
    go = mp.get_context("spawn").Event()
    gui, ring, control_pid, wall0, log = _start_gui(tmp_path, target=gui_whose_main_thread_exits, go=go)
    try:
        _wait_rows(ring, gui, 1000)
        t_go = time.perf_counter()
        go.set()
        _, _, ticks = _first_safe_ticks_after(ring, control_pid, wall0, t_go)
        assert -1.0 <= ticks <= GENEROUS_TICKS, f"safe {ticks:.1f} ticks after the main thread's exit"
        text = log.read_text()
        assert "its pulse stopped, the kernel shows it" in text, text
    finally:
        gui.kill()
        gui.join(TIMEOUT_S)
        ring.unlink()
        ring.close()


def test_a_live_gui_whose_pulse_stalls_for_300_ms_is_not_stopped(tmp_path):
    """The design: a stale pulse alone stops nothing (a starved GUI thread, a held GIL, a modal
    dialog); only a GUI the kernel shows exiting, or a heartbeat silent for `heartbeat_timeout_s`."""
    stall = mp.get_context("spawn").Event()
    gui, ring, control_pid, _, log = _start_gui(tmp_path, stall=stall, stall_s=0.3)
    try:
        _wait_rows(ring, gui, 500)
        before = ring.written
        stall.set()
        deadline = time.monotonic() + TIMEOUT_S
        while stall.is_set():
            assert time.monotonic() < deadline and gui.is_alive(), "the stand-in GUI did not stall"
            time.sleep(0.005)
        _wait_rows(ring, gui, ring.written + 200)  # the trial goes on after the stall
        rows = ring.last(ring.written - before)
        assert len(rows) >= 500  # 300 ms of stall + 200 ticks after it
        assert not np.any(rows[:, SAFE] == 1.0), "a stalled but living GUI stopped the trial"
        assert not gone(control_pid)
        assert "holding the safe state" not in log.read_text()
    finally:
        gui.kill()
        gui.join(TIMEOUT_S)
        ring.unlink()
        ring.close()


def test_the_watch_reads_a_living_a_stopped_and_a_killed_process_from_proc():
    child = subprocess.Popen([sys.executable, "-c", "import time\nb = bytearray(100 << 20)\n"
                              "for i in range(0, len(b), 4096): b[i] = 1\nprint('ready', flush=True)\n"
                              "time.sleep(60)"], stdout=subprocess.PIPE)
    try:
        assert child.stdout.readline() == b"ready\n"
        link = [0.0] * 8
        watch = GuiWatch(link, child.pid)
        link[PULSE] = time.monotonic()
        assert watch.check(link[PULSE]) is None and watch.proc_checks == 0  # a fresh pulse: no /proc read
        assert watch.check(link[PULSE] + 1.0) is None and watch.proc_checks == 1  # stale, alive: no trip
        os.kill(child.pid, signal.SIGSTOP)  # Ctrl+Z on the GUI: alive
        assert watch.exiting() is None
        os.kill(child.pid, signal.SIGKILL)
        deadline = time.monotonic() + TIMEOUT_S
        while (why := watch.check(time.monotonic() + 1.0)) is None:
            assert time.monotonic() < deadline, "the watch never saw the killed process exit"
        assert "died" in why or "gone" in why
        child.wait(TIMEOUT_S)
        assert "gone" in watch.exiting()  # reaped: the kept /proc descriptor reads ESRCH
        watch.close()
    finally:
        if child.poll() is None:
            child.kill()
        child.wait()
