"""The one reader of session files (docs/recording_format.md): used by resume, the GUI and the analysis.

- `read_session(path)`: the root attributes and every trial group in recording order (`SessionInfo`,
  `TrialInfo`: attributes, committed row count, event counts). A group still marked `running` whose
  writer is gone (crash, kill -9, power loss) is reported as `interrupted`, and so is the session.
- `resume_point(info, plan_keys)`: where `teleop run --resume` continues.
- `read_signals(path, trial, names, last_s=...)`: a trial's committed 1 kHz rows (optionally only its
  last seconds); `read_events(path, trial)`: its committed events; `read_trial`: both, every dataset.
- `writer_identity()` / `writer_alive(identity)`: who records a file, and whether that process lives
  (from `liveness.py`); the returned types are in `session_info.py`. Import them all from here.

Only the first `n_rows` rows and `n_events` events of a trial are part of the recording ("Crash
safety" in the format document); everything here returns exactly those. Every problem with the file
raises `SessionFileError`, whose message names the file and says what to do.
"""

from __future__ import annotations

import math
import os
import re
from collections import Counter
from collections.abc import Iterable, Sequence
from pathlib import Path

import h5py
import numpy as np

from app.core.vocabulary import TrialStatus
from app.recording.liveness import writer_alive, writer_identity
from app.recording.packing import EXACT_SUFFIX, Packing
from app.recording.records import EVENTS_DATASET, FORMAT_NAME, FORMAT_VERSION, FORMAT_VERSIONS, TRIALS_GROUP
from app.recording.schema import BOOL_COLUMNS, COLUMNS
from app.recording.session_info import Event, SessionInfo, TrialInfo, TrialSignals, as_int, counting_run

__all__ = ["Event", "SessionFileError", "SessionInfo", "TrialInfo", "TrialSignals", "group_number",
           "counting_run", "read_column", "read_events", "read_session", "read_signals", "read_trial",
           "resume_point", "writer_alive",
           "writer_identity"]

_GROUP_RE = re.compile(r"^(\d{3,})_")
_BOOL_COLUMNS = frozenset(BOOL_COLUMNS)
_CRASH_REASON = "the recorder stopped without ending the trial (crash, kill or power loss)"

PathLike = str | os.PathLike[str]


class SessionFileError(Exception):
    """A path that is not a readable session file, or a trial lacking what was asked for; the
    message says what is wrong and what to do."""


def _text(value: object) -> str:
    if isinstance(value, bytes):
        return value.decode("utf-8", "replace")
    if isinstance(value, np.ndarray) and value.shape == ():
        return _text(value.item())
    return str(value)


def _float(value: object) -> float:
    try:
        return float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        return math.nan

def _attr(obj: h5py.HLObject, name: str, default: object) -> object:
    value = obj.attrs.get(name, default)
    if isinstance(value, bytes):
        return value.decode("utf-8", "replace")
    if isinstance(value, np.generic):
        return value.item()
    return value


def _open(path: PathLike) -> h5py.File:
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
        raise SessionFileError(f"{p}: an HDF5 file of another format, not a session recording ({what}, "
                               f"expected {FORMAT_NAME!r}); give a session file written by `teleop run`")
    version = _attr(f, "format_version", None)
    if not isinstance(version, int) or version not in FORMAT_VERSIONS:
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


def _group_order(name: str) -> tuple[int, str]:
    """Recording order: the NNN prefix of the group name (groups without one last), then the name."""
    n = group_number(name)
    return (n if n >= 0 else 1 << 30, name)


def _committed(g: h5py.Group, dataset: str, count_attr: str) -> int:
    """Rows of `dataset` that are part of the recording: the first `count_attr` (`n_rows` / `n_events`,
    the recorder's committed counts), at most the dataset's length; all of it without the attribute."""
    if dataset not in g:
        return 0
    length = int(g[dataset].shape[0])
    if count_attr not in g.attrs:
        return length
    return max(0, min(length, as_int(g.attrs[count_attr], length)))


def _event_counts(g: h5py.Group, n: int) -> dict[str, int]:
    if n == 0:
        return {}
    table = g[EVENTS_DATASET]
    if table.dtype.names is None or "kind" not in table.dtype.names:
        return {}
    return dict(Counter(_text(k) for k in table["kind"][:n]))


def _status(recorded: str, alive: bool) -> str:
    if recorded == TrialStatus.RUNNING:
        return TrialStatus.RUNNING if alive else TrialStatus.INTERRUPTED
    try:
        return TrialStatus(recorded)
    except ValueError:
        return TrialStatus.INTERRUPTED  # not a status of the format: the trial cannot count as finished


def _trial_info(g: h5py.Group, alive: bool) -> TrialInfo:
    recorded = str(_attr(g, "status", TrialStatus.RUNNING))
    status = _status(recorded, alive)
    reason = str(_attr(g, "reason", ""))
    if status == TrialStatus.INTERRUPTED and recorded == TrialStatus.RUNNING and not reason:
        reason = _CRASH_REASON
    n_events = _committed(g, EVENTS_DATASET, "n_events")
    name = g.name.rsplit("/", 1)[-1]
    return TrialInfo(
        group=g.name,
        number=group_number(name),
        block=str(_attr(g, "block", "")),
        trial=str(_attr(g, "trial", name)),
        status=status,
        recorded_status=recorded,
        reason=reason,
        n_rows=_committed(g, "time_s", "n_rows"),
        n_events=n_events,
        index=as_int(_attr(g, "index", -1), -1),
        kind=str(_attr(g, "kind", "")),
        mode=str(_attr(g, "mode", "")),
        haptics=bool(_attr(g, "haptics", False)),
        posture=str(_attr(g, "posture", "")),
        x_axis=str(_attr(g, "x_axis", "")),
        trajectory=str(_attr(g, "trajectory", "")),
        planned_duration_s=_float(_attr(g, "planned_duration_s", math.nan)),
        duration_s=_float(_attr(g, "duration_s", math.nan)),
        ilc_on_at_s=_float(_attr(g, "ilc_on_at_s", math.nan)),
        late_ticks=as_int(_attr(g, "late_ticks", 0), 0),
        benchtop_json=str(_attr(g, "benchtop_json", "")),
        datasets=tuple(sorted(k for k, v in g.items() if isinstance(v, h5py.Dataset) and not k.endswith(EXACT_SUFFIX))),
        event_counts=_event_counts(g, n_events),
        chosen=bool(_attr(g, "chosen", False)),
        bad_reason=str(_attr(g, "bad_reason", "")),
        notes=str(_attr(g, "notes", "")),
    )


def read_session(path: PathLike) -> SessionInfo:
    """Root attributes and trial groups (in recording order) of a session file.

    Raises SessionFileError for a missing path, a file that is not HDF5, HDF5 not in our format or
    of a newer format version — and for a file caught in the middle of a block write by its (live)
    recorder: read it again.
    """
    with _open(path) as f:
        try:
            attrs = {k: _attr(f, k, None) for k in f.attrs}
            alive = writer_alive(str(attrs.get("writer", "")))
            trials_group = f.get(TRIALS_GROUP)
            names = sorted(trials_group.keys(), key=_group_order) if isinstance(trials_group, h5py.Group) else []
            trials = tuple(_trial_info(trials_group[n], alive) for n in names)  # type: ignore[index]
        except (RuntimeError, OSError, KeyError) as err:  # h5py's errors for metadata being rewritten
            raise SessionFileError(f"{path}: could not be read while it is being written ({err}); "
                                   "try again in a moment") from None
    status = str(attrs.get("session_status", TrialStatus.RUNNING))
    if status == TrialStatus.RUNNING and not alive:
        status = TrialStatus.INTERRUPTED
    return SessionInfo(str(path), attrs, status, alive, trials)


def resume_point(info: SessionInfo, plan_keys: Sequence[str]) -> int:
    """Index into the plan of the first trial whose counting run (`SessionInfo.counting`) is not `completed`.

    `plan_keys` are the plan's `block/trial` keys in order; returns len(plan_keys) when every trial is
    completed. An interrupted or aborted trial is re-run from its start (docs/recording_format.md).
    """
    latest = {key: t.status for key, t in info.counting().items()}
    for i, key in enumerate(plan_keys):
        if latest.get(key) != TrialStatus.COMPLETED:
            return i
    return len(plan_keys)

# ---- a trial's rows and events -----------------------------------------------------------------


def _group(f: h5py.File, path: PathLike, trial: TrialInfo | str) -> h5py.Group:
    group = trial.group if isinstance(trial, TrialInfo) else trial
    if "/" not in group:
        group = f"/{TRIALS_GROUP}/{group}"
    g = f.get(group)
    if not isinstance(g, h5py.Group):
        raise SessionFileError(f"{path}: no trial group {group!r}; read_session lists the groups")
    return g


def _as_array(name: str, raw: np.ndarray) -> np.ndarray:
    return raw.astype(bool) if name in _BOOL_COLUMNS else np.asarray(raw, dtype=float)


def read_column(g: h5py.Group, name: str, start: int, stop: int) -> np.ndarray:
    """Rows [start, stop) of a dataset as the trial loop produced them: flags as bool, floats as
    float64, a packed sensor column (int32 counts, packing.py) unpacked, with the float64 values of
    the chunks its `.exact` companion holds."""
    ds = g[name]
    packing = Packing.from_attrs(ds.attrs) if ds.dtype.kind in "iu" and name not in _BOOL_COLUMNS else None
    if packing is None:
        return _as_array(name, ds[start:stop])
    values = packing.unpack(ds[start:stop])
    exact = g.get(name + EXACT_SUFFIX)
    if isinstance(exact, h5py.Dataset):
        dsid, rows = exact.id, exact.chunks[0]
        for i in range(dsid.get_num_chunks()):
            r0 = int(dsid.get_chunk_info(i).chunk_offset[0])
            lo, hi = max(r0, start), min(r0 + rows, stop)
            if lo < hi:
                values[lo - start : hi - start] = exact[lo:hi]
    return values


def read_signals(
    path: PathLike,
    trial: TrialInfo | str,
    names: Iterable[str] | None = None,
    *,
    optional: Iterable[str] = (),
    last_s: float | None = None,
) -> TrialSignals:
    """A trial's committed rows of `time_s` (always read) and the datasets `names` (None: every dataset
    of the row schema the group holds), plus those of `optional` it holds; all rows, or only those of
    its last `last_s` seconds.

    `trial` is a `TrialInfo` or a group path/name. Reading only an analysed window keeps memory small
    for 5-minute trials (300 000 rows each). Raises SessionFileError naming any missing dataset.
    """
    with _open(path) as f:
        g = _group(f, path, trial)
        label = trial.key if isinstance(trial, TrialInfo) else g.name
        wanted = [c.name for c in COLUMNS if c.name in g] if names is None else list(names)
        missing = [n for n in ("time_s", *wanted) if n not in g]
        if missing:
            raise SessionFileError(f"trial {label} ({g.name.rsplit('/', 1)[-1]}): missing dataset(s) "
                                   f"{', '.join(missing)}")
        wanted += [n for n in optional if n in g and n not in wanted]
        wanted = [n for n in dict.fromkeys(wanted) if n != "time_s"]  # time_s is always read, once
        n = _committed(g, "time_s", "n_rows")
        time_all = np.asarray(g["time_s"][:n], dtype=float)
        first, last = (float(time_all[0]), float(time_all[-1])) if n else (math.nan, math.nan)
        start = 0 if last_s is None or n == 0 else int(np.searchsorted(time_all, last - last_s, side="left"))
        signals: dict[str, np.ndarray] = {}
        for name in wanted:
            ds = g[name]
            if ds.shape[0] < n:
                raise SessionFileError(f"trial {label}: dataset {name} has {ds.shape[0]} rows, expected {n}")
            signals[name] = read_column(g, name, start, n)
    return TrialSignals(start, first, last, time_all[start:], signals)


def read_events(path: PathLike, trial: TrialInfo | str) -> list[Event]:
    """A trial's committed events, in order."""
    with _open(path) as f:
        g = _group(f, path, trial)
        n = _committed(g, EVENTS_DATASET, "n_events")
        table = g[EVENTS_DATASET][:n] if n else []
    return [Event(float(t), _text(kind), _text(detail)) for t, kind, detail in table]


def read_trial(path: PathLike, trial: TrialInfo | str) -> tuple[dict[str, np.ndarray], list[Event]]:
    """Every committed dataset of the row schema in a trial group ({name: array}, `time_s` first)
    and its committed events."""
    sig = read_signals(path, trial)
    return {"time_s": sig.time_s, **sig.signals}, read_events(path, trial)
