"""The cohort's report.html (self-contained: figures embedded) and the JSON record of a comparison."""

from __future__ import annotations

import base64
import html
import math
from pathlib import Path
from typing import Any

from app.analysis.figures import SavedFigure
from app.cohort.groupstats import ALPHA, POWER, Comparison
from app.cohort.table import Row

_CSS = """
body { font-family: system-ui, sans-serif; margin: 2em auto; max-width: 1150px; color: #222; }
h2 { font-size: 1.15em; margin-top: 1.6em; border-bottom: 1px solid #ccc; }
table { border-collapse: collapse; font-size: 0.85em; }
th, td { border: 1px solid #ccc; padding: 3px 7px; text-align: left; vertical-align: top; }
th { background: #f2f2f2; } td.num { text-align: right; font-variant-numeric: tabular-nums; white-space: nowrap; }
tr.failed td { color: #a33; } figure img { max-width: 100%; border: 1px solid #ddd; }
figcaption, p.note { font-size: 0.85em; color: #555; }
"""


def _e(x: object) -> str:
    return html.escape(str(x))


def _f(x: float | None, digits: int = 3) -> str:
    if x is None or not math.isfinite(x):
        return "–"
    return f"{x:.{digits}g}"


def comparison_record(c: Comparison) -> dict[str, Any]:
    def num(x: float | None) -> float | None:
        return x if x is not None and math.isfinite(x) else None

    return {"comparison": c.name, "metric": c.metric, "a": c.label_a, "b": c.label_b, "n": c.n,
            "participants": list(c.participants), "values_a": list(c.a), "values_b": list(c.b),
            "mean_diff": num(c.mean_diff), "sd_diff": num(c.sd_diff), "ci95_diff": [num(v) for v in c.ci_diff],
            "t": num(c.t), "p_ttest_rel": num(c.p_t), "p_wilcoxon": num(c.p_wilcoxon), "d_z": num(c.d_z),
            "ci95_d_z_exact": [num(v) for v in c.ci_d_z_exact], "ci95_d_z_bootstrap": [num(v) for v in c.ci_d_z], "n_needed_alpha05_power80": c.n_needed,
            "power_simulated_at_n_needed": num(c.power_simulated), "note": c.note}


def _stats_table(comps: list[Comparison]) -> str:
    head = ("comparison", "metric", "n", "mean a", "mean b", "mean diff [95 % CI]", "t", "p (paired t)",
            "p (Wilcoxon)", "d_z [95 % CI, noncentral t]", "[95 % CI, bootstrap]", f"n for {POWER:.0%} power", "simulated power at that n", "note")
    rows = []
    for c in comps:
        ma, mb = sum(c.a) / c.n, sum(c.b) / c.n
        needed = "not reachable" if c.n_needed is None else str(c.n_needed)
        cells = (c.name, c.metric, c.n, _f(ma), _f(mb), f"{_f(c.mean_diff)} [{_f(c.ci_diff[0])}, {_f(c.ci_diff[1])}]",
                 _f(c.t), _f(c.p_t), _f(c.p_wilcoxon), f"{_f(c.d_z)} [{_f(c.ci_d_z_exact[0])}, {_f(c.ci_d_z_exact[1])}]",
                 f"[{_f(c.ci_d_z[0])}, {_f(c.ci_d_z[1])}]",
                 needed, _f(c.power_simulated, 2), c.note)
        rows.append("<tr>" + "".join(f"<td class=num>{_e(x)}</td>" if 2 <= i < len(cells) - 1 else f"<td>{_e(x)}</td>"
                                     for i, x in enumerate(cells)) + "</tr>")
    return "<table><tr>" + "".join(f"<th>{_e(h)}</th>" for h in head) + "</tr>" + "".join(rows) + "</table>"


def _people_table(manifest: dict[str, Any]) -> str:
    rows = []
    for p in manifest.get("participants", []):
        err = p.get("error") or {}
        gains = ", ".join(f"{k}={v:.4g}" for k, v in (p.get("gains") or {}).items())
        what = f"{err.get('type')}: {err.get('message')} ({err.get('traceback')})" if err else ""
        rows.append(f"<tr class={_e(p.get('status'))}><td>{_e(p.get('id'))}</td><td class=num>{_e(p.get('seed'))}</td>"
                    f"<td>{_e(gains)}</td><td>{_e(p.get('status'))}</td><td>{_e(what)}</td></tr>")
    return ("<table><tr><th>participant</th><th>seed</th><th>varied gains</th><th>status</th><th>failure</th></tr>"
            + "".join(rows) + "</table>")


def _img(fig: SavedFigure) -> str:
    data = base64.b64encode(Path(fig.png).read_bytes()).decode("ascii")
    return (f"<figure><img src='data:image/png;base64,{data}' alt='{_e(fig.title)}'>"
            f"<figcaption>{_e(fig.title)}</figcaption></figure>")


def write_report(path: Path, manifest: dict[str, Any], rows: list[Row], comps: list[Comparison],
                 figures: list[SavedFigure], notes: list[str]) -> Path:
    days: dict[int, list[str]] = {}
    for p in manifest.get("protocols", []):
        days.setdefault(int(p["day"]), []).append(str(p["name"]))
    protos = ", ".join(f"day {d}: {' | '.join(names)}" for d, names in sorted(days.items()))
    analysed = len({r.participant for r in rows})
    body = [f"<h1>Virtual cohort: {analysed} participant(s) analysed</h1>",
            f"<p>Protocols: {_e(protos)}. Cohort seed {_e(manifest.get('cohort_seed'))}; varied gains: "
            f"{_e(', '.join(manifest.get('vary', [])) or 'none')}; software {_e(manifest.get('software_version'))}.</p>",
            "<h2>Group statistics</h2>",
            "<p class=note>Per participant, the mean over its trials of the per-cycle RMS error (the paper's "
            "Sec. V-C analysis, the same code as <code>teleop analyze</code>); b − a per participant; paired "
            f"t-test and Wilcoxon signed-rank test (two-sided); Cohen's d_z = mean/SD of the differences, its CI "
            "from the noncentral t (exact for normal differences) and by bootstrap (rough with few participants). "
            f"Power: participants needed for a two-sided paired t-test at α = {ALPHA} and {POWER:.0%} power "
            "(noncentral t), checked by resampling the cohort's differences at that size (2000 cohorts) and "
            "counting how often the test detects the effect. The haptics comparison follows the protocol's order: "
            "when every participant runs haptics off before haptics on, what the participant learns in between "
            "is part of the difference (counterbalance the order with two protocol variants to separate them).</p>",
            _stats_table(comps) if comps else "<p>No comparison: each needs at least 2 participants with both conditions.</p>",
            "<h2>Figures</h2>", *(_img(f) for f in figures),
            "<h2>Participants</h2>", _people_table(manifest)]
    if notes:
        body += ["<h2>Left out of the analysis</h2><ul>", *(f"<li>{_e(n)}</li>" for n in notes), "</ul>"]
    page = (f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>teleop cohort report</title>"
            f"<style>{_CSS}</style></head><body>{''.join(body)}</body></html>\n")
    path.write_text(page, encoding="utf-8")
    return path
