"""The real-time clock: absolute deadlines at a speed factor, lateness in trial seconds, priority asks."""

import os
import time

import pytest

from app.runtime.control import realtime
from app.runtime.control.realtime import RealTimeClock, apply_realtime_priority


class FakeTime:
    """perf_counter advances only by sleeps and by 1 µs per read (a spinning loop makes progress)."""

    def __init__(self) -> None:
        self.now = 100.0
        self.sleeps: list[float] = []

    def perf_counter(self) -> float:
        self.now += 1e-6
        return self.now

    def sleep(self, s: float) -> None:
        self.sleeps.append(s)
        self.now += s


@pytest.fixture
def fake(monkeypatch):
    ft = FakeTime()
    monkeypatch.setattr(realtime, "time", ft)
    return ft


def test_deadlines_are_absolute_at_the_speed_factor(fake):
    clock = RealTimeClock(speed=4.0)
    clock.start()
    t0 = fake.now
    for k in range(1, 6):
        late = clock.wait_until(k * 0.001)
        assert fake.now >= t0 + k * 0.001 / 4.0  # never early
        assert late < 1e-5 * 4.0  # wakes within a few fake µs of the deadline
    assert clock.ticks == 5 and clock.late_ticks == 0
    assert fake.sleeps == []  # waits shorter than the 0.3 ms spin window are spun, not slept


def test_long_waits_sleep_then_spin(fake):
    clock = RealTimeClock(speed=1.0, spin_s=0.0003)
    clock.start()
    clock.wait_until(0.010)
    assert len(fake.sleeps) == 1 and fake.sleeps[0] == pytest.approx(0.0097, abs=1e-5)


def test_lateness_is_in_trial_seconds_and_every_late_tick_counts(fake):
    clock = RealTimeClock(speed=2.0)
    clock.start()
    fake.now += 0.010  # the loop stalls 10 ms of wall time: 20 ms of trial time at ×2
    lates = [clock.wait_until(k * 0.001) for k in range(25)]
    assert lates[0] == pytest.approx(0.020, abs=1e-4)
    assert max(lates) == lates[0]  # the stalled tick is the worst; the overdue ones run back to back
    late_ticks = sum(1 for x in lates if x > 0.001)
    assert clock.late_ticks == late_ticks and 15 <= late_ticks <= 20  # catches up, skipping none
    assert clock.max_late_s == pytest.approx(0.020, abs=1e-4)


def test_real_clock_paces_ticks_in_order_at_high_speed():
    clock = RealTimeClock(speed=10_000.0)
    clock.start()
    stamps = []
    for k in range(300):
        clock.wait_until(k * 0.001)
        stamps.append(time.perf_counter())
        assert stamps[-1] >= clock.deadline(k * 0.001)
    assert stamps == sorted(stamps) and clock.ticks == 300


@pytest.mark.parametrize("bad", [0.0, -1.0, float("nan"), float("inf")])
def test_bad_speed_says_what_to_give(bad):
    with pytest.raises(ValueError, match="positive, finite multiple of real time"):
        RealTimeClock(speed=bad)


def test_refused_priority_is_reported_not_raised(monkeypatch):
    def refuse(*args):
        raise PermissionError(1, "Operation not permitted")

    monkeypatch.setattr(realtime.os, "sched_setscheduler", refuse)
    monkeypatch.setattr(realtime.os, "sched_setaffinity", refuse)
    monkeypatch.setattr(realtime.os, "sched_getaffinity", lambda pid: {0, 1})
    got = apply_realtime_priority()
    assert not got.granted
    assert got.scheduler.startswith("none: not permitted") and "CAP_SYS_NICE" in got.scheduler
    assert got.affinity.startswith("none: not permitted")


def test_granted_priority_pins_the_last_cpu(monkeypatch):
    calls = []
    monkeypatch.setattr(realtime.os, "sched_setscheduler", lambda pid, pol, param: calls.append(("fifo", pol)))
    monkeypatch.setattr(realtime.os, "sched_setaffinity", lambda pid, cpus: calls.append(("cpus", cpus)))
    monkeypatch.setattr(realtime.os, "sched_getaffinity", lambda pid: {0, 1, 2})
    got = apply_realtime_priority()
    assert got.granted and got.scheduler == "SCHED_FIFO" and got.affinity == "cpu 2"
    assert calls == [("fifo", realtime.os.SCHED_FIFO), ("cpus", {2})]


def test_a_trace_tells_a_late_wake_up_from_a_long_tick(fake):
    clock = RealTimeClock(speed=1.0, spin_s=0.0003)
    clock.trace = realtime.TickTrace(capacity=3)
    clock.start()
    clock.wait_until(0.010)  # 10 ms ahead: sleeps, and the fake sleep returns on time
    fake.now += 0.005  # the tick's work overran the next deadline by 4 ms
    clock.wait_until(0.011)
    clock.wait_until(0.0115)
    clock.wait_until(0.0116)  # beyond the capacity: not kept, the clock runs on
    tr = clock.trace
    assert tr.n == 3
    assert tr.entry_early[0] == pytest.approx(0.010, abs=1e-5) and tr.wake_late[0] == pytest.approx(0.0, abs=1e-5)
    assert tr.entry_early[1] == pytest.approx(-0.004, abs=1e-5) and tr.wake_late[1] == 0.0
    assert clock.ticks == 4


def test_the_core_keeper_runs_pinned_at_sched_idle_and_is_gone_after_close():
    cpu = min(os.sched_getaffinity(0))
    keeper = realtime.CoreKeeper(cpu)
    assert keeper.start() == f"cpu {cpu} at SCHED_IDLE"
    pid = keeper.pid
    try:
        assert os.sched_getscheduler(pid) == os.SCHED_IDLE
        assert os.sched_getaffinity(pid) == {cpu}
        keeper.resume()
        assert keeper.running
        keeper.pause()
        assert not keeper.running
    finally:
        keeper.close()
    assert keeper.pid is None
    with pytest.raises(ProcessLookupError):
        os.kill(pid, 0)  # reaped, not a zombie


def test_a_keeper_that_cannot_pin_says_why():
    keeper = realtime.CoreKeeper(10_000)  # no such CPU
    got = keeper.start()
    assert got.startswith("none: ") and keeper.pid is None
    keeper.close()  # nothing to do, no error
