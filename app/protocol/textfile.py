"""Reading a protocol, rig file or trajectory CSV safely: a regular file, at most `max_bytes`, UTF-8.

A FIFO would block the reader forever and `/dev/zero` would fill memory, so the file is opened
non-blocking and checked with `fstat` on the open descriptor (no race between the check and the read)
before a single byte is read; at most `max_bytes + 1` bytes are ever read.
"""

from __future__ import annotations

import os
import stat
from pathlib import Path

PROTOCOL_MAX_BYTES = 1 << 20
"""1 MiB: the shipped protocols and rig files are a few KiB; anything this big is not one."""
CSV_MAX_BYTES = 1 << 20
"""1 MiB: a trajectory table of 0–100 % is a few KiB (the shipped ones ~2 KiB)."""


class InputFileError(Exception):
    """The file cannot be used; the message says why, in words for the experimenter. `line`: where
    (1 unless a line is to blame); `not_utf8`: the bytes are not UTF-8 (callers word that their way)."""

    def __init__(self, text: str, line: int = 1, not_utf8: bool = False) -> None:
        super().__init__(text)
        self.line = line
        self.not_utf8 = not_utf8


def _kind(mode: int) -> str:
    if stat.S_ISDIR(mode):
        return "a folder"
    if stat.S_ISFIFO(mode):
        return "a FIFO (named pipe)"
    if stat.S_ISCHR(mode) or stat.S_ISBLK(mode):
        return "a device"
    if stat.S_ISSOCK(mode):
        return "a socket"
    return "not a plain file"


def read_text_file(path: str | Path, max_bytes: int, what: str) -> str:
    """The file's text, or `InputFileError` (missing, not a regular file, too big, not UTF-8)."""
    try:
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_NOCTTY", 0))
    except IsADirectoryError:
        raise InputFileError(f"is a folder, not a regular file; give {what}") from None
    except OSError as exc:
        raise InputFileError(f"cannot read the file: {exc.strerror or exc}") from None
    try:
        mode = os.fstat(fd).st_mode
        if not stat.S_ISREG(mode):
            raise InputFileError(f"is {_kind(mode)}, not a regular file; give {what}")
        chunks: list[bytes] = []
        size = 0
        while size <= max_bytes:
            chunk = os.read(fd, max_bytes + 1 - size)
            if not chunk:
                break
            chunks.append(chunk)
            size += len(chunk)
    except OSError as exc:
        raise InputFileError(f"cannot read the file: {exc.strerror or exc}") from None
    finally:
        os.close(fd)
    if size > max_bytes:
        raise InputFileError(f"the file is larger than {max_bytes // 1024} KiB; {what} is a few KiB of text "
                             "(is this the right file?)")
    try:
        return b"".join(chunks).decode("utf-8")
    except UnicodeDecodeError as exc:
        data = b"".join(chunks)
        line = data.count(b"\n", 0, exc.start) + 1
        raise InputFileError("the file is not UTF-8 text; save it as UTF-8", line, not_utf8=True) from None
