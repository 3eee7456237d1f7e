"""The spawned control process through `ProcessControl`: the stream, commands, and both deaths.

Each test spawns a real control process on the simulated rig at many times real time; waits are
polling loops with generous timeouts (the machine may be busy), never timing assertions.
"""

import multiprocessing as mp
import os
import signal
import time

import numpy as np
import pytest

from app.core.params import Gains
from app.protocol.spec import SineTrajectory, TrialSpec
from app.recording.schema import ROW_FIELDS
from app.runtime.control.api import Abort, ControlConfig, EStop, StartTrial
from app.runtime.control.client import ControlProcessError, Feeder, ProcessControl
from app.runtime.control.process import EXIT_GUI_LOST
from app.runtime.control.ring import TelemetryRing
from app.runtime.memory import MemorySink
from app.runtime.stream import Progress, Safety, TrialEnd, TrialStart
from tests.control.stand_in_gui import fake_gui, gone

TIMEOUT_S = 30.0
WRIST = ROW_FIELDS.index("wrist_torque_cmd_nm")
SAFE = ROW_FIELDS.index("safe")
TIME = ROW_FIELDS.index("time_s")
WRIST_ANGLE = ROW_FIELDS.index("wrist_angle_deg")


def spec(duration_s: float, mode: str = "torque", trial: str = "t") -> TrialSpec:
    """Seated sine tracking; torque mode with haptics pushes the wrist (Eq. 5), so torque ≠ 0."""
    return TrialSpec(block="b", trial=trial, kind="training", posture="seated", mode=mode, haptics=True,
                     x_axis="time", trajectory=SineTrajectory(10.0, 0.5), duration_s=duration_s)


def config(**kw) -> ControlConfig:
    base = {"seed": 3, "speed": 20.0, "realtime_priority": False, "heartbeat_timeout_s": 10.0}
    return ControlConfig(**(base | kw))


class CountingSink(MemorySink):
    """MemorySink that also notes how many rows of the trial had arrived when each record did."""

    def __init__(self) -> None:
        super().__init__()
        self.rows_at: list[tuple[object, int]] = []

    def record(self, rec) -> None:
        super().record(rec)
        self.rows_at.append((rec, len(self.trials[-1]) if self.trials else 0))


_FEEDERS: dict[int, Feeder] = {}


def feed(items: list, sink) -> None:
    """One Feeder per sink for the whole test (it keeps the trial's row writer between batches)."""
    feeder = _FEEDERS.get(id(sink))
    if feeder is None or feeder.sink is not sink:
        feeder = _FEEDERS[id(sink)] = Feeder(sink)
    feeder(items)


def pump(link: ProcessControl, sink, until, timeout_s: float = TIMEOUT_S) -> None:
    deadline = time.monotonic() + timeout_s
    while True:
        feed(link.poll(), sink)
        if until():
            return
        assert time.monotonic() < deadline, "timed out waiting for the control process"
        time.sleep(0.005)


def ended(sink: MemorySink) -> bool:
    return bool(sink.records) and isinstance(sink.records[-1], TrialEnd)


def rows_in_trial(sink: MemorySink) -> int:
    return len(sink.trials[-1]) if sink.trials else 0


@pytest.fixture
def link_factory():
    links = []

    def make(cfg: ControlConfig, hang_timeout_s: float = 10.0) -> ProcessControl:
        link = ProcessControl(cfg, hang_timeout_s=hang_timeout_s)
        links.append(link)
        link.start()
        return link

    yield make
    for link in links:
        link.close()


def test_every_row_arrives_in_order_between_trial_start_and_end(link_factory):
    link = link_factory(config(speed=50.0, realtime_priority=True))
    assert link.status.realtime_priority.startswith("none: not real time (speed x50)")
    assert link.status.core_keeper.startswith("none: ")
    s = spec(3.0)
    sink = CountingSink()
    link.send(StartTrial(0, s))
    pump(link, sink, lambda: ended(sink))
    start, end = sink.records[0], sink.records[-1]
    assert isinstance(start, TrialStart) and start.spec == s
    assert isinstance(end, TrialEnd) and end.status == "completed" and end.spec == s
    cols = sink.columns()
    assert len(sink.trials) == 1 and end.n_ticks == 3000 == len(cols["time_s"])
    np.testing.assert_allclose(cols["time_s"], np.arange(3000) * 0.001, atol=1e-12)
    # records sit exactly where the loop emitted them: Progress at t = k s after k·1000 rows
    progress = [(rec.t_s, n) for rec, n in sink.rows_at if isinstance(rec, Progress)]
    assert progress == [(1.0, 1000), (2.0, 2000), (3.0, 3000)]
    assert link.overflows == 0


def test_abort_and_estop_end_the_trial_aborted_with_the_reason(link_factory):
    link = link_factory(config())
    sink = MemorySink()
    link.send(StartTrial(0, spec(60.0)))
    with pytest.raises(RuntimeError, match="still running"):
        link.send(StartTrial(1, spec(60.0)))
    pump(link, sink, lambda: rows_in_trial(sink) >= 1000)
    link.send(Abort("participant uncomfortable"))
    pump(link, sink, lambda: ended(sink))
    end = sink.records[-1]
    assert (end.status, end.reason) == ("aborted", "participant uncomfortable")
    assert end.n_ticks == len(sink.trials[0]) < 60_000
    # the soft ramp, row by row: from the abort's tick t0 the wrist torque is Eq. 5 (−k_w·θ_wrist, from
    # the recorded wrist angle) scaled by 1 − (t − t0)/ramp_s, down to 0 at t0 + ramp_s, and 0 after
    rows = np.asarray(sink.trials[0])
    (t0,) = [r.t_s for r in sink.records if isinstance(r, Safety) and r.kind == "lifecycle:ramp_out"]
    k_w, ramp_s = Gains().k_w_nm_per_deg, Gains().ramp_s
    t = rows[:, TIME]
    during = (t >= t0) & (t < t0 + ramp_s)
    want = np.clip(1.0 - (t[during] - t0) / ramp_s, 0.0, 1.0) * (-k_w * rows[during, WRIST_ANGLE])
    np.testing.assert_allclose(rows[during, WRIST], want, atol=1e-9)
    assert during.sum() == round(ramp_s / 0.001)  # the whole ramp is there, one row per tick
    assert np.max(np.abs(want)) > 0.02  # not a cut to zero: torque flows, scaled down, through the ramp
    assert np.all(rows[t >= t0 + ramp_s, WRIST] == 0.0) and len(rows) - int(np.argmax(t >= t0 + ramp_s)) >= 1
    before = rows[(t >= ramp_s) & (t < t0)]  # after the ramp in, before the abort: Eq. 5 unscaled
    assert len(before) >= 400
    np.testing.assert_allclose(before[:, WRIST], -k_w * before[:, WRIST_ANGLE], atol=1e-9)

    link.send(StartTrial(1, spec(60.0, trial="u")))
    pump(link, sink, lambda: rows_in_trial(sink) >= 1000 and len(sink.trials) == 2)
    link.send(EStop("test E-STOP"))
    pump(link, sink, lambda: ended(sink))
    end = sink.records[-1]
    assert (end.index, end.status, end.reason) == (1, "aborted", "test E-STOP")
    rows = np.asarray(sink.trials[1])
    assert rows[-1, SAFE] == 1.0 and rows[-1, WRIST] == 0.0
    assert np.any(np.abs(rows[:, WRIST]) > 0.01)  # the wrist was being pushed before
    assert any(isinstance(r, Safety) and r.kind == "estop" for r in sink.records)


def test_a_hung_gui_makes_the_loop_reach_zero_wrist_torque_and_exit(link_factory):
    link = link_factory(config(heartbeat_timeout_s=0.3))
    sink = MemorySink()
    link.send(StartTrial(0, spec(120.0)))
    pump(link, sink, lambda: rows_in_trial(sink) >= 1500)
    link.heartbeat_enabled = False  # the GUI stops beating but we keep reading
    pump(link, sink, lambda: not link.alive())
    feed(link.poll(), sink)
    end = sink.records[-1]
    assert isinstance(end, TrialEnd) and end.status == "interrupted"
    assert "heartbeat" in end.reason
    rows = np.asarray(sink.trials[0])
    assert np.any(np.abs(rows[:, WRIST]) > 0.01)
    assert rows[-1, SAFE] == 1.0 and rows[-1, WRIST] == 0.0
    assert link._proc.exitcode == EXIT_GUI_LOST  # noqa: SLF001


def test_a_killed_gui_process_leaves_the_rig_at_zero_wrist_torque():
    ctx = mp.get_context("spawn")
    out = ctx.Queue()
    gui = ctx.Process(target=fake_gui, args=(config(heartbeat_timeout_s=0.5), spec(120.0), out))
    gui.start()
    ring = None
    try:
        ring_name, control_pid, _ = out.get(timeout=TIMEOUT_S)
        ring = TelemetryRing.attach(ring_name)
        deadline = time.monotonic() + TIMEOUT_S
        while ring.written < 1500:
            assert time.monotonic() < deadline and gui.is_alive(), "the fake GUI's trial did not run"
            time.sleep(0.005)
        os.kill(gui.pid, signal.SIGKILL)
        gui.join(TIMEOUT_S)
        deadline = time.monotonic() + TIMEOUT_S
        while not gone(control_pid):
            assert time.monotonic() < deadline, "the control process outlived the GUI"
            time.sleep(0.005)
        tail = ring.last(20)
        everything = ring.last(ring.written)
        assert np.any(np.abs(everything[:, WRIST]) > 0.01)  # it was pushing the wrist
        assert tail[-1, SAFE] == 1.0 and tail[-1, WRIST] == 0.0
        assert tail[-1, TIME] < 120.0  # it stopped, it did not run the trial out
    finally:
        if gui.is_alive():
            gui.kill()
        if ring is not None:
            ring.unlink()
            ring.close()


def test_a_killed_control_process_is_noticed_and_the_trial_marked_interrupted(link_factory):
    link = link_factory(config())
    sink = MemorySink()
    link.send(StartTrial(0, spec(60.0)))
    pump(link, sink, lambda: rows_in_trial(sink) >= 500)
    assert link.alive()
    os.kill(link.pid, signal.SIGKILL)
    pump(link, sink, lambda: not link.alive())
    pump(link, sink, lambda: ended(sink))
    end = sink.records[-1]
    assert end.status == "interrupted" and end.index == 0
    assert end.reason == "control process died: killed by SIGKILL"
    assert end.n_ticks == len(sink.trials[0]) >= 500
    with pytest.raises(ControlProcessError, match="not running"):
        link.send(StartTrial(1, spec(1.0)))


def test_a_stuck_control_process_is_killed_and_the_trial_marked_interrupted(link_factory):
    link = link_factory(config(), hang_timeout_s=0.3)
    sink = MemorySink()
    link.send(StartTrial(0, spec(60.0)))
    pump(link, sink, lambda: rows_in_trial(sink) >= 500)
    os.kill(link.pid, signal.SIGSTOP)  # alive, but its loop no longer runs
    pump(link, sink, lambda: ended(sink))
    end = sink.records[-1]
    assert end.status == "interrupted" and "stopped responding" in end.reason
    assert not link.alive() and link._proc.exitcode == -signal.SIGKILL  # noqa: SLF001 - never resumes


def test_a_trial_the_loop_cannot_run_ends_interrupted_with_the_error(link_factory):
    import dataclasses

    link = link_factory(config())
    sink = MemorySink()
    link.send(StartTrial(0, dataclasses.replace(spec(5.0), posture="flying")))
    pump(link, sink, lambda: ended(sink))
    end = sink.records[-1]
    assert isinstance(sink.records[0], TrialStart) and end.status == "interrupted"
    assert end.reason.startswith("control process error: ParameterError") and "posture" in end.reason
    pump(link, sink, lambda: not link.alive())  # a broken loop drives no rig: the process exits


def test_the_gui_threads_leave_the_loops_core(monkeypatch):
    from app.runtime.control import realtime as control_client

    calls = []
    monkeypatch.setattr(control_client.os, "sched_getaffinity", lambda pid: {0, 1})
    monkeypatch.setattr(control_client.os, "sched_setaffinity", lambda tid, cpus: calls.append((tid, cpus)))
    monkeypatch.setattr(control_client.os, "listdir", lambda path: ["11", "12"])
    assert control_client.keep_off_cpu("cpu 1") == "cpus 0"
    assert calls == [(11, {0}), (12, {0})]
    calls.clear()
    assert control_client.keep_off_cpu("none: not asked").startswith("not changed")
    assert control_client.keep_off_cpu("cpu 0").startswith("cpus 1")
    monkeypatch.setattr(control_client.os, "sched_getaffinity", lambda pid: {1})
    assert control_client.keep_off_cpu("cpu 1").startswith("not changed: no CPU other")


@pytest.mark.parametrize("sig", ["SIGTERM", "SIGHUP"])
def test_a_signal_to_the_control_process_estops_in_that_tick_and_ends_the_trial(link_factory, sig):
    """SIGTERM (or SIGHUP, a closed terminal) sent to the control process itself: the running trial is
    E-STOPped — safe from the tick the handler ran, wrist torque 0 — it ends with the signal's name,
    and the process exits cleanly (exit code 0, not killed)."""
    link = link_factory(config())
    sink = MemorySink()
    link.send(StartTrial(0, spec(60.0)))
    pump(link, sink, lambda: rows_in_trial(sink) >= 1000)
    os.kill(link.pid, getattr(signal, sig))
    pump(link, sink, lambda: ended(sink))
    end = sink.records[-1]
    assert end.status in ("aborted", "interrupted") and sig in end.reason, end
    rows = np.asarray(sink.trials[0])
    (estop,) = [r for r in sink.records if isinstance(r, Safety) and r.kind == "estop"]
    k = int(np.argmax(rows[:, SAFE] == 1.0))
    assert rows[k, TIME] == estop.t_s and np.all(rows[k:, SAFE] == 1.0) and np.all(rows[k:, WRIST] == 0.0)
    assert np.any(np.abs(rows[:k, WRIST]) > 0.01) and len(rows) < 60_000
    pump(link, sink, lambda: not link.alive())
    assert link._proc.exitcode == 0  # noqa: SLF001
