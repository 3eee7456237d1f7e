"""`cycles.csv`: every per-cycle error of the analysed walking trials in long format, for R, JASP or a
spreadsheet (one row per trial, cycle and measure; docs/analysis.md).

Columns: `session` (the label, `day k` when several files are analysed together), `participant`,
`protocol`, `group` (the trial's HDF5 group), `block`, `trial`, `kind`, `mode`, `haptics` (0/1),
`cycle` (1… within the trial's compared cycles, in time order), `t_start_s` (the cycle's heel strike,
trial time), `measure` (`wrist_rms_deg`, `ankle_rms_deg` or `ankle_torque_rms_pct`), `value`. The
values are those of summary.json's per-cycle lists.
"""

from __future__ import annotations

import csv
from collections.abc import Sequence

from app.analysis.session import SessionAnalysis

HEADER = ("session", "participant", "protocol", "group", "block", "trial", "kind", "mode", "haptics", "cycle",
          "t_start_s", "measure", "value")


def cycle_rows(a: SessionAnalysis, label: str) -> list[tuple[object, ...]]:
    """The rows of one session's analysis."""
    out: list[tuple[object, ...]] = []
    for o in a.outcomes:
        w = o.walking
        if w is None:
            continue
        info = o.info
        measures = [("wrist_rms_deg", w.wrist_rms_deg), ("ankle_rms_deg", w.ankle_rms_deg),
                    ("ankle_torque_rms_pct", w.ankle_torque_rms_pct)]
        for name, values in measures:
            if values is None:
                continue
            for k, (cycle, value) in enumerate(zip(w.cycles, values, strict=True), 1):
                out.append((label, a.session.participant, a.session.protocol_name, info.group.rsplit("/", 1)[-1],
                            info.block, info.trial, info.kind, info.mode, int(info.haptics), k,
                            f"{cycle.t_start_s:.3f}", name, f"{float(value):.17g}"))
    return out


def write_cycles_csv(analyses: Sequence[tuple[str, SessionAnalysis]], path: str) -> int:
    """Write `path`; returns the number of data rows."""
    rows = [r for label, a in analyses for r in cycle_rows(a, label)]
    with open(path, "w", newline="", encoding="utf-8") as fh:
        w = csv.writer(fh)
        w.writerow(HEADER)
        w.writerows(rows)
    return len(rows)
