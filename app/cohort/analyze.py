"""`teleop cohort-analyze DIR`: the cohort table, the group statistics, the power analysis, the
figures and report.html, written to DIR/analysis (or --out)."""

from __future__ import annotations

import json
import os
from collections.abc import Callable
from pathlib import Path

from app.analysis.stats import Thresholds
from app.cohort.figures import metric_figure
from app.cohort.groupstats import comparisons
from app.cohort.manifest import ManifestError, read_manifest
from app.cohort.report import comparison_record, write_report
from app.cohort.table import METRICS, cohort_rows, write_csv


class CohortAnalysisError(ValueError):
    """The folder cannot be analysed (exit 2); the message says why."""


def analyze_cohort(folder: str, out_dir: str | None = None, thresholds: Thresholds | None = None,
                   progress: Callable[[str], None] = lambda _m: None) -> str:
    """Write cohort.csv, group_stats.json, the figures and report.html; return the report's path."""
    try:
        manifest = read_manifest(folder)
    except ManifestError as err:
        raise CohortAnalysisError(str(err)) from None
    if manifest is None:
        raise CohortAnalysisError(f"{folder}: no manifest.json; give the --out folder of a `teleop cohort` run")
    rows, notes = cohort_rows(manifest, thresholds or Thresholds(), progress, folder)
    if not rows:
        raise CohortAnalysisError(f"{folder}: no participant has an analysable walking trial"
                                  + (f" ({notes[0]})" if notes else ""))
    out = Path(out_dir or os.path.join(folder, "analysis"))
    out.mkdir(parents=True, exist_ok=True)
    write_csv(rows, out / "cohort.csv")
    progress("group statistics and power")
    comps = comparisons(rows, seed=int(manifest.get("cohort_seed", 0)))
    (out / "group_stats.json").write_text(json.dumps({"comparisons": [comparison_record(c) for c in comps],
                                                      "left_out": notes}, indent=1) + "\n", encoding="utf-8")
    progress("drawing the figures")
    figures = [f for f in (metric_figure(rows, m, str(out)) for m in METRICS) if f is not None]
    report = write_report(out / "report.html", manifest, rows, comps, figures, notes)
    return str(report)
