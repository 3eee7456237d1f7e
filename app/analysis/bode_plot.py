"""Figures like the paper's Fig. 5: a sample sine trace (A) and Bode plots (B) of benchtop tests."""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from matplotlib.figure import Figure

from app.analysis.benchtop_result import BenchtopResult
from app.analysis.frequency import BANDWIDTH_MAGNITUDE_DB, BANDWIDTH_PHASE_LAG_DEG, bode_arrays


def bode_figure(results: Sequence[BenchtopResult]) -> Figure:
    """Magnitude (dB) and phase (deg) against frequency for each benchtop frequency-response trial,
    with the −3 dB and −150° bandwidth limits (paper Sec. IV)."""
    fig = Figure(figsize=(6.5, 5.5), layout="constrained")
    ax_m, ax_p = fig.subplots(2, 1, sharex=True)
    for r in results:
        if not r.frequency_response:
            continue
        f, m, ph = bode_arrays(r.frequency_response)
        bw = r.bandwidth_hz
        shown = f"> {f.max():g}" if bw is None else f"{bw:g}"
        label = f"{r.info.mode} (bandwidth {shown} Hz)"
        ax_m.plot(f, m, marker="o", markersize=3, label=label)
        ax_p.plot(f, ph, marker="o", markersize=3)
    ax_m.axhline(BANDWIDTH_MAGNITUDE_DB, color="#c0392b", linestyle="--", linewidth=1, label="−3 dB")
    ax_p.axhline(-BANDWIDTH_PHASE_LAG_DEG, color="#c0392b", linestyle="--", linewidth=1, label="−150°")
    ax_m.set_ylabel("magnitude (dB)")
    ax_p.set_ylabel("phase (deg)")
    ax_p.set_xlabel("frequency (Hz)")
    for ax in (ax_m, ax_p):
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7, loc="lower left")
    fig.suptitle("Frequency response (benchtop)", fontsize=10)
    return fig


def trace_figure(r: BenchtopResult) -> Figure:
    """Input (desired) dashed and output (measured) solid over one segment, e.g. 6 Hz (Fig. 5A)."""
    if r.trace is None:
        raise ValueError(f"benchtop trial {r.info.key} has no sample trace")
    t, u, y = (np.asarray(a, dtype=float) for a in r.trace)
    fig = Figure(figsize=(6.5, 2.6), layout="constrained")
    ax = fig.subplots()
    ax.plot(t, u, color="#222222", linestyle="--", linewidth=1.4, label="desired")
    ax.plot(t, y, color="#1f5fa8", linewidth=1.2, label="measured")
    ax.set_xlabel("time (s)")
    ax.set_ylabel(r.units or "value")
    ax.set_title(f"{r.info.key}: {r.info.mode}", fontsize=10)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    return fig
