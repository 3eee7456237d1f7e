"""Crash-safe HDF5 session recorder (DESIGN.md §5 and §7; format and reasoning: docs/recording_format.md).

A `kill -9` at any moment leaves a file that plain `h5py.File(path, "r")` opens, with every row but
at most the last second:
- oldest HDF5 format (superblock v0): no "open for write" flag, so no `h5clear` after a crash
  (`libver="latest"` and SWMR set that flag and HDF5 then refuses plain opens);
- no HDF5 call between block writes, so the file on disk is what the last flush left;
- two-phase commit per block: append rows and events, flush; then set `n_rows`/`n_events`, flush
  (with `fsync`, each phase also reaches the disk in order: power loss behaves the same);
- each write covers rows [n_rows, n_rows + block) and resizes to exactly that: a failed write is redone;
- compressed chunks (gzip + shuffle, format version 2) are each written exactly once, to new space:
  a chunk holds `min_block_rows` rows, every block but a trial's last is whole chunks, and the
  recorder compresses them itself (`write_direct_chunk`), so no committed chunk is ever rewritten
  (a rewritten compressed chunk moves, and its old place could be reused before the index points
  away from it). A chunk in which a column holds only its fill value (NaN, or 0 for flags) is not
  written at all: HDF5 returns the fill value for it, so a column that carries nothing in a trial's
  mode costs no space and still reads as full-length NaN.
Rows are buffered as tuples (one list append per tick) and converted once per block with numpy; a
block is written once `min_block_rows` are buffered and `write_interval_s` of wall time passed, or at
`max_block_rows` (1 kHz real time: every 1000 rows; headless: `max_block_rows` at a time).
A full disk ends the recording cleanly (`app/recording/diskspace.py`): the trial `interrupted`,
reason "disk full", every committed block readable.
"""

from __future__ import annotations

import contextlib
import math
import os
import re
import time
import zlib
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from datetime import datetime
from pathlib import Path

import h5py
import numpy as np

from app.recording import diskspace
from app.recording.diskspace import DiskFull, is_enospc
from app.recording.provenance import provenance
from app.recording.reader import read_session, writer_identity
from app.recording.records import (
    EVENTS_DATASET,
    FORMAT_VERSION,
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
CHUNK_ROWS = 1000
"""Default rows per block unit and HDF5 chunk (`min_block_rows`): one chunk per second at 1 kHz."""
MAX_BLOCK_ROWS = 16000
EVENT_CHUNK_ROWS = 256
LIBVER = ("earliest", "v108")
"""Oldest file format: superblock v0/v1, no consistency flags (see the module docstring)."""
ISTORE_K = 256
"""Half the entries of a chunk-index (v1 B-tree) node: 512 chunks per node, so a trial of up to
512 chunks (8.5 min at 1000-row chunks) never splits its index node while it is recorded."""
GZIP_LEVEL = 1
"""deflate level of the chunks (1: cheapest; see docs/recording_format.md "Size" for measurements)."""
_SEVERITY = (OSError, RuntimeError, ValueError)
"""What h5py raises for a failed write."""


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
    min_block_rows (1000; also the rows of a chunk), max_block_rows (16000, rounded down to whole
    chunks), write_interval_s (0.5): when blocks are written; gzip_level (1; 0: no compression);
    threads (0: compress in the calling thread; N: a pool of N threads, zlib releases the GIL);
    reserve_bytes (diskspace.RESERVE_BYTES; 0: none); on_disk_full: called once with the reason
    when the disk fills (`teleop run` stops the trial with it).
    """

    def __init__(self, f: h5py.File, next_number: int, *, clock: Callable[[], float] = time.monotonic,
                 fsync: bool = True, min_block_rows: int = CHUNK_ROWS, max_block_rows: int = MAX_BLOCK_ROWS,
                 write_interval_s: float = 0.5, gzip_level: int = GZIP_LEVEL, threads: int = 0,
                 reserve_bytes: int = diskspace.RESERVE_BYTES,
                 on_disk_full: Callable[[str], None] | None = None) -> None:
        """Use `create` or `open_existing` (they check the options first)."""
        self.path = Path(f.filename)
        self.clock = clock
        self.fsync = fsync
        self.min_block_rows = min_block_rows
        self.chunk_rows = min_block_rows
        self.max_block_rows = max(min_block_rows, max_block_rows // min_block_rows * min_block_rows)
        self.write_interval_s = write_interval_s
        self.gzip_level = gzip_level
        self.reserve_bytes = reserve_bytes
        self.on_disk_full = on_disk_full
        self.flushes = 0
        """How many times the file was flushed (two per block: data, then its commit)."""
        self.disk_full = ""
        """Empty, or why recording stopped: the disk is full (the trial then ends `interrupted`)."""
        self.broken = ""
        """Empty, or why the file can take no more writes (a write failed even after the reserve was freed)."""
        self._pool = ThreadPoolExecutor(threads, thread_name_prefix="recorder-zlib") if threads > 0 else None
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
        reserve = int(options.get("reserve_bytes", diskspace.RESERVE_BYTES))  # type: ignore[call-overload]
        for n in range(1000):
            path = folder / (f"{stem}.h5" if n == 0 else f"{stem}-{n}.h5")
            if path.exists():
                continue
            try:
                diskspace.make_reserve(path, reserve)  # before the file: a full disk refuses here
            except OSError as exc:
                raise RecorderError(str(exc)) from None
            try:
                f = _create_file(path)
            except OSError as exc:
                diskspace.release_reserve(path)
                if path.exists():
                    continue
                raise RecorderError(f"{path}: cannot create the session file ({exc})") from exc
            break
        else:
            raise RecorderError(f"{folder}: 1000 session files named {stem}*.h5 already exist; choose another --out")
        try:
            f.attrs.update(provenance())
            f.attrs.update(meta.root_attrs())
            f.attrs["session_status"] = RUNNING
            f.attrs["writer"] = writer_identity()
            f.create_group(TRIALS_GROUP)
            rec = cls(f, 0, **options)  # type: ignore[arg-type]
            rec._flush()
            rec._sync_dir()
        except _SEVERITY as exc:  # nothing recorded yet: no file rather than a broken one
            _close_quietly(f)
            path.unlink(missing_ok=True)
            diskspace.release_reserve(path)
            raise RecorderError(f"{path}: cannot create the session file ({exc})") from None
        return rec

    @classmethod
    def open_existing(cls, path: str | os.PathLike[str], **options: object) -> SessionRecorder:
        """Reopen a session file to append new trial groups (`teleop run --resume`).

        Trial groups left `running` by a writer that is gone are cut to their committed rows and
        marked `interrupted`. Raises SessionFileError for a file not in our format, RecorderError if
        another live process is recording it or the disk is full.

        Nothing is written before the disk is known to hold it: a reserve left by a crash is removed,
        then a new reserve is allocated (refused on a full disk, the file untouched); the cut and
        the status changes touch only metadata, never a committed chunk.
        """
        _check_options(options)
        info = read_session(path)
        writer = str(info.attrs.get("writer", ""))
        if info.writer_alive:
            raise RecorderError(f"{path}: is being recorded by a running process ({writer}); stop it before resuming")
        diskspace.release_reserve(path)  # left by a crash
        reserve = int(options.get("reserve_bytes", diskspace.RESERVE_BYTES))  # type: ignore[call-overload]
        free = diskspace.free_bytes(path)
        if free < reserve + diskspace.BLOCK_MARGIN_BYTES:
            raise RecorderError(f"{path}: the disk is full ({diskspace.mb(free)} free); nothing was written to "
                                "the file; free space, or copy the file to another disk and resume it there")
        try:
            diskspace.make_reserve(path, reserve)
        except OSError as exc:
            raise RecorderError(f"{exc}; nothing was written to {path}") from None
        try:
            f = h5py.File(path, "r+", locking=False)
        except OSError as exc:
            diskspace.release_reserve(path)
            raise RecorderError(f"{path}: cannot open the session file for writing ({exc})") from exc
        rec = cls(f, max((t.number for t in info.trials), default=-1) + 1, **options)  # type: ignore[arg-type]
        try:
            for t in info.trials:
                if t.recorded_status == RUNNING:
                    _cut_to_commit(f[t.group])
                    f[t.group].attrs.update({"status": "interrupted", "reason": t.reason})
            f.attrs["session_status"] = RUNNING
            f.attrs["writer"] = writer_identity()
            if _attr_int(f, "format_version") < FORMAT_VERSION:
                f.attrs["format_version"] = FORMAT_VERSION  # new groups are version 2; old ones still read
            rec._flush()
        except (RecorderError, *_SEVERITY) as exc:
            rec._abandon()
            raise RecorderError(f"{path}: resuming failed ({exc})") from None
        if rec.disk_full:
            rec.close()
            raise RecorderError(f"{path}: the disk filled while resuming; the file keeps what it held; "
                                "free space and resume again")
        return rec

    # ---- trials -----------------------------------------------------------------------------

    def begin_trial(self, attrs: TrialAttrs) -> TrialWriter:
        """Create the trial's group (status `running`) and return its writer."""
        f = self._file()
        if self._trial is not None:
            key = self._trial.attrs.key
            raise RecorderError(f"trial {key} is still being recorded; end it before beginning {attrs.key}")
        if self.disk_full or self.broken:
            raise RecorderError(f"{self.path}: cannot begin trial {attrs.key}: {self.disk_full or self.broken}")
        name = f"/{TRIALS_GROUP}/{self._next_number:03d}_{_safe_name(attrs.block)}__{_safe_name(attrs.trial)}"
        try:
            g = f.create_group(name)
            g.attrs.update(attrs.group_attrs())
            g.attrs.update({"status": RUNNING, "reason": "", "duration_s": 0.0, "late_ticks": 0, "notes": "",
                            "n_rows": 0, "n_events": 0, "start_time": now_iso(), "chunk_rows": self.chunk_rows})
            gzip = {"compression": "gzip", "compression_opts": self.gzip_level} if self.gzip_level else {}
            for col in COLUMNS:
                shape = (0,) if col.width == 1 else (0, col.width)
                if col.kind == "bool":
                    kind = {"dtype": np.uint8, "fillvalue": 0, **gzip}
                else:
                    kind = {"dtype": "<f8", "fillvalue": math.nan, "shuffle": bool(gzip), **gzip}
                d = g.create_dataset(col.name, shape, maxshape=(None, *shape[1:]),
                                     chunks=(self.chunk_rows, *shape[1:]), **kind)
                d.attrs["units"] = column_units(col, attrs.x_axis, attrs.mode)
                d.attrs["description"] = col.description
            ev = g.create_dataset(EVENTS_DATASET, (0,), maxshape=(None,), dtype=EVENT_DTYPE, chunks=(EVENT_CHUNK_ROWS,))
            ev.attrs["description"] = "the trial's events in order: time since trial start, kind, detail"
        except _SEVERITY as exc:
            if not is_enospc(exc):
                raise
            self._flush()  # frees the reserve, marks the disk full, and says so if the file could not be kept
            raise DiskFull(f"{self.path}: {self.disk_full}") from None
        self._flush()
        self._next_number += 1
        self._trial = TrialWriter(self, g, attrs)
        return self._trial

    def set_session_status(self, status: str) -> None:
        """Root attribute `session_status`: running | completed | aborted | interrupted."""
        f = self._file()
        if status not in SESSION_STATUSES:
            raise RecorderError(f"session status {status!r}: use one of {', '.join(SESSION_STATUSES)}")
        if self.broken:
            return
        if self.disk_full and status == "completed":
            status = "interrupted"  # a trial was cut short by the full disk
        f.attrs["session_status"] = str(status)
        self._flush()

    def close(self) -> None:
        """End a trial still open as `interrupted`, clear the root attribute `writer`, close the file
        (and delete the disk-space reserve)."""
        if self._f is None:
            return
        try:
            if not self.broken:
                if self._trial is not None:
                    self._trial.end("interrupted", "the recorder was closed before the trial ended")
                if self._f.attrs.get("session_status") == RUNNING:
                    self._f.attrs["session_status"] = "interrupted"
                self._f.attrs["writer"] = ""
                self._flush()
        finally:
            self._abandon()

    def _abandon(self) -> None:
        """Close the file without writing more (what is on disk stays as the last flush left it)."""
        if self._f is not None:
            _close_quietly(self._f)
            self._f = None
        if self._pool is not None:
            self._pool.shutdown(wait=True)
            self._pool = None
        diskspace.release_reserve(self.path)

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
        """Everything written so far to the file (and, with fsync, to the disk).

        On a full disk: delete the reserve, mark the recording `disk_full` (and tell `on_disk_full`),
        flush again into the freed space. Raises RecorderError only when even that fails (`broken`)."""
        f = self._file()
        try:
            f.flush()
            if self.fsync:
                _fsync(self.path)
        except _SEVERITY as exc:
            if not is_enospc(exc):
                self.broken = f"writing the session file failed ({exc})"
                raise RecorderError(f"{self.path}: {self.broken}") from exc
            self.mark_disk_full(f"disk full: writing {self.path.name} failed (no space left on the device)")
            try:
                f.flush()
                if self.fsync:
                    _fsync(self.path)
            except _SEVERITY as again:
                self.broken = f"disk full: even the reserve could not take the last write ({again})"
                raise RecorderError(f"{self.path}: {self.broken}; the file holds what the last "
                                    "complete flush left") from None
        self.flushes += 1

    def mark_disk_full(self, reason: str) -> None:
        """Stop recording rows: delete the reserve (its space takes the closing writes), remember why,
        call `on_disk_full` once."""
        if self.disk_full:
            return
        diskspace.release_reserve(self.path)
        self.disk_full = reason
        if self.on_disk_full is not None:
            self.on_disk_full(reason)

    def check_room(self, n_bytes: int) -> bool:
        """Whether `n_bytes` (and the margin) fit on the disk now; marks the disk full if not."""
        if self.disk_full:
            return False
        free = diskspace.free_bytes(self.path)
        if free >= n_bytes + diskspace.BLOCK_MARGIN_BYTES:
            return True
        self.mark_disk_full(f"disk full: {diskspace.mb(free)} left on the disk of {self.path.name}, "
                            f"too little for the next block of rows")
        return False

    def _sync_dir(self) -> None:
        if self.fsync:
            _fsync(self.path.parent)

    def _trial_ended(self) -> None:
        self._trial = None


_OPTIONS = {"clock", "fsync", "min_block_rows", "max_block_rows", "write_interval_s", "gzip_level", "threads",
            "reserve_bytes", "on_disk_full"}


def _check_options(options: dict[str, object]) -> None:
    unknown = sorted(set(options) - _OPTIONS)
    if unknown:
        raise RecorderError(f"unknown recorder option(s) {', '.join(unknown)}; see SessionRecorder's docstring")
    lo, hi = options.get("min_block_rows", CHUNK_ROWS), options.get("max_block_rows", MAX_BLOCK_ROWS)
    if not (isinstance(lo, int) and isinstance(hi, int) and 1 <= lo <= hi):
        raise RecorderError(f"block sizes: need 1 <= min_block_rows ({lo}) <= max_block_rows ({hi})")
    level = options.get("gzip_level", GZIP_LEVEL)
    if not (isinstance(level, int) and 0 <= level <= 9):
        raise RecorderError(f"gzip_level {level!r}: use 0 (none) to 9")


def _create_file(path: Path) -> h5py.File:
    """A new file in the oldest format (no consistency flags), chunk-index nodes of 2·ISTORE_K entries,
    no HDF5 file locking (readers may open it while it is recorded)."""
    fcpl = h5py.h5p.create(h5py.h5p.FILE_CREATE)
    _set_istore_k(fcpl, ISTORE_K)  # superblock version 1 (HDF5 1.6+), still without consistency flags
    fapl = h5py.h5p.create(h5py.h5p.FILE_ACCESS)
    fapl.set_libver_bounds(h5py.h5f.LIBVER_EARLIEST, h5py.h5f.LIBVER_V18)
    fapl.set_file_locking(False, True)
    fid = h5py.h5f.create(os.fsencode(path), h5py.h5f.ACC_EXCL, fcpl=fcpl, fapl=fapl)
    return h5py.File(fid)


def _set_istore_k(fcpl: h5py.h5p.PropFCID, k: int) -> bool:
    """`H5Pset_istore_k` (h5py does not wrap it) through the HDF5 library h5py loaded; False if that
    library cannot be found (the default, 32, is then used: nodes split past 64 chunks)."""
    import ctypes

    try:
        with open("/proc/self/maps") as maps:
            libs = sorted({line.split()[-1] for line in maps if "libhdf5" in line and "hdf5_hl" not in line
                           and line.split()[-1].startswith("/")})
        lib = ctypes.CDLL(libs[0]) if libs else ctypes.CDLL(None)
        fn = lib.H5Pset_istore_k
    except (OSError, AttributeError, IndexError):
        return False
    fn.argtypes = [ctypes.c_int64, ctypes.c_uint]
    fn.restype = ctypes.c_int
    return fn(fcpl.id, k) >= 0


def _close_quietly(f: h5py.File) -> None:
    with contextlib.suppress(_SEVERITY):
        f.close()


def _attr_int(obj: h5py.HLObject, name: str) -> int:
    try:
        return int(obj.attrs.get(name, 0))
    except (TypeError, ValueError):
        return 0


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


def _encode(values: np.ndarray, shuffle: bool, level: int) -> bytes | None:
    """One chunk as HDF5's filter pipeline (shuffle, then deflate) would store it; None when it holds
    only the fill value (NaN for floats, 0 for flags): such a chunk is not written."""
    if shuffle:
        if np.isnan(values).all():
            return None
        raw = values.view(np.uint8).reshape(-1, values.dtype.itemsize).T.tobytes()
    else:
        if not values.any():
            return None
        raw = values.tobytes()
    return zlib.compress(raw, level) if level else raw


class _Column:
    """One dataset of the trial as the writer sees it."""

    __slots__ = ("name", "dsid", "lo", "hi", "width", "flag", "fill")

    def __init__(self, name: str, d: h5py.Dataset, lo: int, width: int, flag: bool) -> None:
        self.name, self.dsid, self.lo, self.hi, self.width, self.flag = name, d.id, lo, lo + width, width, flag
        self.fill = 0 if flag else math.nan


class TrialWriter:
    """Appends one trial's rows and events; `end` closes the trial."""

    def __init__(self, rec: SessionRecorder, group: h5py.Group, attrs: TrialAttrs) -> None:
        self.rec = rec
        self.group = group.name
        """Full HDF5 path of the trial's group."""
        self.attrs = attrs
        self.rows_committed = 0
        self.events_committed = 0
        self.rows_dropped = 0
        """Rows not recorded because the disk was full."""
        self.block_rows: list[int] = []
        """Rows of each block written, in order (the last one may be short: the trial's end)."""
        self.chunks_written = 0
        self.chunks_skipped = 0
        """Chunks holding only the fill value, not written (they read as NaN / 0)."""
        self._g = group
        self._columns = [_Column(col.name, group[col.name], COLUMN_OFFSETS[col.name], col.width, col.kind == "bool")
                         for col in COLUMNS]
        self._events_ds = group[EVENTS_DATASET]
        self._rows: list[tuple[float | bool, ...]] = []
        self._events: list[tuple[float, str, str]] = []
        self._pending: dict[str, object] = {}
        self._last_time_s = 0.0
        self._last_write = rec.clock()
        self._check_at = rec.min_block_rows
        self._check_every = max(1, min(250, rec.min_block_rows))
        self._ended = False

    @property
    def rows_appended(self) -> int:
        return self.rows_committed + len(self._rows) + self.rows_dropped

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
        """Write and commit the whole chunks buffered now (the rest waits for more rows or the end)."""
        self._check_active()
        if self._rows:
            self._block(self._rows)  # every buffered row checked now
        self._write(final=False)

    def end(self, status: str, reason: str = "", duration_s: float | None = None, late_ticks: int = 0) -> None:
        """Write the rest, then set `status`, `reason`, `duration_s` (None/NaN: the last time_s), `late_ticks`.

        After a full disk the trial is `interrupted` whatever `status` says, and the reason says why."""
        self._check_active()
        if status not in TRIAL_STATUSES:
            raise RecorderError(f"trial status {status!r}: use one of {', '.join(TRIAL_STATUSES)}")
        if self._rows:
            self._last_time_s = float(self._rows[-1][0])
        if duration_s is None or math.isnan(duration_s):
            duration_s = self._last_time_s
        self._pending.update({"status": str(status), "reason": str(reason), "duration_s": float(duration_s),
                              "late_ticks": int(late_ticks)})
        try:
            self._write(final=True)
        finally:
            self._ended = True
            self._check_at = 0  # the next append reaches _maybe_write, which refuses
            self.rec._trial_ended()

    # ---- writing ----------------------------------------------------------------------------

    def _check_active(self) -> None:
        if self._ended:
            raise RecorderError(f"trial {self.attrs.key} has ended; begin a new trial to record more")

    def _maybe_write(self) -> None:
        self._check_active()
        rec = self.rec
        if rec.disk_full or rec.broken:  # nothing more is written before the end: keep memory bounded
            cap = 2 * rec.max_block_rows  # the rows right after the last commit are kept, the rest dropped
            if len(self._rows) > cap:
                self.rows_dropped += len(self._rows) - cap
                del self._rows[cap:]
            self._check_at = len(self._rows) + self._check_every
            return
        n = len(self._rows)
        if n >= rec.max_block_rows or rec.clock() - self._last_write >= rec.write_interval_s:
            self._write(final=False)
        else:
            self._check_at = min(n + self._check_every, rec.max_block_rows)

    def _block(self, rows: list[tuple[float | bool, ...]]) -> np.ndarray:
        """The rows as a (ROW_LEN, n) array: one contiguous line per scalar."""
        try:
            block = np.array(rows, dtype=np.float64)
        except ValueError:
            block = np.empty(0)
        if block.ndim != 2 or block.shape[1] != ROW_LEN:
            bad = sorted(set(map(len, rows)) - {ROW_LEN})
            raise RecorderError(
                f"trial {self.attrs.key}: rows must hold {ROW_LEN} values in the order of "
                f"app.recording.schema.ROW_FIELDS ({ROW_FIELDS[0]} … {ROW_FIELDS[-1]}); got rows of length {bad}"
            )
        return block

    def _chunks(self, block: np.ndarray, n0: int) -> list[tuple[_Column, int, np.ndarray]]:
        """(column, first row, chunk values padded to whole chunks) of every chunk of the block."""
        c = self.rec.chunk_rows
        n = block.shape[0]
        pad = -n % c
        jobs = []
        for col in self._columns:
            values = block[:, col.lo] if col.width == 1 else block[:, col.lo : col.hi]
            values = (values != 0.0).astype(np.uint8) if col.flag else np.ascontiguousarray(values)
            if pad:
                tail = np.full((pad, *values.shape[1:]), col.fill, dtype=values.dtype)
                values = np.concatenate([values, tail])
            for i in range(0, n + pad, c):
                jobs.append((col, n0 + i, values[i : i + c]))
        return jobs

    def _write_rows(self, block: np.ndarray, n0: int) -> None:
        """Phase 1's rows: every dataset extended to n0 + n rows, each non-fill chunk written once."""
        rec = self.rec
        jobs = self._chunks(block, n0)
        level = rec.gzip_level

        def encode(job: tuple[_Column, int, np.ndarray]) -> bytes | None:
            return _encode(job[2], not job[0].flag and level > 0, level)

        encoded = list(rec._pool.map(encode, jobs)) if rec._pool is not None else [encode(j) for j in jobs]
        n_end = n0 + block.shape[0]
        for col in self._columns:
            col.dsid.set_extent((n_end,) if col.width == 1 else (n_end, col.width))
        for (col, row0, _), data in zip(jobs, encoded, strict=True):
            if data is None:
                self.chunks_skipped += 1
                continue
            col.dsid.write_direct_chunk((row0,) if col.width == 1 else (row0, 0), data)
            self.chunks_written += 1

    def _write(self, final: bool) -> None:
        """Phase 1: append the buffered rows (whole chunks; at the end all) and events, flush.
        Phase 2: commit the counts, flush. A full disk stops the rows; what was committed stays."""
        rec = self.rec
        rows = self._rows
        n = len(rows) if final else len(rows) // rec.chunk_rows * rec.chunk_rows
        n_ev = len(self._events)
        n0, e0 = self.rows_committed, self.events_committed
        attrs = dict(self._pending)
        if rec.broken:
            self.rows_dropped += len(rows)
            self._rows, self._events, self._pending = [], [], {}
            return
        if n and not rec.check_room(n * ROW_LEN * 8):
            if final:  # the reserve is free now: the rows after the last commit go in as far as they fit
                room = diskspace.free_bytes(rec.path) - diskspace.BLOCK_MARGIN_BYTES
                n = max(0, min(n, room // (2 * ROW_LEN * 8)))
            else:
                n = 0  # kept in memory for the trial's end
        block = self._block(rows[:n]) if n else None
        if block is not None:
            full_before = rec.disk_full
            try:
                self._write_rows(block, n0)
            except _SEVERITY as exc:
                if not is_enospc(exc):
                    raise
                rec.mark_disk_full(f"disk full: writing {rec.path.name} failed (no space left on the device)")
            if rec.disk_full and not full_before:  # the write failed: its rows do not count
                block = None
            else:
                self._last_time_s = float(block[-1, 0])
                attrs.setdefault("duration_s", self._last_time_s)
        n = 0 if block is None else n
        if n_ev:
            _append(self._events_ds, e0, np.array(self._events, dtype=EVENT_DTYPE))
        if n or n_ev:
            rec._flush()  # on ENOSPC it flushes again into the freed reserve: phase 1 is then complete
        if rec.disk_full:
            attrs["status"] = "interrupted"
            given = str(attrs.get("reason", self._g.attrs.get("reason", "")))
            attrs["reason"] = rec.disk_full if not given or rec.disk_full in given else f"{rec.disk_full} ({given})"
        attrs["n_rows"] = n0 + n
        attrs["n_events"] = e0 + n_ev
        for name, value in attrs.items():
            self._g.attrs.modify(name, value)  # in place where type and shape allow
        rec._flush()
        self.rows_committed, self.events_committed = n0 + n, e0 + n_ev
        if n:
            self.block_rows.append(n)
        self.rows_dropped += len(rows) - n if final else 0
        self._rows = [] if final else rows[n:]
        self._events, self._pending = [], {}
        self._last_write = rec.clock()
        self._check_at = rec.min_block_rows


__all__ = ["RecorderError", "SessionMeta", "SessionRecorder", "TrialAttrs", "TrialWriter"]
