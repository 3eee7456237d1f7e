"""What the experimenter reads off the windows and the file after a trial: times, counts, messages."""

from __future__ import annotations

import math

import numpy as np
from PySide6.QtCore import Qt
from PySide6.QtWidgets import QApplication

from app.core.controller import RAMP_IN_EVENT
from app.recording.schema import ROW_FIELDS
from app.runtime.stream import HeelStrike, Safety
from app.ui.live_buffer import COL
from app.ui.live_status import LiveTrial, SafetyLine
from app.ui.status_panel import StatusPanel
from tests.ui.helpers import WAIT_MS, click, groups, press
from tests.ui.test_session_gui import _button, abort_with_reason, active, click_trial, on_next_modal


def test_elapsed_rounds_down_and_counts_have_plurals(qtbot):
    from app.protocol.loader import load_plan
    from tests.ui.conftest import SHORT

    spec = load_plan(SHORT).trials[1]
    live = LiveTrial()
    live.begin(1, spec)
    b = np.zeros((10080, len(ROW_FIELDS)))
    b[:, COL["time_s"]] = np.arange(1, 10081) * 0.001  # up to 10.08 s
    b[-1, COL["late_s"]] = 0.002
    live.on_rows(b)
    assert live.time_text().startswith("0:10 elapsed")
    live.on_record(HeelStrike(1, 1.0, 1.1))
    assert live.gait_text().startswith("1 heel strike ·") and live.late_text().startswith("1 late tick ")
    live.on_record(HeelStrike(1, 2.1, 1.1))
    assert live.gait_text().startswith("2 heel strikes ·")


def test_lifecycle_lines_are_listed_not_counted_and_the_list_shows_the_newest(qtbot):
    panel = StatusPanel()
    qtbot.addWidget(panel)
    panel.resize(380, 300)
    panel.show()
    live = LiveTrial()
    live.on_record(Safety(0, 0.0, RAMP_IN_EVENT, "ramping in over 0.5 s"))
    for k in range(40):
        panel.add_event(SafetyLine("t", 0.01 * k, "rate_limit", f"motor {k % 3} command rate limited " * 3))
    panel.add_event(SafetyLine("t", 1.0, "ramp_out", "end of trial"))
    assert panel.n_events == 40 and panel.events_count.text() == "40 safety events in this session"
    assert live.events_total == 0, "a ramp in is not a safety event"
    bar = panel.events.verticalScrollBar()
    qtbot.waitUntil(lambda: bar.maximum() > 0 and bar.value() == bar.maximum(), timeout=WAIT_MS)


def test_ilc_on_at_s_is_nan_when_the_trial_ended_before_learning_switched_on(open_gui, qtbot):
    gui = open_gui(speed=4.0, countdown_s=0.0)
    r, exp = gui.runner, gui.experimenter
    active(qtbot, exp)
    click_trial(qtbot, exp, 1)  # ILC from 5 s
    press(exp, Qt.Key.Key_Space)
    qtbot.waitUntil(lambda: r.live.t_s > 1.0, timeout=WAIT_MS)
    abort_with_reason(qtbot, r, exp, 1, "test")
    r.request_quit()
    (g,) = groups(r.recorder.path)
    assert g["status"] == "aborted" and "ilc_on" not in g["kinds"]
    assert math.isnan(g["ilc_on_at_s"])


def test_quit_while_idle_with_trials_left_asks_and_a_complete_session_says_so(open_gui, qtbot):
    gui = open_gui(speed=8.0)
    r, exp = gui.runner, gui.experimenter
    active(qtbot, exp)
    on_next_modal(qtbot, lambda d: click(qtbot, _button(d, "Cancel")))
    press(exp, Qt.Key.Key_Q, Qt.KeyboardModifier.ControlModifier)
    active(qtbot, exp)
    assert not r.closed, "Cancel keeps the session open"
    assert not exp.done_banner.isVisible()
    for i in range(3):
        press(exp, Qt.Key.Key_Space)
        qtbot.waitUntil(lambda i=i: r.model.trials[i].status == "completed", timeout=WAIT_MS)
    assert exp.done_banner.isVisible() and "Session complete" in exp.done_banner.text()
    press(exp, Qt.Key.Key_Q, Qt.KeyboardModifier.ControlModifier)  # nothing left: no question
    assert r.closed and QApplication.activeModalWidget() is None
    assert [g["status"] for g in groups(r.recorder.path)] == ["completed"] * 3
