"""A closed session file compacted before `teleop run` or `teleop gui` exits (app/recording/compact.py),
with its progress on stderr and a line in the session log."""

from __future__ import annotations

import sys
from collections.abc import Callable
from pathlib import Path

from app import __version__
from app.recording.compact import Compaction, compact, short_chunk_rows


def needs_compaction(path: Path) -> int:
    """How many of the file's trials are in short chunks (0: nothing to compact, or it cannot be read)."""
    try:
        return short_chunk_rows(path)
    except OSError:
        return 0


def compact_at_close(path: Path, command: str, *, quiet: bool = False, stopped: Callable[[], str] = lambda: "",
                     log: Callable[[str], None] | None = None,
                     on_progress: Callable[[str], None] | None = None) -> Compaction | None:
    """Rewrite `path` in long chunks unless they are long already or the run was `stopped()` (the name of
    what stopped it: a signal, or the GUI's Cancel). Stopped while it works, it keeps the original.
    `on_progress(line)` after each trial (`k/n <trial group>`, from this thread); returns what was done
    (None when nothing was tried or it was stopped)."""
    say = log or (lambda line: None)
    if needs_compaction(path) == 0:
        return None
    if stopped():
        say(f"not compacted (stopped by {stopped()}); `teleop repack {path.name}` makes the small copy")
        return None

    def progress(line: str) -> None:
        if stopped():  # Ctrl+C while compacting: the original stays as recorded
            raise KeyboardInterrupt
        line = line.removeprefix("repack: ")
        if on_progress is not None:
            on_progress(line)
        if not quiet:
            print(f"teleop {command}: compacting {path.name}: {line}", file=sys.stderr)

    try:
        result = compact(path, progress, by=f"teleop {command} {__version__}")
    except KeyboardInterrupt:
        say(f"compaction stopped ({stopped() or 'by the operator'}); the file is as recorded")
        return None
    line = result.summary(path.name)
    say(line)
    if not quiet or result.skipped:
        print(f"teleop {command}: {line}", file=sys.stderr)
    return result
