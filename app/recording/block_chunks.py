"""A block of telemetry rows cut into every dataset's chunks, each shuffled as HDF5's shuffle filter stores
it; compressing them is the caller's step, so a pool's jobs are compress-only (the deflate releases
the GIL). Nothing here touches a file.

The scalar float columns are gathered into one array, column by column, and their byte planes cut in
one copy, the flags likewise; wider columns and the packed sensor columns go one by one (the counts are
checked chunk by chunk, packing.py). Timed with `timeit` on a 1000-row block: byte-plane copies with a
short innermost axis (a width-3 column's 3 values) are ~2× slower per byte in numpy than one column's
contiguous values, hence the two ways; the whole block costs the same as cutting it column by column
(0.63 ms), most of it the packed columns. The bytes are what HDF5's own shuffle filter stores for each
chunk (tests/recording/test_deflate.py reads them back raw with `read_direct_chunk`).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Protocol

import numpy as np

from app.recording.deflate import shuffled_chunks
from app.recording.packing import Packing
from app.recording.schema import ROW_LEN


class ColumnLike(Protocol):
    dsid: object
    lo: int
    width: int
    flag: bool
    packing: Packing | None
    exact_dsid: object


Chunk = tuple[object, int, int, "np.ndarray | None", bool]
"""(dataset id, first row, width, the chunk's shuffled bytes — None when it holds only the fill value,
and is not written —, whether it is a `.exact` chunk)."""


class BlockChunks:
    """The chunk cutting for one trial's columns (`columns`: the trial writer's, all but hard links)."""

    def __init__(self, columns: Sequence[ColumnLike], chunk_rows: int, shuffle: bool = True) -> None:
        self.chunk_rows = chunk_rows
        self.shuffle = shuffle
        """False when the datasets have no shuffle filter (no compression: gzip_level 0)."""
        widths = sorted({c.width for c in columns if not c.flag and c.packing is None})
        self.groups = []
        """Per width of the plain float columns: (width, columns, their positions in a row)."""
        for w in widths:
            cols = [c for c in columns if not c.flag and c.packing is None and c.width == w]
            self.groups.append((w, cols, np.array([c.lo + k for c in cols for k in range(w)], dtype=np.intp)))
        self.flags = [c for c in columns if c.flag]
        self.flag_at = np.array([c.lo for c in self.flags], dtype=np.intp)
        self.packed = [c for c in columns if c.packing is not None]
        self.pad_row = np.full(ROW_LEN, math.nan)
        """What a chunk past the last row holds: the fill values (NaN; 0 for flags)."""
        self.pad_row[self.flag_at] = 0.0

    def chunks(self, block: np.ndarray, n0: int) -> list[Chunk]:
        """Every dataset's chunks of `block` ((n, ROW_LEN) float64, rows n0…), the last one padded."""
        c = self.chunk_rows
        pad = -block.shape[0] % c
        if pad:
            block = np.concatenate([block, np.broadcast_to(self.pad_row, (pad, ROW_LEN))])
        n_chunks = block.shape[0] // c
        starts = [n0 + k * c for k in range(n_chunks)]
        out: list[Chunk] = []
        for w, cols, at in self.groups:
            if w == 1:  # one copy of all of them, column by column, then their byte planes at once
                t = np.ascontiguousarray(block[:, at].T)  # (columns, rows)
                fill_only = np.isnan(t).reshape(len(cols), n_chunks, c).all(axis=2)
                if self.shuffle:
                    s = np.ascontiguousarray(t.view(np.uint8).reshape(len(cols), n_chunks, c, 8).transpose(0, 1, 3, 2))
                else:
                    s = t.view(np.uint8)
                s = s.reshape(len(cols), n_chunks, -1)
                for j, col in enumerate(cols):
                    out += [(col.dsid, r0, 1, None if fill_only[j, k] else s[j, k], False) for k, r0 in enumerate(starts)]
                continue
            for col in cols:  # (rows, w) each: a chunk's elements are its rows' w values in turn
                v = np.ascontiguousarray(block[:, col.lo : col.lo + w])
                fill = np.isnan(v).reshape(n_chunks, c * w).all(axis=1)
                s = shuffled_chunks(v, c, self.shuffle)
                out += [(col.dsid, r0, w, None if fill[k] else s[k], False) for k, r0 in enumerate(starts)]
        if self.flags:
            f = (block[:, self.flag_at] != 0.0).astype(np.uint8).reshape(n_chunks, c, len(self.flags))
            f = np.ascontiguousarray(f.transpose(2, 0, 1))
            written = f.any(axis=2)
            for j, col in enumerate(self.flags):
                out += [(col.dsid, r0, 1, f[j, k] if written[j, k] else None, False) for k, r0 in enumerate(starts)]
        for col in self.packed:
            values = block[:, col.lo] if col.width == 1 else block[:, col.lo : col.lo + col.width]
            counts, exact = col.packing.pack_chunks(values, c)  # type: ignore[union-attr]
            s = shuffled_chunks(counts, c, self.shuffle)
            written = counts.reshape(n_chunks, -1).any(axis=1)
            for k, r0 in enumerate(starts):
                out.append((col.dsid, r0, col.width, s[k] if written[k] else None, False))
                if not exact[k]:
                    floats = values[k * c : (k + 1) * c]
                    keep = not np.isnan(floats).all()
                    out.append((col.exact_dsid, r0, col.width, shuffled_chunks(floats, c, self.shuffle)[0] if keep else None, True))
        return out
