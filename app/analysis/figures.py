"""Figures like the paper's Fig. 7 (RMS bars with thresholds) and Fig. 8/9 (per-cycle traces).

Uses matplotlib's object API (`Figure` + its own Agg canvas): no pyplot, no global backend state,
no display needed. Every figure is saved as PNG and SVG.
"""

from __future__ import annotations

import os
import re
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from matplotlib.collections import LineCollection
from matplotlib.figure import Figure

from app.analysis.stats import WRIST_LITERATURE_RANGE_DEG, Thresholds
from app.analysis.tracking import PERCENT_GRID
from app.analysis.walking import WalkingResult

MEASURED, DESIRED, THRESHOLD = "#1f5fa8", "#222222", "#c0392b"


@dataclass(frozen=True)
class SavedFigure:
    stem: str
    title: str
    png: str
    svg: str


def safe_stem(text: str) -> str:
    """A file-name-safe version of a trial group name."""
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", text).strip("_") or "trial"


def save(fig: Figure, out_dir: str, stem: str, title: str) -> SavedFigure:
    png, svg = os.path.join(out_dir, stem + ".png"), os.path.join(out_dir, stem + ".svg")
    fig.savefig(png, dpi=130)
    fig.savefig(svg)
    return SavedFigure(stem, title, png, svg)


def _label(r: WalkingResult, prefix: str = "") -> str:
    hapt = ", haptics" if r.info.haptics else ""
    # block and trial on their own lines (underscores as spaces) so eight bars' labels do not overlap
    block, trial = r.info.block.replace("_", " "), r.info.trial.replace("_", " ")
    head = f"{prefix}\n" if prefix else ""
    return f"{head}{block}\n{trial}\n({r.info.mode}{hapt})"


def _bars(
    ax, results: Sequence[WalkingResult], attr: str, ylabel: str, threshold: float, thr_label: str,
    prefixes: dict[int, str] | None = None,
) -> None:
    stats = [getattr(r, attr) for r in results]
    x = np.arange(len(results))
    means = [s.mean for s in stats]
    sds = [s.sd if s.n > 1 else 0.0 for s in stats]
    ax.bar(x, means, yerr=sds, capsize=4, color=MEASURED, alpha=0.85, ecolor="black")
    ax.axhline(threshold, color=THRESHOLD, linestyle="--", linewidth=1.5, label=thr_label)
    pre = prefixes or {}
    ax.set_xticks(x, [_label(r, pre.get(id(r), "")) for r in results], fontsize=7)
    ax.set_ylabel(ylabel)
    ax.set_ylim(0, max([threshold, *[m + s for m, s in zip(means, sds, strict=True)]]) * 1.2)
    ax.legend(loc="upper right", fontsize=7)
    ax.grid(axis="y", alpha=0.3)


def rms_bars(
    results: Sequence[WalkingResult], thresholds: Thresholds, prefixes: Sequence[str] | None = None
) -> Figure:
    """Like Fig. 7: mean ± SD of the per-cycle RMS errors per trial, with the perception thresholds.

    `prefixes` (one per result, e.g. "day 1"): a first label line saying which session a bar is from.

    A: wrist (with the literature range of wrist proprioception shaded), B: ankle position error,
    C: ankle torque error in % of the maximum torque. Panels without trials are left out.
    """
    pos = [r for r in results if r.ankle_rms_deg is not None]
    tor = [r for r in results if r.ankle_torque_rms_pct is not None]
    panels = 1 + bool(pos) + bool(tor)
    fig = Figure(figsize=(max(6.0, 1.3 * len(results) + 2.0), 3.2 * panels), layout="constrained")
    axes = fig.subplots(panels, 1, squeeze=False)[:, 0]
    pre = {id(r): p for r, p in zip(results, prefixes, strict=True)} if prefixes else None
    lo, hi = WRIST_LITERATURE_RANGE_DEG
    ax = axes[0]
    ax.axhspan(
        lo, hi, color=THRESHOLD, alpha=0.08, label=f"wrist proprioception, literature {lo:g}–{hi:g} deg"
    )
    _bars(
        ax,
        results,
        "wrist",
        "wrist RMS error (deg)",
        thresholds.wrist_deg,
        f"threshold {thresholds.wrist_deg:g} deg",
        pre,
    )
    ax.set_ylim(0, max(ax.get_ylim()[1], hi * 1.1))
    ax.set_title("A  Wrist tracking error (participant)", loc="left", fontsize=10)
    k = 1
    if pos:
        _bars(
            axes[k],
            pos,
            "ankle",
            "ankle RMS error (deg)",
            thresholds.ankle_deg,
            f"ankle proprioception {thresholds.ankle_deg:g} deg",
            pre,
        )
        axes[k].set_title("B  Ankle position error (position control)", loc="left", fontsize=10)
        k += 1
    if tor:
        _bars(
            axes[k],
            tor,
            "torque",
            "ankle torque RMS error (% of max)",
            thresholds.ankle_torque_pct,
            f"ankle torque perception {thresholds.ankle_torque_pct:g} %",
            pre,
        )
        axes[k].set_title(
            f"{'C' if pos else 'B'}  Ankle torque error (torque control)", loc="left", fontsize=10
        )
    return fig


def _trace_panel(ax, measured: np.ndarray, desired: np.ndarray | None, ylabel: str, what: str) -> None:
    if measured.size:
        segments = [np.column_stack([PERCENT_GRID, row]) for row in measured]
        ax.add_collection(
            LineCollection(
                segments,
                colors=MEASURED,
                linewidths=0.6,
                alpha=0.3,
                label=f"each cycle (n = {len(measured)})",
            )
        )
        ax.autoscale_view()
    if measured.size and np.isfinite(measured).any():
        ax.plot(
            PERCENT_GRID, np.nanmean(measured, axis=0), color=MEASURED, linewidth=2.2, label=f"{what} (mean)"
        )
    if desired is not None and np.isfinite(desired).any():
        ax.plot(
            PERCENT_GRID,
            np.nanmean(desired, axis=0),
            color=DESIRED,
            linewidth=1.6,
            linestyle="--",
            label="desired",
        )
    ax.set_ylabel(ylabel, fontsize=8)
    ax.grid(alpha=0.3)
    ax.legend(loc="best", fontsize=7)


def cycle_traces(r: WalkingResult) -> Figure:
    """Like Fig. 8 (position) / Fig. 9 (torque): every analysed cycle thin, the mean bold, desired dashed.

    Rows: wrist angle; ankle angle; ankle torque; commanded wrist torque (when haptics were on).
    x axis: percent gait cycle, or percent stance for trials displayed against stance.
    """
    t = r.traces
    pos, tor = r.info.mode == "position", r.info.mode == "torque"
    rows = [
        ("wrist angle (deg)", t["wrist_angle_deg"], t["wrist_desired_deg"], "measured"),
        ("ankle angle (deg)", t["ankle_angle_deg"], t["ankle_desired_deg"] if pos else None, "measured"),
        (
            "ankle torque (N·m)",
            t["ankle_torque_nm"],
            t["ankle_torque_desired_nm"] if tor else None,
            "measured",
        ),
    ]
    if r.info.haptics:
        rows.append(("wrist torque (N·m)", t["wrist_torque_cmd_nm"], None, "commanded"))
    fig = Figure(figsize=(6.5, 2.1 * len(rows) + 0.6), layout="constrained")
    axes = fig.subplots(len(rows), 1, sharex=True, squeeze=False)[:, 0]
    for ax, (label, meas, des, what) in zip(axes, rows, strict=True):
        _trace_panel(ax, meas, des, label, what)
    axes[-1].set_xlabel("% stance" if r.info.x_axis == "stance" else "% gait cycle")
    axes[-1].set_xlim(0, 100)
    hapt = "haptics on" if r.info.haptics else "haptics off"
    fig.suptitle(
        f"{r.info.block}/{r.info.trial}: {r.info.mode} control, {hapt}, last {len(r.cycles)} cycles",
        fontsize=10,
    )
    return fig
