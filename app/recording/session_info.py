"""What `app.recording.reader` returns: a session's and its trials' metadata, a trial's rows, its events.

Plain frozen values: nothing here opens a file. Field meanings follow docs/recording_format.md.
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import NamedTuple

import numpy as np


def as_int(value: object, default: int) -> int:
    """`int(value)`, or `default` for what is not a number (an attribute of the wrong type)."""
    try:
        return int(value)  # type: ignore[call-overload]
    except (TypeError, ValueError):
        return default


def counting_run(statuses: Sequence[str], chosen: Sequence[bool] = ()) -> int:
    """Which run of one block/trial counts, given its runs' statuses in recording order: the last run
    the experimenter chose (`chosen`), else the last completed one, else the last one (-1: no runs).

    The one rule for the GUI's session tree, `teleop analyze` (`SessionInfo.counted`) and resume."""
    for i in range(len(chosen) - 1, -1, -1):
        if i < len(statuses) and chosen[i]:
            return i
    for i in range(len(statuses) - 1, -1, -1):
        if statuses[i] == "completed":
            return i
    return len(statuses) - 1


@dataclass(frozen=True)
class TrialInfo:
    """One trial group as recorded: its attributes, committed counts and event counts (no 1 kHz data)."""

    group: str
    """Full HDF5 path, e.g. `/trials/003_walking-training__passive`."""
    number: int
    """The group's sequence number NNN (recording order)."""
    block: str
    trial: str
    status: str
    """completed | aborted | interrupted, or running while its writer is alive (a `TrialStatus`)."""
    recorded_status: str = ""
    """The `status` attribute as stored (`running` after a crash)."""
    reason: str = ""
    """Why it was aborted or interrupted (for a crashed trial: that the recorder stopped)."""
    n_rows: int = 0
    """Committed rows; rows beyond this (only after a crash) are not part of the recording."""
    n_events: int = 0
    """Committed events."""
    index: int = -1
    """Order of the trial in the plan."""
    kind: str = ""
    mode: str = ""
    haptics: bool = False
    posture: str = ""
    x_axis: str = ""
    trajectory: str = ""
    planned_duration_s: float = math.nan
    duration_s: float = math.nan
    ilc_on_at_s: float = math.nan
    late_ticks: int = 0
    benchtop_json: str = ""
    """A benchtop test's trajectory as JSON, empty in every other trial."""
    datasets: tuple[str, ...] = ()
    """Names of the group's datasets, sorted."""
    event_counts: Mapping[str, int] = field(default_factory=dict)
    """Number of committed events of each kind."""
    chosen: bool = False
    """The experimenter chose this run as the one that counts (attribute `chosen`)."""
    bad_reason: str = ""
    """Marked bad by the experimenter, and why (attribute `bad_reason`; empty: not marked)."""
    notes: str = ""

    @property
    def name(self) -> str:
        """The group's name under /trials, e.g. `003_walking-training__passive`."""
        return self.group.rsplit("/", 1)[-1]

    @property
    def key(self) -> str:
        return f"{self.block}/{self.trial}"

    @property
    def safety_event_count(self) -> int:
        return sum(n for kind, n in self.event_counts.items() if kind.startswith("safety:"))


@dataclass(frozen=True)
class SessionInfo:
    """A session file's root attributes and all its trial groups in recording order."""

    path: str
    attrs: Mapping[str, object]
    session_status: str
    """As stored, except `running` with no live writer is reported as `interrupted`."""
    writer_alive: bool
    trials: tuple[TrialInfo, ...]

    def _text(self, name: str) -> str:
        return str(self.attrs.get(name, ""))

    @property
    def participant(self) -> str:
        return self._text("participant")

    @property
    def protocol_name(self) -> str:
        return self._text("protocol_name")

    @property
    def protocol_yaml(self) -> str:
        return self._text("protocol_yaml")

    @property
    def software_version(self) -> str:
        return self._text("software_version")

    @property
    def start_time(self) -> str:
        return self._text("start_time")

    @property
    def backend(self) -> str:
        return self._text("backend")

    @property
    def realtime_priority(self) -> str:
        return self._text("realtime_priority")

    @property
    def seed(self) -> int:
        return as_int(self.attrs.get("seed", -1), -1)

    @property
    def format_version(self) -> int:
        return as_int(self.attrs.get("format_version", -1), -1)

    def latest(self, key: str) -> TrialInfo | None:
        """The group recorded last for `block/trial` (not necessarily the one that counts)."""
        found = None
        for t in self.trials:
            if t.key == key:
                found = t
        return found

    def runs(self, key: str) -> tuple[TrialInfo, ...]:
        """Every group of `block/trial`, in recording order."""
        return tuple(t for t in self.trials if t.key == key)

    def counting(self) -> dict[str, TrialInfo]:
        """block/trial -> the run that counts (`counting_run`)."""
        by_key: dict[str, list[TrialInfo]] = {}
        for t in self.trials:
            by_key.setdefault(t.key, []).append(t)
        return {k: runs[counting_run([r.status for r in runs], [r.chosen for r in runs])]
                for k, runs in by_key.items()}

    @property
    def counted(self) -> tuple[TrialInfo, ...]:
        """The trials that count, in recording order: per block/trial the run `counting_run` picks
        (the one the experimenter chose, else the last completed, else the last)."""
        counts = self.counting()
        return tuple(t for t in self.trials if counts[t.key] is t)

    @property
    def superseded_groups(self) -> tuple[str, ...]:
        """Names of the groups of a block/trial that do not count (another run does; not analysed)."""
        counts = self.counting()
        return tuple(t.name for t in self.trials if counts[t.key] is not t)

    @property
    def late_ticks(self) -> int:
        """Late ticks over the trials that count."""
        return sum(t.late_ticks for t in self.counted)

    @property
    def safety_events(self) -> dict[str, int]:
        """Safety events by kind over the trials that count."""
        total: Counter[str] = Counter()
        for t in self.counted:
            for kind, n in t.event_counts.items():
                if kind.startswith("safety:"):
                    total[kind] += n
        return dict(sorted(total.items()))


@dataclass(frozen=True)
class TrialSignals:
    """Committed 1 kHz rows of one trial from `start_row` to the end: float64 or bool arrays."""

    start_row: int
    first_time_s: float
    """`time_s` of the trial's first row (NaN if the trial holds no rows)."""
    last_time_s: float
    """`time_s` of the trial's last committed row: the end of what the trial holds."""
    time_s: np.ndarray
    signals: dict[str, np.ndarray]
    """Dataset name → (N,) or (N, 3) array, for each name asked for (and each optional one present)."""

    @property
    def recorded_s(self) -> float:
        return 0.0 if not math.isfinite(self.first_time_s) else self.last_time_s - self.first_time_s

    def __getitem__(self, name: str) -> np.ndarray:
        return self.time_s if name == "time_s" else self.signals[name]


class Event(NamedTuple):
    """One row of a trial's `events` table."""

    t_s: float
    kind: str
    detail: str
