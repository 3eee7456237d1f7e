"""The session as the experimenter sees it: the plan's trials with their state and the next one to run.

A plain state machine (no Qt): the experimenter window draws it, the runner drives it from the record
stream. Trial states:

    pending ──start──> running ──TrialEnd──> completed | aborted | interrupted
    pending ──skip───> skipped   (nothing is recorded; Start on a skipped trial runs it)

Any finished trial can be run again (Repeat, or Start on it): the recording gets a new group for it,
and every run is kept. The run that counts is chosen by `counting_run` (app/recording/session_info.py,
the rule `teleop analyze` uses): the one the experimenter chose, else the last completed, else the
last; the trial's `counted_status` (and so the session's end status) is that run's. After a trial completes the
selection moves to the next trial not yet completed (wrapping round to skipped ones); after an abort
or interruption it stays on the trial, so Start re-runs it (the `teleop run --resume` rule: re-run
from its start, never midway).
"""

from __future__ import annotations

from dataclasses import dataclass, field

from app.protocol.spec import Plan, TrialSpec
from app.recording.session_info import counting_run

PENDING, RUNNING, COMPLETED, ABORTED, INTERRUPTED, SKIPPED = (
    "pending", "running", "completed", "aborted", "interrupted", "skipped")
FINISHED = (COMPLETED, ABORTED, INTERRUPTED)


@dataclass
class TrialState:
    index: int
    spec: TrialSpec
    status: str = PENDING
    reason: str = ""
    runs: int = 0
    """How many times this trial was started in this GUI session."""
    notes: str = ""
    """The notes saved with its latest run."""
    history: list[str] = field(default_factory=list)
    """The statuses of its recorded runs, in recording order (a resumed file: from the file)."""
    chosen: list[bool] = field(default_factory=list)
    """Per run: the experimenter chose it to count."""
    skip_reason: str = ""

    @property
    def counting(self) -> int:
        """Index into `history` of the run that counts (-1: never recorded)."""
        return counting_run(self.history, self.chosen)

    @property
    def counted_status(self) -> str:
        """The status of the run that counts; `status` while no run is recorded (pending, skipped, running)."""
        k = self.counting
        return self.history[k] if k >= 0 and self.status != RUNNING else self.status


class SessionModel:
    """Trial states, the selection (next trial to run) and the running trial of one session."""

    def __init__(self, plan: Plan, recorded: dict[str, tuple[str, str]] | None = None,
                 selected: int | None = 0) -> None:
        """`recorded`: {block/trial: (status, reason)} of the latest groups of a resumed session file."""
        self.plan = plan
        self.trials = [TrialState(i, spec) for i, spec in enumerate(plan.trials)]
        for t in self.trials:
            if recorded and t.spec.key in recorded:
                t.status, t.reason = recorded[t.spec.key]
                t.history, t.chosen = [t.status], [False]
        self.selected: int | None = selected if plan.trials else None
        self.running: int | None = None
        self.last_finished: int | None = None
        self.trials_run = 0

    # ---- queries ---------------------------------------------------------------------------------
    def blocks(self) -> list[tuple[str, list[int]]]:
        """Blocks in plan order with the indices of their trials."""
        out: list[tuple[str, list[int]]] = []
        for t in self.trials:
            if not out or out[-1][0] != t.spec.block:
                out.append((t.spec.block, []))
            out[-1][1].append(t.index)
        return out

    @property
    def can_start(self) -> bool:
        return self.running is None and self.selected is not None

    @property
    def can_repeat(self) -> bool:
        return self.running is None and self.last_finished is not None

    @property
    def can_skip(self) -> bool:
        return self.running is None and self.selected is not None

    def next_not_completed(self, after: int) -> int | None:
        """The first trial after `after` that is not completed, else the first before it, else None."""
        for t in (*self.trials[after + 1:], *self.trials[:after]):
            if t.counted_status != COMPLETED:
                return t.index
        return None

    def all_completed(self) -> bool:
        return all(t.counted_status == COMPLETED for t in self.trials)

    def session_status(self) -> tuple[str, str]:
        """(status, reason) for the session's end: completed only if every trial's latest run completed."""
        if self.all_completed():
            return COMPLETED, ""
        if any(t.counted_status == INTERRUPTED for t in self.trials):
            return INTERRUPTED, "a trial was interrupted"
        left = [t.spec.key for t in self.trials if t.counted_status != COMPLETED]
        return ABORTED, f"{len(left)} trial(s) not completed: {', '.join(left[:5])}" + (" …" if len(left) > 5 else "")

    # ---- transitions -----------------------------------------------------------------------------
    def select(self, index: int | None) -> None:
        if index is not None and not 0 <= index < len(self.trials):
            raise IndexError(f"trial index {index} out of range 0..{len(self.trials) - 1}")
        self.selected = index

    def trial_started(self, index: int) -> None:
        t = self.trials[index]
        t.status, t.reason = RUNNING, ""
        t.runs += 1
        self.running = index
        self.selected = index
        self.trials_run += 1

    def trial_ended(self, index: int, status: str, reason: str, notes: str = "") -> None:
        t = self.trials[index]
        t.status, t.reason = status, reason
        t.history.append(status)
        t.chosen.append(False)
        if notes:
            t.notes = notes
        if self.running == index:
            self.running = None
        self.last_finished = index
        self.selected = self.next_not_completed(index) if status == COMPLETED else index

    def skip(self) -> int | None:
        """Mark the selected trial skipped and select the next not completed; returns the skipped index."""
        if not self.can_skip:
            return None
        i = self.selected
        assert i is not None
        if self.trials[i].status in (PENDING, SKIPPED):
            self.trials[i].status = SKIPPED
            self.trials[i].skip_reason = self.trials[i].notes
        self.selected = self.next_not_completed(i)
        return i

    def choose(self, index: int, run: int) -> None:
        """The experimenter's choice: run `run` (index into the trial's history) counts."""
        t = self.trials[index]
        if not 0 <= run < len(t.history):
            raise IndexError(f"trial {t.spec.key} has runs 0..{len(t.history) - 1}, not {run}")
        t.chosen = [k == run for k in range(len(t.history))]

    def skipped(self) -> list[dict[str, str]]:
        """The trials skipped and not run since, with the reason (root attribute `skipped_json`)."""
        return [{"trial": t.spec.key, "reason": t.skip_reason or "no reason given"}
                for t in self.trials if t.status == SKIPPED]

    def repeat(self) -> int | None:
        """Select the most recently finished trial to run it again."""
        if not self.can_repeat:
            return None
        self.selected = self.last_finished
        return self.selected
