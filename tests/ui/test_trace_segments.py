"""The participant's trace drawn incrementally shows exactly the trace (no gap, no stale piece after a restart)."""

from __future__ import annotations

import numpy as np

from app.ui.participant import ParticipantWindow
from app.ui.trace_segments import SEGMENT_POINTS
from tests.ui.conftest import SHORT


def test_segments_and_tail_together_are_the_whole_trace_and_a_restart_clears_them(qtbot):
    from app.protocol.loader import load_plan
    from app.recording.schema import ROW_FIELDS
    from app.ui.live_buffer import COL

    spec = load_plan(SHORT).trials[1]  # percent gait
    w = ParticipantWindow()
    qtbot.addWidget(w)
    w.show_trial(spec)
    rng = np.random.default_rng(3)
    t = np.arange(3000) * 0.001
    rows = np.zeros((t.size, len(ROW_FIELDS)))
    rows[:, COL["time_s"]] = t
    rows[:, COL["display_x"]] = (t % 1.2) / 1.2 * 100.0  # a heel strike every 1.2 s
    rows[:, COL["wrist_angle_deg"]] = rng.normal(0.0, 5.0, t.size)
    for k in range(0, 1104, 16):  # 60 fps frames of 16 rows, within the first stride (1.2 s)
        w.add_rows(rows[k:k + 16])
        w.refresh()
    assert w.segments.frozen >= 1000 // 2 // SEGMENT_POINTS - 1, "most of the trace is frozen"
    x, y = w.segments.data()
    np.testing.assert_array_equal(x, rows[0:1104:2, COL["display_x"]])  # every 2nd row, in order, no gap
    np.testing.assert_array_equal(y, rows[0:1104:2, COL["wrist_angle_deg"]])
    for k in range(1104, 1304, 16):  # across the heel strike at 1.2 s
        w.add_rows(rows[k:k + 16])
        w.refresh()
    x, _ = w.segments.data()
    assert x[0] < 1.0 and x.size < 60, "after the restart only the new stride is on screen"
    hidden = sum(not c.isVisible() for c in w.segments._pool)  # noqa: SLF001
    assert hidden == len(w.segments._pool) - w.segments.frozen  # noqa: SLF001
