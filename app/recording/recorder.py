"""Crash-safe HDF5 session recorder (format and reasoning: docs/recording_format.md).

A `kill -9` at any moment leaves a file that plain `h5py.File(path, "r")` opens, with every row but
at most the last second:
- oldest HDF5 format (superblock v0): no "open for write" flag, so no `h5clear` after a crash
  (`libver="latest"` and SWMR set that flag and HDF5 then refuses plain opens);
- no HDF5 call between block writes, so the file on disk is what the last flush left;
- two-phase commit per block: append rows and events, flush; then set `n_rows`/`n_events`, flush
  (with `fsync`, each phase also reaches the disk in order: power loss behaves the same);
- each write covers rows [n_rows, n_rows + block) and resizes to exactly that: a failed write is redone;
- compressed chunks (gzip + shuffle, format version 2; version 3 adds packed sensor columns and
  hard-linked ones, see packing.py and begin_trial) are each written exactly once, to new space:
  a chunk holds `min_block_rows` rows, every block but a trial's last is whole chunks, and the
  recorder compresses them itself (`write_direct_chunk`), so no committed chunk is ever rewritten
  (a rewritten compressed chunk moves, and its old place could be reused before the index points
  away from it). A chunk in which a column holds only its fill value (NaN, or 0 for flags) is not
  written at all: HDF5 returns the fill value for it, so a column that carries nothing in a trial's
  mode costs no space and still reads as full-length NaN.
Rows are buffered packed (one `struct` pack per tick, the loop's tuple freed at once) and cut into
chunks once per block with numpy (block_chunks.py); a
block is written once `min_block_rows` are buffered and `write_interval_s` of wall time passed, or at
`max_block_rows` (1 kHz real time: every 1000 rows; headless: `max_block_rows` at a time).
A full disk ends the recording cleanly (`app/recording/diskspace.py`): the trial `interrupted`,
reason "disk full", every committed block readable.
"""

from __future__ import annotations

import os
import re
import time
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from datetime import datetime
from pathlib import Path

import h5py

from app.recording import deflate, diskspace
from app.recording.diskspace import DiskFull, is_enospc
from app.recording.h5layout import (  # noqa: F401 - the layout's constants, re-exported
    CHUNK_ROWS,
    EVENT_CHUNK_ROWS,
    EVENT_DTYPE,
    GZIP_LEVEL,
    ISTORE_K,
    LIBVER,
    MAX_BLOCK_ROWS,
    RecorderError,
    add_trial_datasets,
    attr_int,
    check_links,
    close_quietly,
    create_file,
    cut_to_commit,
    fsync_path,
)
from app.recording.h5layout import SEVERITY as _SEVERITY
from app.recording.packing import Packing
from app.recording.provenance import provenance
from app.recording.reader import read_session, writer_identity
from app.recording.records import (
    FORMAT_VERSION,
    RUNNING,
    SESSION_STATUSES,
    TRIALS_GROUP,
    SessionMeta,
    TrialAttrs,
    now_iso,
)
from app.recording.trial_writer import TrialWriter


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
        self.compress = deflate.encoder(gzip_level)
        """Each chunk's deflate encoder (app/recording/deflate.py: ISA-L's, or zlib's)."""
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
                f = create_file(path)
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
            f.attrs["deflate_encoder"] = deflate.encoder_name(rec.gzip_level)
            rec._flush()
            rec._sync_dir()
        except _SEVERITY as exc:  # nothing recorded yet: no file rather than a broken one
            close_quietly(f)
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
                    cut_to_commit(f[t.group])
                    f[t.group].attrs.update({"status": "interrupted", "reason": t.reason})
            f.attrs["session_status"] = RUNNING
            f.attrs["writer"] = writer_identity()
            if attr_int(f, "format_version") < FORMAT_VERSION:
                f.attrs["format_version"] = FORMAT_VERSION  # new groups are the current version; old ones still read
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

    def begin_trial(self, attrs: TrialAttrs, links: dict[str, str] | None = None,
                    packings: dict[str, Packing] | None = None) -> TrialWriter:
        """Create the trial's group (status `running`) and return its writer.

        `links`: {column: column it always equals} in this trial (`display_x` is `gait_phase_pct` in a
        gait trial): stored once, the name a hard link (the writer checks every block). `packings`:
        {sensor column: how the rig makes it from counts}: stored as int32 counts (packing.py)."""
        f = self._file()
        if self._trial is not None:
            key = self._trial.attrs.key
            raise RecorderError(f"trial {key} is still being recorded; end it before beginning {attrs.key}")
        if self.disk_full or self.broken:
            raise RecorderError(f"{self.path}: cannot begin trial {attrs.key}: {self.disk_full or self.broken}")
        links, packings = dict(links or {}), dict(packings or {})
        check_links(links, packings)
        name = f"/{TRIALS_GROUP}/{self._next_number:03d}_{_safe_name(attrs.block)}__{_safe_name(attrs.trial)}"
        try:
            g = f.create_group(name)
            g.attrs.update(attrs.group_attrs())
            g.attrs.update({"status": RUNNING, "reason": "", "duration_s": 0.0, "late_ticks": 0, "notes": "",
                            "n_rows": 0, "n_events": 0, "start_time": now_iso(), "chunk_rows": self.chunk_rows})
            add_trial_datasets(g, attrs, self.chunk_rows, self.gzip_level, links, packings)
        except _SEVERITY as exc:
            if not is_enospc(exc):
                raise
            self._flush()  # frees the reserve, marks the disk full, and says so if the file could not be kept
            raise DiskFull(f"{self.path}: {self.disk_full}") from None
        self._flush()
        self._next_number += 1
        self._trial = TrialWriter(self, g, attrs, links)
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
            close_quietly(self._f)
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

    def annotate_trial(self, group: str, attrs: dict[str, object]) -> None:
        """Set attributes of a trial group that has ended (e.g. the abort reason typed afterwards)."""
        g = self._file()[group]
        for name, value in attrs.items():
            g.attrs[name] = value
        self._flush()

    def annotate_session(self, attrs: dict[str, object]) -> None:
        """Set root attributes after the start (the GUI's skips and checklist ticks, as JSON text)."""
        self._file().attrs.update(attrs)
        self._flush()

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
                fsync_path(self.path)
        except _SEVERITY as exc:
            if not is_enospc(exc):
                self.broken = f"writing the session file failed ({exc})"
                raise RecorderError(f"{self.path}: {self.broken}") from exc
            self.mark_disk_full(f"disk full: writing {self.path.name} failed (no space left on the device)")
            try:
                f.flush()
                if self.fsync:
                    fsync_path(self.path)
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
            fsync_path(self.path.parent)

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


__all__ = ["RecorderError", "SessionMeta", "SessionRecorder", "TrialAttrs", "TrialWriter"]
