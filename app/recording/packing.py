"""Sensor columns stored as the rig's integer counts (docs/recording_format.md, "Packed sensor columns").

An encoder or an ADC produces whole counts; the rig turns them into physical units with one float
operation: `value = counts · scale_factor + add_offset` (the encoders: `q·n`) or
`value = counts / counts_per_unit + add_offset` (the simulated strain gauges: `n / 20` for 0.05 N·m steps).
Stored as float64 such a value costs ~5 of its 8 bytes after shuffle + deflate; as an int32 count it
costs ~1. Storing the count is lossless only if the reader's one operation gives back the very float
the rig produced, so the writer checks every chunk: it packs the counts, unpacks them as the reader
will, and compares bit for bit. A chunk where any value does not come back exactly (a value off the
grid, out of range) also stores its float64 values in the column's `<name>.exact` dataset, which the
reader takes for that chunk instead. NaN is the count `MISSING_COUNT`.

The attribute names are those of the CF conventions (`scale_factor`, `add_offset`, `missing_value`),
so netCDF-aware readers (xarray, MATLAB's ncread) unpack `scale_factor` columns themselves.
Nothing here touches a file.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

MISSING_COUNT = np.iinfo(np.int32).min
"""The stored count of a NaN value."""
_LIMIT = float(np.iinfo(np.int32).max)
_NAN_BITS = np.array(np.nan).view(np.int64)
"""The bits of the NaN `unpack` returns for the missing count."""
EXACT_SUFFIX = ".exact"
"""`<column>.exact`: the float64 values of the chunks that counts could not hold exactly."""


@dataclass(frozen=True)
class Packing:
    """How a column's physical values are made from the rig's counts.

    Exactly one of `scale_factor` (value = n·scale_factor + add_offset) and `counts_per_unit`
    (value = n / counts_per_unit + add_offset) is non-zero."""

    scale_factor: float = 0.0
    counts_per_unit: float = 0.0
    add_offset: float = 0.0

    def __post_init__(self) -> None:
        if (self.scale_factor == 0.0) == (self.counts_per_unit == 0.0):
            raise ValueError("Packing: give exactly one of scale_factor and counts_per_unit")

    def attrs(self) -> dict[str, float | int]:
        """The dataset attributes that say how to unpack it."""
        out: dict[str, float | int] = {"add_offset": self.add_offset, "missing_value": int(MISSING_COUNT)}
        if self.scale_factor:
            out["scale_factor"] = self.scale_factor
        else:
            out["counts_per_unit"] = self.counts_per_unit
        return out

    def formula(self) -> str:
        """How to unpack, in words for the dataset's description."""
        op = f"counts * {self.scale_factor!r}" if self.scale_factor else f"counts / {self.counts_per_unit!r}"
        return f"value = {op} + {self.add_offset!r}, NaN where counts == {MISSING_COUNT}"

    @staticmethod
    def from_attrs(attrs: object) -> Packing | None:
        """The packing a dataset's attributes declare, None for a plain float dataset."""
        get = getattr(attrs, "get", None)
        if get is None:
            return None
        scale, per_unit = get("scale_factor"), get("counts_per_unit")
        if scale is None and per_unit is None:
            return None
        return Packing(float(scale or 0.0), float(per_unit or 0.0), float(get("add_offset", 0.0)))

    def pack(self, values: np.ndarray) -> tuple[np.ndarray, bool]:
        """(int32 counts, whether `unpack` gives back `values` bit for bit)."""
        counts, exact = self.pack_chunks(values, max(1, len(values)))
        return counts, bool(exact.all())

    def pack_chunks(self, values: np.ndarray, chunk_rows: int) -> tuple[np.ndarray, np.ndarray]:
        """(int32 counts, per chunk of `chunk_rows` rows whether `unpack` gives its values back bit for
        bit: sign and NaN payload included). `len(values)` is a whole number of chunks.

        The check is the round trip itself: the counts unpacked with `unpack`'s own operations, compared
        bit for bit with `values` (a NaN comes back as numpy's NaN; a value off the grid, out of the
        int32 range or infinite comes back different). In place where it can: ~3× fewer passes."""
        v = np.ascontiguousarray(values, dtype=np.float64)
        bits = v.view(np.int64)
        nan = np.isnan(v)
        x = v - self.add_offset if self.add_offset else v
        x = x / self.scale_factor if self.scale_factor else x * self.counts_per_unit
        np.rint(x, out=x)
        np.copyto(x, 0.0, where=nan)
        np.clip(x, -_LIMIT + 1, _LIMIT - 1, out=x)
        counts = x.astype(np.int32)
        counts[nan] = MISSING_COUNT
        back = counts.astype(np.float64)  # unpack's operations, in its order
        if self.scale_factor:
            back *= self.scale_factor
        else:
            back /= self.counts_per_unit
        if self.add_offset:
            back += self.add_offset
        same = back.view(np.int64) == bits
        same |= nan & (bits == _NAN_BITS)
        n_chunks = len(v) // chunk_rows
        return counts, same.reshape(n_chunks, same.size // n_chunks if n_chunks else 0).all(axis=1)

    def unpack(self, counts: np.ndarray) -> np.ndarray:
        """The float64 values of `counts` (the count `MISSING_COUNT` is NaN)."""
        c = np.asarray(counts)
        n = c.astype(np.float64)
        v = n * self.scale_factor if self.scale_factor else n / self.counts_per_unit
        if self.add_offset:
            v = v + self.add_offset
        return np.where(c == MISSING_COUNT, np.nan, v)
