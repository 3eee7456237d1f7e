"""Types and constants of the session recording format (DESIGN.md §5, docs/recording_format.md).

Shared by the writer (`recorder.py`) and the reading side (`session_file.py`). The trial loop builds
one flat tuple per tick in the order of `ROW_FIELDS`; nothing here touches a file.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from datetime import datetime

import app
import app.compiled
from app.core.benchtop import REFERENCE_UNITS

FORMAT_NAME = "teleop-session"
FORMAT_VERSION = 1
TRIALS_GROUP = "trials"
EVENTS_DATASET = "events"

TRIAL_STATUSES = ("completed", "aborted", "interrupted")
"""Final statuses a trial can end with; `running` is the status while it is being recorded."""
SESSION_STATUSES = ("running", "completed", "aborted", "interrupted")
RUNNING = "running"


@dataclass(frozen=True)
class Column:
    """One 1 kHz dataset of a trial group: `width` consecutive scalars of a row."""

    name: str
    width: int
    """1 for an (N,) dataset, 3 for an (N, 3) per-digit dataset (heel, lateral toe, medial toe)."""
    kind: str
    """`f8` (float64, fill NaN) or `bool` (HDF5 enum FALSE=0/TRUE=1, fill FALSE)."""
    units: str
    """The dataset's `units` attribute (`display_x` gets `%` or `s` from the trial's x axis,
    `benchtop_reference` the benchtop test's units: `column_units`)."""


COLUMNS: tuple[Column, ...] = (
    Column("time_s", 1, "f8", "s"),
    Column("wrist_angle_deg", 1, "f8", "deg"),
    Column("wrist_desired_deg", 1, "f8", "deg"),
    Column("wrist_torque_cmd_nm", 1, "f8", "N·m"),
    Column("ankle_angle_deg", 1, "f8", "deg"),
    Column("ankle_desired_deg", 1, "f8", "deg"),
    Column("ankle_torque_nm", 1, "f8", "N·m"),
    Column("ankle_torque_desired_nm", 1, "f8", "N·m"),
    Column("digit_angle_deg", 3, "f8", "deg"),
    Column("digit_desired_deg", 3, "f8", "deg"),
    Column("digit_torque_nm", 3, "f8", "N·m"),
    Column("digit_torque_desired_nm", 3, "f8", "N·m"),
    Column("motor_angle_deg", 3, "f8", "deg"),
    Column("motor_angle_cmd_deg", 3, "f8", "deg"),
    Column("gait_phase_pct", 1, "f8", "%"),
    Column("stance_phase_pct", 1, "f8", "%"),
    Column("display_x", 1, "f8", "%"),
    Column("heel_strike", 1, "bool", "bool"),
    Column("in_stance", 1, "bool", "bool"),
    Column("ilc_on", 1, "bool", "bool"),
    Column("haptics_on", 1, "bool", "bool"),
    Column("safe", 1, "bool", "bool"),
    Column("late_s", 1, "f8", "s"),
    Column("benchtop_reference", 1, "f8", "-"),
    Column("benchtop_measured", 1, "f8", "N·m"),
)


def _row_fields() -> tuple[str, ...]:
    names: list[str] = []
    for col in COLUMNS:
        if col.width == 1:
            names.append(col.name)
        else:
            names.extend(f"{col.name}[{i}]" for i in range(col.width))
    return tuple(names)


ROW_FIELDS: tuple[str, ...] = _row_fields()
"""Every scalar of a row, in order: `time_s`, …, `digit_angle_deg[0]`, `[1]`, `[2]`, …, `late_s`."""
ROW_LEN = len(ROW_FIELDS)

COLUMN_OFFSETS: dict[str, int] = {}
"""Index in a row of each dataset's first scalar."""
_offset = 0
for _col in COLUMNS:
    COLUMN_OFFSETS[_col.name] = _offset
    _offset += _col.width
del _offset, _col


def display_units(x_axis: str) -> str:
    """Units of `display_x`: seconds within the window for the time axis, percent otherwise."""
    return "s" if x_axis == "time" else "%"


def reference_units(mode: str) -> str:
    """Units of `benchtop_reference`: the benchtop test's (deg, N·m or kg); `-` in other trials (all NaN)."""
    return REFERENCE_UNITS.get(mode, "-")


def column_units(col: Column, x_axis: str, mode: str) -> str:
    """The `units` attribute a trial's dataset gets (two depend on the trial)."""
    if col.name == "display_x":
        return display_units(x_axis)
    if col.name == "benchtop_reference":
        return reference_units(mode)
    return col.units


def now_iso() -> str:
    """The current local time, ISO 8601 with timezone, to the second."""
    return datetime.now().astimezone().isoformat(timespec="seconds")


@dataclass(frozen=True)
class SessionMeta:
    """The root attributes of a session file (docs/recording_format.md, "Root attributes")."""

    participant: str
    protocol_name: str
    protocol_yaml: str = ""
    protocol_path: str = ""
    backend: str = "sim"
    seed: int = -1
    """Seed of the simulated backend; −1 for hardware."""
    fit_toe_offset_deg: float = 0.0
    fit_height_m: float = 0.0
    wrist_side: str = "right"
    realtime_priority: str = "virtual"
    """What the control loop got: `SCHED_FIFO`, `none: <reason>`, or `virtual`."""
    loop_affinity: str = ""
    """The loop's pinned core (`cpu N`) or `none: <reason>`; empty for a headless run."""
    core_keeper: str = ""
    """`cpu N at SCHED_IDLE` when the loop's core was kept busy during trials, or `none: <reason>`."""
    hot_path: str = field(default_factory=lambda: app.compiled.STATUS[1])
    """Which build of the 1 kHz path ran: compiled by mypyc, or the Python sources and why (same rows)."""
    software_version: str = app.__version__
    start_time: str = field(default_factory=now_iso)
    """ISO 8601 with timezone; also names the file."""

    def root_attrs(self) -> dict[str, object]:
        return {
            "format": FORMAT_NAME,
            "format_version": FORMAT_VERSION,
            "participant": self.participant,
            "protocol_name": self.protocol_name,
            "protocol_path": self.protocol_path,
            "protocol_yaml": self.protocol_yaml,
            "software_version": self.software_version,
            "start_time": self.start_time,
            "backend": self.backend,
            "seed": int(self.seed),
            "fit_toe_offset_deg": float(self.fit_toe_offset_deg),
            "fit_height_m": float(self.fit_height_m),
            "wrist_side": self.wrist_side,
            "realtime_priority": self.realtime_priority,
            "loop_affinity": self.loop_affinity,
            "core_keeper": self.core_keeper,
            "hot_path": self.hot_path,
        }


@dataclass(frozen=True)
class TrialAttrs:
    """The attributes a trial group gets when it starts (the rest are set as it runs and ends)."""

    block: str
    trial: str
    kind: str
    mode: str
    haptics: bool
    posture: str
    x_axis: str
    trajectory: str
    """Trajectory file name or sine label."""
    planned_duration_s: float
    ilc_on_at_s: float | None
    """When iterative learning turns on (s since trial start); None or NaN if never."""
    index: int
    """Order of this trial in the plan."""
    gains_json: str = "{}"
    device_json: str = "{}"
    benchtop_json: str = ""
    """A benchtop test's trajectory as JSON (its segments; `SweepTrajectory.as_record`), else empty."""

    @property
    def key(self) -> str:
        return f"{self.block}/{self.trial}"

    def group_attrs(self) -> dict[str, object]:
        ilc = math.nan if self.ilc_on_at_s is None else float(self.ilc_on_at_s)
        return {
            "block": self.block,
            "trial": self.trial,
            "kind": self.kind,
            "mode": self.mode,
            "haptics": bool(self.haptics),
            "posture": self.posture,
            "x_axis": self.x_axis,
            "trajectory": self.trajectory,
            "planned_duration_s": float(self.planned_duration_s),
            "ilc_on_at_s": ilc,
            "index": int(self.index),
            "gains_json": self.gains_json,
            "device_json": self.device_json,
            "benchtop_json": self.benchtop_json,
        }
