"""The control process's records pipe: one framed, atomic, never-blocking message per record.

`RecordOut` is the loop's side (app/runtime/control/process.py): each message is one non-blocking
write under PIPE_BUF (all-or-nothing: a killed process never leaves half a message); a full pipe parks
the message in a backlog instead of blocking the loop; `LINK[REC_SENT]` counts messages emitted.
"""

from __future__ import annotations

import dataclasses
import os
import pickle
import struct
from collections import deque

from app.runtime.control.ring import TelemetryRing
from app.runtime.stream import Safety

REC_SENT = 3
"""The link block's slot counting emitted records (process.py's `REC_SENT`)."""
MAX_MESSAGE_BYTES = 4000
"""Below PIPE_BUF (4096 on Linux) so a non-blocking write is all-or-nothing."""


def encode(item: object) -> bytes:
    """One framed message, wire-compatible with `multiprocessing.Connection.recv`."""
    payload = pickle.dumps(item, protocol=pickle.HIGHEST_PROTOCOL)
    return struct.pack("!i", len(payload)) + payload


class RecordOut:
    """The loop's side of the records pipe: never blocks, never writes half a message."""

    def __init__(self, fd: int, ring: TelemetryRing, link) -> None:
        os.set_blocking(fd, False)
        self._fd = fd
        self._ring = ring
        self._link = link
        self.backlog: deque[bytes] = deque()
        self.dropped = 0

    def send(self, stamp: int, item: object) -> None:
        msg = encode((stamp, item))
        if len(msg) > MAX_MESSAGE_BYTES:
            msg = encode((stamp, _shrunk(item)))
        self._link[REC_SENT] += 1
        if self.backlog or not self._write(msg):
            self.backlog.append(msg)

    def flush(self) -> bool:
        """Write what the backlog holds; True when it is empty."""
        backlog = self.backlog
        while backlog:
            if not self._write(backlog[0]):
                return False
            backlog.popleft()
        return True

    def _write(self, msg: bytes) -> bool:
        try:
            os.write(self._fd, msg)
            return True
        except BlockingIOError:
            return False
        except OSError:  # nobody can read any more: nothing to deliver to
            self.dropped += 1
            return True


def _shrunk(item: object) -> object:
    """A too-large record, cut down to fit one atomic message (long Safety details)."""
    if isinstance(item, Safety):
        return dataclasses.replace(item, detail=item.detail[:1000] + " …")
    raise ValueError(f"record {type(item).__name__} is too large for the records pipe")
