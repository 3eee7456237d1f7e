"""`summary.json`: the session's metadata and one record per trial (schema in docs/analysis.md).

Every trial record has the keys of the schema in docs/analysis.md — block, trial, mode, haptics, status, cycles,
wrist_rms_deg {mean, sd}, ankle_rms_deg {mean, sd} | null, ankle_torque_rms_pct {mean, sd} | null,
p_wrist, p_ankle — plus documented extras (analysis state, note, per-cycle values, benchtop results).
Non-finite numbers are written as null.
"""

from __future__ import annotations

import json
import math
from typing import Any

import app
from app.analysis.segmentation import WINDOW_S
from app.analysis.session import SessionAnalysis, TrialOutcome
from app.analysis.stats import WRIST_LITERATURE_RANGE_DEG, finite_or_none


def _values(arr: Any) -> list[float | None] | None:
    if arr is None:
        return None
    return [finite_or_none(float(x)) for x in arr]


def trial_record(o: TrialOutcome) -> dict[str, Any]:
    info, w = o.info, o.walking
    rec: dict[str, Any] = {
        "block": info.block,
        "trial": info.trial,
        "mode": info.mode,
        "haptics": info.haptics,
        "status": info.status,
        "cycles": len(w.cycles) if w else None,
        "wrist_rms_deg": w.wrist.as_dict() if w else None,
        "ankle_rms_deg": w.ankle.as_dict() if w and w.ankle else None,
        "ankle_torque_rms_pct": w.torque.as_dict() if w and w.torque else None,
        "p_wrist": finite_or_none(w.p_wrist) if w else None,
        "p_ankle": finite_or_none(w.p_ankle) if w else None,
        # extras
        "analysis": o.state,
        "note": o.note,
        "flags": list(o.flags),
        "group": info.name,
        "kind": info.kind,
        "posture": info.posture,
        "x_axis": info.x_axis,
        "trajectory": info.trajectory,
        "reason": info.reason,
        "planned_duration_s": finite_or_none(info.planned_duration_s),
        "duration_s": finite_or_none(info.duration_s),
        "late_ticks": info.late_ticks,
        "safety_events": {
            "total": info.safety_event_count,
            "by_kind": {k: n for k, n in sorted(info.event_counts.items()) if k.startswith("safety:")},
        },
    }
    if w:
        rec["cycles_available"] = w.cycles_available
        rec["cycles_in_safe_state"] = w.excluded_safe
        rec["cycles_in_ramp"] = w.excluded_ramp
        rec["wrist_error_over"] = "stance" if w.wrist_part == "stance" else "gait cycle"
        rec["ankle_torque_max_nm"] = finite_or_none(w.ankle_torque_max_nm)
        rec["cycle_start_s"] = [c.t_start_s for c in w.cycles]
        rec["per_cycle"] = {
            "wrist_rms_deg": _values(w.wrist_rms_deg),
            "ankle_rms_deg": _values(w.ankle_rms_deg),
            "ankle_torque_rms_pct": _values(w.ankle_torque_rms_pct),
        }
    if o.benchtop is not None:
        rec["benchtop"] = o.benchtop.summary()
    return rec


def build_summary(a: SessionAnalysis) -> dict[str, Any]:
    s = a.session
    safety = s.safety_events
    return {
        "session": {
            "file": s.path,
            "participant": s.participant,
            "protocol": s.protocol_name,
            "software_version": s.software_version,
            "analysis_software_version": app.__version__,
            "start_time": s.start_time,
            "backend": s.backend,
            "seed": s.seed,
            "format_version": s.format_version,
            "session_status": s.session_status,
            "realtime_priority": s.realtime_priority,
            "late_ticks": s.late_ticks,
            "safety_events": {"total": sum(safety.values()), "by_kind": safety},
            "superseded_groups": list(s.superseded_groups),
            "window_s": WINDOW_S,
            "cycles_compared": dict(a.cycles_compared),
            "thresholds": a.thresholds.as_dict(),
            "wrist_threshold_literature_range_deg": list(WRIST_LITERATURE_RANGE_DEG),
        },
        "trials": [trial_record(o) for o in a.outcomes],
    }


def write_summary(a: SessionAnalysis, path: str) -> dict[str, Any]:
    data = build_summary(a)
    with open(path, "w", encoding="utf-8") as fh:
        json.dump(data, fh, indent=2, allow_nan=False)
        fh.write("\n")
    return data


def fmt_p(p: float | None) -> str:
    """p-values as the paper prints them (1.18e-08), '—' when there is none."""
    if p is None or not math.isfinite(p):
        return "—"
    return f"{p:.3g}" if p >= 1e-3 else f"{p:.2e}"
