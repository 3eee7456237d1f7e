"""Cohort figures, one per metric: each participant's line over the conditions (day × haptics), and
the distribution of the participants' values per condition (box plot with the points)."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")  # no screen needed: files only
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from app.analysis.figures import SavedFigure, save  # noqa: E402
from app.cohort.table import Row  # noqa: E402

UNITS = {"wrist_rms_deg": "wrist RMS error (°)", "ankle_rms_deg": "ankle RMS error (°)",
         "ankle_torque_rms_pct": "ankle torque RMS error (% of max)"}


def condition(r: Row) -> tuple[int, str, bool]:
    return (r.day, r.mode, r.haptics)


def condition_label(c: tuple[int, str, bool]) -> str:
    day, mode, haptics = c
    return f"day {day}\n{mode}\nhaptics {'on' if haptics else 'off'}"


def per_condition(rows: list[Row], metric: str) -> tuple[list[tuple[int, str, bool]], dict[str, dict]]:
    """Conditions in order, and participant → condition → mean value over its trials."""
    sel = [r for r in rows if r.metric == metric and r.posture == "walking"]
    conds = sorted({condition(r) for r in sel})
    table: dict[str, dict] = {}
    for r in sel:
        table.setdefault(r.participant, {}).setdefault(condition(r), []).append(r.value)
    return conds, {p: {c: float(np.mean(v)) for c, v in cs.items()} for p, cs in table.items()}


def metric_figure(rows: list[Row], metric: str, out_dir: str) -> SavedFigure | None:
    conds, table = per_condition(rows, metric)
    if not conds:
        return None
    x = np.arange(len(conds))
    fig, (left, right) = plt.subplots(1, 2, figsize=(11, 4.2), sharey=True)
    for p, values in sorted(table.items()):
        ys = [values.get(c, np.nan) for c in conds]
        left.plot(x, ys, marker="o", lw=1, alpha=0.7, label=p)
    left.set_title("each participant over the conditions")
    data = [[v[c] for v in table.values() if c in v] for c in conds]
    right.boxplot(data, positions=x, widths=0.5, showfliers=False)
    rng = np.random.default_rng(0)  # the jitter only; the values are the data
    for i, d in enumerate(data):
        right.scatter(i + rng.uniform(-0.12, 0.12, len(d)), d, s=12, alpha=0.6)
    right.set_title("distribution per condition")
    for ax in (left, right):
        ax.set_xticks(x, [condition_label(c) for c in conds], fontsize=8)
        ax.grid(alpha=0.3)
    left.set_ylabel(UNITS.get(metric, metric))
    if len(table) <= 12:
        left.legend(fontsize=7, ncol=2)
    fig.tight_layout()
    saved = save(fig, out_dir, f"cohort_{metric}", f"{UNITS.get(metric, metric)}: per participant and per condition")
    plt.close(fig)
    return saved
