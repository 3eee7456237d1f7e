"""The telemetry ring: a single-producer single-consumer ring of float64 rows in shared memory.

The control process writes one row per tick (`ROW_FIELDS` order); the GUI process reads everything
that arrived since its last read as one numpy block. Layout of the shared block:

    header: int64[8]  — [0] rows written (monotonic), [1] rows read (monotonic), [2] overflows,
                        [3] capacity (rows), [4] width (floats per row), [5] magic
    data:   float64[capacity, width]

Row n lives at slot n % capacity. Only the producer writes the write counter and only the consumer
the read counter; each counter is an aligned 8-byte store (atomic on x86-64 and arm64), and the
producer stores the row before it advances the counter. The producer never overwrites an unread
row: when the ring is full it drops the row and counts an overflow (with ≥ 60 s of capacity that
means the GUI stopped reading; it must not happen in practice, and the count says if it did).
"""

from __future__ import annotations

import contextlib
import math
import struct
from multiprocessing import resource_tracker, shared_memory

import numpy as np

_HEADER = 8
_W, _R, _OVERFLOW, _CAP, _WIDTH, _MAGIC = range(6)
MAGIC = 0x7E1E0F
DEFAULT_SECONDS = 60.0


def capacity_for(seconds: float, rate_hz: float = 1000.0) -> int:
    """Rows needed to hold `seconds` of telemetry at `rate_hz`."""
    return int(math.ceil(seconds * rate_hz))


class TelemetryRing:
    """Create with `TelemetryRing.create(width, capacity)`; the other process attaches by `name`."""

    def __init__(self, shm: shared_memory.SharedMemory, owner: bool) -> None:
        self._shm = shm
        self.owner = owner
        self._hdr = np.ndarray((_HEADER,), dtype=np.int64, buffer=shm.buf, offset=0)
        if int(self._hdr[_MAGIC]) != MAGIC:
            raise ValueError(f"shared memory {shm.name!r} is not a telemetry ring (wrong magic number)")
        self.capacity = int(self._hdr[_CAP])
        self.width = int(self._hdr[_WIDTH])
        self._data = np.ndarray((self.capacity, self.width), dtype=np.float64, buffer=shm.buf,
                                offset=_HEADER * 8)
        # the producer's hot path: header as int64 memoryview, rows packed with one precompiled struct
        self._counters = shm.buf[:_HEADER * 8].cast("q")
        self._buf = shm.buf
        self._pack = struct.Struct(f"{self.width}d").pack_into
        self._row_bytes = self.width * 8
        self._w = int(self._hdr[_W])  # producer's private copy of its own counter
        self._free = 0  # rows the producer knows it may write without looking at the read counter
        self._closed = False

    @classmethod
    def create(cls, width: int, capacity: int) -> TelemetryRing:
        if width < 1 or capacity < 2:
            raise ValueError(f"a ring needs width ≥ 1 and capacity ≥ 2 rows, got {width} × {capacity}")
        shm = shared_memory.SharedMemory(create=True, size=(_HEADER + capacity * width) * 8)
        hdr = np.ndarray((_HEADER,), dtype=np.int64, buffer=shm.buf)
        hdr[:] = 0
        hdr[_CAP], hdr[_WIDTH], hdr[_MAGIC] = capacity, width, MAGIC
        del hdr
        return cls(shm, owner=True)

    @classmethod
    def attach(cls, name: str, track: bool = True) -> TelemetryRing:
        """Map an existing ring. `track=False` keeps this process's resource tracker from unlinking it
        (for a process that is not a child of the owner, e.g. a test reading a dead GUI's ring)."""
        shm = shared_memory.SharedMemory(name=name)
        if not track:
            resource_tracker.unregister(shm._name, "shared_memory")  # noqa: SLF001 - Python 3.11 API gap
        return cls(shm, owner=False)

    @property
    def name(self) -> str:
        return self._shm.name

    # ------------------------------------------------------------------ producer side
    def push(self, row) -> bool:
        """Append one row (a sequence of `width` floats or bools). False (and an overflow counted) if
        the ring is full: an unread row is never overwritten."""
        w = self._w
        if self._free <= 0:
            c = self._counters
            self._free = self.capacity - (w - c[_R])
            if self._free <= 0:
                c[_OVERFLOW] += 1
                return False
        self._pack(self._buf, _HEADER * 8 + (w % self.capacity) * self._row_bytes, *row)
        self._free -= 1
        self._w = w + 1
        self._counters[_W] = w + 1
        return True

    @property
    def pushed(self) -> int:
        """Rows this producer has written (its private counter: no shared-memory read)."""
        return self._w

    @property
    def written(self) -> int:
        """Rows written so far (the producer's counter, read from the shared block)."""
        return int(self._hdr[_W])

    # ------------------------------------------------------------------ consumer side
    @property
    def read_count(self) -> int:
        return int(self._hdr[_R])

    @property
    def overflows(self) -> int:
        return int(self._hdr[_OVERFLOW])

    def available(self) -> int:
        return int(self._hdr[_W]) - int(self._hdr[_R])

    def read(self, limit: int | None = None) -> tuple[int, np.ndarray]:
        """Every unread row (at most up to row count `limit`) as one (n, width) copy, and the count of
        the first of them. Frees their slots for the producer."""
        hdr = self._hdr
        r = int(hdr[_R])
        w = int(hdr[_W])
        if limit is not None and limit < w:
            w = max(limit, r)
        n = w - r
        if n <= 0:
            return r, np.empty((0, self.width))
        cap = self.capacity
        i, j = r % cap, w % cap
        if i < j or j == 0:
            block = self._data[i:i + n].copy()
        else:
            block = np.concatenate((self._data[i:], self._data[:j]))
        hdr[_R] = w
        return r, block

    def last(self, n: int) -> np.ndarray:
        """A copy of the newest `n` written rows (read or not), oldest first; does not consume."""
        w = int(self._hdr[_W])
        n = max(0, min(n, w, self.capacity))
        idx = np.arange(w - n, w) % self.capacity
        return self._data[idx].copy()

    # ------------------------------------------------------------------ lifetime
    def close(self) -> None:
        """Unmap (and, for the creator, unlink) the shared block."""
        if self._closed:
            return
        self._closed = True
        self._counters.release()
        del self._hdr, self._data, self._counters, self._buf
        self._shm.close()
        if self.owner:
            with contextlib.suppress(FileNotFoundError):
                self._shm.unlink()

    def unlink(self) -> None:
        """Remove the name of a ring this process did not create (its creator died)."""
        with contextlib.suppress(FileNotFoundError):
            shared_memory.SharedMemory(name=self.name).unlink()
