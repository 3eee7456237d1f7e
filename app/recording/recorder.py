"""Crash-safe HDF5 session recorder (format and reasoning: docs/recording_format.md).

A `kill -9` at any moment leaves a file that plain `h5py.File(path, "r")` opens, with every row but
at most the last second:
- oldest HDF5 format (superblock v0): no "open for write" flag, so no `h5clear` after a crash
  (`libver="latest"` and SWMR set that flag and HDF5 then refuses plain opens);
- no HDF5 call between block writes, so the file on disk is what the last flush left;
- two-phase commit per block: append rows and events, flush; then set `n_rows`/`n_events`, flush
  (with `fsync`, each phase also reaches the disk in order: power loss behaves the same);
- each write covers rows [n_rows, n_rows + block) and resizes to exactly that: a failed write is redone.
Rows are buffered as tuples (one list append per tick) and converted once per block with numpy; a
block is written once `min_block_rows` are buffered and `write_interval_s` of wall time passed, or at
`max_block_rows` (1 kHz real time: every 1000 rows; headless: `max_block_rows` at a time).
"""

from __future__ import annotations

import math
import os
import re
import time
from collections.abc import Callable
from datetime import datetime
from itertools import chain
from pathlib import Path

import h5py
import numpy as np

from app.recording.reader import read_session, writer_identity
from app.recording.records import (
    EVENTS_DATASET,
    RUNNING,
    SESSION_STATUSES,
    TRIAL_STATUSES,
    TRIALS_GROUP,
    SessionMeta,
    TrialAttrs,
    now_iso,
)
from app.recording.schema import COLUMN_OFFSETS, COLUMNS, ROW_FIELDS, ROW_LEN, column_units

EVENT_DTYPE = np.dtype(
    [("t_s", "<f8"), ("kind", h5py.string_dtype("utf-8")), ("detail", h5py.string_dtype("utf-8"))]
)
CHUNK_ROWS = 8192
"""Rows per HDF5 chunk: a 5-minute trial is 37 chunks per dataset, so its chunk index never splits."""
EVENT_CHUNK_ROWS = 256
LIBVER = ("earliest", "v108")
"""Oldest file format: superblock v0, no consistency flags (see the module docstring)."""


class RecorderError(RuntimeError):
    """A misuse of the recorder or a failed write; the message says what to do."""


def _safe_name(text: str) -> str:
    """A name usable in file and HDF5 group names: runs of other characters become '-'."""
    return re.sub(r"[^A-Za-z0-9._-]+", "-", text).strip("-") or "unnamed"


def _file_stamp(start_time: str) -> str:
    try:
        return datetime.fromisoformat(start_time).strftime("%Y%m%d-%H%M%S")
    except ValueError:
        return datetime.now().strftime("%Y%m%d-%H%M%S")


class SessionRecorder:
    """One session file: root attributes, then one group per trial, written block by block.

    Options (keyword arguments of `create` and `open_existing`):
    clock: wall clock in seconds (time.monotonic); fsync: push each commit to the disk (True);
    min_block_rows (1000), max_block_rows (16384), write_interval_s (0.5): when blocks are written.
    """

    def __init__(self, f: h5py.File, next_number: int, *, clock: Callable[[], float] = time.monotonic,
                 fsync: bool = True, min_block_rows: int = 1000, max_block_rows: int = 2 * CHUNK_ROWS,
                 write_interval_s: float = 0.5) -> None:
        """Use `create` or `open_existing` (they check the options first)."""
        self.path = Path(f.filename)
        self.clock = clock
        self.fsync = fsync
        self.min_block_rows = min_block_rows
        self.max_block_rows = max_block_rows
        self.write_interval_s = write_interval_s
        self.flushes = 0
        """How many times the file was flushed (two per block: data, then its commit)."""
        self._f: h5py.File | None = f
        self._next_number = next_number
        self._trial: TrialWriter | None = None

    # ---- opening ----------------------------------------------------------------------------

    @classmethod
    def create(cls, out_dir: str | os.PathLike[str], meta: SessionMeta, **options: object) -> SessionRecorder:
        """A new session file `<participant>_<protocol>_<YYYYmmdd-HHMMSS>.h5` in `out_dir`."""
        _check_options(options)
        folder = Path(out_dir)
        try:
            folder.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise RecorderError(f"{folder}: cannot create the output folder ({exc}); choose another --out") from exc
        stem = f"{_safe_name(meta.participant)}_{_safe_name(meta.protocol_name)}_{_file_stamp(meta.start_time)}"
        for n in range(1000):
            path = folder / (f"{stem}.h5" if n == 0 else f"{stem}-{n}.h5")
            if path.exists():
                continue
            try:
                f = h5py.File(path, "x", libver=LIBVER, locking=False)
            except OSError as exc:
                if path.exists():
                    continue
                raise RecorderError(f"{path}: cannot create the session file ({exc})") from exc
            break
        else:
            raise RecorderError(f"{folder}: 1000 session files named {stem}*.h5 already exist; choose another --out")
        f.attrs.update(meta.root_attrs())
        f.attrs["session_status"] = RUNNING
        f.attrs["writer"] = writer_identity()
        f.create_group(TRIALS_GROUP)
        rec = cls(f, 0, **options)  # type: ignore[arg-type]
        rec._flush()
        rec._sync_dir()
        return rec

    @classmethod
    def open_existing(cls, path: str | os.PathLike[str], **options: object) -> SessionRecorder:
        """Reopen a session file to append new trial groups (`teleop run --resume`).

        Trial groups left `running` by a writer that is gone are cut to their committed rows and
        marked `interrupted`. Raises SessionFileError for a file not in our format, RecorderError if
        another live process is recording it.
        """
        _check_options(options)
        info = read_session(path)
        writer = str(info.attrs.get("writer", ""))
        if info.writer_alive:
            raise RecorderError(f"{path}: is being recorded by a running process ({writer}); stop it before resuming")
        try:
            f = h5py.File(path, "r+", locking=False)
        except OSError as exc:
            raise RecorderError(f"{path}: cannot open the session file for writing ({exc})") from exc
        for t in info.trials:
            if t.recorded_status == RUNNING:
                _cut_to_commit(f[t.group])
                f[t.group].attrs.update({"status": "interrupted", "reason": t.reason})
        f.attrs["session_status"] = RUNNING
        f.attrs["writer"] = writer_identity()
        numbers = [t.number for t in info.trials]
        rec = cls(f, max(numbers, default=-1) + 1, **options)  # type: ignore[arg-type]
        rec._flush()
        return rec

    # ---- trials -----------------------------------------------------------------------------

    def begin_trial(self, attrs: TrialAttrs) -> TrialWriter:
        """Create the trial's group (status `running`) and return its writer."""
        f = self._file()
        if self._trial is not None:
            key = self._trial.attrs.key
            raise RecorderError(f"trial {key} is still being recorded; end it before beginning {attrs.key}")
        name = f"/{TRIALS_GROUP}/{self._next_number:03d}_{_safe_name(attrs.block)}__{_safe_name(attrs.trial)}"
        g = f.create_group(name)
        g.attrs.update(attrs.group_attrs())
        g.attrs.update({"status": RUNNING, "reason": "", "duration_s": 0.0, "late_ticks": 0, "notes": "",
                        "n_rows": 0, "n_events": 0, "start_time": now_iso()})
        for col in COLUMNS:
            shape = (0,) if col.width == 1 else (0, col.width)
            kind = {"dtype": np.bool_} if col.kind == "bool" else {"dtype": "<f8", "fillvalue": math.nan}
            d = g.create_dataset(col.name, shape, maxshape=(None, *shape[1:]), chunks=(CHUNK_ROWS, *shape[1:]), **kind)
            d.attrs["units"] = column_units(col, attrs.x_axis, attrs.mode)
        g.create_dataset(EVENTS_DATASET, (0,), maxshape=(None,), dtype=EVENT_DTYPE, chunks=(EVENT_CHUNK_ROWS,))
        self._flush()
        self._next_number += 1
        self._trial = TrialWriter(self, g, attrs)
        return self._trial

    def set_session_status(self, status: str) -> None:
        """Root attribute `session_status`: running | completed | aborted | interrupted."""
        f = self._file()
        if status not in SESSION_STATUSES:
            raise RecorderError(f"session status {status!r}: use one of {', '.join(SESSION_STATUSES)}")
        f.attrs["session_status"] = str(status)
        self._flush()

    def close(self) -> None:
        """End a trial still open as `interrupted`, clear the root attribute `writer`, close the file."""
        if self._f is None:
            return
        try:
            if self._trial is not None:
                self._trial.end("interrupted", "the recorder was closed before the trial ended")
            if self._f.attrs.get("session_status") == RUNNING:
                self._f.attrs["session_status"] = "interrupted"
            self._f.attrs["writer"] = ""
            self._flush()
        finally:
            self._f.close()
            self._f = None

    @property
    def closed(self) -> bool:
        return self._f is None

    def __enter__(self) -> SessionRecorder:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # ---- file access ------------------------------------------------------------------------

    def _file(self) -> h5py.File:
        if self._f is None:
            raise RecorderError(f"{self.path}: the recorder is closed; reopen it with SessionRecorder.open_existing")
        return self._f

    def _flush(self) -> None:
        """Everything written so far to the file (and, with fsync, to the disk)."""
        f = self._file()
        try:
            f.flush()
            if self.fsync:
                _fsync(self.path)
        except OSError as exc:
            raise RecorderError(f"{self.path}: writing the session file failed ({exc}); check free disk space") from exc
        self.flushes += 1

    def _sync_dir(self) -> None:
        if self.fsync:
            _fsync(self.path.parent)

    def _trial_ended(self) -> None:
        self._trial = None


def _check_options(options: dict[str, object]) -> None:
    unknown = sorted(set(options) - {"clock", "fsync", "min_block_rows", "max_block_rows", "write_interval_s"})
    if unknown:
        raise RecorderError(f"unknown recorder option(s) {', '.join(unknown)}; see SessionRecorder's docstring")
    lo, hi = options.get("min_block_rows", 1000), options.get("max_block_rows", 2 * CHUNK_ROWS)
    if not (isinstance(lo, int) and isinstance(hi, int) and 1 <= lo <= hi):
        raise RecorderError(f"block sizes: need 1 <= min_block_rows ({lo}) <= max_block_rows ({hi})")


def _fsync(path: Path) -> None:
    fd = os.open(path, os.O_RDONLY)  # fsync on a read-only descriptor syncs the file (Linux, macOS)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def _cut_to_commit(g: h5py.Group) -> None:
    """Shrink a crashed trial's datasets to its committed `n_rows` / `n_events`."""
    counts = {col.name: int(g.attrs.get("n_rows", 0)) for col in COLUMNS}
    counts[EVENTS_DATASET] = int(g.attrs.get("n_events", 0))
    for name, n in counts.items():
        if name in g and g[name].shape[0] != n:
            g[name].resize(n, axis=0)


def _append(d: h5py.Dataset, n0: int, values: np.ndarray) -> None:
    """Resize `d` to n0 + len(values) rows and write `values` there (low-level: ~3× less overhead)."""
    values = np.ascontiguousarray(values)
    dsid = d.id
    dsid.set_extent((n0 + values.shape[0], *values.shape[1:]))
    file_space = dsid.get_space()
    file_space.select_hyperslab((n0,) + (0,) * (values.ndim - 1), values.shape)
    dsid.write(h5py.h5s.create_simple(values.shape), file_space, values)


class TrialWriter:
    """Appends one trial's rows and events; `end` closes the trial."""

    def __init__(self, rec: SessionRecorder, group: h5py.Group, attrs: TrialAttrs) -> None:
        self.rec = rec
        self.group = group.name
        """Full HDF5 path of the trial's group."""
        self.attrs = attrs
        self.rows_committed = 0
        self.events_committed = 0
        self.block_rows: list[int] = []
        """Rows of each block written, in order (the last one may be short: the trial's end)."""
        self._g = group
        self._datasets = [(col, group[col.name], COLUMN_OFFSETS[col.name]) for col in COLUMNS]
        self._events_ds = group[EVENTS_DATASET]
        self._rows: list[tuple[float | bool, ...]] = []
        self._events: list[tuple[float, str, str]] = []
        self._pending: dict[str, object] = {}
        self._last_time_s = 0.0
        self._last_write = rec.clock()
        self._check_at = rec.min_block_rows
        self._check_every = max(1, min(250, rec.min_block_rows))
        self._ended = False

    def append(self, row: tuple[float | bool, ...]) -> None:
        """One tick: a flat tuple of ROW_LEN floats/bools in the order of ROW_FIELDS."""
        rows = self._rows
        rows.append(row)
        if len(rows) >= self._check_at:
            self._maybe_write()

    def event(self, t_s: float, kind: str, detail: str = "") -> None:
        """One row of the `events` table, written with the next block."""
        self._events.append((float(t_s), str(kind), str(detail)))

    def set_note(self, text: str) -> None:
        """The trial's `notes` attribute (the experimenter's free text), written with the next block."""
        self._pending["notes"] = str(text)

    def add_attrs(self, attrs: dict[str, float | int | str]) -> None:
        """More trial attributes (a hardware link's statistics), written with the next block."""
        self._pending.update(attrs)

    def flush(self) -> None:
        """Write and commit everything buffered now."""
        self._check_active()
        self._write()

    def end(self, status: str, reason: str = "", duration_s: float | None = None, late_ticks: int = 0) -> None:
        """Write the rest, then set `status`, `reason`, `duration_s` (None/NaN: the last time_s), `late_ticks`."""
        self._check_active()
        if status not in TRIAL_STATUSES:
            raise RecorderError(f"trial status {status!r}: use one of {', '.join(TRIAL_STATUSES)}")
        if self._rows:
            self._last_time_s = float(self._rows[-1][0])
        if duration_s is None or math.isnan(duration_s):
            duration_s = self._last_time_s
        self._pending.update({"status": str(status), "reason": str(reason), "duration_s": float(duration_s),
                              "late_ticks": int(late_ticks)})
        self._write()
        self._ended = True
        self._check_at = 0  # the next append reaches _maybe_write, which refuses
        self.rec._trial_ended()

    # ---- writing ----------------------------------------------------------------------------

    def _check_active(self) -> None:
        if self._ended:
            raise RecorderError(f"trial {self.attrs.key} has ended; begin a new trial to record more")

    def _maybe_write(self) -> None:
        self._check_active()
        n = len(self._rows)
        rec = self.rec
        if n >= rec.max_block_rows or rec.clock() - self._last_write >= rec.write_interval_s:
            self._write()
        else:
            self._check_at = min(n + self._check_every, rec.max_block_rows)

    def _block(self) -> np.ndarray:
        rows = self._rows
        lengths = set(map(len, rows))
        if lengths != {ROW_LEN}:
            bad = sorted(lengths - {ROW_LEN})
            raise RecorderError(
                f"trial {self.attrs.key}: rows must hold {ROW_LEN} values in the order of "
                f"app.recording.schema.ROW_FIELDS ({ROW_FIELDS[0]} … {ROW_FIELDS[-1]}); got rows of length {bad}"
            )
        n = len(rows)
        return np.fromiter(chain.from_iterable(rows), dtype=np.float64, count=n * ROW_LEN).reshape(n, ROW_LEN)

    def _write(self) -> None:
        """Phase 1: append the buffered rows and events, flush. Phase 2: commit the counts, flush."""
        n, n_ev = len(self._rows), len(self._events)
        n0, e0 = self.rows_committed, self.events_committed
        attrs = dict(self._pending)
        if n:
            block = self._block()
            for col, d, off in self._datasets:
                values = block[:, off] if col.width == 1 else block[:, off : off + col.width]
                _append(d, n0, values != 0.0 if col.kind == "bool" else values)
            self._last_time_s = float(block[-1, 0])
            attrs.setdefault("duration_s", self._last_time_s)
        if n_ev:
            _append(self._events_ds, e0, np.array(self._events, dtype=EVENT_DTYPE))
        if n or n_ev:
            self.rec._flush()
        attrs["n_rows"] = n0 + n
        attrs["n_events"] = e0 + n_ev
        for name, value in attrs.items():
            self._g.attrs.modify(name, value)  # in place where type and shape allow
        self.rec._flush()
        self.rows_committed, self.events_committed = n0 + n, e0 + n_ev
        if n:
            self.block_rows.append(n)
        self._rows, self._events, self._pending = [], [], {}
        self._last_write = self.rec.clock()
        self._check_at = self.rec.min_block_rows


__all__ = ["RecorderError", "SessionMeta", "SessionRecorder", "TrialAttrs", "TrialWriter"]
