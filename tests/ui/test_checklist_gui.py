"""The block's checklist before its first trial: Space opens it, Start only when every item is ticked and a
name given, the ticks in the file; the block's next trial starts at once."""

from __future__ import annotations

import json
from pathlib import Path

import h5py
from PySide6.QtCore import Qt
from PySide6.QtWidgets import QApplication

from tests.ui.helpers import WAIT_MS, click, press, type_text
from tests.ui.test_session_gui import _button, active, on_next_modal

PROTOCOL = Path(__file__).resolve().parent / "checklist.yaml"


def test_the_checklist_is_ticked_before_the_block_starts_and_saved_with_who_ticked_it(open_gui, qtbot):
    gui = open_gui(speed=4.0, protocol=PROTOCOL, countdown_s=0.0)
    r, exp = gui.runner, gui.experimenter
    active(qtbot, exp)
    on_next_modal(qtbot, lambda d: click(qtbot, _button(d, "Not yet")))
    press(exp, Qt.Key.Key_Space)
    assert r.model.running is None and r.counting is None, "nothing starts before the checklist is ticked"

    seen = {}

    def tick(dialog) -> None:
        seen["items"] = [b.text() for b in dialog.boxes]
        click(qtbot, dialog.boxes[0])
        seen["start_with_one"] = dialog.ok.isEnabled()
        click(qtbot, dialog.boxes[1])
        seen["start_without_name"] = dialog.ok.isEnabled()
        click(qtbot, dialog.who)
        qtbot.waitUntil(lambda: QApplication.focusWidget() is dialog.who, timeout=WAIT_MS)
        type_text(dialog, "jw")
        click(qtbot, _button(dialog, "Start"))

    on_next_modal(qtbot, tick)
    active(qtbot, exp)
    press(exp, Qt.Key.Key_Space)
    assert seen == {"items": ["tare the gauges", "check the cuff"], "start_with_one": False,
                    "start_without_name": False}
    qtbot.waitUntil(lambda: r.model.trials[0].status == "completed", timeout=WAIT_MS)
    active(qtbot, exp)
    press(exp, Qt.Key.Key_Space)  # the block's second trial: no checklist again
    assert QApplication.activeModalWidget() is None
    qtbot.waitUntil(lambda: r.model.trials[1].status == "completed", timeout=WAIT_MS)
    r.finish()
    with h5py.File(r.recorder.path, "r") as f:
        ticks = json.loads(f.attrs["checklist_json"])
    assert len(ticks) == 1
    assert {k: ticks[0][k] for k in ("block", "items", "by")} == {
        "block": "seated", "items": ["tare the gauges", "check the cuff"], "by": "jw"}
    assert ticks[0]["at"].endswith("+00:00")
