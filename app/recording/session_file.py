"""Reading side of a session file: list trials and their statuses, find where to resume.

A trial group still marked `running` whose writer is gone (crash, kill -9, power loss) is reported
as `interrupted`. Only the first `n_rows` rows of a trial are committed (docs/recording_format.md,
"Crash safety"); `read_trial` returns exactly those.
"""

from __future__ import annotations

import os
import re
import socket
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path

import h5py
import numpy as np

from app.recording.records import (
    EVENTS_DATASET,
    FORMAT_NAME,
    FORMAT_VERSION,
    RUNNING,
    TRIALS_GROUP,
)
from app.recording.schema import COLUMNS

_GROUP_RE = re.compile(r"^(\d{3,})_")


class SessionFileError(Exception):
    """A path that is not a readable session file; the message says what is wrong and what to do."""


# ---- who is writing ---------------------------------------------------------------------------


def _proc_start_ticks(pid: int) -> str:
    """Start time of a process in clock ticks since boot (Linux), '' where unknown."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return ""
    fields = stat[stat.rfind(")") + 2 :].split()
    return fields[19] if len(fields) > 19 else ""


def writer_identity() -> str:
    """`host pid start` of this process, stored in the root attribute `writer` while recording."""
    pid = os.getpid()
    return f"{socket.gethostname()} {pid} {_proc_start_ticks(pid)}".strip()


def writer_alive(identity: str) -> bool:
    """Whether the process named by a `writer` attribute still runs (on this host; other hosts: no)."""
    parts = identity.split()
    if len(parts) < 2 or parts[0] != socket.gethostname() or not parts[1].isdigit():
        return False
    pid = int(parts[1])
    if pid == os.getpid():
        return True
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except FileNotFoundError:
        return False
    except OSError:
        try:
            os.kill(pid, 0)
        except ProcessLookupError:
            return False
        except PermissionError:
            return True
        return True
    if stat[stat.rfind(")") + 2 :].split()[:1] in (["Z"], ["X"]):
        return False  # a zombie has stopped writing
    return len(parts) < 3 or parts[2] == _proc_start_ticks(pid)


# ---- what is in the file ------------------------------------------------------------------------


@dataclass(frozen=True)
class TrialInfo:
    """One trial group as recorded."""

    group: str
    """Full HDF5 path, e.g. `/trials/003_walking-training__passive`."""
    number: int
    """The group's sequence number NNN (recording order)."""
    index: int
    """Order of the trial in the plan."""
    block: str
    trial: str
    status: str
    """completed | aborted | interrupted, or running while its writer is alive."""
    recorded_status: str
    """The `status` attribute as stored (`running` after a crash)."""
    reason: str
    n_rows: int
    """Committed rows; rows beyond this (only after a crash) are not part of the recording."""
    duration_s: float
    planned_duration_s: float

    @property
    def key(self) -> str:
        return f"{self.block}/{self.trial}"


@dataclass(frozen=True)
class SessionInfo:
    """A session file's root attributes and its trials in recording order."""

    path: str
    attrs: Mapping[str, object]
    session_status: str
    """As stored, except `running` with no live writer is reported as `interrupted`."""
    writer_alive: bool
    trials: tuple[TrialInfo, ...]

    @property
    def participant(self) -> str:
        return str(self.attrs.get("participant", ""))

    @property
    def protocol_name(self) -> str:
        return str(self.attrs.get("protocol_name", ""))

    @property
    def protocol_yaml(self) -> str:
        return str(self.attrs.get("protocol_yaml", ""))

    def latest(self, key: str) -> TrialInfo | None:
        """The group that counts for `block/trial`: the last one recorded."""
        found = None
        for t in self.trials:
            if t.key == key:
                found = t
        return found


def _attr(obj: h5py.HLObject, name: str, default: object) -> object:
    value = obj.attrs.get(name, default)
    if isinstance(value, bytes):
        return value.decode("utf-8", "replace")
    if isinstance(value, np.generic):
        return value.item()
    return value


def _open(path: str | os.PathLike[str]) -> h5py.File:
    p = Path(path)
    if not p.exists():
        raise SessionFileError(f"{p}: no such file; give the path of a session file (.h5) that `teleop run` wrote")
    if p.is_dir():
        raise SessionFileError(f"{p}: is a folder; give the path of one session file (.h5) inside it")
    if not h5py.is_hdf5(p):
        raise SessionFileError(
            f"{p}: not an HDF5 file (no HDF5 signature); give a session file written by `teleop run`"
        )
    try:
        f = h5py.File(p, "r", locking=False)  # the recorder holds no lock either (recorder.py)
    except OSError as exc:
        raise SessionFileError(f"{p}: HDF5 file cannot be opened ({exc}); it may be damaged") from exc
    fmt = _attr(f, "format", None)
    if fmt != FORMAT_NAME:
        f.close()
        what = "has no root attribute 'format'" if fmt is None else f"has format {fmt!r}"
        raise SessionFileError(f"{p}: an HDF5 file but not a session recording ({what}, expected {FORMAT_NAME!r})")
    version = _attr(f, "format_version", None)
    if not isinstance(version, int) or version > FORMAT_VERSION:
        f.close()
        raise SessionFileError(
            f"{p}: session format version {version!r} is not supported by this software (reads up to "
            f"{FORMAT_VERSION}); update the software"
        )
    return f


def group_number(name: str) -> int:
    """NNN of a trial group name `NNN_<block>__<trial>`, −1 if the name has no number."""
    m = _GROUP_RE.match(name)
    return int(m.group(1)) if m else -1


def _trial_info(g: h5py.Group, alive: bool) -> TrialInfo:
    recorded = str(_attr(g, "status", RUNNING))
    status = "interrupted" if recorded == RUNNING and not alive else recorded
    reason = str(_attr(g, "reason", ""))
    if status == "interrupted" and recorded == RUNNING and not reason:
        reason = "the recorder stopped without ending the trial (crash, kill or power loss)"
    return TrialInfo(
        group=g.name,
        number=group_number(g.name.rsplit("/", 1)[-1]),
        index=int(_attr(g, "index", -1)),  # type: ignore[arg-type]
        block=str(_attr(g, "block", "")),
        trial=str(_attr(g, "trial", "")),
        status=status,
        recorded_status=recorded,
        reason=reason,
        n_rows=int(_attr(g, "n_rows", 0)),  # type: ignore[arg-type]
        duration_s=float(_attr(g, "duration_s", float("nan"))),  # type: ignore[arg-type]
        planned_duration_s=float(_attr(g, "planned_duration_s", float("nan"))),  # type: ignore[arg-type]
    )


def read_session(path: str | os.PathLike[str]) -> SessionInfo:
    """Root attributes and trials (in recording order) of a session file.

    Raises SessionFileError for a missing path, a file that is not HDF5, or HDF5 not in our format —
    and for a file caught in the middle of a block write by its (live) recorder: read it again.
    """
    with _open(path) as f:
        try:
            attrs = {k: _attr(f, k, None) for k in f.attrs}
            alive = writer_alive(str(attrs.get("writer", "")))
            trials_group = f.get(TRIALS_GROUP)
            names = sorted(trials_group.keys(), key=lambda n: (group_number(n), n)) if trials_group else []
            trials = tuple(_trial_info(trials_group[n], alive) for n in names)  # type: ignore[index]
        except (RuntimeError, OSError, KeyError) as err:  # h5py's errors for metadata being rewritten
            raise SessionFileError(f"{path}: could not be read while it is being written ({err}); "
                                   "try again in a moment") from None
    status = str(attrs.get("session_status", RUNNING))
    if status == RUNNING and not alive:
        status = "interrupted"
    return SessionInfo(str(path), attrs, status, alive, trials)


def resume_point(info: SessionInfo, plan_keys: Sequence[str]) -> int:
    """Index into the plan of the first trial whose latest group is not `completed`.

    `plan_keys` are the plan's `block/trial` keys in order; returns len(plan_keys) when every trial is
    completed. An interrupted or aborted trial is re-run from its start (DESIGN.md §3, checkpoints).
    """
    latest: dict[str, str] = {}
    for t in info.trials:
        latest[t.key] = t.status
    for i, key in enumerate(plan_keys):
        if latest.get(key) != "completed":
            return i
    return len(plan_keys)


def read_trial(
    path: str | os.PathLike[str], group: str
) -> tuple[dict[str, np.ndarray], list[tuple[float, str, str]]]:
    """The committed rows of one trial group as {dataset name: array}, and its events (t_s, kind, detail)."""
    with _open(path) as f:
        if group not in f:
            raise SessionFileError(f"{path}: no trial group {group!r}; read_session lists the groups")
        g = f[group]
        n = int(_attr(g, "n_rows", 0))  # type: ignore[arg-type]
        data = {c.name: g[c.name][:n] for c in COLUMNS if c.name in g}
        n_events = int(_attr(g, "n_events", 0))  # type: ignore[arg-type]
        table = g[EVENTS_DATASET][:n_events] if EVENTS_DATASET in g else []
    events = [(float(t), _text(kind), _text(detail)) for t, kind, detail in table]
    return data, events


def _text(value: object) -> str:
    return value.decode("utf-8", "replace") if isinstance(value, bytes) else str(value)
