"""`teleop repack SESSION.h5 [--out FILE] [--chunk-rows N]`: a copy of a finished session file in long
chunks, for sharing and archiving.

A session recorded in real time writes one 1000-row chunk per dataset per second, so that a crash loses
at most a second (docs/recording_format.md, "Crash safety"). Deflate finds less to share in a short chunk:
a 5-minute walking trial recorded that way takes ~21–22 MB, the same rows in 16000-row chunks (as the
`--speed max` dry runs write them) ~16.5–19 MB. The copy holds the same datasets, attributes, events and
hard links in the same format version, every value bit for bit (checked column by column against the
original through `app.recording.reader` before the copy is kept), only the committed rows of each
trial, and the root attributes `repacked_from` and `repacked_chunk_rows`. The original is not touched.
A packed column's `.exact` companion keeps its own chunks: they say which 1000 rows hold floats.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

import h5py
import numpy as np

from app.recording import deflate
from app.recording.h5layout import GZIP_LEVEL, create_file
from app.recording.packing import EXACT_SUFFIX
from app.recording.reader import SessionFileError, read_column, read_session
from app.recording.records import EVENTS_DATASET, TRIALS_GROUP

REPACK_CHUNK_ROWS = 16000
"""Rows per chunk of the copy: the `--speed max` dry runs' chunk (16 s at 1 kHz)."""


class RepackError(Exception):
    """The file cannot be repacked (what to do is in the message)."""


def _copy_column(src: h5py.Dataset, dst_group: h5py.Group, name: str, n: int, chunk_rows: int, compress) -> None:  # noqa: ANN001
    """`src`'s first `n` rows as stored (counts stay counts) into a new dataset of `chunk_rows`-row
    chunks, shuffled and deflated like the recorder's, fill-only chunks left unwritten."""
    shape = (n, *src.shape[1:])
    rows = max(1, min(chunk_rows, n))
    d = dst_group.create_dataset(name, shape=shape, maxshape=(None, *src.shape[1:]), dtype=src.dtype,
                                 chunks=(rows, *src.shape[1:]), compression="gzip", compression_opts=GZIP_LEVEL,
                                 shuffle=src.dtype.itemsize > 1, fillvalue=src.fillvalue)
    for key, value in src.attrs.items():
        d.attrs[key] = value
    fill = np.asarray(src.fillvalue, dtype=src.dtype)
    fill_bits = fill.view(np.int64) if src.dtype.kind == "f" else fill
    for r0 in range(0, n, rows):
        chunk = np.asarray(src[r0 : min(r0 + rows, n)])
        if chunk.shape[0] < rows:  # the last chunk: padded with the fill value, as the recorder does
            chunk = np.concatenate([chunk, np.full((rows - chunk.shape[0], *chunk.shape[1:]), fill, chunk.dtype)])
        if bool(((chunk.view(np.int64) if chunk.dtype.kind == "f" else chunk) == fill_bits).all()):
            continue  # fill only: not written, it reads as the fill value
        d.id.write_direct_chunk((r0,) + (0,) * (chunk.ndim - 1), deflate.chunk_bytes(chunk, True, compress))


def _same_bits(a: np.ndarray, b: np.ndarray) -> bool:
    if a.shape != b.shape or a.dtype != b.dtype:
        return False
    if a.dtype.kind == "f":
        return bool(np.array_equal(a.view(np.int64), b.view(np.int64)))
    return bool(np.array_equal(a, b))


def repack(path: str | os.PathLike[str], out: str | os.PathLike[str] | None = None,
           chunk_rows: int = REPACK_CHUNK_ROWS, progress=None,  # noqa: ANN001
           attrs: dict[str, object] | None = None, allow_writer: str = "", resumable: bool = False) -> Path:
    """Write the copy (default `<stem>.repacked.h5` beside the file) and return its path.

    `resumable`: the copy is created as the recorder creates its files (`h5layout.create_file`: its
    chunk-index nodes of 512 entries, so trials recorded into it by a resume never split one), else
    with HDF5's default nodes (64 entries: ~20 KB less per dataset; a copy to share). `progress(line)` is
    called after each trial (it may raise to stop: the partial copy is removed); `attrs`: more root
    attributes of the copy; `allow_writer`: a live `writer` that is no refusal (compact.py's own mark)."""
    src_path = Path(path)
    try:
        info = read_session(src_path)
    except SessionFileError as err:
        raise RepackError(str(err)) from None
    if info.writer_alive and str(info.attrs.get("writer", "")) != allow_writer:
        raise RepackError(f"{src_path}: still being recorded; repack it once the session has ended")
    if chunk_rows < 1000:
        raise RepackError(f"--chunk-rows {chunk_rows}: use 1000 or more (longer chunks compress better)")
    target = Path(out) if out else src_path.with_name(src_path.stem + ".repacked.h5")
    if target.exists():
        raise RepackError(f"{target}: exists; remove it or choose another --out")
    compress = deflate.encoder(GZIP_LEVEL)
    try:
        with h5py.File(src_path, "r", locking=False) as f, _new_file(target, resumable) as g:
            for key, value in f.attrs.items():
                g.attrs[key] = value
            g.attrs["writer"] = ""
            g.attrs["repacked_from"] = src_path.name
            g.attrs["repacked_chunk_rows"] = chunk_rows
            for key, value in (attrs or {}).items():
                g.attrs[key] = value
            dst_trials = g.create_group(TRIALS_GROUP)
            names = sorted(f[TRIALS_GROUP])
            for i, gname in enumerate(names):
                _copy_trial(f[TRIALS_GROUP][gname], dst_trials.create_group(gname), chunk_rows, compress)
                if progress is not None:
                    progress(f"repack: {i + 1}/{len(names)} {gname}")
        _check(src_path, target)
    except BaseException:
        target.unlink(missing_ok=True)
        raise
    return target


def _new_file(target: Path, resumable: bool) -> h5py.File:
    return create_file(target) if resumable else h5py.File(target, "w-", libver="earliest")


def _copy_trial(src: h5py.Group, dst: h5py.Group, chunk_rows: int, compress) -> None:  # noqa: ANN001
    for key, value in src.attrs.items():
        dst.attrs[key] = value
    n = int(src.attrs.get("n_rows", 0))
    if "chunk_rows" in src.attrs:  # the copy's rows per chunk of its 1 kHz datasets
        dst.attrs["chunk_rows"] = max(1, min(chunk_rows, n))
    seen: dict[int, str] = {}
    for name in sorted(src):
        obj = src[name]
        addr = h5py.h5o.get_info(obj.id).addr  # one object, two names: a hard link
        if addr in seen:  # display_x linked to its source column: linked again in the copy
            dst[name] = dst[seen[addr]]
            continue
        seen[addr] = name
        if not isinstance(obj, h5py.Dataset):
            src.copy(obj, dst, name=name)
        elif name == EVENTS_DATASET or name.endswith(EXACT_SUFFIX) or obj.ndim == 0 or obj.shape[0] < n:
            src.copy(obj, dst, name=name)  # as they are: events, the `.exact` chunks' layout, odd ones
        else:
            _copy_column(obj, dst, name, n, chunk_rows, compress)


def _check(src_path: Path, target: Path) -> None:
    """Every committed value of every trial reads back the same, and the events are the same."""
    with h5py.File(src_path, "r", locking=False) as f, h5py.File(target, "r") as g:
        for gname in f[TRIALS_GROUP]:
            a, b = f[TRIALS_GROUP][gname], g[TRIALS_GROUP][gname]
            n = int(a.attrs.get("n_rows", 0))
            for name, ds in a.items():
                if name.endswith(EXACT_SUFFIX) or not isinstance(ds, h5py.Dataset):
                    continue
                if name == EVENTS_DATASET:
                    same = bool(np.array_equal(ds[:], b[name][:]))
                else:
                    same = ds.ndim > 0 and _same_bits(read_column(a, name, 0, n), read_column(b, name, 0, n))
                if not same:
                    raise RepackError(f"{target}: {gname}/{name} did not read back the same; the copy was removed")


def repack_command(session: str, out: str | None, chunk_rows: int) -> int:
    try:
        target = repack(session, out, chunk_rows, progress=lambda line: print(line, file=sys.stderr))
    except RepackError as err:
        print(f"teleop repack: {err}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:  # the partial copy is already removed
        print("teleop repack: stopped (Ctrl+C); no copy was kept, the original is untouched", file=sys.stderr)
        return 130
    before, after = Path(session).stat().st_size, target.stat().st_size
    print(f"teleop repack: {before / 1e6:.1f} MB -> {after / 1e6:.1f} MB ({after / before:.0%}), every value "
          f"checked", file=sys.stderr)
    print(target)
    return 0
