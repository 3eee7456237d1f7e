"""The session state machine and the plot buffers, without Qt."""

from __future__ import annotations

import numpy as np

from app.protocol.loader import load_plan
from app.recording.schema import ROW_FIELDS
from app.ui.live_buffer import COL, CycleTrace, RollingColumns
from app.ui.live_status import LiveTrial, fmt_mmss
from app.ui.session_model import SessionModel
from tests.ui.conftest import SHORT


def plan():
    return load_plan(SHORT)


def test_completed_trial_moves_selection_on_aborted_one_stays_for_a_rerun():
    m = SessionModel(plan())
    assert m.selected == 0 and m.can_start
    m.trial_started(0)
    assert not m.can_start and not m.can_skip and m.running == 0
    m.trial_ended(0, "completed", "")
    assert m.selected == 1 and m.can_start
    m.trial_started(1)
    m.trial_ended(1, "aborted", "participant uncomfortable")
    assert m.selected == 1, "an aborted trial is re-run from its start"
    assert m.session_status()[0] == "aborted"


def test_skip_and_repeat_then_session_completes_only_when_every_trial_did():
    m = SessionModel(plan())
    assert m.skip() == 0
    assert m.trials[0].status == "skipped" and m.selected == 1
    for i in (1, 2):
        m.trial_started(i)
        m.trial_ended(i, "completed", "")
    assert m.selected == 0, "after the last trial the skipped one is offered"
    assert m.repeat() == 2 and m.selected == 2
    m.trial_started(2)
    m.trial_ended(2, "completed", "")
    assert m.trials[2].runs == 2 and m.session_status()[0] == "aborted"
    m.trial_started(0)
    m.trial_ended(0, "completed", "")
    assert m.selected is None and not m.can_start
    assert m.session_status() == ("completed", "")


def test_resumed_model_shows_recorded_states():
    m = SessionModel(plan(), {"seated/sine": ("completed", ""), "walking/passive": ("interrupted", "crash")}, 1)
    assert [t.status for t in m.trials] == ["completed", "interrupted", "pending"]
    assert m.selected == 1 and m.session_status()[0] == "interrupted"


def rows(t_s: np.ndarray, **cols) -> np.ndarray:
    block = np.zeros((t_s.shape[0], len(ROW_FIELDS)))
    block[:, COL["time_s"]] = t_s
    for name, values in cols.items():
        block[:, COL[name]] = values
    return block


def test_rolling_columns_keep_the_newest_rows_decimated_steadily_across_blocks():
    buf = RollingColumns(("time_s", "wrist_angle_deg"), capacity=100, step=4)
    t = np.arange(0, 1000) * 0.001
    for chunk in np.array_split(np.arange(1000), 37):  # odd block sizes
        buf.extend(rows(t[chunk], wrist_angle_deg=2 * t[chunk]))
    kept = buf.column("time_s")
    assert len(buf) == 100
    np.testing.assert_allclose(kept, t[::4][-100:])
    np.testing.assert_allclose(buf.column("wrist_angle_deg"), 2 * kept)
    assert buf.latest("time_s") == t[::4][-1]


def test_cycle_trace_restarts_when_display_x_goes_back_to_zero():
    trace = CycleTrace(span=100.0, step=1)
    t = np.arange(0, 2500) * 0.001
    x = (t / 1.0 * 100.0) % 100.0  # a heel strike every second
    trace.extend(x[:1700], t[:1700])
    trace.extend(x[1700:], t[1700:])
    xs, ys = trace.view()
    assert trace.restarts == 2
    assert xs[0] == 0.0 and np.all(np.diff(xs) > 0)
    np.testing.assert_allclose(ys, t[2000:])


def test_live_trial_texts():
    spec = plan().trials[1]
    live = LiveTrial()
    live.begin(1, spec)
    live.on_rows(rows(np.arange(0, 2000) * 0.001, late_s=np.r_[np.zeros(1990), np.full(10, 0.002)],
                      haptics_on=1.0))
    assert live.late_ticks == 10 and live.t_s == 1.999
    assert "switches on at 0:05" in live.ilc_text()
    assert "8 s" not in live.time_text() and "0:08" in live.time_text()
    assert fmt_mmss(75.2) == "1:15" and fmt_mmss(75.2, up=True) == "1:16" and fmt_mmss(-1) == "0:00"
    assert live.time_text() == "0:01 elapsed · 0:07 left of 0:08"  # 1.999 s: one whole second elapsed
