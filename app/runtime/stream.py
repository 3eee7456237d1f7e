"""The record stream of a session run: plans, not callbacks (docs/architecture.md).

Running a plan emits records that every consumer subscribes to — the recorder, the console progress,
the GUI — plus one telemetry row per tick (a flat tuple of floats in the order of
`app/recording/schema.py`). Records are small frozen dataclasses; rows are plain tuples for speed.

A subscriber takes records through `record` and, for each trial, hands back the function that takes
that trial's rows (`rows_for`, called right after `record(TrialStart)`), or None to take no rows: the
loop then makes exactly one call per tick to it, and no subscriber rebinds methods on the fly.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Protocol

from app.protocol.spec import TrialSpec
from app.recording.schema import ColumnDescriptor, descriptor

RowWriter = Callable[[tuple], None]
"""Takes one telemetry row."""


def drop_row(row: tuple) -> None:
    """A row writer that keeps nothing."""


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
    columns: tuple[ColumnDescriptor, ...] = ()
    """The trial's row layout: every column's name, width, kind, units and offset in a row
    (`app.recording.schema.descriptor`)."""


def trial_start(index: int, spec: TrialSpec, t_s: float = 0.0) -> TrialStart:
    """The `TrialStart` of `spec`, with its row layout."""
    return TrialStart(index, spec, t_s, descriptor(spec.x_axis, spec.mode))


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

    def rows_for(self, start: TrialStart) -> RowWriter | None:
        """The function that takes the rows of the trial `start` begins (None: no rows)."""
        ...


class _FanRows:
    def __init__(self, writers: list[RowWriter]) -> None:
        self.writers = writers

    def __call__(self, row: tuple) -> None:
        for w in self.writers:
            w(row)


class Fanout:
    """Sends every record to each subscriber, in order, and each row to every subscriber that takes
    rows (with exactly one, the loop calls that subscriber's writer directly)."""

    def __init__(self, subscribers: list[Subscriber]) -> None:
        self.subscribers = list(subscribers)

    def record(self, rec: Record) -> None:
        for s in self.subscribers:
            s.record(rec)

    def rows_for(self, start: TrialStart) -> RowWriter | None:
        writers = [w for s in self.subscribers if (w := s.rows_for(start)) is not None]
        if not writers:
            return None
        return writers[0] if len(writers) == 1 else _FanRows(writers)
