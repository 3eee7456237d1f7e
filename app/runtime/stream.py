"""The record stream of a session run (DESIGN.md §3, "plans, not callbacks").

Running a plan emits records that every consumer subscribes to — the recorder, the console progress,
the GUI — plus one telemetry row per tick (a flat tuple in `ROW_FIELDS` order, see
`app/recording/recorder.py`). Records are small frozen dataclasses; rows are plain tuples for speed.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Protocol

from app.protocol.spec import TrialSpec


@dataclass(frozen=True)
class SessionStart:
    participant: str
    protocol_name: str
    protocol_path: str
    n_trials: int
    start_time: str
    backend: str
    seed: int


@dataclass(frozen=True)
class TrialStart:
    index: int
    spec: TrialSpec
    t_s: float = 0.0


@dataclass(frozen=True)
class IlcOn:
    index: int
    t_s: float


@dataclass(frozen=True)
class HeelStrike:
    index: int
    t_s: float
    stride_s: float


@dataclass(frozen=True)
class Safety:
    index: int
    t_s: float
    kind: str
    detail: str


@dataclass(frozen=True)
class Progress:
    """Emitted once per simulated second: what a progress bar needs."""

    index: int
    t_s: float
    duration_s: float


@dataclass(frozen=True)
class TrialEnd:
    index: int
    spec: TrialSpec
    status: str
    """completed | aborted | interrupted"""
    reason: str
    duration_s: float
    late_ticks: int
    n_ticks: int
    notes: str = ""


@dataclass(frozen=True)
class SessionEnd:
    status: str
    reason: str = ""
    trials_run: int = 0
    extra: dict = field(default_factory=dict)


Record = SessionStart | TrialStart | IlcOn | HeelStrike | Safety | Progress | TrialEnd | SessionEnd


class Subscriber(Protocol):
    def record(self, rec: Record) -> None: ...

    def row(self, row: tuple) -> None: ...


class Fanout:
    """Sends every record and row to each subscriber, in order."""

    def __init__(self, subscribers: list[Subscriber]) -> None:
        self.subscribers = list(subscribers)
        self._bind_rows()

    def _bind_rows(self) -> None:
        """Rows go only to subscribers that take them (`takes_rows`, default True), through the row
        function each has now; with exactly one, `row` is that function itself (one call per tick)."""
        fns = [s.row for s in self.subscribers if getattr(s, "takes_rows", True)]
        self._row_fns = fns
        if len(fns) == 1:
            self.row = fns[0]  # type: ignore[method-assign]
        else:
            self.__dict__.pop("row", None)

    def record(self, rec: Record) -> None:
        for s in self.subscribers:
            s.record(rec)
        if isinstance(rec, (TrialStart, TrialEnd, SessionEnd)):  # where subscribers rebind their row
            self._bind_rows()

    def row(self, row: tuple) -> None:
        for f in self._row_fns:
            f(row)
