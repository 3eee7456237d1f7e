"""Click and type through a session on the simulated rig; check what the session file holds."""

from __future__ import annotations

import os
import signal

import h5py
import numpy as np
from PySide6.QtCore import Qt, QTimer
from PySide6.QtWidgets import QApplication

from app.recording.reader import read_session
from app.ui import dialogs
from app.ui.runner import QUIT_REASON

WAIT_MS = 30_000


def _text(value) -> str:
    return value.decode() if isinstance(value, bytes) else str(value)


def groups(path) -> list[dict]:
    """Every trial group in recording order (read with h5py alone): attributes, committed rows, event kinds."""
    out = []
    with h5py.File(path, "r") as f:
        for name in sorted(f["trials"]):
            g = f["trials"][name]
            n, n_ev = int(g.attrs["n_rows"]), int(g.attrs["n_events"])
            out.append(dict(key=f"{_text(g.attrs['block'])}/{_text(g.attrs['trial'])}",
                            status=_text(g.attrs["status"]), reason=_text(g.attrs["reason"]), n_rows=n,
                            notes=_text(g.attrs["notes"]), time_s=g["time_s"][:n],
                            kinds=[_text(k) for k in g["events"]["kind"][:n_ev]]))
    return out


def click(qtbot, button) -> None:
    qtbot.mouseClick(button, Qt.MouseButton.LeftButton)


def test_click_start_abort_with_reason_estop_by_esc_then_resume_from_the_file(open_gui, qtbot, monkeypatch):
    gui = open_gui(speed=8.0)
    r, exp, part = gui.runner, gui.experimenter, gui.participant
    assert part.is_waiting and r.model.selected == 0

    click(qtbot, exp.buttons["start"])
    assert not part.is_waiting, "the participant sees the trial as soon as it starts"
    qtbot.waitUntil(lambda: r.model.trials[0].status == "completed", timeout=WAIT_MS)
    assert r.model.selected == 1 and part.is_waiting

    monkeypatch.setattr(dialogs, "ask_abort_reason", lambda parent, trial: "participant uncomfortable")
    r.link.speed = 4.0  # the 8-s walk lasts 2 s: the abort and the E-STOP land long before it ends
    click(qtbot, exp.buttons["start"])
    qtbot.waitUntil(lambda: r.live.t_s > 0.5, timeout=WAIT_MS)
    click(qtbot, exp.buttons["abort"])
    qtbot.waitUntil(lambda: r.model.trials[1].status == "aborted", timeout=WAIT_MS)
    assert r.model.trials[1].reason == "participant uncomfortable"
    assert r.model.selected == 1, "the aborted trial is offered again"

    click(qtbot, exp.buttons["start"])
    qtbot.waitUntil(lambda: r.live.t_s > 0.5, timeout=WAIT_MS)
    exp.notes.setFocus()
    qtbot.keyClicks(exp.notes, "cuff slipped")
    qtbot.keyClick(exp.notes, Qt.Key.Key_Escape)  # E-STOP while typing in the notes field
    qtbot.waitUntil(lambda: r.model.trials[1].runs == 2 and r.model.trials[1].status == "aborted",
                    timeout=WAIT_MS)
    assert r.model.trials[1].reason == "E-STOP pressed"
    path = r.recorder.path
    click(qtbot, exp.buttons["quit"])
    assert r.closed and r.exit_code == 3

    g = groups(path)
    assert [(x["key"], x["status"]) for x in g] == [
        ("seated/sine", "completed"), ("walking/passive", "aborted"), ("walking/passive", "aborted")]
    assert g[0]["n_rows"] == 3000 and g[0]["time_s"][-1] == 2.999
    assert g[1]["reason"] == "participant uncomfortable" and 500 < g[1]["n_rows"] < 8000
    assert g[2]["reason"] == "E-STOP pressed" and "safety:estop" in g[2]["kinds"]
    assert g[2]["notes"] == "cuff slipped"
    assert np.all(np.diff(g[1]["time_s"]) > 0)
    assert read_session(path).session_status == "aborted"

    gui2 = open_gui(speed=20.0, autostart=True, resume=str(path))
    r2 = gui2.runner
    assert [t.status for t in r2.model.trials][:2] == ["completed", "aborted"] and r2.model.selected == 1
    qtbot.waitUntil(lambda: r2.closed, timeout=WAIT_MS)
    assert r2.exit_code == 0
    g = groups(path)
    assert [(x["key"], x["status"], x["n_rows"]) for x in g[3:]] == [
        ("walking/passive", "completed", 8000), ("torque/more_pf", "completed", 3000)]
    assert "ilc_on" in g[3]["kinds"] and "heel_strike" in g[3]["kinds"]
    info = read_session(path)
    assert info.session_status == "completed"
    assert all(info.latest(k).status == "completed" for k in ("seated/sine", "walking/passive", "torque/more_pf"))


def test_the_keyboard_alone_drives_a_session(open_gui, qtbot, monkeypatch):
    gui = open_gui(speed=8.0)
    r, exp = gui.runner, gui.experimenter
    qtbot.waitUntil(lambda: QApplication.activeWindow() is exp, timeout=WAIT_MS)
    qtbot.keyClick(gui.participant, Qt.Key.Key_Escape)  # Esc is E-STOP in the participant's window too
    assert exp.escape.presses == 1 and "E-STOP" in exp.statusBar().currentMessage()

    qtbot.keyClick(exp, Qt.Key.Key_Space)
    assert r.model.running == 0
    qtbot.waitUntil(lambda: r.model.trials[0].status == "completed", timeout=WAIT_MS)
    qtbot.keyClick(exp, Qt.Key.Key_S)
    assert r.model.trials[1].status == "skipped" and r.model.selected == 2

    qtbot.keyClick(exp, Qt.Key.Key_Return)
    assert r.model.running == 2
    exp.notes.setFocus()
    qtbot.keyClicks(exp.notes, "ras ok")  # letters typed into the notes are not shortcuts
    assert exp.notes.toPlainText() == "ras ok"
    assert r.model.running == 2 and r.model.trials[1].status == "skipped"
    exp.notes.clearFocus()
    qtbot.waitUntil(lambda: r.model.trials[2].status == "completed", timeout=WAIT_MS)

    r.link.speed = 2.0  # slow enough that the abort lands well before the 3-s trial ends
    qtbot.keyClick(exp, Qt.Key.Key_R)
    assert r.model.selected == 2
    qtbot.keyClick(exp, Qt.Key.Key_Enter)
    qtbot.waitUntil(lambda: r.live.n_rows > 0, timeout=WAIT_MS)
    monkeypatch.setattr(dialogs, "ask_abort_reason", lambda parent, trial: "wrong settings for this trial")
    qtbot.keyClick(exp, Qt.Key.Key_A)
    qtbot.waitUntil(lambda: r.model.running is None, timeout=WAIT_MS)

    qtbot.keyClick(exp, Qt.Key.Key_Space)
    qtbot.waitUntil(lambda: r.live.n_rows > 0, timeout=WAIT_MS)
    asked = []
    monkeypatch.setattr(dialogs, "confirm_quit", lambda parent, trial: asked.append(trial) or True)
    qtbot.keyClick(exp, Qt.Key.Key_Q, Qt.KeyboardModifier.ControlModifier)
    assert asked == ["torque/more_pf"]
    qtbot.waitUntil(lambda: r.closed, timeout=WAIT_MS)

    g = groups(r.recorder.path)
    assert [(x["key"], x["status"], x["reason"]) for x in g] == [
        ("seated/sine", "completed", ""), ("torque/more_pf", "completed", ""),
        ("torque/more_pf", "aborted", "wrong settings for this trial"),
        ("torque/more_pf", "aborted", QUIT_REASON)]
    assert g[1]["notes"] == "ras ok"
    assert read_session(r.recorder.path).session_status == "aborted"


def test_esc_in_the_abort_dialog_is_still_estop(open_gui, qtbot):
    gui = open_gui(speed=4.0)
    r, exp = gui.runner, gui.experimenter
    r.select(1)
    click(qtbot, exp.buttons["start"])
    qtbot.waitUntil(lambda: r.live.t_s > 0.3, timeout=WAIT_MS)
    seen = []

    def press_esc_in_dialog():
        dialog = QApplication.activeModalWidget()
        seen.append(type(dialog).__name__)
        qtbot.keyClick(dialog.reason.lineEdit(), Qt.Key.Key_Escape)

    QTimer.singleShot(100, press_esc_in_dialog)
    click(qtbot, exp.buttons["abort"])  # the real dialog: blocks until Esc closes it
    assert seen == ["AbortReasonDialog"]
    qtbot.waitUntil(lambda: r.model.trials[1].status == "aborted", timeout=WAIT_MS)
    assert r.model.trials[1].reason == "E-STOP pressed"


def test_control_process_death_shows_a_banner_and_marks_the_trial_interrupted(open_gui, qtbot):
    gui = open_gui(speed=4.0)
    r, exp = gui.runner, gui.experimenter
    r.select(1)
    click(qtbot, exp.buttons["start"])
    qtbot.waitUntil(lambda: r.live.t_s > 0.5, timeout=WAIT_MS)
    r.link.kill()
    qtbot.waitUntil(lambda: exp.banner.isVisible(), timeout=WAIT_MS)
    assert "interrupted" in exp.banner.text()
    assert r.model.trials[1].status == "interrupted"
    assert not exp.buttons["start"].isEnabled()
    assert not r.start_selected()
    r.request_quit()
    g = groups(r.recorder.path)
    assert [(x["key"], x["status"], x["reason"]) for x in g] == [
        ("walking/passive", "interrupted", "control process died")]
    assert g[0]["n_rows"] > 400
    assert read_session(r.recorder.path).session_status == "interrupted"


def test_killing_the_control_process_shows_the_banner_and_the_file_says_interrupted(open_gui, qtbot):
    from app.core.params import Fit
    from app.runtime.control.api import ControlConfig
    from app.runtime.control.client import ProcessControl

    link = ProcessControl(ControlConfig(seed=0, fit=Fit(), speed=4.0))
    gui = open_gui(speed=4.0, link=link)
    r, exp = gui.runner, gui.experimenter
    r.select(1)
    click(qtbot, exp.buttons["start"])
    qtbot.waitUntil(lambda: r.live.t_s > 0.5, timeout=WAIT_MS)
    os.kill(link.pid, signal.SIGKILL)
    qtbot.waitUntil(lambda: exp.banner.isVisible(), timeout=WAIT_MS)
    assert "walking/passive is marked interrupted" in exp.banner.text()
    r.request_quit()
    g = groups(r.recorder.path)
    assert [(x["key"], x["status"]) for x in g] == [("walking/passive", "interrupted")]
    assert "SIGKILL" in g[0]["reason"] and g[0]["n_rows"] > 400


def test_a_failing_recording_is_shown_and_aborts_the_trial(open_gui, qtbot, monkeypatch):
    from app.recording.recorder import RecorderError, TrialWriter

    real_append = TrialWriter.append

    def append(self, row):
        if row[0] > 1.0:
            raise RecorderError("disk full (simulated)")
        real_append(self, row)

    monkeypatch.setattr(TrialWriter, "append", append)
    gui = open_gui(speed=4.0)
    r, exp = gui.runner, gui.experimenter
    r.select(1)
    click(qtbot, exp.buttons["start"])
    qtbot.waitUntil(lambda: exp.banner.isVisible(), timeout=WAIT_MS)
    assert "RECORDING FAILED" in exp.banner.text() and "disk full" in exp.banner.text()
    qtbot.waitUntil(lambda: r.model.running is None, timeout=WAIT_MS)
    assert r.model.trials[1].status == "aborted" and r.model.trials[1].reason.startswith("recording failed")
