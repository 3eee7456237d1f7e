"""The experimenter's window: the session tree, the commands, live plots, status and notes.

Keys (also on the buttons): Space/Enter start the selected trial (after a 3-2-1 countdown), A abort
(at once; asks for the reason afterwards), S skip, R repeat, Esc E-STOP (always, anywhere in the
application; it latches until Ctrl+E re-arms, after a confirmation), Ctrl+Q quit (asks first when a
trial runs). A red banner appears when the control process stops answering or the E-STOP holds.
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

from app.ui import dialogs, theme
from app.ui.keys import EscapeFilter, NotesFocus, add_shortcuts
from app.ui.live_plots import LivePlots
from app.ui.runner import SessionRunner
from app.ui.session_tree import SessionTree
from app.ui.status_panel import StatusPanel

STATUS_EVERY_FRAMES = 6
"""The status texts change slowly: redraw them at 10 Hz, the plots every frame."""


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
        self.header = QLabel(f"<b>{r.session.participant}</b> · protocol <b>{r.plan.name}</b> · "
                             f"file {r.recorder.path}" + (" · resumed" if r.session.resuming else ""))
        self.header.setTextInteractionFlags(Qt.TextInteractionFlag.TextSelectableByMouse)

        self.tree = SessionTree(r.model, r.select)
        self.notes_label = QLabel("Notes (saved with the next trial)")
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
        split.setSizes([470, 900, 380])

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
        v.addWidget(self.header)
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
        self.runner.start_selected()

    def on_abort(self) -> None:
        """Abort at once (the ramp out starts now), then ask why; a countdown is just cancelled."""
        r = self.runner
        i = r.abort_now()
        if i is None:
            return
        reason = dialogs.ask_abort_reason(self, r.plan.trials[i].key)
        if reason:
            r.set_abort_reason(i, reason)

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
            if left and not dialogs.confirm_quit_idle(self, left):
                return
        r.request_quit()

    def _focus_changed(self, *_args) -> None:
        if self.notes_focus.typing:
            self.keys_cue.setText("⌨ <b>typing into Notes</b> — Tab or a click elsewhere gives the keys back "
                                  "(Esc is still E-STOP)")
            self.keys_cue.setStyleSheet("QLabel { color: #e65100; }")
        else:
            self.keys_cue.setText("⌨ keys: Space start · A abort · S skip · R repeat · Esc E-STOP")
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
        self.notes_label.setText(f"Notes (saved with {spec.key})")

    def _trial_ended(self, index: int, status: str, reason: str) -> None:  # noqa: ARG002
        self.notes.blockSignals(True)
        self.notes.clear()
        self.notes.blockSignals(False)
        self.notes_label.setText("Notes (saved with the next trial)")

    def _frame(self) -> None:
        self.plots.refresh()
        self._frames += 1
        if self._frames % STATUS_EVERY_FRAMES == 0 or not self.runner.live.running:
            self.status.update_from(self.runner.live)

    def _finished(self, code: int) -> None:  # noqa: ARG002
        self.refresh()
        self._remove_filters()

    def _remove_filters(self) -> None:
        if self._filters_removed:
            return
        self._filters_removed = True
        self.escape.remove()
        self.notes_focus.remove()
        with contextlib.suppress(RuntimeError, TypeError):
            QApplication.instance().focusChanged.disconnect(self._focus_changed)
