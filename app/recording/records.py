"""Types and constants of the session recording format (docs/recording_format.md): the file's root
attributes, a trial group's attributes, the format's name and version. The 1 kHz columns are in
`app/recording/schema.py`. Shared by the writer and the reader; nothing here touches a file.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from datetime import datetime

import app
from app.core.vocabulary import FINAL_TRIAL_STATUSES, TrialStatus
from app.core.vocabulary import SESSION_STATUSES as _SESSION_STATUSES

FORMAT_NAME = "teleop-session"
FORMAT_VERSION = 3
"""3: as 2, and a trial may store sensor columns as the rig's int32 counts (`scale_factor` or
`counts_per_unit`, `add_offset`; app/recording/packing.py) and a column equal to another by
construction as a hard link to it (`display_x`); 2: chunks compressed (gzip + shuffle), flags as uint8,
fill-only chunks not stored; 1: uncompressed, flags as an HDF5 enum (bool). The reader reads all three."""
FORMAT_VERSIONS = (1, 2, 3)
TRIALS_GROUP = "trials"
EVENTS_DATASET = "events"

# HDF5 attributes take plain `str` (numpy turns a str subclass into a fixed-width unicode array)
TRIAL_STATUSES: tuple[str, ...] = tuple(str(s) for s in FINAL_TRIAL_STATUSES)
"""Final statuses a trial can end with; `running` is the status while it is being recorded."""
SESSION_STATUSES: tuple[str, ...] = tuple(str(s) for s in _SESSION_STATUSES)
RUNNING: str = str(TrialStatus.RUNNING)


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
    hot_path: str = ""
    """Which build of the 1 kHz path ran: compiled by mypyc, or the Python sources and why (same rows);
    the caller passes `app.compiled.STATUS[1]`."""
    rig_path: str = ""
    """The rig file used (`--rig`), empty for the built-in simulated rig."""
    rig_yaml: str = ""
    """That rig file's full text."""
    rig_sim_json: str = ""
    """A simulated rig file's `sim:` section, the parameters put on top of the participant's, as JSON
    {group: {field: value}}; empty without one (app/devices/rig_sim.py)."""
    participant_model_json: str = ""
    """The simulated participant: the parameters its seed drew and what it had learned at the start
    (JSON, app/runtime/participant_model.py); empty for hardware."""
    software_version: str = app.__version__
    start_time: str = field(default_factory=now_iso)
    """ISO 8601 with timezone; also names the file."""
    session_info: dict[str, str] = field(default_factory=dict)
    """The protocol's `session_info:` fields as given (`teleop run --info key=value`, the start dialog)."""

    def root_attrs(self) -> dict[str, object]:
        attrs: dict[str, object] = {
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
            "rig_path": self.rig_path,
            "rig_yaml": self.rig_yaml,
            "rig_sim_json": self.rig_sim_json,
            "participant_model_json": self.participant_model_json,
        }
        attrs["session_info_json"] = json.dumps(self.session_info, sort_keys=True)
        attrs.update({f"info_{k}": str(v) for k, v in self.session_info.items()})
        return attrs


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
    trajectory_json: str = ""
    """The trajectory's contents as JSON: a table's `name`, `x_axis`, `pct`, `wrist_deg` and `source`
    (the CSV's comment header), a sine's parameters; empty if unknown."""

    @property
    def key(self) -> str:
        return f"{self.block}/{self.trial}"

    def group_attrs(self) -> dict[str, object]:
        ilc = math.nan if self.ilc_on_at_s is None else float(self.ilc_on_at_s)
        return {
            "block": self.block,
            "trial": self.trial,
            "kind": str(self.kind),
            "mode": str(self.mode),
            "haptics": bool(self.haptics),
            "posture": str(self.posture),
            "x_axis": str(self.x_axis),
            "trajectory": self.trajectory,
            "planned_duration_s": float(self.planned_duration_s),
            "ilc_on_at_s": ilc,
            "index": int(self.index),
            "gains_json": self.gains_json,
            "device_json": self.device_json,
            "benchtop_json": self.benchtop_json,
            "trajectory_json": self.trajectory_json,
        }
