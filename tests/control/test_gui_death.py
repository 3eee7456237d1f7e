"""Issue 12, item 5: a dead GUI puts the control process in the safe state at once — the kernel's
parent-death signal, not the loop's polling of `getppid()` every 10 ticks. The bound here is generous
(1 s of ticks); bench/gui_death.py measures the real figure."""

import multiprocessing as mp
import os
import signal
import time

import numpy as np

from app.protocol.spec import SineTrajectory, TrialSpec
from app.recording.schema import ROW_FIELDS
from app.runtime.control.api import ControlConfig
from app.runtime.control.ring import TelemetryRing
from tests.control.stand_in_gui import fake_gui, gone

TIMEOUT_S = 30.0
SAFE, WRIST = ROW_FIELDS.index("safe"), ROW_FIELDS.index("wrist_torque_cmd_nm")


def test_a_killed_gui_reaches_the_safe_state_by_the_kernels_signal(tmp_path):
    ctx = mp.get_context("spawn")
    out = ctx.Queue()
    trial = TrialSpec(block="b", trial="t", kind="training", posture="seated", mode="torque", haptics=True,
                      x_axis="time", trajectory=SineTrajectory(10.0, 0.5), duration_s=120.0)
    cfg = ControlConfig(seed=3, speed=1.0, realtime_priority=False, heartbeat_timeout_s=10.0)
    log = tmp_path / "control_stderr.txt"
    gui = ctx.Process(target=fake_gui, args=(cfg, trial, out, str(log)))
    gui.start()
    ring = None
    try:
        ring_name, control_pid = out.get(timeout=TIMEOUT_S)
        ring = TelemetryRing.attach(ring_name)
        deadline = time.monotonic() + TIMEOUT_S
        while ring.written < 1000:
            assert time.monotonic() < deadline and gui.is_alive(), "the fake GUI's trial did not run"
            time.sleep(0.005)
        at_kill = ring.written
        os.kill(gui.pid, signal.SIGKILL)
        gui.join(TIMEOUT_S)
        deadline = time.monotonic() + TIMEOUT_S
        while not gone(control_pid):
            assert time.monotonic() < deadline, "the control process outlived the GUI"
            time.sleep(0.005)
        rows = ring.last(ring.written)
        safe = np.flatnonzero(rows[:, SAFE] == 1.0)
        assert safe.size, "no safe row"
        first_safe = int(safe[0])
        assert first_safe >= at_kill - 1  # not before the kill
        assert first_safe - at_kill <= 1000, f"safe {first_safe - at_kill} ticks after the kill"
        assert rows[-1, SAFE] == 1.0 and rows[-1, WRIST] == 0.0
        text = log.read_text()
        assert "kernel parent-death signal" in text, text
    finally:
        if gui.is_alive():
            gui.kill()
        if ring is not None:
            ring.unlink()
            ring.close()
