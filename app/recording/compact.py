"""Compaction at a session's close: a file recorded in 1000-row chunks rewritten in 16000-row chunks,
verified, in place.

While a session is recorded at 1 kHz, every dataset gets one 1000-row chunk per second, so a crash loses
at most a second (docs/recording_format.md, "Crash safety"); deflate finds less to share in a short
chunk (a 5-minute walking trial: ~21–22 MB). Once the recorder has closed the file, nothing can be lost
to a crash any more, so `teleop run` and `teleop gui` then rewrite it with `repack` (16000-row chunks:
~18.5–19 MB for that trial): the copy is written beside the file as `<stem>.compacting.h5`, every
committed value read back from both and compared bit for bit, synced to the disk, and only then renamed
over the original (one atomic `rename`). Whatever stops it — a full disk, an error, Ctrl+C, a kill —
leaves the original as the recorder closed it (a killed compaction leaves its `.compacting.h5`, which
the next compaction of that file removes; session listings ignore it). A file whose trials are all in
long chunks already (a `--speed max` dry run) is left as it is.
"""

from __future__ import annotations

import contextlib
import os
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import h5py

from app.recording import diskspace
from app.recording.h5layout import fsync_path
from app.recording.liveness import writer_identity
from app.recording.reader import SessionFileError, read_session
from app.recording.records import TRIALS_GROUP
from app.recording.repack import REPACK_CHUNK_ROWS, RepackError, repack

TEMP_SUFFIX = ".compacting.h5"
"""The name ending of the copy while it is written and checked (never a session file of its own)."""


@dataclass(frozen=True)
class Compaction:
    """What happened: bytes before and after (equal when nothing was done) and, if it was not done, why."""

    before_bytes: int
    after_bytes: int
    skipped: str = ""

    def summary(self, name: str) -> str:
        if self.skipped:
            return f"{name}: not compacted ({self.skipped})"
        return (f"{name}: compacted {self.before_bytes / 1e6:.1f} MB -> {self.after_bytes / 1e6:.1f} MB "
                f"({self.after_bytes / max(self.before_bytes, 1):.0%}; 16000-row chunks, every value checked)")


def temp_path(path: str | os.PathLike[str]) -> Path:
    p = Path(path)
    return p.with_name(p.stem + TEMP_SUFFIX)


def is_temp(path: str | os.PathLike[str]) -> bool:
    """A compaction's copy in progress (or left by a kill): not a session file to list."""
    return Path(path).name.endswith(TEMP_SUFFIX)


def short_chunk_rows(path: str | os.PathLike[str]) -> int:
    """How many trial groups of the file have chunks shorter than the trial or `REPACK_CHUNK_ROWS` rows."""
    with h5py.File(path, "r", locking=False) as f:
        trials = f.get(TRIALS_GROUP)
        if trials is None:
            return 0
        n_short = 0
        for g in trials.values():
            n = int(g.attrs.get("n_rows", 0))
            n_short += int(g.attrs.get("chunk_rows", REPACK_CHUNK_ROWS)) < min(n, REPACK_CHUNK_ROWS)
        return n_short


def _set_writer(path: Path, identity: str) -> None:
    with h5py.File(path, "r+", locking=False) as f:
        f.attrs["writer"] = identity
        f.flush()


def _writer(path: Path) -> str:
    with h5py.File(path, "r", locking=False) as f:
        return str(f.attrs.get("writer", ""))


def compact(path: str | os.PathLike[str], progress: Callable[[str], None] | None = None,
            by: str = "") -> Compaction:
    """Rewrite the closed session file at `path` in 16000-row chunks (see the module docstring).

    While it works, the file's root attribute `writer` names this process, so a `--resume` of the file
    started meanwhile is refused (a live writer) instead of writing into the file about to be replaced;
    it is cleared again if the compaction is not done. `progress(line)` after each trial (it may raise,
    e.g. KeyboardInterrupt, to stop: the original is kept); `by`: who compacted (root attribute
    `compacted_by`). Raises only what `progress` raises; a compaction that cannot be done is reported
    in `Compaction.skipped`."""
    p = Path(path)
    before = p.stat().st_size
    tmp = temp_path(p)
    tmp.unlink(missing_ok=True)  # left by a compaction that was killed: never the only copy
    try:
        if short_chunk_rows(p) == 0:
            return Compaction(before, before, "its trials are in long chunks already")
        if read_session(p).writer_alive:
            return Compaction(before, before, "a process is recording it")
    except (OSError, SessionFileError) as exc:
        return Compaction(before, before, f"cannot read it ({exc})")
    free = diskspace.free_bytes(p)
    if free < before + diskspace.BLOCK_MARGIN_BYTES:
        return Compaction(before, before, f"{diskspace.mb(free)} free on its disk, the copy needs about "
                                          f"{diskspace.mb(before)}; `teleop repack` it on another disk")
    me = f"{writer_identity()} compacting"
    done = False
    try:
        _set_writer(p, me)
        repack(p, tmp, REPACK_CHUNK_ROWS, progress=progress, attrs={"compacted_by": by or "compact"},
               allow_writer=me, resumable=True)
        if _writer(p) != me:
            raise RepackError("another process opened it meanwhile")
        fsync_path(tmp)
        os.replace(tmp, p)  # the copy's `writer` is empty
        done = True
        fsync_path(p.parent)
    except (RepackError, OSError, RuntimeError, ValueError) as exc:
        return Compaction(before, before, f"{exc}; the file is as recorded")
    finally:
        if not done:
            tmp.unlink(missing_ok=True)
            with contextlib.suppress(OSError, RuntimeError, ValueError):
                _set_writer(p, "")
    return Compaction(before, p.stat().st_size)
