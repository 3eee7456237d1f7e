"""The experimenter's commands between trials and during one (a mixin of `SessionRunner`).

Abort acts at once: the ramp out starts when it is sent (`abort_now`) and the reason, asked
afterwards, is attached to the trial (`set_abort_reason`: to its TrialEnd if it has not ended yet,
else to its recording). An E-STOP latches (`app.runtime.control.latch.EStopLatch`): no trial
starts until `rearm()`.
"""

from __future__ import annotations

from app.runtime.control.api import Abort, EStop, Rearm
from app.ui.session_model import ABORTED

ABORT_NO_REASON = "aborted by the experimenter (no reason given)"
"""The reason an abort is sent with; replaced by the one the experimenter gives afterwards."""


class RunnerCommands:
    """Needs the runner's link, model, plan, sink, signals and `cancel_countdown`."""

    def abort_now(self) -> int | None:
        """Abort at once, the reason to follow (`set_abort_reason`): the ramp out starts now.

        Returns the index of the trial being stopped; None when none ran (a countdown is cancelled)."""
        if self.cancel_countdown("aborted before it started"):
            return None
        if not self.running or not self.link_ok:
            return None
        i = self.model.running
        self.link.send(Abort(ABORT_NO_REASON))
        self.message.emit(f"abort sent: {self.plan.trials[i].key} is ramping out")
        return i

    def set_abort_reason(self, index: int, reason: str) -> None:
        """The experimenter's reason for an abort already sent: on its TrialEnd, or into its recording."""
        reason = reason.strip()
        if not reason:
            return
        t = self.model.trials[index]
        if self.model.running == index:
            self._reasons[index] = reason
        elif t.status == ABORTED and t.reason == ABORT_NO_REASON:
            t.reason = reason
            self.sink.annotate(index, {"reason": reason})
            self.changed.emit()
        self.message.emit(f"abort reason saved with {t.spec.key}: {reason}")

    def abort(self, reason: str) -> bool:
        """Abort the running trial with the experimenter's reason (required)."""
        reason = reason.strip()
        if not reason:
            raise ValueError("an abort needs a reason; say why the trial was stopped")
        if not self.running or not self.link_ok:
            return False
        self.link.send(Abort(reason))
        self.message.emit(f"abort sent: {reason}")
        return True

    def estop(self) -> None:
        """E-STOP: always sent, trial or not, and latched until `rearm`; pilot mode stops after it."""
        self.autostart = False
        self.cancel_countdown("E-STOP")
        if self.link_ok and not self.closed:
            self.link.send(EStop())
        else:
            self.link.latched = True
        self.message.emit("E-STOP sent — the rig goes to its safe state" if self.link_ok else
                          "E-STOP: the control process is gone; its watchdog already holds the safe state")
        self.latch_changed.emit(True)
        self.changed.emit()

    def rearm(self) -> bool:
        """Clear the E-STOP latch (the experimenter confirmed it is safe); False if it was not set."""
        if not self.latched:
            return False
        self.link.send(Rearm())
        self.message.emit("re-armed after the E-STOP: Space starts the next trial")
        self.latch_changed.emit(False)
        self.changed.emit()
        return True

    def skip(self) -> None:
        if self.counting is not None:
            return
        i = self.model.skip()
        if i is not None:
            self._record_skips()
            why = self.model.trials[i].skip_reason
            self.message.emit(f"skipped {self.plan.trials[i].key}" + (f" ({why})" if why else
                              " — select it and type the reason in Notes; it is saved in the file"))
            self.changed.emit()

    def repeat(self) -> None:
        if self.counting is not None:
            return
        i = self.model.repeat()
        if i is not None:
            self.message.emit(f"{self.plan.trials[i].key} selected to run again (a new recording)")
            self.changed.emit()

    def select(self, index: int) -> None:
        if not self.running and self.counting is None:
            self.model.select(index)
            self.changed.emit()
