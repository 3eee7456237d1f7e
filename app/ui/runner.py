"""The GUI's side of a session: commands to the control process, its stream into the file and the views.

Every frame (≤ 60 fps, a QTimer) the runner polls the `ControlLink`, hands the records and rows, in
stream order, to the same `RecorderSink` `teleop run` uses (so the file is the same; it writes from
its own thread, `record_thread.py`), updates the session model and the live status, and tells the
windows to redraw. A control process that stops
answering is noticed within a frame of `alive()` turning False: a red banner, and the running trial
is ended as `interrupted` in the model and in the file.

Before a trial moves, a countdown (`countdown_s`, 3-2-1, shown on both windows) runs; Abort or
E-STOP during it cancels the start (nothing is recorded). The commands are in `commands.py`.

`autostart` (pilot mode) starts each trial after the previous one completes and finishes the session
after the last one — or at the first trial that does not complete, as `teleop run` does.
"""

from __future__ import annotations

import dataclasses
import time

import numpy as np
from PySide6.QtCore import QObject, QTimer, Signal

from app.recording.empty_session import remove_if_empty
from app.recording.recorder import SessionRecorder
from app.recording.sink import RecorderSink, sim_packings
from app.runtime.control.api import Abort, ControlLink, Quit, StartTrial
from app.runtime.control.latch import EStopLatch
from app.runtime.control.rig_link import ArmingFailed, LinkStats, LinkStatus
from app.runtime.session import now_iso
from app.runtime.session_log import SessionLog
from app.runtime.setup import ResolvedSession
from app.runtime.stream import Record, SessionEnd, SessionStart, Subscriber, TrialEnd
from app.ui.commands import ABORT_NO_REASON, RunnerCommands
from app.ui.countdown import Countdown
from app.ui.live_status import LiveTrial
from app.ui.record_thread import RecorderThread
from app.ui.session_model import COMPLETED, INTERRUPTED, SKIPPED, SessionModel
from app.ui.trial_review import TrialReview

EXIT_OK, EXIT_TRIAL_FAILED = 0, 3
QUIT_REASON = "the experimenter quit the session during the trial"
LOST_REASON = "control process died"


class SessionRunner(QObject, RunnerCommands, TrialReview):
    changed = Signal()
    """The model changed (states, selection, what is enabled)."""
    trial_started = Signal(int)
    trial_ended = Signal(int, str, str)
    rows = Signal(object)
    """A (n, len(ROW_FIELDS)) block of telemetry rows."""
    safety = Signal(object)
    """A `SafetyLine` to list."""
    message = Signal(str)
    """A one-line status message (E-STOP sent, skipped, notes saved …)."""
    control_lost = Signal(str)
    recording_failed = Signal(str)
    frame_done = Signal()
    """Redraw the experimenter's window."""
    participant_frame = Signal()
    """Redraw the participant's window (alternating with the experimenter's when drawing is slow)."""
    finished = Signal(int)
    """The session file is closed; the exit code."""
    latch_changed = Signal(bool)
    """The E-STOP latch was set (True) or re-armed (False)."""
    rig_record = Signal(object)
    """A hardware rig's `LinkStatus` or `ArmingFailed` (app/runtime/control/rig_link.py; app/ui/arming.py)."""

    def __init__(self, session: ResolvedSession, link: ControlLink, recorder: SessionRecorder, *,
                 autostart: bool = False, fps: float = 60.0, autostart_gap_ms: int = 300,
                 countdown_s: float = 0.0, lsl: Subscriber | None = None, parent: QObject | None = None) -> None:
        super().__init__(parent)
        self.session = session
        self.plan = session.plan
        self.link = link if isinstance(link, EStopLatch) else EStopLatch(link)
        self.countdown_s = countdown_s
        self._countdown = Countdown(countdown_s, self)
        self.countdown = self._countdown.step
        self._countdown.go.connect(self._go)
        self._reasons: dict[int, str] = {}
        self.recorder = recorder
        self._link_stats: dict[str, float] = {}
        sim = session.setup.backend == "sim"  # the same packed sensor columns as `teleop run` (format 3)
        packings = sim_packings(self.plan.trials[0].device if self.plan.trials else None) if sim else {}
        stamp = getattr(lsl, "local_clock", None)  # LSL's clock into the file, as `teleop run --lsl` stamps it
        self.log = SessionLog(recorder.path)
        """`<session>.log` beside the file, the lines `teleop run` writes (app/runtime/session_log.py)."""
        self.sink = RecorderThread(RecorderSink(recorder, self._trial_link_stats, packings=packings,
                                                clock_stamp=stamp), also=[lsl] if lsl is not None else [],
                                   log=self.log)
        self._write_failed = False
        self.model = SessionModel(self.plan, session.recorded, session.start_index)
        self.live = LiveTrial()
        self.autostart = autostart
        self.autostart_gap_ms = autostart_gap_ms
        self.link_ok = True
        self.closed = False
        self.removed_empty = False
        """The session file this session created held nothing when it closed (no trial started) and was removed."""
        self.exit_code: int | None = None
        self.checks = {}
        self.checklists_done: dict[str, dict[str, object]] = self.ticked_checklists(session.checklist_json)
        """{block: its tick entry}: ticked in this session, or in the file of a resumed one (kept in `checklist_json`)."""
        self.skipped_before = self.recorded_skips(session.skipped_json)
        """A resumed file's skips (trial key, reason), kept in `skipped_json` until the trial runs."""
        self.started_keys: set[str] = set()
        self.checklist_by = str(next(reversed(self.checklists_done.values()), {}).get("by", ""))
        self._notes_dirty: dict[int, str] = {}
        self._notes_timer = QTimer(self)
        self._notes_timer.setSingleShot(True)
        self._notes_timer.timeout.connect(self.write_notes)
        self._quit_pending = False
        self._interrupted_now: int | None = None
        self._timer = QTimer(self)
        self._timer.setInterval(max(1, int(round(1000.0 / min(fps, 60.0)))))
        self._timer.timeout.connect(self.frame)
        self._period_s = self._timer.interval() / 1000.0
        self._due = 0.0
        self._draw_at = 0.0
        self._draw_cost_s = 0.0
        self._drew = False
        self._alternate = False
        self._turn = 0
        self.frames_drawn = 0
        self.frames_skipped = 0

    # ---- life cycle ------------------------------------------------------------------------------
    def begin(self) -> None:
        s = self.session
        self.sink.record(SessionStart(s.participant, self.plan.name, self.plan.source_path,
                                      len(self.plan.trials), now_iso(), s.setup.backend, s.seed))
        self._timer.start()
        for t in self.model.trials:  # a resumed session: the numbers of what the file holds
            if t.history:
                self.request_check(t.index)
        if self.autostart:
            QTimer.singleShot(self.autostart_gap_ms, self._auto_next)

    @property
    def running(self) -> bool:
        return self.model.running is not None

    @property
    def leaves_no_file(self) -> bool:
        """Quitting now removes the session file: this session created it and nothing is in it yet (no
        trial started, no skip or checklist entry; `finish` decides from the file itself)."""
        return (not self.session.resuming and self.model.trials_run == 0 and not self.model.skipped()
                and not self.checklists_done)

    @property
    def counting(self) -> int | None:
        """The trial whose countdown runs (None: none); `countdown` (the signal) tells each step."""
        return self._countdown.index

    @property
    def latched(self) -> bool:
        return self.link.latched

    @property
    def can_start(self) -> bool:
        return self.counting is None and not self.latched and self.model.can_start

    @property
    def can_skip(self) -> bool:
        return self.counting is None and self.model.can_skip

    @property
    def can_repeat(self) -> bool:
        return self.counting is None and self.model.can_repeat

    def frame(self) -> None:
        """One frame: everything the control process sent since the last frame, then a redraw.

        Polling (which is also the heartbeat the control process watches) happens every frame; the
        redraw is skipped while drawing would take more than half the GUI's time, and the two windows
        take turns when a redraw costs more than half a frame (a loaded machine): the display
        degrades, the trial and its heartbeat do not.
        """
        if self.closed:
            return
        now = time.perf_counter()
        if self._drew:  # the last redraw cost its own time plus the painting that delayed this frame
            cost = self._draw_cost_s + max(0.0, now - self._due)
            self._draw_at = now + max(0.0, cost - self._period_s)
            self._alternate = cost > 0.5 * self._period_s
        self._due = now + self._period_s
        self._interrupted_now: int | None = None
        if self.link_ok:
            for item in self.link.poll():
                if isinstance(item, np.ndarray):
                    self._rows(item)
                else:
                    self._record(item)
            if not self.link.alive():
                self._lost()
        if self.sink.error is not None and not self._write_failed:
            self._recording_failed(self.sink.error)
        self._take_checks()
        self._drew = now >= self._draw_at
        if self._drew:  # slow drawing: one window per frame, so no two paints run back to back
            t0 = time.perf_counter()
            self._turn += 1
            if not self._alternate or self._turn % 2:
                self.frame_done.emit()
            if not self._alternate or not self._turn % 2:
                self.participant_frame.emit()
            self._draw_cost_s = time.perf_counter() - t0
            self.frames_drawn += 1
        else:
            self.frames_skipped += 1

    def _recording_failed(self, err: BaseException) -> None:
        self._write_failed = True
        self.autostart = False
        text = f"RECORDING FAILED — {err}"
        if self.running and self.link_ok:
            self.link.send(Abort(f"recording failed: {err}"))
            text += " — the trial is aborted"
        self.recording_failed.emit(text)

    def _trial_link_stats(self) -> dict[str, float]:
        """A hardware trial's link figures (trial attributes, as `teleop run` writes them); {} on sim."""
        stats, self._link_stats = self._link_stats, {}
        return stats

    def _rows(self, block: np.ndarray) -> None:
        self.sink.rows(block)
        self.live.on_rows(block)
        self.rows.emit(block)

    def _record(self, rec: Record) -> None:
        if isinstance(rec, LinkStats):
            self._link_stats = rec.stats  # the trial's link figures: with its TrialEnd, into the file
            return
        if isinstance(rec, LinkStatus | ArmingFailed):
            self.rig_record.emit(rec)
            if isinstance(rec, LinkStatus):
                return
            # the pre-trial check refused it: nothing moved, nothing was recorded; the trial ends aborted
            rec = TrialEnd(rec.index, self.plan.trials[rec.index], "aborted", rec.reason, 0.0, 0, 0)
        if isinstance(rec, TrialEnd):
            note = self.sink.notes.get(rec.index, "")
            given = self._reasons.pop(rec.index, None)
            if given is not None and rec.reason == ABORT_NO_REASON:
                rec = dataclasses.replace(rec, reason=given)
        self.sink.record(rec)
        line = self.live.on_record(rec)
        if line is not None:
            self.safety.emit(line)
        if isinstance(rec, TrialEnd):
            self._trial_end(rec, note)

    def _trial_end(self, rec: TrialEnd, note: str) -> None:
        self.model.trial_ended(rec.index, rec.status, rec.reason, note)
        if rec.status == INTERRUPTED:
            self._interrupted_now = rec.index
        self.request_check(rec.index)
        if note:
            self.message.emit(f"notes saved with {rec.spec.key}")
        self.trial_ended.emit(rec.index, rec.status, rec.reason)
        self.changed.emit()
        if self._quit_pending:
            self.finish()
        elif self.autostart:
            if rec.status == COMPLETED and self.model.selected is not None:
                QTimer.singleShot(self.autostart_gap_ms, self._auto_next)
            else:
                self.finish()

    def _lost(self) -> None:
        """The control process is gone: take what it left, end the open trial as interrupted."""
        self.link_ok = False
        for item in self.link.poll():  # the last rows, and the link's own TrialEnd if it makes one
            if isinstance(item, np.ndarray):
                self._rows(item)
            else:
                self._record(item)
        if self.model.running is not None:
            j = self.model.running
            self._record(TrialEnd(j, self.plan.trials[j], INTERRUPTED, LOST_REASON, self.live.t_s,
                                  self.live.late_ticks, self.live.n_rows))
        i = self._interrupted_now  # ended by the link's own TrialEnd, or by the one made above
        what = "no trial was running"
        if i is not None:
            why = f" ({self.live.reason})" if self.live.index == i and self.live.reason else ""
            what = f"trial {self.plan.trials[i].key} is marked interrupted{why}"
        self.control_lost.emit(f"CONTROL PROCESS STOPPED — {what}. The rig's watchdog holds the safe state. "
                               "Quit, then resume the session from its file.")
        self.changed.emit()
        if self.autostart and not self.closed:
            self.finish()

    def _auto_next(self) -> None:
        if self.closed or self.running or not self.autostart:
            return
        if self.model.selected is None or self.model.all_completed() or not self.start_selected():
            self.finish()

    # ---- commands --------------------------------------------------------------------------------
    def start_selected(self) -> bool:
        """Start the selected trial after the countdown; False if nothing can start now."""
        if self.closed or not self.link_ok or not self.can_start:
            if self.latched and not self.closed:
                why = self.link.estop_reason
                self.message.emit(f"{why}: no trial starts" if why.startswith("drives not enabled") else
                                  "E-STOP latched: re-arm (Ctrl+E) before starting a trial")
            return False
        i = self.model.selected
        assert i is not None
        if self.countdown_s <= 0:
            return self._launch(i)
        self._countdown.begin(i)
        self.changed.emit()
        return True

    def _go(self, i: int) -> None:
        if not self._launch(i):
            self.changed.emit()

    def cancel_countdown(self, why: str) -> bool:
        """Stop a countdown before anything moved (nothing is recorded); False if none ran."""
        i = self._countdown.cancel()
        if i is None:
            return False
        self.message.emit(f"start of {self.plan.trials[i].key} cancelled ({why}); nothing was recorded")
        self.changed.emit()
        return True

    def _launch(self, i: int) -> bool:
        if self.closed or not self.link_ok or not self.model.can_start:
            return False
        spec = self.plan.trials[i]
        try:
            self.link.send(StartTrial(i, spec))
        except (RuntimeError, OSError) as err:  # the process is gone or still busy: say so, start nothing
            self.message.emit(f"cannot start {spec.key}: {err}")
            return False
        t = self.model.trials[i]
        if t.history or t.status == SKIPPED:  # a new run: its own notes (the old ones stay with the old run)
            t.notes = ""
        was_skipped = t.status == SKIPPED or any(e["trial"] == spec.key for e in self.skipped_before)
        self.started_keys.add(spec.key)
        self.model.trial_started(i)
        self.live.begin(i, spec)
        if was_skipped:
            self._record_skips()
        if t.notes:
            self.sink.notes[i] = t.notes
        self.trial_started.emit(i)
        self.changed.emit()
        return True

    def request_quit(self, reason: str = QUIT_REASON) -> None:
        """Quit: a running trial is aborted first (its end is recorded), then the file is closed."""
        if self.closed:
            return
        self.cancel_countdown("quit")
        if self.running and self.link_ok:
            self._quit_pending = True
            self.autostart = False
            self.link.send(Abort(reason))
            QTimer.singleShot(10_000, self.finish)  # the loop never answered: close anyway
        else:
            self.finish()

    def finish(self) -> None:
        """End the session: session status into the file, the control process told to quit, file closed.

        A session file created by this session that holds no trial (and no skip or checklist entry) is
        then removed (`app.recording.empty_session`); a resumed one is always kept."""
        if self.closed:
            return
        self.closed = True
        self._timer.stop()
        self._countdown.cancel()
        status, reason = self.model.session_status()
        if not self.link_ok and status == COMPLETED:
            reason = "control process died after the last trial"
        self._notes_timer.stop()
        self.write_notes()
        self.sink.record(SessionEnd(status, reason, self.model.trials_run))
        try:
            if self.link_ok:
                self.link.send(Quit())
            self.link.close()
        finally:
            self.sink.close()
            self.recorder.close()
            self.log.close(f"teleop gui: session file closed ({status})")
        if not self.session.resuming:  # opened and quit without a trial: no empty file left behind
            self.removed_empty = remove_if_empty(self.recorder.path)
            if self.removed_empty:
                self.log.path.unlink(missing_ok=True)  # the log of a session that recorded nothing
        self.exit_code = EXIT_OK if self.model.all_completed() else EXIT_TRIAL_FAILED
        self.finished.emit(self.exit_code)
