"""The session files already in a data folder: which ones belong to a participant and a protocol.

Used before a new session starts (the GUI warns when the participant already has a session of the
same protocol there: a resume may be what was meant). Reads only root attributes; files that are not
session recordings (or cannot be read now) are passed over.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from pathlib import Path

from app.recording.compact import is_temp
from app.recording.reader import SessionFileError, read_session


@dataclass(frozen=True)
class Earlier:
    path: str
    start_time: str
    status: str
    trials: int


def sessions_of(folder: str | os.PathLike[str], participant: str, protocol_name: str,
                exclude: str | os.PathLike[str] | None = None) -> list[Earlier]:
    """The session files in `folder` (not in subfolders) of `participant` with `protocol_name`, oldest first."""
    p = Path(folder)
    if not p.is_dir():
        return []
    skip = Path(exclude).resolve() if exclude else None
    found = []
    for f in sorted(p.glob("*.h5")):
        if (skip is not None and f.resolve() == skip) or is_temp(f):  # a compaction's copy is no session
            continue
        try:
            info = read_session(f)
        except (SessionFileError, OSError):
            continue
        if info.participant == participant and info.protocol_name == protocol_name:
            found.append(Earlier(str(f), info.start_time, info.session_status, len(info.trials)))
    return sorted(found, key=lambda e: e.start_time)


def duplicate_warning(earlier: list[Earlier], participant: str, protocol_name: str) -> str:
    """One line for the window (empty when there is nothing to warn about)."""
    if not earlier:
        return ""
    last = earlier[-1]
    n = len(earlier)
    return (f"{participant} already has {n} session{'' if n == 1 else 's'} of protocol {protocol_name} in this "
            f"folder — the latest {Path(last.path).name} ({last.status}, {last.trials} trial group"
            f"{'' if last.trials == 1 else 's'}); to continue it instead: teleop gui --resume {last.path}")
