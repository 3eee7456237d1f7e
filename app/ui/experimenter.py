"""The experimenter's window: the session tree, the commands, live plots, status and notes.

Keys (also on the buttons): Space/Enter start the selected trial (after a 3-2-1 countdown), A abort
(at once; asks for the reason afterwards), S skip, R repeat, Esc E-STOP (always, anywhere in the
application; it latches until Ctrl+E re-arms, after a confirmation), Ctrl+Q quit (asks first when a
trial runs or trials are left). Under the tree: *Count this run* and *Mark bad…* act on the trial (or
the run) clicked in the tree; Notes write to the selected trial (`trial_review.py`). A red banner appears when the control process stops answering or the E-STOP holds.
"""

from __future__ import annotations

import contextlib

from PySide6.QtCore import Qt
from PySide6.QtGui import QCloseEvent
from PySide6.QtWidgets import (
    QApplication,
    QHBoxLayout,
    QLabel,
    QMainWindow,
    QPlainTextEdit,
    QPushButton,
    QSplitter,
    QVBoxLayout,
    QWidget,
)

from app.recording import diskspace
from app.ui import dialogs, theme
from app.ui.checklist import ask_checklist
from app.ui.keys import EscapeFilter, NotesFocus, add_shortcuts
from app.ui.live_plots import LivePlots
from app.ui.runner import SessionRunner
from app.ui.session_bar import SessionBar, header_text
from app.ui.session_tree import SessionTree
from app.ui.status_panel import StatusPanel

STATUS_EVERY_FRAMES = 6
"""The status texts change slowly: redraw them at 10 Hz."""
PLOTS_EVERY_FRAMES = 2
"""The experimenter's plots at 30 fps (watching, not following: the participant's screen keeps 60)."""


KEYS_CUE = "⌨ keys: " + " · ".join(pair.replace(" ", "\u00a0") for pair in (
    "Space start", "A abort", "S skip", "R repeat", "Esc E-STOP"))
"""Where the keys go; a key and its action never split across lines."""


class ExperimenterWindow(QMainWindow):
    def __init__(self, runner: SessionRunner, parent=None) -> None:
        super().__init__(parent)
        self.runner = runner
        r = runner
        self.setWindowTitle(f"Teleoperation session — {r.session.participant} — {r.plan.name}")

        self.banner = QLabel("")
        self.banner.setStyleSheet(theme.BANNER_STYLE)
        self.banner.setWordWrap(True)
        self.banner.hide()
        self.estop_banner = QLabel("E-STOP — the rig holds its safe state; no trial starts until you re-arm "
                                   "(check the participant and the rig, then Re-arm… / Ctrl+E)")
        self.estop_banner.setStyleSheet(theme.BANNER_STYLE)
        self.estop_banner.setWordWrap(True)
        self.estop_banner.hide()
        self.countdown_label = QLabel("")
        self.countdown_label.setStyleSheet(theme.COUNTDOWN_STYLE)
        self.countdown_label.hide()
        self.done_banner = QLabel("")
        self.done_banner.setStyleSheet(theme.DONE_STYLE)
        self.done_banner.hide()
        setup = r.session.setup
        self.header = QLabel(header_text(r.session.participant, r.plan.name, setup.rig_path, setup.backend,
                                         str(r.recorder.path), r.session.resuming))
        self.header.setTextInteractionFlags(Qt.TextInteractionFlag.TextSelectableByMouse)
        self.header.setWordWrap(True)
        self.notice = QLabel("")
        self.notice.setStyleSheet(theme.NOTICE_STYLE)
        self.notice.setWordWrap(True)
        self.notice.setTextInteractionFlags(Qt.TextInteractionFlag.TextSelectableByMouse)
        self.notice.hide()
        self.session_bar = SessionBar(str(r.recorder.path), self._recording_state, self._bytes_left)

        self.tree = SessionTree(r.model, r.select, checks=r.checks)
        self.review_buttons: dict[str, QPushButton] = {}
        review = QHBoxLayout()
        for name, text, tip in (("count", "Count this run", "the run clicked in the tree is the one that counts "
                                 "(default: the last completed run); saved in the file, used by teleop analyze"),
                                ("bad", "Mark bad…", "mark the trial (or the run) clicked in the tree bad, with a "
                                 "reason; teleop analyze leaves it out")):
            b = QPushButton(text)
            b.setToolTip(tip)
            b.setFocusPolicy(Qt.FocusPolicy.NoFocus)
            review.addWidget(b)
            self.review_buttons[name] = b
        review.addStretch(1)
        self.notes_label = QLabel("Notes")
        self.notes_label.setWordWrap(True)
        self.notes = QPlainTextEdit()
        self.notes.setPlaceholderText("click here to type notes about this trial — saved in its recording; "
                                      "Tab or a click elsewhere gives the keys back")
        self.notes.setMaximumHeight(110)
        self.notes.textChanged.connect(lambda: r.set_notes(self.notes.toPlainText()))
        left = QWidget()
        lv = QVBoxLayout(left)
        lv.setContentsMargins(0, 0, 0, 0)
        lv.addWidget(QLabel("<b>Session</b> — click a trial to run it next"))
        lv.addWidget(self.tree, 1)
        lv.addLayout(review)
        lv.addWidget(self.notes_label)
        lv.addWidget(self.notes)

        self.plots = LivePlots()
        self.status = StatusPanel()
        split = QSplitter(Qt.Orientation.Horizontal)
        split.addWidget(left)
        split.addWidget(self.plots)
        split.addWidget(self.status)
        split.setStretchFactor(0, 0)
        split.setStretchFactor(1, 1)
        split.setStretchFactor(2, 0)
        split.setSizes([640, 820, 380])  # the tree's result column readable at 1920 wide

        self.buttons: dict[str, QPushButton] = {}
        bar = QHBoxLayout()
        self.button_bar = bar
        """The row of buttons (app/ui/arming.py adds *Enable drives* to it)."""
        for name, text, tip in (("start", "▶ Start  [Space]", "start the selected trial (Space or Enter)"),
                                ("abort", "■ Abort…  [A]", "abort the running trial; asks for the reason (A)"),
                                ("skip", "Skip  [S]", "skip the selected trial (S)"),
                                ("repeat", "↻ Repeat  [R]", "select the last trial again to re-run it (R)"),
                                ("rearm", "Re-arm…  [Ctrl+E]", "after an E-STOP: confirm that trials may start "
                                 "again (Ctrl+E)"),
                                ("quit", "Quit  [Ctrl+Q]", "end the session and close the file (Ctrl+Q)")):
            b = QPushButton(text)
            b.setToolTip(tip)
            b.setStyleSheet(theme.BUTTON_STYLE)
            b.setFocusPolicy(Qt.FocusPolicy.NoFocus)
            bar.addWidget(b)
            self.buttons[name] = b
        bar.addStretch(1)
        self.keys_cue = QLabel("")
        self.keys_cue.setWordWrap(True)
        self.keys_cue.setMaximumWidth(420)
        bar.addWidget(self.keys_cue)
        self.estop_button = QPushButton("E-STOP  [Esc]")
        self.estop_button.setStyleSheet(theme.ESTOP_STYLE)
        self.estop_button.setToolTip("emergency stop: the rig goes to its safe state within one tick (Esc)")
        self.estop_button.setFocusPolicy(Qt.FocusPolicy.NoFocus)
        self.estop_button.setMinimumSize(240, 64)
        bar.addWidget(self.estop_button)

        central = QWidget()
        v = QVBoxLayout(central)
        v.addWidget(self.banner)
        v.addWidget(self.estop_banner)
        v.addWidget(self.countdown_label)
        v.addWidget(self.done_banner)
        v.addWidget(self.notice)
        v.addWidget(self.header)
        v.addWidget(self.session_bar)
        v.addWidget(split, 1)
        v.addLayout(bar)
        self.setCentralWidget(central)
        self.resize(1760, 990)
        self.notes_focus = NotesFocus(self.notes, central, self)
        self.notes_focus.install()
        central.setFocus()
        QApplication.instance().focusChanged.connect(self._focus_changed)
        self._focus_changed()

        actions = {"start": self.on_start, "abort": self.on_abort, "skip": r.skip, "repeat": r.repeat,
                   "rearm": self.on_rearm, "quit": self.on_quit}
        for name, fn in actions.items():
            self.buttons[name].clicked.connect(fn)
        self.estop_button.clicked.connect(self.on_estop)
        self.review_buttons["count"].clicked.connect(self.on_count_run)
        self.review_buttons["bad"].clicked.connect(self.on_mark_bad)
        self._notes_for: tuple[int | None, bool] | None = None
        self.shortcuts = add_shortcuts(self, actions)
        self.escape = EscapeFilter(self.on_estop, self)
        self.escape.install()

        r.changed.connect(self.refresh)
        r.trial_started.connect(self._trial_started)
        r.trial_ended.connect(self._trial_ended)
        r.rows.connect(self.plots.add_rows)
        r.safety.connect(self.status.add_event)
        r.message.connect(lambda text: self.statusBar().showMessage(text, 15000))
        r.control_lost.connect(self.show_banner)
        r.recording_failed.connect(self.show_banner)
        r.frame_done.connect(self._frame)
        r.finished.connect(self._finished)
        r.countdown.connect(self._countdown)
        r.latch_changed.connect(self._latch)
        self._frames = 0
        self._filters_removed = False
        self.refresh()

    # ---- actions ---------------------------------------------------------------------------------
    def on_start(self) -> None:
        r = self.runner
        i = r.model.selected
        if i is not None and r.can_start and not r.autostart:
            items = r.checklist_due(i)
            if items:
                who = ask_checklist(self, r.plan.trials[i].block, items, r.checklist_by)
                if who is None:
                    return
                r.checklist_by = who
                r.record_checklist(i, who)
        r.start_selected()

    def on_abort(self) -> None:
        """Abort at once (the ramp out starts now), then ask why; a countdown is just cancelled."""
        r = self.runner
        i = r.abort_now()
        if i is None:
            return
        reason = dialogs.ask_abort_reason(self, r.plan.trials[i].key)
        if reason:
            r.set_abort_reason(i, reason)

    def _picked(self) -> tuple[int, int] | None:
        """(trial, run) the review buttons act on: the row clicked, if it is the selected trial's."""
        m = self.runner.model
        picked = self.tree.picked_run
        if picked is not None and picked[0] == m.selected:
            return picked
        c = self.runner.checks.get(m.selected) if m.selected is not None else None
        return (c.index, c.counting) if c is not None and c.runs else None

    def on_count_run(self) -> None:
        picked = self._picked()
        if picked is not None and not self.runner.running:
            self.runner.choose_run(*picked)

    def on_mark_bad(self) -> None:
        picked = self._picked()
        r = self.runner
        if picked is None or r.running:
            return
        i, k = picked
        c = r.checks[i]
        name = f"{r.plan.trials[i].key} (run {k + 1} of {len(c.runs)})" if len(c.runs) > 1 else r.plan.trials[i].key
        reason = dialogs.ask_bad_reason(self, name)
        if reason:
            r.mark_bad(i, k, reason)

    def on_rearm(self) -> None:
        r = self.runner
        if r.latched and dialogs.confirm_rearm(self, r.link.estop_reason or "E-STOP pressed"):
            r.rearm()

    def on_estop(self) -> None:
        self.notes_focus.give_back()
        self.runner.estop()
        self.statusBar().showMessage("E-STOP sent", 15000)

    def on_quit(self) -> None:
        r = self.runner
        if r.closed:
            self.close()
            return
        if r.running:
            key = r.plan.trials[r.model.running].key
            if not dialogs.confirm_quit(self, key):
                return
        else:
            left = [t.spec.key for t in r.model.trials if t.status != "completed"]
            if left and not dialogs.confirm_quit_idle(self, left, empty=r.leaves_no_file):
                return
        r.request_quit()

    def _focus_changed(self, *_args) -> None:
        if self.notes_focus.typing:
            self.keys_cue.setText("⌨ <b>typing into Notes</b> — Tab or a click elsewhere gives the keys back "
                                  "(Esc is still E-STOP)")
            self.keys_cue.setStyleSheet("QLabel { color: #e65100; }")
        else:
            self.keys_cue.setText(KEYS_CUE)
            self.keys_cue.setStyleSheet("QLabel { color: #2e7d32; }")

    def closeEvent(self, event: QCloseEvent) -> None:  # noqa: N802 (Qt's name)
        if self.runner.closed:
            self._remove_filters()
            event.accept()
            return
        event.ignore()
        self.on_quit()

    # ---- updates ---------------------------------------------------------------------------------
    def refresh(self) -> None:
        r = self.runner
        m = r.model
        self.tree.refresh()
        self._show_notes_of(r.notes_target)
        picked = self._picked()
        idle = not r.running and r.counting is None and not r.closed
        self.review_buttons["count"].setEnabled(idle and picked is not None and len(r.checks[picked[0]].runs) > 1)
        self.review_buttons["bad"].setEnabled(idle and picked is not None)
        ok = r.link_ok and not r.closed
        self.buttons["start"].setEnabled(ok and r.can_start)
        self.buttons["abort"].setEnabled(ok and (r.running or r.counting is not None))
        self.buttons["skip"].setEnabled(ok and r.can_skip)
        self.buttons["repeat"].setEnabled(ok and r.can_repeat)
        self.buttons["rearm"].setEnabled(r.latched and not r.closed)
        self.estop_banner.setVisible(r.latched and not r.closed)
        complete = m.all_completed() and m.running is None
        if complete:
            self.done_banner.setText(f"Session complete — all {len(m.trials)} trials completed. "
                                     "Quit (Ctrl+Q) closes the file; Repeat (R) runs a trial again.")
        self.done_banner.setVisible(complete)
        if m.running is None and m.selected is not None:
            self.buttons["start"].setText(f"▶ Start {m.trials[m.selected].spec.trial}  [Space]")
        else:
            self.buttons["start"].setText("▶ Start  [Space]")

    def _show_notes_of(self, index: int | None) -> None:
        """The notes field shows (and edits) the notes of trial `index` once it becomes the target."""
        m = self.runner.model
        key = (index, index is not None and m.running == index)  # a start or an end reloads it too
        if key == self._notes_for:
            return
        self._notes_for = key
        if index is None:
            self.notes_label.setText("Notes")
            text = ""
        else:
            t = m.trials[index]
            what = {"running": "saved with the running trial", "skipped": "the reason it was skipped",
                    "pending": "saved with it when it starts"}.get(t.status, "saved in its recording")
            self.notes_label.setText(f"Notes on <b>{t.spec.key}</b> ({what})")
            text = t.notes
        if self.notes.toPlainText() != text:
            self.notes.blockSignals(True)
            self.notes.setPlainText(text)
            self.notes.blockSignals(False)

    def show_notice(self, text: str) -> None:
        """A warning that needs no action now (e.g. the participant already has a session of this protocol)."""
        self.notice.setText(text)
        self.notice.setVisible(bool(text))

    def _recording_state(self) -> str:
        r = self.runner
        if r.closed:
            return "closed"
        if r.sink.error is not None:
            return "✗ RECORDING FAILED"
        return "recording" if r.running else "open"

    def _bytes_left(self) -> int:
        m = self.runner.model
        left = [t.spec.duration_s for t in m.trials if t.counted_status != "completed"]
        return diskspace.session_bytes(left) if left else 0

    def show_banner(self, text: str) -> None:
        self.banner.setText(text)
        self.banner.show()
        self.refresh()

    def _countdown(self, index: int, left: int) -> None:
        key = self.runner.plan.trials[index].key
        self.countdown_label.setText(f"{key} starts in {left} …  (A cancels · Esc E-STOP)")
        self.countdown_label.setVisible(left > 0)

    def _latch(self, latched: bool) -> None:  # noqa: ARG002
        self.refresh()

    def _trial_started(self, index: int) -> None:
        self.statusBar().clearMessage()  # "E-STOP sent", "skipped …" belong to what came before
        spec = self.runner.plan.trials[index]
        self.plots.configure(spec)
        self.status.add_trial_header(spec.key)
        self.refresh()

    def _trial_ended(self, index: int, status: str, reason: str) -> None:  # noqa: ARG002
        self.refresh()

    def _frame(self) -> None:
        self._frames += 1
        if self._frames % PLOTS_EVERY_FRAMES == 0 or not self.runner.live.running:
            self.plots.refresh()
        if self._frames % STATUS_EVERY_FRAMES == 0 or not self.runner.live.running:
            self.status.update_from(self.runner.live)

    def _finished(self, code: int) -> None:  # noqa: ARG002
        self.refresh()
        self.session_bar.tick()
        self.session_bar.stop()
        self._remove_filters()

    def _remove_filters(self) -> None:
        if self._filters_removed:
            return
        self._filters_removed = True
        self.escape.remove()
        self.notes_focus.remove()
        with contextlib.suppress(RuntimeError, TypeError):
            QApplication.instance().focusChanged.disconnect(self._focus_changed)
