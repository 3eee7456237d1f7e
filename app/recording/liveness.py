"""Who records a session file, and whether that process still runs (the root attribute `writer`).

A session or trial still marked `running` whose writer is gone (crash, kill -9, power loss) was cut
short; `app.recording.reader` reports it as `interrupted`, and resume refuses a file whose writer lives.
"""

from __future__ import annotations

import os
import socket
from pathlib import Path


def _proc_start_ticks(pid: int) -> str:
    """Start time of a process in clock ticks since boot (Linux), '' where unknown."""
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return ""
    fields = stat[stat.rfind(")") + 2 :].split()
    return fields[19] if len(fields) > 19 else ""


def writer_identity() -> str:
    """`host pid start` of this process, stored in the root attribute `writer` while recording."""
    pid = os.getpid()
    return f"{socket.gethostname()} {pid} {_proc_start_ticks(pid)}".strip()


def writer_alive(identity: str) -> bool:
    """Whether the process named by a `writer` attribute still runs (on this host; other hosts: no)."""
    parts = identity.split()
    if len(parts) < 2 or parts[0] != socket.gethostname() or not parts[1].isdigit():
        return False
    pid = int(parts[1])
    if pid == os.getpid():
        return True
    try:
        stat = Path(f"/proc/{pid}/stat").read_text()
    except FileNotFoundError:
        return False
    except OSError:
        try:
            os.kill(pid, 0)
        except ProcessLookupError:
            return False
        except PermissionError:
            return True
        return True
    if stat[stat.rfind(")") + 2 :].split()[:1] in (["Z"], ["X"]):
        return False  # a zombie has stopped writing
    return len(parts) < 3 or parts[2] == _proc_start_ticks(pid)
