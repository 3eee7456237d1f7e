"""After each trial: its numbers in the tree (the analysis' own code), marking it bad, notes on a finished
trial — driven through the real window (keys to `windowHandle()`, clicks on the tree and the buttons)."""

from __future__ import annotations

import json
import math
from pathlib import Path

import h5py
import numpy as np
from PySide6.QtCore import Qt
from PySide6.QtWidgets import QApplication

from app.analysis.command import analyze_main
from tests.ui.helpers import WAIT_MS, click, groups, press, type_text
from tests.ui.test_session_gui import _button, active, click_trial, on_next_modal

REVIEW = Path(__file__).resolve().parent / "review.yaml"
"""Two 34 s position walks, one 34 s torque walk: long enough for the analysis' last 30 s."""


def _analyze(path, out: Path) -> dict:
    assert analyze_main([str(path), "--out", str(out)]) == 0
    return json.loads((out / "summary.json").read_text())


def _run_trial(qtbot, r, exp, index: int) -> str:
    """Space, wait for the trial's end and its numbers in the tree; the result text."""
    active(qtbot, exp)
    press(exp, Qt.Key.Key_Space)
    qtbot.waitUntil(lambda: r.model.trials[index].status == "completed", timeout=WAIT_MS)
    item = exp.tree.items[index]
    qtbot.waitUntil(lambda: "cycles" in item.text(2), timeout=WAIT_MS)
    return item.text(2)


def test_after_a_walking_trial_the_tree_shows_the_numbers_teleop_analyze_computes(open_gui, qtbot, tmp_path):
    gui = open_gui(speed=40.0, protocol=REVIEW, countdown_s=0.0)
    r, exp = gui.runner, gui.experimenter
    text = _run_trial(qtbot, r, exp, 0)
    path = r.recorder.path
    r.finish()
    (g,) = groups(path)
    with h5py.File(path, "r") as f:  # the truth, read with h5py alone
        grp = f["trials"][sorted(f["trials"])[0]]
        n = int(grp.attrs["n_rows"])
        t = grp["time_s"][:n]
        # format 3 stores the wrist encoder as counts × scale_factor (docs/recording_format.md)
        wrist = grp["wrist_angle_deg"]
        wrist_deg = wrist[:n] * wrist.attrs.get("scale_factor", 1.0) + wrist.attrs.get("add_offset", 0.0)
        err = grp["wrist_desired_deg"][:n] - wrist_deg
    strikes = g["kinds"].count("heel_strike")
    safety = sum(k.startswith("safety:") for k in g["kinds"])
    assert f"{strikes} cycles" in text and f"{int(g['attrs']['late_ticks'])} late" in text
    assert f"{safety} safety" in text
    trial = _analyze(path, tmp_path / "an")["trials"][0]
    assert trial["analysis"] == "analysed"
    assert f"wrist {trial['wrist_rms_deg']['mean']:.2f}°" in text
    assert f"ankle {trial['ankle_rms_deg']['mean']:.2f}°" in text
    assert f"({trial['cycles']} in last 30 s)" in text
    # and the figure is the tracking error of the last 30 s, not something else (an independent, cruder RMS)
    last = t >= t[-1] - 30.0
    crude = math.sqrt(float(np.mean(err[last] ** 2)))
    assert 0.5 * crude <= trial["wrist_rms_deg"]["mean"] <= 1.5 * crude


def test_a_trial_too_short_for_the_analysis_says_so_with_its_counts(open_gui, qtbot):
    gui = open_gui(speed=8.0, countdown_s=0.0)  # short.yaml: the 8 s walk
    r, exp = gui.runner, gui.experimenter
    active(qtbot, exp)
    click_trial(qtbot, exp, 1)
    text = _run_trial(qtbot, r, exp, 1)
    assert "too short" in text and "late" in text and "wrist" not in text


def test_mark_bad_in_the_tree_is_saved_and_teleop_analyze_leaves_the_trial_out(open_gui, qtbot, tmp_path):
    gui = open_gui(speed=40.0, protocol=REVIEW, countdown_s=0.0)
    r, exp = gui.runner, gui.experimenter
    _run_trial(qtbot, r, exp, 0)
    _run_trial(qtbot, r, exp, 1)
    active(qtbot, exp)
    click_trial(qtbot, exp, 0)
    assert exp.review_buttons["bad"].isEnabled()

    def answer(dialog) -> None:
        qtbot.waitUntil(lambda: QApplication.focusWidget() in (dialog.reason, dialog.reason.lineEdit()),
                        timeout=WAIT_MS)  # typing goes to the reason
        type_text(dialog, "cable slipped")
        click(qtbot, _button(dialog, "Mark bad"))

    on_next_modal(qtbot, answer)
    click(qtbot, exp.review_buttons["bad"])
    qtbot.waitUntil(lambda: "marked bad" in exp.tree.items[0].text(2), timeout=WAIT_MS)
    assert "✗ bad" in exp.tree.items[0].text(1)
    path = r.recorder.path
    r.finish()
    assert [g["attrs"].get("bad_reason", "") for g in groups(path)] == ["cable slipped", ""]
    trials = _analyze(path, tmp_path / "an")["trials"]
    assert [(t["trial"], t["analysis"]) for t in trials] == [("passive", "excluded"), ("again", "analysed")]
    assert "cable slipped" in trials[0]["note"]


def test_notes_typed_on_a_finished_trial_go_into_its_recording(open_gui, qtbot):
    gui = open_gui(speed=8.0, countdown_s=0.0)
    r, exp = gui.runner, gui.experimenter
    active(qtbot, exp)
    press(exp, Qt.Key.Key_Space)
    qtbot.waitUntil(lambda: r.model.trials[0].status == "completed", timeout=WAIT_MS)
    assert r.model.selected == 1 and exp.notes.toPlainText() == ""
    click_trial(qtbot, exp, 0)  # back to the trial that just finished
    assert "seated/sine" in exp.notes_label.text()
    click(qtbot, exp.notes.viewport())
    type_text(exp, "knee pain")
    press(exp, Qt.Key.Key_Tab)
    assert QApplication.focusWidget() is not exp.notes
    r.finish()  # writes what is still pending
    (g,) = groups(r.recorder.path)
    assert g["key"] == "seated/sine" and g["notes"] == "knee pain"
