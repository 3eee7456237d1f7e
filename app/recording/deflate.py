"""The deflate encoder of the recorder's chunks: ISA-L's when the `isal` package is installed, else zlib's.

Both write the same standard zlib stream (RFC 1950/1951) that HDF5's deflate filter inflates, so every
HDF5 reader (h5py, MATLAB, R, HDFView) reads the file whichever encoder wrote it; only the encoding
cost and the bytes differ. Measured on the recorder's own chunks of a 60 s simulated walking trial
(`python bench/recorder.py --config level=1,threads=0`, docs/recording_format.md "Size"): zlib 1.2.13
level 1 costs 2.2–3.0 µs per 1 kHz tick on this machine, ISA-L level 1 0.9 µs, its output ~3 % larger.
ISA-L's levels are 0–3 (0 does not fall back to stored blocks: random bytes grow 25 %), so a deflate
level of 1–3 maps to ISA-L 1, 4–6 to 2, 7–9 to 3.
"""

from __future__ import annotations

import zlib
from collections.abc import Callable

import numpy as np

try:
    from isal import isal_zlib as _isal
except ImportError:  # the recorder works without it, at zlib's speed
    _isal = None


def _isal_level(level: int) -> int:
    return 1 if level <= 3 else 2 if level <= 6 else 3


def encoder(level: int) -> Callable[[bytes | memoryview], bytes]:
    """`compress(data)`: `data` as one zlib stream at deflate `level` (1–9; 0: stored as it is)."""
    if level <= 0:
        return bytes
    if _isal is not None:
        isal_level = _isal_level(level)
        return lambda data: _isal.compress(data, isal_level)
    return lambda data: zlib.compress(data, level)


def encoder_name(level: int) -> str:
    """Which encoder writes the chunks at `level`, for the file's provenance."""
    if level <= 0:
        return "none (stored)"
    if _isal is not None:
        from isal import __version__ as isal_version

        return f"ISA-L (python-isal {isal_version}) level {_isal_level(level)} for deflate level {level}"
    return f"zlib {zlib.ZLIB_RUNTIME_VERSION} level {level}"


def shuffled_chunks(values: np.ndarray, chunk_rows: int, shuffle: bool = True) -> np.ndarray:
    """`values` (whole chunks of `chunk_rows` rows, any trailing shape) as (chunks, bytes of one chunk):
    each row the chunk's bytes shuffled (byte 0 of every element, then byte 1, …) or, without
    `shuffle`, as they are."""
    v = np.ascontiguousarray(values)
    size = v.dtype.itemsize
    per_row = int(np.prod(v.shape[1:], dtype=np.int64))
    n_chunks = v.shape[0] // chunk_rows
    if size == 1 or not shuffle:
        return v.reshape(n_chunks, chunk_rows * per_row).view(np.uint8)
    b = v.view(np.uint8).reshape(n_chunks, chunk_rows * per_row, size)
    return np.ascontiguousarray(b.transpose(0, 2, 1)).reshape(n_chunks, -1)


def chunk_bytes(values: np.ndarray, shuffle: bool, compress: Callable[[bytes | memoryview], bytes]) -> bytes:
    """One chunk as HDF5's filter pipeline stores it: its bytes shuffled (`shuffled_chunks`) when
    `shuffle`, then `compress`ed (`encoder`)."""
    if len(values) == 0:
        return compress(b"")
    return compress(memoryview(shuffled_chunks(values, len(values), shuffle)[0]).cast("B"))
