"""A closed session file compacted before `teleop run` or `teleop gui` exits (app/recording/compact.py),
with its progress on stderr and a line in the session log."""

from __future__ import annotations

import sys
from collections.abc import Callable
from pathlib import Path

from app import __version__
from app.recording.compact import compact, short_chunk_rows


def compact_at_close(path: Path, command: str, *, quiet: bool = False, stopped: Callable[[], str] = lambda: "",
                     log: Callable[[str], None] | None = None) -> None:
    """Rewrite `path` in long chunks unless they are long already or the run was `stopped()` (the name of
    the signal that stopped it: the operator wants out). Ctrl+C while it works keeps the original."""
    say = log or (lambda line: None)
    try:
        if short_chunk_rows(path) == 0:
            return
    except OSError:
        return
    if stopped():
        say(f"not compacted (stopped by {stopped()}); `teleop repack {path.name}` makes the small copy")
        return

    def progress(line: str) -> None:
        if stopped():  # Ctrl+C while compacting: the original stays as recorded
            raise KeyboardInterrupt
        if not quiet:
            print(f"teleop {command}: compacting {path.name}: {line.removeprefix('repack: ')}", file=sys.stderr)

    try:
        result = compact(path, progress, by=f"teleop {command} {__version__}")
    except KeyboardInterrupt:
        say("compaction stopped by the operator; the file is as recorded")
        return
    line = result.summary(path.name)
    say(line)
    if not quiet or result.skipped:
        print(f"teleop {command}: {line}", file=sys.stderr)
