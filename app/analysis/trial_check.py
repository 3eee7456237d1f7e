"""One trial's numbers right after it ended, for the GUI's session tree: is it usable?

The same code as `teleop analyze` (`walking.prepare` and `walking.analyse`, paper Sec. V-C): per-cycle
RMS wrist error and ankle error (angle in position control, torque as % of the maximum in torque
control) over the usable cycles of the trial's last 30 s — all of them, since the equal cycle count
across trials is only known once the session is analysed, so `teleop analyze` may use fewer. Plus
the counts the experimenter checks: gait cycles (heel strikes recorded; not on a benchtop trial, whose
heel loads are no steps), late ticks, safety events.
A trial `teleop analyze` would exclude says why (`note`), with the counts still given.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from app.analysis import walking
from app.analysis.benchtop import is_benchtop
from app.analysis.session import MARKED_BAD
from app.analysis.stats import Thresholds
from app.recording.reader import SessionFileError, TrialInfo


@dataclass(frozen=True)
class TrialCheck:
    group: str
    """The HDF5 group checked (one run of the trial)."""
    heel_strikes: int
    """Heel strikes recorded over the whole trial (the gait cycles counted)."""
    late_ticks: int
    safety_events: int
    cycles_used: int = 0
    """Usable cycles of the last 30 s the errors are taken over (0: no errors computed)."""
    wrist_rms_deg: float = math.nan
    """Mean over cycles of the per-cycle RMS wrist error."""
    ankle_rms_deg: float = math.nan
    """Position control: mean per-cycle RMS ankle angle error."""
    ankle_torque_pct: float = math.nan
    """Torque control: mean per-cycle RMS ankle torque error, % of the maximum torque."""
    note: str = ""
    """Why there are no errors (not a walking trial, too short, marked bad …); empty when computed."""
    counts_cycles: bool = True
    """False for a benchtop trial: its loads on the heel are no steps, so no cycle count is shown."""

    def text(self) -> str:
        """One line for the tree: `wrist 2.1° · ankle 1.3° · 24 cycles · 0 late · 1 safety`."""
        parts = []
        if self.cycles_used:
            parts.append(f"wrist {self.wrist_rms_deg:.2f}°")
            if math.isfinite(self.ankle_rms_deg):
                parts.append(f"ankle {self.ankle_rms_deg:.2f}°")
            if math.isfinite(self.ankle_torque_pct):
                parts.append(f"torque {self.ankle_torque_pct:.1f} %")
            parts.append(f"({self.cycles_used} in last 30 s)")
        if self.counts_cycles:
            parts.append(f"{self.heel_strikes} cycle{'' if self.heel_strikes == 1 else 's'}")
        parts.append(f"{self.late_ticks} late")
        parts.append(f"{self.safety_events} safety")
        line = " · ".join(parts)
        return f"{self.note} — {line}" if self.note else line


def check_trial(path: str, info: TrialInfo, thresholds: Thresholds | None = None) -> TrialCheck:
    """The numbers of one recorded trial (one group of the session file at `path`)."""
    base = dict(group=info.group, heel_strikes=int(info.event_counts.get("heel_strike", 0)),
                late_ticks=info.late_ticks, safety_events=info.safety_event_count)
    if info.bad_reason:
        return TrialCheck(**base, note=f"{MARKED_BAD}: {info.bad_reason}")
    if not walking.is_walking(info):
        return TrialCheck(**base, note=f"no error figures for a {info.posture or 'non-walking'} trial",
                          counts_cycles=not is_benchtop(info))
    try:
        p = walking.prepare(path, info)
    except SessionFileError as exc:
        return TrialCheck(**base, note=f"unreadable: {exc}")
    if isinstance(p, walking.Excluded):
        return TrialCheck(**base, note=p.reason)
    res = walking.analyse(p, len(p.cycles), thresholds or Thresholds())
    ankle = res.ankle
    torque = res.torque
    return TrialCheck(**base, cycles_used=len(res.cycles), wrist_rms_deg=res.wrist.mean,
                      ankle_rms_deg=ankle.mean if ankle is not None else math.nan,
                      ankle_torque_pct=torque.mean if torque is not None else math.nan)
