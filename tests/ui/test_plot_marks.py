"""Marks on the experimenter's live plots where learning switched on and where haptics changed."""

from __future__ import annotations

import numpy as np
from PySide6.QtCore import Qt

from app.recording.schema import ROW_FIELDS
from app.ui.live_buffer import COL
from app.ui.live_plots import LivePlots
from tests.ui.helpers import WAIT_MS, press
from tests.ui.test_session_gui import active, click_trial


def _marks(exp):
    return dict((label, x) for x, label in exp.plots.marks.visible())


def test_the_live_plots_mark_where_learning_switched_on(open_gui, qtbot):
    gui = open_gui(speed=2.0, countdown_s=0.0)  # short.yaml walking/passive: 8 s, learning from 5 s, haptics on
    r, exp = gui.runner, gui.experimenter
    spec = r.plan.trials[1]
    assert spec.ilc_on_at_s == 5.0 and spec.haptics
    active(qtbot, exp)
    click_trial(qtbot, exp, 1)
    press(exp, Qt.Key.Key_Space)
    qtbot.waitUntil(lambda: r.model.running == 1 and r.live.t_s > 2.0, timeout=WAIT_MS)
    assert "learning on" not in _marks(exp), "no mark before learning switched on"
    qtbot.waitUntil(lambda: "learning on" in _marks(exp) and r.live.t_s > 6.0, timeout=WAIT_MS)
    marks = _marks(exp)
    t_now = exp.plots.marks.t_now_s  # the plots' 0 ("now") when they were last drawn
    assert r.live.t_s - 0.5 < t_now <= r.live.t_s
    assert abs(marks["learning on"] - (5.0 - t_now)) < 0.02, (marks, t_now)
    assert -10.0 <= marks["learning on"] < 0.0


def test_haptics_changes_are_marked_and_marks_leave_with_the_window(qtbot):
    plots = LivePlots()
    qtbot.addWidget(plots)
    rows = np.zeros((14000, len(ROW_FIELDS)))
    rows[:, COL["time_s"]] = np.arange(14000) * 0.001
    rows[2000:4000, COL["haptics_on"]] = 1.0  # on at 2.0 s, off at 4.0 s
    for k in range(0, 6000, 500):  # in blocks, as the runner hands them over
        plots.add_rows(rows[k:k + 500])
    plots.refresh()
    t_now = plots.marks.t_now_s
    assert 5.99 <= t_now <= 5.999  # the plots keep every 8th row
    got = sorted((label, round(x, 3)) for x, label in plots.marks.visible())
    assert got == [("haptics off", round(4.0 - t_now, 3)), ("haptics on", round(2.0 - t_now, 3))]
    for k in range(6000, 14000, 500):
        plots.add_rows(rows[k:k + 500])
    plots.refresh()  # now 13.999 s: the on mark (2 s) is more than 10 s back, the off mark (4 s) is not
    assert [label for _x, label in plots.marks.visible()] == ["haptics off"]
    plots.configure(None)  # a new trial: no marks
    assert plots.marks.visible() == []
