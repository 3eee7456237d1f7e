"""What the status panel shows about the running trial, kept from the record stream (no Qt).

Elapsed and remaining time, iterative learning (on, or when it will switch on), haptics, heel strikes
and cadence, late ticks and the safety events.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from app.protocol.spec import TrialSpec
from app.runtime.stream import HeelStrike, IlcOn, Record, Safety, TrialEnd
from app.ui.live_buffer import COL

LATE_TICK_S = 0.001
"""A tick starting more than this late counts as late (the loop's own threshold, README "Benchmarks")."""
MAX_EVENTS = 500


LIFECYCLE_KINDS = frozenset({"ramp_in", "ramp_out", "lifecycle:ramp_in", "lifecycle:ramp_out"})
"""Events the loop reports through the safety channel that are the trial's normal life, not safety
events: listed quietly, never counted (issue 12 item 8)."""


def fmt_mmss(seconds: float, up: bool = False) -> str:
    """`75.8` → `1:15` (whole seconds elapsed, rounded down); `up=True` for time left (`1:16`: the
    trial is not over at `0:00`); negative or NaN → `0:00`."""
    if not seconds > 0:
        return "0:00"
    whole = math.ceil(seconds - 1e-9) if up else math.floor(seconds + 1e-9)
    minutes, rest = divmod(int(whole), 60)
    return f"{minutes}:{rest:02d}"


def plural(n: int, one: str, many: str | None = None) -> str:
    """`1 heel strike`, `2 heel strikes`."""
    return f"{n} {one if n == 1 else (many or one + 's')}"


@dataclass(frozen=True)
class SafetyLine:
    trial: str
    t_s: float
    kind: str
    detail: str

    @property
    def lifecycle(self) -> bool:
        return self.kind in LIFECYCLE_KINDS or self.kind.startswith("lifecycle:")

    def text(self) -> str:
        return f"{self.t_s:7.2f} s  {self.kind}: {self.detail}"


class LiveTrial:
    """The running (or latest) trial's live facts."""

    def __init__(self) -> None:
        self.index: int | None = None
        self.spec: TrialSpec | None = None
        self.events: list[SafetyLine] = []
        self.events_total = 0
        self.begin(None, None)

    def begin(self, index: int | None, spec: TrialSpec | None) -> None:
        self.index, self.spec = index, spec
        self.running = spec is not None
        self.t_s = 0.0
        self.n_rows = 0
        self.late_ticks = 0
        self.heel_strikes = 0
        self.stride_s = float("nan")
        self.ilc_on_since_s: float | None = None
        self.haptics_on = bool(spec.haptics) if spec else False
        self.safe = False
        self.status = "running" if spec else ""
        self.reason = ""

    # ---- feeding ---------------------------------------------------------------------------------
    def on_rows(self, block: np.ndarray) -> None:
        if not self.running or block.shape[0] == 0:
            return
        last = block[-1]
        self.t_s = float(last[COL["time_s"]])
        self.n_rows += block.shape[0]
        self.late_ticks += int(np.count_nonzero(block[:, COL["late_s"]] > LATE_TICK_S))
        self.haptics_on = bool(last[COL["haptics_on"]])
        self.safe = bool(last[COL["safe"]])

    def on_record(self, rec: Record) -> SafetyLine | None:
        """Update from a record; returns the line to list when it is a safety event."""
        if isinstance(rec, HeelStrike):
            self.heel_strikes += 1
            self.stride_s = rec.stride_s
        elif isinstance(rec, IlcOn):
            self.ilc_on_since_s = rec.t_s
        elif isinstance(rec, Safety):
            key = self.spec.trial if self.spec and rec.index == self.index else f"trial {rec.index}"
            line = SafetyLine(key, rec.t_s, rec.kind, rec.detail)
            self.events.append(line)
            self.events_total += not line.lifecycle
            del self.events[:-MAX_EVENTS]
            return line
        elif isinstance(rec, TrialEnd) and rec.index == self.index:
            self.running = False
            self.status, self.reason = rec.status, rec.reason
            self.late_ticks = rec.late_ticks
            if math.isfinite(rec.duration_s):
                self.t_s = rec.duration_s
        return None

    # ---- what the panel shows --------------------------------------------------------------------
    @property
    def duration_s(self) -> float:
        return float(self.spec.duration_s) if self.spec else 0.0

    @property
    def remaining_s(self) -> float:
        return max(0.0, self.duration_s - self.t_s)

    @property
    def cadence_steps_min(self) -> float:
        """Steps per minute: two steps per stride of the prosthetic side (NaN before the first stride)."""
        return 120.0 / self.stride_s if self.stride_s > 0 else float("nan")

    def time_text(self) -> str:
        if not self.spec:
            return "no trial yet"
        return f"{fmt_mmss(self.t_s)} elapsed · {fmt_mmss(self.remaining_s, up=True)} left of {fmt_mmss(self.duration_s)}"

    def ilc_text(self) -> str:
        if not self.spec or self.spec.mode != "position":
            return "not used"
        at = self.spec.ilc_on_at_s
        if self.ilc_on_since_s is not None:
            return f"ON since {fmt_mmss(self.ilc_on_since_s)}"
        if at is None:
            return "off for the whole trial"
        if self.running:
            return f"off · switches on at {fmt_mmss(at)} (in {fmt_mmss(at - self.t_s, up=True)})"
        return f"off · on at {fmt_mmss(at)}"

    def haptics_text(self) -> str:
        if not self.spec:
            return "—"
        planned = "on" if self.spec.haptics else "off"
        return f"{'ON' if self.haptics_on else 'off'} (planned {planned})" if self.running else planned

    def gait_text(self) -> str:
        if not self.spec or self.spec.posture != "walking":
            return "not walking"
        if self.heel_strikes == 0:
            return "no heel strike yet"
        return (f"{plural(self.heel_strikes, 'heel strike')} · {self.cadence_steps_min:.0f} steps/min "
                f"(stride {self.stride_s:.2f} s)")

    def late_text(self) -> str:
        if not self.spec:
            return "—"
        share = 100.0 * self.late_ticks / self.n_rows if self.n_rows else 0.0
        return f"{plural(self.late_ticks, 'late tick')} (> 1 ms) of {self.n_rows} ({share:.3f} %)"
