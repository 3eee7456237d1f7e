"""Console progress for headless runs: a bar for the trial and one for the session, on stderr.

On a terminal the bars redraw in place; in a log (CI) a line is printed every 10 % of each trial.
"""

from __future__ import annotations

import sys
from typing import TextIO

from app.runtime.stream import Progress, Record, Safety, SessionEnd, SessionStart, TrialEnd, TrialStart


def bar(fraction: float, width: int = 24) -> str:
    fraction = min(max(fraction, 0.0), 1.0)
    n = int(round(fraction * width))
    return "[" + "#" * n + "-" * (width - n) + "]"


class ConsoleProgress:
    def __init__(self, stream: TextIO | None = None, total_s: float = 0.0) -> None:
        self.out = stream or sys.stderr
        self.tty = hasattr(self.out, "isatty") and self.out.isatty()
        self.total_s = total_s
        self.done_s = 0.0
        self.n_trials = 0
        self.k = 0
        self._label = ""
        self._last_decile = -1
        self.safety_events = 0

    def rows_for(self, start: TrialStart) -> None:
        """Progress comes from the records alone: no rows."""
        return None

    def record(self, rec: Record) -> None:
        if isinstance(rec, SessionStart):
            self.n_trials = rec.n_trials
            print(f"session: {rec.protocol_name}, {rec.n_trials} trial(s), participant {rec.participant}, "
                  f"backend {rec.backend}", file=self.out)
        elif isinstance(rec, TrialStart):
            self.k += 1
            s = rec.spec
            self._label = (f"trial {self.k}/{self.n_trials} {s.key} ({s.mode}, haptics "
                           f"{'on' if s.haptics else 'off'}, {s.duration_s:g} s)")
            self._last_decile = -1
            if not self.tty:
                print(self._label, file=self.out)
        elif isinstance(rec, Progress):
            self._progress(rec)
        elif isinstance(rec, Safety):
            if rec.kind.startswith("watchdog") or rec.kind == "estop":
                self._newline()
                print(f"  SAFETY {rec.kind} at {rec.t_s:.3f} s: {rec.detail}", file=self.out)
        elif isinstance(rec, TrialEnd):
            self.done_s += rec.duration_s
            self._newline()
            extra = f": {rec.reason}" if rec.reason else ""
            print(f"  {rec.spec.key} {rec.status} after {rec.duration_s:.1f} s{extra}", file=self.out)
        elif isinstance(rec, SessionEnd):
            extra = f" ({rec.reason})" if rec.reason else ""
            print(f"session {rec.status}{extra}: {rec.trials_run} trial(s) run", file=self.out)

    def _progress(self, rec: Progress) -> None:
        frac = rec.t_s / rec.duration_s if rec.duration_s else 1.0
        sess = (self.done_s + rec.t_s) / self.total_s if self.total_s else frac
        if self.tty:
            self.out.write(f"\r{self._label} {bar(frac)} {rec.t_s:5.0f}/{rec.duration_s:g} s  "
                           f"session {bar(sess, 12)} {100 * sess:3.0f}%")
            self.out.flush()
        else:
            decile = int(frac * 10)
            if decile != self._last_decile and decile % 2 == 0:
                self._last_decile = decile
                print(f"  {bar(frac)} {rec.t_s:5.0f}/{rec.duration_s:g} s   session {100 * sess:3.0f}%",
                      file=self.out)

    def _newline(self) -> None:
        if self.tty:
            self.out.write("\n")
