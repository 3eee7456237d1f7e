"""The session log: a text file beside the session file (`<session>.log`) with one line per thing that
happened — session and trial start and end (status, reason), learning on, safety events, E-STOP, the
end of the run and why — each with the wall-clock time. A subscriber of the record stream; every line
is flushed as it is written, so a crash keeps the log up to its last line. A resumed session appends."""

from __future__ import annotations

import contextlib
from datetime import datetime
from pathlib import Path
from typing import TextIO

from app.runtime.stream import (
    IlcOn,
    Record,
    RowWriter,
    Safety,
    SessionEnd,
    SessionStart,
    TrialEnd,
    TrialStart,
)


def append_line(session_path: str | Path, text: str) -> None:
    """One timestamped line at the end of the session's log after it was closed (the compaction at close)."""
    SessionLog(session_path, announce=False).close(text)


def log_path(session_path: str | Path) -> Path:
    """`<session>.log` beside the session file."""
    return Path(session_path).with_suffix(".log")


class SessionLog:
    def __init__(self, session_path: str | Path, announce: bool = True) -> None:
        """Opens `<session>.log` to append; `announce`: first a line naming the session file."""
        self.path = log_path(session_path)
        try:
            self._fh: TextIO | None = self.path.open("a", encoding="utf-8")
        except OSError:
            self._fh = None
        if announce:
            self.line(f"session file {Path(session_path).name}")

    def line(self, text: str) -> None:
        """One timestamped line, flushed."""
        if self._fh is None:
            return
        try:
            self._fh.write(f"{datetime.now().astimezone().isoformat(timespec='milliseconds')}  {text}\n")
            self._fh.flush()
        except OSError:  # a full disk: the recording matters, the log stops here
            self._fh = None

    def rows_for(self, start: TrialStart) -> RowWriter | None:
        return None

    def record(self, rec: Record) -> None:
        if isinstance(rec, SessionStart):
            self.line(f"session start: participant {rec.participant}, protocol {rec.protocol_name} "
                      f"({rec.protocol_path}), {rec.n_trials} trial(s), backend {rec.backend}, seed {rec.seed}")
        elif isinstance(rec, TrialStart):
            s = rec.spec
            self.line(f"trial {rec.index + 1} start: {s.key} ({s.mode}, {s.posture}, haptics "
                      f"{'on' if s.haptics else 'off'}, {s.duration_s:g} s)")
        elif isinstance(rec, IlcOn):
            self.line(f"trial {rec.index + 1} at {rec.t_s:.3f} s: iterative learning on")
        elif isinstance(rec, Safety) and not rec.kind.startswith("lifecycle:"):
            self.line(f"trial {rec.index + 1} at {rec.t_s:.3f} s: safety {rec.kind}: {rec.detail}")
        elif isinstance(rec, TrialEnd):
            why = f": {rec.reason}" if rec.reason else ""
            self.line(f"trial {rec.index + 1} end: {rec.spec.key} {rec.status}{why} after {rec.duration_s:.3f} s, "
                      f"{rec.late_ticks} late tick(s)")
        elif isinstance(rec, SessionEnd):
            why = f": {rec.reason}" if rec.reason else ""
            self.line(f"session end: {rec.status}{why}, {rec.trials_run} trial(s) run")

    def close(self, last: str = "") -> None:
        if last:
            self.line(last)
        if self._fh is not None:
            with contextlib.suppress(OSError):  # the log never stops a run
                self._fh.close()
            self._fh = None
