"""E-STOP acts in the tick it arrives in, through the real control process (README: "E-STOP reaches the
safe state in the same tick"). Counted from the telemetry, not the final row: each tick's start on the
loop's clock (`TRIAL_WALL0 + time_s + late_s`, CLOCK_MONOTONIC) is compared with when the GUI's
`send` ran — every tick that started after the command was sent is safe, none before it."""

import time

import numpy as np
import pytest

from app.recording.schema import ROW_FIELDS
from app.runtime.control.api import EStop, StartTrial
from app.runtime.control.client import ProcessControl
from app.runtime.control.process import TRIAL_WALL0
from app.runtime.memory import MemorySink
from app.runtime.stream import Safety
from tests.control.test_control_process import config, ended, pump, rows_in_trial, spec

SAFE, WRIST, TIME, LATE = (ROW_FIELDS.index(n) for n in ("safe", "wrist_torque_cmd_nm", "time_s", "late_s"))
CHECK_S = 0.0005
"""The loop reads the command counter right after its tick starts: a send that lands in that window
(microseconds) is taken by the tick that had just started; half a tick covers it."""


@pytest.fixture
def link():
    made = ProcessControl(config(speed=1.0), hang_timeout_s=10.0)
    made.start()
    yield made
    made.close()


def test_estop_is_safe_from_the_first_tick_that_starts_after_it_was_sent(link):
    sink = MemorySink()
    link.send(StartTrial(0, spec(60.0)))
    pump(link, sink, lambda: rows_in_trial(sink) >= 1000)
    wall0 = float(link._link[TRIAL_WALL0])  # noqa: SLF001 - the loop's trial time 0
    t_before = time.perf_counter()
    link.send(EStop("same-tick test"))
    t_after = time.perf_counter()
    pump(link, sink, lambda: ended(sink))
    rows = np.asarray(sink.trials[0])
    starts = wall0 + rows[:, TIME] + rows[:, LATE]
    safe = rows[:, SAFE] == 1.0
    k = int(np.argmax(safe))
    assert safe[k] and not safe[:k].any() and safe[k:].all()
    assert starts[k] >= t_before - CHECK_S, "safe before the E-STOP was sent"
    assert starts[k - 1] <= t_after + CHECK_S, (
        f"tick {k - 1} started {1000 * (starts[k - 1] - t_after):.2f} ms after the send and was not safe")
    assert rows[k, WRIST] == 0.0 and np.all(rows[k:, WRIST] == 0.0)  # wrist torque 0 in that very tick
    assert abs(rows[k - 1, WRIST]) > 0.0  # it was pushing the wrist the tick before
    estop = [r for r in sink.records if isinstance(r, Safety) and r.kind == "estop"]
    assert len(estop) == 1 and estop[0].t_s == rows[k, TIME]  # the event names that tick
    assert sink.records[-1].status == "aborted" and sink.records[-1].reason == "same-tick test"
