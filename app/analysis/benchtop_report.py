"""How `teleop analyze` shows benchtop results: console lines, the report's section, the static figure."""

from __future__ import annotations

import html
from collections.abc import Sequence

import numpy as np
from matplotlib.figure import Figure

from app.analysis.benchtop_result import BenchtopResult
from app.analysis.benchtop_tests import TRACE_HZ
from app.analysis.frequency import bode_arrays
from app.analysis.session import SessionAnalysis


def _results(a: SessionAnalysis) -> list[BenchtopResult]:
    return [o.benchtop for o in a.outcomes if o.benchtop is not None]


def _headline(r: BenchtopResult) -> str:
    if r.frequency_response:
        f, m, ph = bode_arrays(r.frequency_response)
        bw = r.bandwidth_hz
        shown = f"> {f.max():g} Hz" if bw is None else f"{bw:g} Hz"
        at = int(np.argmin(np.abs(f - TRACE_HZ)))
        return (f"bandwidth {shown}; magnitude {m.min():+.2f} … {m.max():+.2f} dB, largest lag "
                f"{(-ph).max():.1f}°; at {f[at]:g} Hz {m[at]:+.2f} dB, {ph[at]:+.1f}°")
    if r.static is not None:
        s = r.static
        return (f"RMS error {s.rms_error:.4g} {r.units} ({s.rms_error_pct_of_max:.1f} % of the largest known "
                f"value), R² {s.r_squared:.4f}, slope {s.slope:.3f}, n = {s.n}")
    return "no result"


def render_benchtop(a: SessionAnalysis) -> str:
    """Console lines: one headline per benchtop test, then its paper targets (met / NOT met)."""
    results = _results(a)
    if not results:
        return ""
    lines = ["benchtop tests (paper Sec. IV):"]
    for r in results:
        lines.append(f"  {r.info.key} [{r.info.mode}]: {_headline(r)}")
        for text, ok in r.targets:
            lines.append(f"      {'met    ' if ok else 'NOT met'}  {text}")
        for note in r.notes:
            lines.append(f"      note: {note}")
    return "\n".join(lines)


def benchtop_html(a: SessionAnalysis) -> str:
    """The report's benchtop section (empty without benchtop results)."""
    results = _results(a)
    if not results:
        return ""
    rows = []
    for r in results:
        targets = "<br>".join(f"{'✔' if ok else '✘'} {html.escape(t)}" for t, ok in r.targets)
        notes = "<br>".join(html.escape(n) for n in r.notes)
        rows.append(f"<tr><td>{html.escape(r.info.key)}</td><td>{html.escape(r.info.mode)}</td>"
                    f"<td>{html.escape(_headline(r))}</td><td>{targets}</td><td>{notes}</td></tr>")
    head = "".join(f"<th>{h}</th>" for h in ("test", "mode", "result", "paper targets", "notes"))
    return (f"<h2>Benchtop tests (paper Sec. IV)</h2><table><thead><tr>{head}</tr></thead>"
            f"<tbody>{''.join(rows)}</tbody></table>")


def static_figure(r: BenchtopResult) -> Figure:
    """Measured against known values of a static test, with the identity line and the fitted line."""
    if r.static_points is None or r.static is None:
        raise ValueError(f"benchtop trial {r.info.key} has no static points")
    known, measured = (np.asarray(a, dtype=float) for a in r.static_points)
    fig = Figure(figsize=(4.8, 4.2), layout="constrained")
    ax = fig.subplots()
    lo, hi = float(min(known.min(), measured.min())), float(max(known.max(), measured.max()))
    pad = 0.05 * (hi - lo or 1.0)
    line = np.array([lo - pad, hi + pad])
    ax.plot(line, line, color="#222222", linestyle="--", linewidth=1.0, label="measured = known")
    s = r.static
    ax.plot(line, s.slope * line + s.intercept, color="#c0392b", linewidth=1.0,
            label=f"fit: slope {s.slope:.3f}, R² {s.r_squared:.4f}")
    ax.scatter(known, measured, s=12 if known.size < 200 else 2, color="#1f5fa8", alpha=0.8,
               label=f"RMS error {s.rms_error:.3g} {r.units}")
    what = "commanded wrist torque" if r.info.mode == "wrist_static_torque" else "strain-gauge torque"
    ax.set_xlabel(f"known torque ({r.units})")
    ax.set_ylabel(f"{what} ({r.units})")
    ax.set_title(f"{r.info.key}: {r.info.mode}", fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="upper left")
    return fig


def static_results(results: Sequence[BenchtopResult]) -> list[BenchtopResult]:
    return [r for r in results if r.static_points is not None and r.static is not None]
