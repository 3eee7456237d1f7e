"""The start dialog's checks and the participant's screen, widget by widget."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from app.protocol.loader import ProtocolError, load_plan
from app.recording.schema import ROW_FIELDS
from app.runtime.headless import run_command
from app.runtime.setup import SessionSetup
from app.ui import theme
from app.ui.live_buffer import COL
from app.ui.participant import ParticipantWindow, y_range
from app.ui.start_dialog import StartDialog
from tests.ui.conftest import SHORT, run_args


def dialog(qtbot, **setup) -> StartDialog:
    d = StartDialog(SessionSetup(**setup))
    qtbot.addWidget(d)
    return d


def test_start_dialog_lists_protocol_problems_as_teleop_validate_does(qtbot, tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text(SHORT.read_text().replace("posture: seated", "posture: sitting"))
    with pytest.raises(ProtocolError) as err:
        load_plan(bad)
    d = dialog(qtbot, participant="P01", protocol_path=str(bad), out_dir=str(tmp_path))
    assert d.summary.toPlainText() == "\n".join(err.value.messages)
    assert "sitting" in d.summary.toPlainText() and "problem" in d.problems.text()
    d.accept()
    assert d.resolved is None and d.result() == 0, "nothing starts on an invalid protocol"
    assert "sitting" in d.problems.text()


def test_start_dialog_checks_participant_and_fit_then_resolves(qtbot, tmp_path):
    d = dialog(qtbot, protocol_path=str(SHORT), out_dir=str(tmp_path))
    assert "ui-short" in d.summary.toPlainText() and "3 trials" in d.summary.toPlainText()
    d.accept()
    assert d.resolved is None and "participant" in d.problems.text()
    d.participant.setText("P07")
    d.height.setValue(0.2)
    d.accept()
    assert d.resolved is None and "too tall" in d.problems.text()
    d.height.setValue(0.07)
    d.toe_offset.setValue(-3.5)
    d.wrist_side.setCurrentText("left")
    d.accept()
    r = d.resolved
    assert r is not None and r.participant == "P07" and r.start_index == 0
    assert (r.fit.height_m, r.fit.toe_offset_deg, r.fit.wrist_side) == (0.07, -3.5, "left")
    assert not list(tmp_path.glob("*.h5")), "the dialog writes no file"


def test_resume_in_the_dialog_follows_the_teleop_run_rule(qtbot, tmp_path, capsys):
    assert run_command(run_args(out=str(tmp_path), only="seated", participant="P09", height_m=0.07)) == 0
    path = str(next(tmp_path.glob("*.h5")))
    capsys.readouterr()
    d = dialog(qtbot, out_dir=str(tmp_path))
    d.set_resume(path)
    assert not d.participant.isEnabled() and d.participant.text() == "P09"
    assert d.height.value() == 0.07
    assert "1 of 3 trials completed; continues with walking/passive" in d.resume_label.text()
    d.accept()
    assert d.resolved is not None and d.resolved.start_index == 1 and d.resolved.resuming
    assert d.resolved.recorded["seated/sine"] == ("completed", "")


def test_resume_of_a_changed_protocol_is_refused(qtbot, tmp_path, capsys):
    proto = tmp_path / "p.yaml"
    proto.write_text(SHORT.read_text())  # bare CSV names fall back to the repository's trajectories/
    assert run_command(run_args(protocol=str(proto), out=str(tmp_path), only="seated")) == 0
    capsys.readouterr()
    proto.write_text(proto.read_text().replace("duration_s: 3\n", "duration_s: 4\n", 1))
    d = dialog(qtbot, out_dir=str(tmp_path))
    d.set_resume(str(next(tmp_path.glob("*.h5"))))
    assert "changed since the session started" in d.problems.text()
    d.accept()
    assert d.resolved is None


def block_for(spec, t_s: np.ndarray, stride_s: float = 1.2) -> np.ndarray:
    b = np.zeros((t_s.shape[0], len(ROW_FIELDS)))
    b[:, COL["time_s"]] = t_s
    x = (t_s / stride_s * 100.0) % 100.0 if spec.x_axis != "time" else t_s % spec.trajectory.window_s
    b[:, COL["display_x"]] = x
    b[:, COL["wrist_angle_deg"]] = [spec.trajectory.wrist_target_deg(t if spec.x_axis == "time" else xi) + 1.0
                                    for t, xi in zip(t_s, x, strict=True)]
    return b


def test_participant_sees_the_target_over_the_whole_axis_and_a_trace_restarting_each_stride(qtbot):
    plan = load_plan(SHORT)
    w = ParticipantWindow()
    qtbot.addWidget(w)
    w.show()
    assert w.is_waiting and "Waiting for the next trial" in w.waiting.text()
    spec = plan.trials[1]  # x: percent gait
    w.show_trial(spec)
    assert not w.is_waiting
    tx, ty = w.target.getData()
    assert tx[0] == 0.0 and tx[-1] == 100.0
    (x0, x1), (y0, y1) = w.plot.viewRange()
    assert x0 <= 0.0 and x1 >= 100.0 and y0 < ty.min() and y1 > ty.max()
    assert (y0, y1) == pytest.approx(y_range(spec))
    w.add_rows(block_for(spec, np.arange(0, 2000) * 0.001))  # 1.67 strides
    w.refresh()
    ax, ay = w.segments.data()  # the trace on screen: frozen segments and the live tail
    assert ax[0] < 1.0 and ax[-1] == pytest.approx((1.999 / 1.2 * 100) % 100, abs=0.2), "restarted at 1.2 s"
    assert w.countdown.text() == "trial ends in 0:07"
    assert w.plot.vb.state["autoRange"] == [False, False], "fixed axes"
    assert w.actual.opts["pen"].width() >= 6 and w.target.opts["pen"].width() >= 6
    assert theme.PARTICIPANT_FONT_PT >= 28 and w.countdown.font().pointSize() >= 28
    assert w.title.font().pointSize() >= 28
    w.show_waiting()
    assert w.is_waiting


def test_time_axis_redraws_the_target_for_each_window(qtbot):
    plan = load_plan(SHORT)
    spec = plan.trials[0]  # sine against time, 2-s window
    w = ParticipantWindow()
    qtbot.addWidget(w)
    w.show_trial(spec)
    assert w.target.getData()[0][-1] == 2.0
    w.add_rows(block_for(spec, np.arange(0, 2500) * 0.001))
    w.refresh()
    ax, _ = w.segments.data()
    assert ax[-1] == pytest.approx(0.499, abs=0.01) and ax[0] < 0.01
    tx, ty = w.target.getData()
    np.testing.assert_allclose(ty, [spec.trajectory.wrist_target_deg(2.0 + x) for x in tx])


def test_a_benchtop_trial_shows_the_participant_nothing_to_follow(qtbot):
    spec = load_plan(SHORT.parents[2] / "protocols" / "benchtop_ankle_torque.yaml").trials[0]
    w = ParticipantWindow()
    qtbot.addWidget(w)
    w.show_trial(spec)
    assert w.is_waiting and "Benchtop" in w.waiting.text()


def test_start_dialog_esc_asks_before_discarding_and_wrist_side_must_be_chosen(qtbot, tmp_path):
    from PySide6.QtCore import Qt

    from tests.ui.helpers import click, press
    from tests.ui.test_session_gui import _button, on_next_modal

    d = dialog(qtbot, protocol_path=str(SHORT), out_dir="sessions")
    d.show()
    qtbot.waitUntil(d.isActiveWindow)
    assert d.out_dir.text() == str(Path.cwd() / "sessions"), "an absolute data folder"
    d.participant.setText("P11")
    d.out_dir.setText(str(tmp_path))
    on_next_modal(qtbot, lambda box: click(qtbot, _button(box, "No")))
    press(d, Qt.Key.Key_Escape)
    assert d.isVisible() and d.participant.text() == "P11", "Esc + No keeps what was typed"
    click(qtbot, d.start_button)
    assert d.resolved is None and "wrist" in d.problems.text(), "no silent default wrist side"
    d.wrist_side.setCurrentText("left")
    click(qtbot, d.start_button)
    assert d.resolved is not None and d.resolved.fit.wrist_side == "left"
    assert [b.text() for b in d.buttons.buttons()].count("Resume session") == 0
