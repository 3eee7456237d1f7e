"""A session opened and quit without a trial leaves no file; one in which anything was recorded (a trial, a
skip reason, a resumed file) keeps it; `teleop analyze` on an empty file (an older version left them)
says so in one line and exits 0."""

from __future__ import annotations

import json

import h5py
import pytest
from PySide6.QtCore import QDeadlineTimer, Qt, QTimer
from PySide6.QtWidgets import QApplication

from app.analysis.command import analyze_main
from app.recording.reader import read_session
from app.recording.recorder import SessionRecorder
from app.recording.records import SessionMeta
from app.runtime.headless import run_command
from app.ui.main import gui_command
from tests.ui.conftest import gui_args, run_args
from tests.ui.helpers import WAIT_MS, click, press, type_text
from tests.ui.test_session_gui import _button, active, click_trial, on_next_modal


def _everything_in(folder) -> list[str]:
    """Every name in the data folder, hidden ones too (the disk-space reserve is `.<file>.reserve`)."""
    return sorted(p.name for p in folder.iterdir())


def _quit(qtbot, exp, seen: dict) -> None:
    """Ctrl+Q as the experimenter presses it, then *Quit* in the question the window asks."""

    def answer(dialog) -> None:
        seen["text"] = dialog.text()
        click(qtbot, _button(dialog, "Quit"))

    on_next_modal(qtbot, answer)
    active(qtbot, exp)
    press(exp, Qt.Key.Key_Q, Qt.KeyboardModifier.ControlModifier)


def test_a_session_opened_and_quit_leaves_no_file(open_gui, qtbot, tmp_path):
    gui = open_gui(speed=8.0)
    r, exp = gui.runner, gui.experimenter
    path = r.recorder.path
    assert path.exists()  # created when the session opens: a crash before the first trial leaves a valid file
    seen: dict = {}
    _quit(qtbot, exp, seen)
    assert r.closed
    assert "nothing is kept" in seen["text"] and "removed" in seen["text"]
    assert r.removed_empty
    assert _everything_in(tmp_path) == []


def test_a_start_cancelled_in_its_countdown_then_quit_leaves_no_file(open_gui, qtbot, tmp_path):
    gui = open_gui(speed=1.0, countdown_s=3.0)
    r, exp = gui.runner, gui.experimenter
    active(qtbot, exp)
    press(exp, Qt.Key.Key_Space)
    qtbot.waitUntil(lambda: r.counting == 0, timeout=WAIT_MS)
    press(exp, Qt.Key.Key_A)  # A during the countdown: nothing moved, nothing recorded
    qtbot.waitUntil(lambda: r.counting is None, timeout=WAIT_MS)
    _quit(qtbot, exp, {})
    assert r.closed and _everything_in(tmp_path) == []


def test_a_session_with_a_trial_keeps_its_file(open_gui, qtbot, tmp_path):
    gui = open_gui(speed=8.0, countdown_s=0.0)
    r, exp = gui.runner, gui.experimenter
    active(qtbot, exp)
    press(exp, Qt.Key.Key_Space)
    qtbot.waitUntil(lambda: r.model.trials[0].status == "completed", timeout=WAIT_MS)
    seen: dict = {}
    _quit(qtbot, exp, seen)
    assert "--resume" in seen["text"] and not r.removed_empty
    info = read_session(r.recorder.path)
    assert [(t.key, t.status) for t in info.trials] == [("seated/sine", "completed")]
    log = r.recorder.path.with_suffix(".log").read_text().splitlines()  # the same log `teleop run` writes
    assert "session start: participant" in log[1] and "trial 1 start: seated/sine" in log[2]
    assert any("trial 1 end: seated/sine completed" in line for line in log)
    assert "teleop gui: session file closed" in log[-1]


def test_a_skip_reason_typed_before_quitting_is_kept_in_the_file(open_gui, qtbot, tmp_path):
    gui = open_gui(speed=8.0)
    r, exp = gui.runner, gui.experimenter
    active(qtbot, exp)
    press(exp, Qt.Key.Key_S)
    click_trial(qtbot, exp, 0)
    click(qtbot, exp.notes.viewport())
    type_text(exp, "no chair")
    press(exp, Qt.Key.Key_Tab)
    _quit(qtbot, exp, {})
    assert not r.removed_empty and r.recorder.path.exists()
    with h5py.File(r.recorder.path, "r") as f:
        assert json.loads(f.attrs["skipped_json"]) == [{"trial": "seated/sine", "reason": "no chair"}]
        assert len(f["trials"]) == 0
    log = r.recorder.path.with_suffix(".log").read_text()
    assert 'skipped trials (trial, reason): [{"trial": "seated/sine", "reason": "no chair"}]' in log


def test_a_resumed_session_quit_at_once_keeps_its_file(open_gui, qtbot, tmp_path, capsys):
    assert run_command(run_args(out=str(tmp_path), only="seated")) == 0
    capsys.readouterr()
    (path,) = tmp_path.glob("*.h5")
    gui = open_gui(speed=8.0, resume=str(path))
    _quit(qtbot, gui.experimenter, {})
    assert gui.runner.closed and not gui.runner.removed_empty
    assert [t.key for t in read_session(path).trials] == ["seated/sine"]


def test_teleop_gui_opened_and_quit_says_so_and_prints_no_path(qtapp_quit_driver, tmp_path, capsys):
    out = tmp_path / "data"
    code = gui_command(gui_args(out=str(out), autostart=False, control="inprocess"))
    cap = capsys.readouterr()
    assert qtapp_quit_driver["quit_clicked"]
    assert code == 3  # trials were left (as before): not a completed session
    assert cap.out == ""
    assert "no trial was started; the empty session file" in cap.err and "was removed" in cap.err
    assert list(out.glob("*.h5")) == [] and list(out.glob(".*")) == []


@pytest.fixture
def qtapp_quit_driver(qapp, qtbot):
    """Drives the windows `teleop gui` opens from inside its event loop: once the experimenter's window is
    active, Ctrl+Q to it, then *Quit* in the question (polling every 20 ms, giving up after WAIT_MS)."""
    from app.ui.experimenter import ExperimenterWindow

    seen = {"quit_clicked": False, "pressed": False}
    deadline = QDeadlineTimer(WAIT_MS)
    timer = QTimer()

    def poll() -> None:
        if deadline.hasExpired():
            timer.stop()
            for w in QApplication.topLevelWidgets():  # give up: close whatever is open, the test fails
                if isinstance(w, ExperimenterWindow):
                    w.runner.finish()
            return
        dialog = QApplication.activeModalWidget()
        if dialog is not None and seen["pressed"]:
            click(qtbot, _button(dialog, "Quit"))
            seen["quit_clicked"] = True
            timer.stop()
            return
        win = QApplication.activeWindow()
        if isinstance(win, ExperimenterWindow) and not seen["pressed"]:
            seen["pressed"] = True  # pressed from its own timer event: the question's loop runs this poll again
            QTimer.singleShot(0, lambda: press(win, Qt.Key.Key_Q, Qt.KeyboardModifier.ControlModifier))

    timer.timeout.connect(poll)
    timer.start(20)
    yield seen
    timer.stop()


def _empty_file(folder) -> str:
    """The file an opened-and-quit session left before this version: the root attributes, no trial."""
    meta = SessionMeta(participant="T01", protocol_name="ui-short", protocol_path="short.yaml",
                       protocol_yaml="name: ui-short\n", software_version="0", start_time="2026-01-01T10:00:00+00:00",
                       backend="sim", seed=0, fit_toe_offset_deg=0.0, fit_height_m=0.0, wrist_side="right")
    rec = SessionRecorder.create(folder, meta)
    rec.close()
    return str(rec.path)


def test_analyze_reports_an_empty_session_in_one_line_and_exits_0(tmp_path, capsys):
    path = _empty_file(tmp_path)
    assert analyze_main([path, "--out", str(tmp_path / "analysis")]) == 0
    cap = capsys.readouterr()
    assert cap.err == ""
    assert cap.out.count("\n") == 1 and "empty session: no trials" in cap.out and path in cap.out
    assert list((tmp_path / "analysis").iterdir()) == []  # nothing written (--out itself is made when checked)


def test_analyze_of_several_days_names_the_empty_one_to_leave_out(tmp_path, capsys):
    assert run_command(run_args(out=str(tmp_path / "day"), only="walking")) == 0
    (full,) = (tmp_path / "day").glob("*.h5")
    empty = _empty_file(tmp_path)
    capsys.readouterr()
    assert analyze_main([empty, str(full), "--out", str(tmp_path / "analysis")]) == 2
    err = capsys.readouterr().err.strip().splitlines()[-1]
    assert empty in err and "empty session: no trials" in err and "leave it out" in err
