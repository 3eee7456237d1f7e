"""The participants file of a data folder (`participants.json`): per participant, the wrist the
exoskeleton is on and the prosthetist's fit, as last entered — so the next session of the same
participant starts with them (the start dialog fills them in; the experimenter still sees and can
change them).

    {"P03": {"wrist_side": "left", "toe_offset_deg": 2.5, "height_m": 0.12, "updated": "2026-…"}}

A missing or unreadable file is an empty one (nothing is filled in); writing replaces the file
atomically (a temporary file, then rename), so a crash never leaves half a file.
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass
from datetime import UTC, datetime
from pathlib import Path

FILE_NAME = "participants.json"
WRIST_SIDES = ("left", "right")


@dataclass(frozen=True)
class Remembered:
    wrist_side: str
    toe_offset_deg: float
    height_m: float
    updated: str


def _read(folder: str | os.PathLike[str]) -> dict[str, dict[str, object]]:
    try:
        data = json.loads((Path(folder) / FILE_NAME).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return {}
    return data if isinstance(data, dict) else {}


def recall(folder: str | os.PathLike[str], participant: str) -> Remembered | None:
    """What was entered for `participant` last time in `folder`, or None (unknown, or a damaged entry)."""
    entry = _read(folder).get(participant)
    if not isinstance(entry, dict):
        return None
    try:
        side = str(entry["wrist_side"])
        toe, height = float(entry["toe_offset_deg"]), float(entry["height_m"])  # type: ignore[arg-type]
    except (KeyError, TypeError, ValueError):
        return None
    if side not in WRIST_SIDES or not (math.isfinite(toe) and math.isfinite(height)):
        return None
    return Remembered(side, toe, height, str(entry.get("updated", "")))


def remember(folder: str | os.PathLike[str], participant: str, wrist_side: str, toe_offset_deg: float,
             height_m: float) -> None:
    """Store the participant's wrist side and fit (creating the file; other participants are kept)."""
    data = _read(folder)
    data[participant] = {"wrist_side": wrist_side, "toe_offset_deg": float(toe_offset_deg),
                         "height_m": float(height_m),
                         "updated": datetime.now(UTC).isoformat(timespec="seconds")}
    path = Path(folder) / FILE_NAME
    tmp = path.with_name(f".{FILE_NAME}.tmp")
    tmp.write_text(json.dumps(data, indent=1, sort_keys=True) + "\n", encoding="utf-8")
    os.replace(tmp, path)
