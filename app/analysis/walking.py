"""The walking-trial analysis of the paper (Sec. V-C): per-cycle RMS over the last 30 s, equal cycle
counts, t-tests against perception thresholds.

Choices (docs/analysis.md states them for the reader):
- Cycles: complete cycles (heel strike to heel strike) lying wholly in the last 30 s of what the trial
  holds; a cycle with any row where the safety layer held the safe state (`safe`) is left out.
- Which rows of a cycle: the part the participant's display covers — the whole cycle for an x axis of
  percent gait, the stance for percent stance (torque trials). Ankle torque error is always over
  stance (the torque controller, Eq. 3, acts in stance only; in swing both torques are near zero and
  would dilute the error). Ankle position error is over the whole cycle.
- Equal counts: within each group of compared trials (testing walking trials; training walking trials
  separately), every trial uses the same number of cycles, the fewest any usable trial of the group
  has — its last n cycles (the ones closest to the trial's end).
- Ankle torque %: per-cycle RMS(τ_desired − τ_measured) over stance, divided by the maximum measured
  ankle torque over the cycles used, × 100.
- Soft ramps: a cycle with any row in the controller's soft ramp in (from the trial start, or its
  `lifecycle:ramp_in` event, for `ramp_s`) or ramp out (from its `lifecycle:ramp_out` event, and at the
  latest `ramp_s` before the last row) is left out: the command is being blended to or from the
  passive hold there, which is neither the participant's nor the controller's tracking.
- Too short: a trial holding less than 30 s of rows, or fewer than 2 usable cycles in its last 30 s,
  is excluded (flagged), not fatal.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field

import numpy as np

from app.analysis.segmentation import WINDOW_S, Cycle, cycles_in_last, find_cycles
from app.analysis.stats import MeanSd, Thresholds, mean_sd, p_less_than
from app.analysis.tracking import cycle_max, cycle_rms, resample_cycles
from app.core.params import Gains
from app.core.vocabulary import WALKING_MODES, Mode, Posture
from app.recording.reader import Event, SessionFileError, TrialInfo, TrialSignals, read_events, read_signals

WALKING_SIGNALS = (
    "wrist_angle_deg",
    "wrist_desired_deg",
    "wrist_torque_cmd_nm",
    "ankle_angle_deg",
    "ankle_desired_deg",
    "ankle_torque_nm",
    "ankle_torque_desired_nm",
    "heel_strike",
    "in_stance",
)
"""The 1 kHz datasets the walking analysis reads (besides `time_s`; `safe` is read when recorded)."""
MIN_CYCLES = 2
"""A t-test needs at least two per-cycle values."""
_TICK_TOLERANCE_S = 0.002

TRACE_SIGNALS = (
    "wrist_desired_deg",
    "wrist_angle_deg",
    "ankle_desired_deg",
    "ankle_angle_deg",
    "ankle_torque_desired_nm",
    "ankle_torque_nm",
    "wrist_torque_cmd_nm",
)


def is_walking(info: TrialInfo) -> bool:
    """A walking trial in position or torque control: the trials Sec. V-C analyses."""
    return info.posture == Posture.WALKING and info.mode in WALKING_MODES


def comparison_group(info: TrialInfo) -> str:
    """Trials compared with each other share a cycle count: testing trials, and training trials apart."""
    return "training" if info.kind == "training" else "testing"


def wrist_part(info: TrialInfo) -> str:
    return "stance" if info.x_axis == "stance" else "cycle"


@dataclass(frozen=True)
class Prepared:
    """A walking trial segmented, with its usable cycles in the last 30 s (before equalisation)."""

    info: TrialInfo
    signals: TrialSignals
    cycles: tuple[Cycle, ...]
    excluded_safe: int
    """Cycles of the window left out because the safety layer held the safe state in them."""
    excluded_ramp: int = 0
    """Cycles of the window left out because they have rows in the soft ramp in or out."""


_RAMP_DETAIL = re.compile(r"over ([0-9.]+) s")


RAMP_IN_KINDS = ("lifecycle:ramp_in", "safety:ramp_in")
RAMP_OUT_KINDS = ("lifecycle:ramp_out", "safety:ramp_out")
"""The ramps' event kinds: lifecycle events; safety events in files written before."""


def _ramp_s(events: list[Event]) -> float:
    """The soft-ramp duration: the `lifecycle:ramp_in` event (`safety:ramp_in` in older files) says it
    ("ramping in over 0.5 s"); else the
    controller's default (`Gains.ramp_s`). (The reader does not expose the trial's `gains_json`.)"""
    for e in events:
        if e.kind in RAMP_IN_KINDS:
            m = _RAMP_DETAIL.search(e.detail)
            if m:
                return float(m.group(1))
    return Gains().ramp_s


def ramp_window(path: str, info: TrialInfo, first_s: float, last_s: float) -> tuple[float, float]:
    """(end of the ramp in, start of the ramp out) in trial time, from the recorded events.

    Ramp in: `ramp_s` after the last `lifecycle:ramp_in` event (the trial start if none). Ramp out: the
    first `lifecycle:ramp_out` event (files before the lifecycle kinds: `safety:ramp_in`/`_out`), and
    at the latest `ramp_s` before the last row (a completed trial
    ramps out over its last `ramp_s`; an interrupted one may have no event).
    """
    try:
        events = read_events(path, info)
    except SessionFileError:
        events = []
    r = _ramp_s(events)
    ins = [e.t_s for e in events if e.kind in RAMP_IN_KINDS]
    outs = [e.t_s for e in events if e.kind in RAMP_OUT_KINDS]
    ramp_in_end = (max(ins) if ins else first_s) + r
    ramp_out_start = min([last_s - r, *outs])
    return ramp_in_end, ramp_out_start


def outside_ramps(cycles: list[Cycle], time_s: np.ndarray, ramp_in_end: float, ramp_out_start: float) -> list[Cycle]:
    """The cycles none of whose rows lies in the ramp in (t < ramp_in_end) or out (t ≥ ramp_out_start)."""
    return [c for c in cycles if c.t_start_s >= ramp_in_end and float(time_s[c.stop - 1]) < ramp_out_start]


@dataclass(frozen=True)
class Excluded:
    """A walking trial that cannot be analysed, and why (one line for the table)."""

    info: TrialInfo
    reason: str


def prepare(path: str, info: TrialInfo) -> Prepared | Excluded:
    """Read the last 30 s of a walking trial and find its usable cycles."""
    try:
        sig = read_signals(path, info, WALKING_SIGNALS, optional=("safe",), last_s=WINDOW_S)
    except SessionFileError as exc:
        return Excluded(info, f"unreadable: {exc}")
    held = sig.recorded_s + _tick_s(sig.time_s)
    if held < WINDOW_S - _TICK_TOLERANCE_S:
        return Excluded(
            info, f"too short: holds {held:.1f} s, the analysis needs the last {WINDOW_S:g} s of cycles"
        )
    window = cycles_in_last(find_cycles(sig.time_s, sig["heel_strike"], sig["in_stance"]), sig.last_time_s)
    ramp_in_end, ramp_out_start = ramp_window(path, info, sig.first_time_s, sig.last_time_s)
    cycles = outside_ramps(window, sig.time_s, ramp_in_end, ramp_out_start)
    in_ramp = len(window) - len(cycles)
    safe = sig.signals.get("safe")
    usable = [c for c in cycles if safe is None or not safe[c.rows()].any()]
    if len(usable) < MIN_CYCLES:
        detail = f" ({len(cycles) - len(usable)} in the safe state)" if len(usable) < len(cycles) else ""
        return Excluded(
            info,
            f"too few cycles: {len(usable)} usable gait cycle(s) in the last {WINDOW_S:g} s{detail}, need {MIN_CYCLES}",
        )
    return Prepared(info, sig, tuple(usable), len(cycles) - len(usable), in_ramp)


def _tick_s(time_s: np.ndarray) -> float:
    return float(np.median(np.diff(time_s))) if time_s.size > 1 else 0.0


def equal_cycle_counts(prepared: list[Prepared]) -> dict[str, int]:
    """Group → the fewest usable cycles any trial of that group has (paper Sec. V-C)."""
    counts: dict[str, int] = {}
    for p in prepared:
        g = comparison_group(p.info)
        counts[g] = min(counts.get(g, len(p.cycles)), len(p.cycles))
    return counts


@dataclass(frozen=True)
class WalkingResult:
    """Per-cycle errors, their summary and the tests of one walking trial."""

    info: TrialInfo
    cycles_available: int
    cycles: tuple[Cycle, ...]
    """Row indices are into the analysed window; add `row_offset` for rows of the trial's datasets."""
    row_offset: int
    excluded_safe: int
    wrist_part: str
    """'cycle' (percent gait) or 'stance' (percent stance): the rows the wrist error is taken over."""
    wrist_rms_deg: np.ndarray
    ankle_rms_deg: np.ndarray | None
    """Position trials only."""
    ankle_torque_rms_pct: np.ndarray | None
    """Torque trials only."""
    ankle_torque_max_nm: float
    p_wrist: float
    p_ankle: float
    traces: dict[str, np.ndarray] = field(default_factory=dict)
    excluded_ramp: int = 0
    """Cycles of the last 30 s left out because they reach into the soft ramp in or out."""
    """Signal name → (n_cycles, 101) resampled over percent gait / stance, for the figures."""

    @property
    def wrist(self) -> MeanSd:
        return mean_sd(self.wrist_rms_deg)

    @property
    def ankle(self) -> MeanSd | None:
        return None if self.ankle_rms_deg is None else mean_sd(self.ankle_rms_deg)

    @property
    def torque(self) -> MeanSd | None:
        return None if self.ankle_torque_rms_pct is None else mean_sd(self.ankle_torque_rms_pct)


def analyse(prepared: Prepared, n_cycles: int, thresholds: Thresholds) -> WalkingResult:
    """Per-cycle RMS errors over the last `n_cycles` usable cycles, and their one-sided t-tests."""
    info, sig = prepared.info, prepared.signals
    cycles = prepared.cycles[len(prepared.cycles) - n_cycles :]
    part = wrist_part(info)
    wrist = cycle_rms(sig["wrist_desired_deg"], sig["wrist_angle_deg"], cycles, part)
    ankle = torque_pct = None
    torque_max = cycle_max(sig["ankle_torque_nm"], cycles)
    if info.mode == Mode.POSITION:
        ankle = cycle_rms(sig["ankle_desired_deg"], sig["ankle_angle_deg"], cycles, "cycle")
        p_ankle = p_less_than(ankle, thresholds.ankle_deg)
    else:
        err_nm = cycle_rms(sig["ankle_torque_desired_nm"], sig["ankle_torque_nm"], cycles, "stance")
        scale = torque_max if math.isfinite(torque_max) and torque_max > 0 else math.nan
        torque_pct = 100.0 * err_nm / scale
        p_ankle = p_less_than(torque_pct, thresholds.ankle_torque_pct)
    trace_part = "stance" if info.x_axis == "stance" else "cycle"
    traces = {name: resample_cycles(sig.time_s, sig[name], cycles, trace_part) for name in TRACE_SIGNALS}
    return WalkingResult(
        info=info,
        cycles_available=len(prepared.cycles),
        cycles=tuple(cycles),
        row_offset=sig.start_row,
        excluded_safe=prepared.excluded_safe,
        excluded_ramp=prepared.excluded_ramp,
        wrist_part=part,
        wrist_rms_deg=wrist,
        ankle_rms_deg=ankle,
        ankle_torque_rms_pct=torque_pct,
        ankle_torque_max_nm=torque_max,
        p_wrist=p_less_than(wrist, thresholds.wrist_deg),
        p_ankle=p_ankle,
        traces=traces,
    )
