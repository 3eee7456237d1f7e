"""Free disk space for a session file: the estimate before a start, the reserve kept while recording.

A full disk must never cost a readable file (issue 12): HDF5 writes that fail half-way can leave a
superblock whose end-of-file lies beyond what reached the disk, and then nothing opens the file.
The recorder therefore
- checks, before a session (or a resume) writes anything, that the disk holds what the remaining
  trials need (`session_bytes` plus `RESERVE_BYTES`), and refuses otherwise;
- keeps a **reserve** while it records: a hidden file `.<session>.h5.reserve` of `RESERVE_BYTES`,
  allocated before the session file is written (`posix_fallocate`: the blocks really exist). When a
  block would not fit in the free space (checked before each block) or a write fails with ENOSPC,
  the recorder deletes the reserve, and the space it frees carries the last writes: the trial's
  status `interrupted` with reason "disk full", the session status, the closing flush. It deletes
  the reserve when it closes the file; a crash can leave it behind, and the next `--resume` (or
  `release_reserve`) removes it.
"""

from __future__ import annotations

import errno
import os
from pathlib import Path

RESERVE_BYTES = 8 * 1024 * 1024
"""Held back while recording: more than the largest block (16000 rows × 37 float64 = 4.7 MB
uncompressed) plus the closing metadata."""
BYTES_PER_ROW_BOUND = 160
"""Upper bound of a compressed row on disk for the estimate (measured: 60–95 B per row for simulated
walking with gzip + shuffle, see docs/recording_format.md "Size"; real encoders compress better)."""
BLOCK_MARGIN_BYTES = 1024 * 1024
"""Free space kept beyond a block's uncompressed size before it is written."""


class DiskFull(OSError):
    """The session file's disk has no room for what must be written."""

    def __init__(self, message: str) -> None:
        super().__init__(errno.ENOSPC, message)
        self.message = message

    def __str__(self) -> str:
        return self.message


def free_bytes(path: str | os.PathLike[str]) -> int:
    """Bytes an unprivileged process may still write on the file system holding `path` (a file or
    folder; the nearest existing parent is used)."""
    p = Path(path)
    while not p.exists() and p != p.parent:
        p = p.parent
    st = os.statvfs(p)
    return st.f_bavail * st.f_frsize


def mb(n: float) -> str:
    return f"{n / 1e6:.1f} MB"


def session_bytes(durations_s: list[float] | tuple[float, ...], rate_hz: float = 1000.0) -> int:
    """Estimated bytes of the trials with these planned durations (an upper bound, see BYTES_PER_ROW_BOUND)."""
    return int(sum(durations_s) * rate_hz * BYTES_PER_ROW_BOUND) + 64 * 1024


def check_room(folder: str | os.PathLike[str], need: int, what: str,
               hint: str = "free space or choose another --out") -> None:
    """Raise DiskFull unless `folder`'s disk holds `need` bytes plus the reserve."""
    free = free_bytes(folder)
    want = need + RESERVE_BYTES
    if free < want:
        raise DiskFull(f"{folder}: only {mb(free)} free on its disk; {what} needs about {mb(want)} "
                       f"({mb(need)} of data, {mb(RESERVE_BYTES)} reserve); {hint}")


def is_enospc(exc: BaseException) -> bool:
    """Whether an error (h5py's OSError/RuntimeError included, which carry HDF5's text) is a full disk."""
    if isinstance(exc, OSError) and exc.errno in (errno.ENOSPC, errno.EDQUOT):
        return True
    text = str(exc)
    return "No space left" in text or "errno = 28" in text or "Disk quota exceeded" in text


def reserve_path(session_path: str | os.PathLike[str]) -> Path:
    p = Path(session_path)
    return p.with_name(f".{p.name}.reserve")


def make_reserve(session_path: str | os.PathLike[str], size: int = RESERVE_BYTES) -> Path | None:
    """Allocate the reserve beside `session_path` (None when `size` is 0). Raises DiskFull if the disk
    cannot hold it — before anything of the session file was written."""
    if size <= 0:
        return None
    path = reserve_path(session_path)
    fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o600)
    try:
        try:
            os.posix_fallocate(fd, 0, size)
        except OSError as exc:
            if exc.errno in (errno.EOPNOTSUPP, errno.EINVAL):  # no fallocate here: write the blocks
                os.ftruncate(fd, 0)
                chunk = b"\0" * (1 << 20)
                for _ in range(0, size, len(chunk)):
                    os.write(fd, chunk)
            else:
                raise
        os.fsync(fd)
    except OSError as exc:
        os.close(fd)
        fd = -1
        path.unlink(missing_ok=True)
        if is_enospc(exc):
            raise DiskFull(f"{Path(session_path).parent}: the disk is full (no room for the "
                           f"{mb(size)} reserve); free space or choose another --out") from None
        raise
    finally:
        if fd >= 0:
            os.close(fd)
    return path


def release_reserve(session_path: str | os.PathLike[str]) -> bool:
    """Delete the reserve of `session_path`, if there is one; True if one was deleted."""
    path = reserve_path(session_path)
    try:
        path.unlink()
    except FileNotFoundError:
        return False
    return True
