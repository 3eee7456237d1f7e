"""The start dialog remembers: the data folder between sessions, each participant's wrist side and fit (in
the data folder's participants file); the screens are named by position and model."""

from __future__ import annotations

import json

from PySide6.QtCore import QRect, Qt
from PySide6.QtGui import QGuiApplication
from PySide6.QtWidgets import QApplication

from app.runtime.setup import SessionSetup
from app.ui.screens import _positions, screen_labels
from app.ui.start_dialog import StartDialog
from tests.ui.conftest import SHORT
from tests.ui.helpers import WAIT_MS, click, press


def _open(qtbot, **setup) -> StartDialog:
    d = StartDialog(SessionSetup(**setup))
    qtbot.addWidget(d)
    d.show()
    d.activateWindow()
    qtbot.waitUntil(lambda: QApplication.activeWindow() is d, timeout=WAIT_MS)
    return d


def _type_into(qtbot, d, widget, text: str) -> None:
    click(qtbot, widget)
    qtbot.waitUntil(lambda: QApplication.focusWidget() is widget, timeout=WAIT_MS)
    widget.selectAll()
    qtbot.keyClicks(widget, text)
    press(d, Qt.Key.Key_Tab)  # leaving the field, as the experimenter does


def test_wrist_side_and_fit_come_back_for_the_same_participant_in_the_same_folder(qtbot, tmp_path):
    folder = tmp_path / "data"
    d = _open(qtbot, protocol_path=str(SHORT), out_dir=str(folder))
    _type_into(qtbot, d, d.participant, "P07")
    assert d.wrist_side.currentText() == "— choose —" and d.remembered.text() == ""
    d.wrist_side.setCurrentText("left")
    d.toe_offset.setValue(-3.5)
    d.height.setValue(0.07)
    click(qtbot, d.start_button)
    assert d.resolved is not None
    stored = json.loads((folder / "participants.json").read_text())
    assert {k: stored["P07"][k] for k in ("wrist_side", "toe_offset_deg", "height_m")} == {
        "wrist_side": "left", "toe_offset_deg": -3.5, "height_m": 0.07}

    d2 = _open(qtbot, protocol_path=str(SHORT))  # no --out: the folder of the last session
    assert d2.out_dir.text() == str(folder)
    _type_into(qtbot, d2, d2.participant, "P07")
    assert (d2.wrist_side.currentText(), d2.toe_offset.value(), d2.height.value()) == ("left", -3.5, 0.07)
    assert "P07" in d2.remembered.text() and "participants.json" in d2.remembered.text()
    _type_into(qtbot, d2, d2.participant, "P08")  # someone else: nothing filled in from P07
    assert d2.remembered.text() == ""
    d2.done(0)  # closed without the discard question (the teardown would otherwise ask)


def test_a_damaged_participants_file_fills_in_nothing_and_is_replaced_on_start(qtbot, tmp_path):
    (tmp_path / "participants.json").write_text("{not json")
    d = _open(qtbot, protocol_path=str(SHORT), out_dir=str(tmp_path))
    _type_into(qtbot, d, d.participant, "P01")
    assert d.remembered.text() == "" and d.wrist_side.currentText() == "— choose —"
    d.wrist_side.setCurrentText("right")
    click(qtbot, d.start_button)
    assert json.loads((tmp_path / "participants.json").read_text())["P01"]["wrist_side"] == "right"


def test_screens_are_named_by_position_and_model(qtbot):
    assert _positions([(0, 0), (1920, 0)]) == ["left", "right"]
    assert _positions([(1920, 0), (0, 0), (3840, 0)]) == ["middle", "left", "right"]
    assert _positions([(0, 0), (0, 1080)]) == ["top", "bottom"]
    assert _positions([(0, 0)]) == ["only screen"]
    screens = QGuiApplication.screens()
    labels = screen_labels(screens)
    g: QRect = screens[0].geometry()
    assert labels[0].startswith("1: ") and f"{g.width()}×{g.height()} at {g.x()},{g.y()}" in labels[0]
    assert "primary" in labels[0] and "model" in labels[0] or screens[0].model() in labels[0]
    d = StartDialog(SessionSetup())
    qtbot.addWidget(d)
    assert [d.screen_choice.itemText(i) for i in range(d.screen_choice.count())] == labels
