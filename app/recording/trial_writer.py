"""One trial's writer: buffers the 1 kHz rows and events and writes them as compressed chunks with a
two-phase commit (the reasoning is in app/recording/recorder.py and docs/recording_format.md)."""

from __future__ import annotations

import math
import struct
from collections.abc import Callable
from concurrent.futures import Future
from typing import TYPE_CHECKING

import h5py
import numpy as np

from app.recording import diskspace
from app.recording.block_chunks import BlockChunks, Chunk
from app.recording.diskspace import is_enospc
from app.recording.h5layout import EVENT_DTYPE, SEVERITY, RecorderError
from app.recording.packing import EXACT_SUFFIX, Packing
from app.recording.records import EVENTS_DATASET, TRIAL_STATUSES, TrialAttrs
from app.recording.schema import COLUMN_OFFSETS, COLUMNS, ROW_FIELDS, ROW_LEN

if TYPE_CHECKING:
    from app.recording.recorder import SessionRecorder

def _append(d: h5py.Dataset, n0: int, values: np.ndarray) -> None:
    """Resize `d` to n0 + len(values) rows and write `values` there (low-level: ~3× less overhead)."""
    values = np.ascontiguousarray(values)
    dsid = d.id
    dsid.set_extent((n0 + values.shape[0], *values.shape[1:]))
    file_space = dsid.get_space()
    file_space.select_hyperslab((n0,) + (0,) * (values.ndim - 1), values.shape)
    dsid.write(h5py.h5s.create_simple(values.shape), file_space, values)


_ROW = struct.Struct(f"<{ROW_LEN}d")
"""One row as the bytes of ROW_LEN little-endian float64 (bools as 0.0/1.0). Each row is packed as it
is appended: the loop's tuple and its floats are freed at once, so the next tick reuses them from
Python's free lists instead of a second's worth of them waiting for the block (measured flat out,
`bench/recorder.py`'s loop: ~0.35 µs/tick less than keeping the tuples and packing at the block); the
block is then one `join` of the packed rows, read as one array."""
_pack = _ROW.pack


def _time_of(packed: bytes) -> float:
    """A packed row's `time_s` (its first value)."""
    return float(struct.unpack_from("<d", packed)[0])


def _compress(raw: np.ndarray | None, compress: Callable[[bytes | memoryview], bytes]) -> bytes | None:
    """A chunk's shuffled bytes (block_chunks.py) as its filter pipeline stores them; None stays None
    (a chunk holding only the fill value is not written). No HDF5 call: the pool may run it."""
    return None if raw is None else compress(memoryview(raw).cast("B"))


_Encoded = list[tuple[h5py.h5d.DatasetID, int, int, "bytes | None", bool]]
"""(dataset, first row, width, the chunk as stored or None for a fill-only chunk, whether it is `.exact`)."""


class _Column:
    """One dataset of the trial as the writer sees it (a packed sensor column also has its `.exact`)."""

    __slots__ = ("name", "dsid", "lo", "hi", "width", "flag", "fill", "packing", "exact_dsid")

    def __init__(self, name: str, g: h5py.Group, lo: int, width: int, flag: bool) -> None:
        d = g[name]
        self.name, self.dsid, self.lo, self.hi, self.width, self.flag = name, d.id, lo, lo + width, width, flag
        self.fill = 0 if flag else math.nan
        self.packing = None if flag else Packing.from_attrs(d.attrs)
        self.exact_dsid = g[name + EXACT_SUFFIX].id if self.packing is not None else None


class TrialWriter:
    """Appends one trial's rows and events; `end` closes the trial."""

    def __init__(self, rec: SessionRecorder, group: h5py.Group, attrs: TrialAttrs,
                 links: dict[str, str] | None = None) -> None:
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
        self.chunks_exact = 0
        """Chunks of packed columns that also stored their float64 values (counts could not hold them)."""
        self._g = group
        links = links or {}
        self._columns = [_Column(col.name, group, COLUMN_OFFSETS[col.name], col.width, col.kind == "bool")
                         for col in COLUMNS if col.name not in links]
        self._cutter = BlockChunks(self._columns, rec.chunk_rows, shuffle=rec.gzip_level > 0)
        self._links = [(name, COLUMN_OFFSETS[name], COLUMN_OFFSETS[source]) for name, source in links.items()]
        """(column, its row index, the row index of the column it is a hard link to): checked per block."""
        self._events_ds = group[EVENTS_DATASET]
        self._rows: list[bytes] = []
        """The rows since the last commit, each packed (`_ROW`)."""
        self._ahead: list[Future[_Encoded]] = []
        """With a compression pool: the encoding of the buffer's first whole chunks, started as each filled
        (the pool converts and compresses them while the loop goes on; only `_write` touches the file)."""
        self._events: list[tuple[float, str, str]] = []
        self._pending: dict[str, object] = {}
        self._last_time_s = 0.0
        self._last_write = rec.clock()
        self._check_at = rec.min_block_rows
        self._check_every = max(1, min(250, rec.min_block_rows))
        self._ended = False
        self.clock_stamp: Callable[[], float] | None = None
        """A clock to stamp with every block (LSL's `local_clock` with `--lsl`): an `lsl_clock` event at
        the newest row's time, its detail the clock's reading."""

    def append(self, row: tuple[float | bool, ...]) -> None:
        """One tick: a flat tuple of ROW_LEN floats/bools in the order of ROW_FIELDS. A row that is not
        that raises RecorderError here, and nothing of it is kept."""
        try:
            packed = _pack(*row)
        except (struct.error, TypeError):
            raise self._bad_row(row) from None
        rows = self._rows
        rows.append(packed)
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
        self._write(final=False)

    def end(self, status: str, reason: str = "", duration_s: float | None = None, late_ticks: int = 0) -> None:
        """Write the rest, then set `status`, `reason`, `duration_s` (None/NaN: the last time_s), `late_ticks`.

        After a full disk the trial is `interrupted` whatever `status` says, and the reason says why."""
        self._check_active()
        if status not in TRIAL_STATUSES:
            raise RecorderError(f"trial status {status!r}: use one of {', '.join(TRIAL_STATUSES)}")
        if self._rows:
            self._last_time_s = _time_of(self._rows[-1])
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
                del self._ahead[cap // rec.chunk_rows :]
            self._check_at = len(self._rows) + self._check_every
            return
        n = len(self._rows)
        if n >= rec.max_block_rows or rec.clock() - self._last_write >= rec.write_interval_s:
            self._write(final=False)
        else:
            self._check_at = min(n + self._check_every, rec.max_block_rows)
            self._encode_ahead()

    def _encode_ahead(self) -> None:
        """Hand each whole chunk buffered since the last commit to the pool, once."""
        pool, c = self.rec._pool, self.rec.chunk_rows
        if pool is None:
            return
        rows, ahead, n0 = self._rows, self._ahead, self.rows_committed
        while (len(ahead) + 1) * c <= len(rows):
            k = len(ahead)
            ahead.append(pool.submit(self._encode_rows, rows[k * c : (k + 1) * c], n0 + k * c))

    def _block(self, rows: list[bytes]) -> np.ndarray:
        """The packed rows as one (n, ROW_LEN) float64 array."""
        return np.frombuffer(b"".join(rows), np.float64).reshape(len(rows), ROW_LEN)

    def _bad_row(self, row: object) -> RecorderError:
        n = len(row) if isinstance(row, tuple | list) else None
        got = f"got rows of length [{n}]" if n is not None and n != ROW_LEN else "got a value that is not a number"
        return RecorderError(
            f"trial {self.attrs.key}: rows must hold {ROW_LEN} values (numbers) in the order of "
            f"app.recording.schema.ROW_FIELDS ({ROW_FIELDS[0]} … {ROW_FIELDS[-1]}); {got}")

    def _chunks(self, block: np.ndarray, n0: int) -> list[Chunk]:
        """Every chunk of the block, shuffled (block_chunks.py; the last one padded with fill values):
        a packed column's chunk is its counts, plus its float64 values in `.exact` when the counts do
        not give them back bit for bit (packing.py). A row breaking a hard link is refused first."""
        for name, at, source in self._links:
            if not np.array_equal(block[:, at], block[:, source], equal_nan=True):
                raise RecorderError(f"trial {self.attrs.key}: {name} is recorded as a link to {ROW_FIELDS[source]} "
                                    f"but a row holds a different value; record it without the link")
        return self._cutter.chunks(block, n0)

    def _encode_rows(self, rows: list[bytes], n0: int) -> _Encoded:
        """Rows n0… as their chunks, compressed. No HDF5 call: the pool may run it."""
        compress = self.rec.compress
        return [(dsid, row0, width, _compress(raw, compress), exact)  # type: ignore[misc]
                for dsid, row0, width, raw, exact in self._chunks(self._block(rows), n0)]

    def _write_rows(self, rows: list[bytes], n0: int) -> None:
        """Phase 1's rows: every dataset extended to n0 + n rows, each non-fill chunk written once. The
        chunks the pool encoded ahead are taken as they are; the rest are encoded now (by the pool too)."""
        rec, c, n = self.rec, self.rec.chunk_rows, len(rows)
        ready = min(len(self._ahead), n // c)
        parts = [f.result() for f in self._ahead[:ready]]  # a link a row broke raises here, before any write
        rest = [rows[i : min(i + c, n)] for i in range(ready * c, n, c)]
        if rec._pool is not None and rest:  # the pool compresses the chunks of every column in parallel
            compress = rec.compress
            jobs = [j for k, part in enumerate(rest) for j in self._chunks(self._block(part), n0 + (ready + k) * c)]
            data = rec._pool.map(lambda job: _compress(job[3], compress), jobs)
            parts.append([(d, r, w, b, x) for (d, r, w, _, x), b in zip(jobs, data, strict=True)])  # type: ignore[misc]
        else:
            parts += [self._encode_rows(part, n0 + (ready + k) * c) for k, part in enumerate(rest)]
        del self._ahead[:ready]
        n_end = n0 + n
        for col in self._columns:
            col.dsid.set_extent((n_end,) if col.width == 1 else (n_end, col.width))
            if col.exact_dsid is not None:
                col.exact_dsid.set_extent((n_end,) if col.width == 1 else (n_end, col.width))
        for part in parts:
            for dsid, row0, width, data, exact in part:
                if data is None:
                    self.chunks_skipped += 1
                    continue
                dsid.write_direct_chunk((row0,) if width == 1 else (row0, 0), data)
                self.chunks_written += 1
                self.chunks_exact += exact

    def _write(self, final: bool) -> None:
        """Phase 1: append the buffered rows (whole chunks; at the end all) and events, flush.
        Phase 2: commit the counts, flush. A full disk stops the rows; what was committed stays."""
        rec = self.rec
        rows = self._rows
        n = len(rows) if final else len(rows) // rec.chunk_rows * rec.chunk_rows
        if self.clock_stamp is not None and n:
            self._events.append((_time_of(rows[-1]), "lsl_clock", repr(float(self.clock_stamp()))))
        n_ev = len(self._events)
        n0, e0 = self.rows_committed, self.events_committed
        attrs = dict(self._pending)
        if rec.broken:
            self.rows_dropped += len(rows)
            self._rows, self._events, self._pending, self._ahead = [], [], {}, []
            return
        if n and not rec.check_room(n * ROW_LEN * 8):
            if final:  # the reserve is free now: the rows after the last commit go in as far as they fit
                room = diskspace.free_bytes(rec.path) - diskspace.BLOCK_MARGIN_BYTES
                n = max(0, min(n, room // (2 * ROW_LEN * 8)))
            else:
                n = 0  # kept in memory for the trial's end
        written = n > 0
        if written:
            full_before = rec.disk_full
            try:
                self._write_rows(rows[:n], n0)
            except SEVERITY as exc:
                if not is_enospc(exc):
                    raise
                rec.mark_disk_full(f"disk full: writing {rec.path.name} failed (no space left on the device)")
            if rec.disk_full and not full_before:  # the write failed: its rows do not count
                written = False
            else:
                self._last_time_s = _time_of(rows[n - 1])
                attrs.setdefault("duration_s", self._last_time_s)
        n = n if written else 0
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
        if final or n:
            self._ahead = []  # all taken (or their rows are gone)
        self._events, self._pending = [], {}
        self._last_write = rec.clock()
        self._check_at = rec.min_block_rows
