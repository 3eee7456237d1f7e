"""The HDF5 layout of a session file — constants and the low-level file helpers — shared by the recorder
and its trial writer (docs/recording_format.md)."""

from __future__ import annotations

import contextlib
import math
import os
from pathlib import Path

import h5py
import numpy as np

from app.recording.packing import EXACT_SUFFIX, Packing
from app.recording.records import EVENTS_DATASET, TrialAttrs
from app.recording.schema import BY_NAME, COLUMNS, column_units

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
SEVERITY = (OSError, RuntimeError, ValueError)
"""What h5py raises for a failed write."""


class RecorderError(RuntimeError):
    """A misuse of the recorder or a failed write; the message says what to do."""


def create_file(path: Path) -> h5py.File:
    """A new file in the oldest format (no consistency flags), chunk-index nodes of 2·ISTORE_K entries,
    no HDF5 file locking (readers may open it while it is recorded)."""
    fcpl = h5py.h5p.create(h5py.h5p.FILE_CREATE)
    set_istore_k(fcpl, ISTORE_K)  # superblock version 1 (HDF5 1.6+), still without consistency flags
    fapl = h5py.h5p.create(h5py.h5p.FILE_ACCESS)
    fapl.set_libver_bounds(h5py.h5f.LIBVER_EARLIEST, h5py.h5f.LIBVER_V18)
    fapl.set_file_locking(False, True)
    fid = h5py.h5f.create(os.fsencode(path), h5py.h5f.ACC_EXCL, fcpl=fcpl, fapl=fapl)
    return h5py.File(fid)


def set_istore_k(fcpl: h5py.h5p.PropFCID, k: int) -> bool:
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


def close_quietly(f: h5py.File) -> None:
    with contextlib.suppress(SEVERITY):
        f.close()


def attr_int(obj: h5py.HLObject, name: str) -> int:
    try:
        return int(obj.attrs.get(name, 0))
    except (TypeError, ValueError):
        return 0


def fsync_path(path: Path) -> None:
    fd = os.open(path, os.O_RDONLY)  # fsync on a read-only descriptor syncs the file (Linux, macOS)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


def cut_to_commit(g: h5py.Group) -> None:
    """Shrink a crashed trial's datasets to its committed `n_rows` / `n_events`."""
    counts = {name: int(g.attrs.get("n_rows", 0)) for col in COLUMNS for name in (col.name, col.name + EXACT_SUFFIX)}
    counts[EVENTS_DATASET] = int(g.attrs.get("n_events", 0))
    for name, n in counts.items():
        if name in g and g[name].shape[0] != n:
            g[name].resize(n, axis=0)


def add_trial_datasets(g: h5py.Group, attrs: TrialAttrs, chunk_rows: int, gzip_level: int,
                       links: dict[str, str], packings: dict[str, Packing]) -> None:
    """Every 1 kHz dataset of a new trial group (empty, extensible, chunks of `chunk_rows`), the
    `links` as hard links, the `packings` as int32 counts with their `.exact` companions."""
    gzip = {"compression": "gzip", "compression_opts": gzip_level} if gzip_level else {}
    for col in COLUMNS:
        if col.name in links:
            continue
        shape = (0,) if col.width == 1 else (0, col.width)
        common = {"maxshape": (None, *shape[1:]), "chunks": (chunk_rows, *shape[1:])}
        packing = packings.get(col.name)
        if col.kind == "bool":
            kind = {"dtype": np.uint8, "fillvalue": 0, **gzip}
        elif packing is not None:
            kind = {"dtype": np.int32, "fillvalue": 0, "shuffle": bool(gzip), **gzip}
        else:
            kind = {"dtype": "<f8", "fillvalue": math.nan, "shuffle": bool(gzip), **gzip}
        d = g.create_dataset(col.name, shape, **common, **kind)
        d.attrs["units"] = column_units(col, attrs.x_axis, attrs.mode)
        d.attrs["description"] = col.description
        if packing is not None:
            d.attrs.update(packing.attrs())
            d.attrs["description"] = f"{col.description} (as the rig's counts: {packing.formula()})"
            x = g.create_dataset(col.name + EXACT_SUFFIX, shape, **common, dtype="<f8", fillvalue=math.nan,
                                 shuffle=bool(gzip), **gzip)
            x.attrs["units"] = d.attrs["units"]
            x.attrs["description"] = (f"{col.name} as float64 in the chunks its counts could not hold "
                                      "exactly (none are normally stored; unwritten chunks read as NaN)")
    for alias, source in links.items():
        g[alias] = g[source]  # a hard link: one dataset, two names
        col = BY_NAME[source]
        g[source].attrs["description"] = f"{col.description}; `{alias}` is this dataset too in this trial"
    ev = g.create_dataset(EVENTS_DATASET, (0,), maxshape=(None,), dtype=EVENT_DTYPE, chunks=(EVENT_CHUNK_ROWS,))
    ev.attrs["description"] = "the trial's events in order: time since trial start, kind, detail"


def check_links(links: dict[str, str], packings: dict[str, Packing]) -> None:
    """RecorderError unless every link joins two row-schema columns of one shape and only floats are packed."""
    for alias, source in links.items():
        a, b = BY_NAME.get(alias), BY_NAME.get(source)
        if a is None or b is None or a.width != b.width or a.kind != b.kind or source in links or alias in packings:
            raise RecorderError(f"link {alias} -> {source}: both must be row-schema columns of one width and "
                                "kind, the source not itself a link, the link not packed")
    for name in packings:
        if name not in BY_NAME or BY_NAME[name].kind != "f8":
            raise RecorderError(f"packing for {name}: only float columns of the row schema can be packed")
