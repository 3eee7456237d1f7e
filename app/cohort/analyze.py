"""`teleop cohort-analyze DIR`: the cohort table, the group statistics, the power analysis, the
figures and report.html, written to DIR/analysis (or --out)."""

from __future__ import annotations

import json
import os
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

from app.analysis.stats import Thresholds
from app.cohort.figures import metric_figure
from app.cohort.groupstats import comparisons
from app.cohort.manifest import ManifestError, read_manifest
from app.cohort.report import comparison_record, write_report
from app.cohort.table import METRICS, Mapper, cohort_rows, serial_map, write_csv


class CohortAnalysisError(ValueError):
    """The folder cannot be analysed (exit 2); the message says why."""


def dask_map(client: Any) -> Mapper:  # noqa: ANN401
    """A mapper that spreads the participants over a Dask client's workers."""

    def run(fn: Callable[..., Any], people: list[dict[str, Any]], thresholds: Thresholds,
            folder: str) -> Iterator[tuple[int, Any]]:
        from dask.distributed import as_completed

        futures = {client.submit(fn, p, thresholds, folder, pure=False): i for i, p in enumerate(people)}
        for fut in as_completed(list(futures)):
            yield futures[fut], fut.result()

    return run


def analyze_cohort(folder: str, out_dir: str | None = None, thresholds: Thresholds | None = None,
                   progress: Callable[[str], None] = lambda _m: None, workers: int = 1, scheduler: str = "") -> str:
    """Write cohort.csv, group_stats.json, the figures and report.html; return the report's path.
    The participants are analysed on a Dask cluster with `scheduler` or `workers` > 1 (a local one),
    else one after the other in this process."""
    if scheduler or workers > 1:
        from app.cohort.cluster import ClusterError, cohort_client

        try:
            with cohort_client(workers, scheduler) as client:
                return _analyze(folder, out_dir, thresholds, progress, dask_map(client))
        except ClusterError as err:
            raise CohortAnalysisError(str(err)) from None
    return _analyze(folder, out_dir, thresholds, progress, serial_map)


def _analyze(folder: str, out_dir: str | None, thresholds: Thresholds | None, progress: Callable[[str], None],
             mapper: Mapper) -> str:
    try:
        manifest = read_manifest(folder)
    except ManifestError as err:
        raise CohortAnalysisError(str(err)) from None
    if manifest is None:
        raise CohortAnalysisError(f"{folder}: no manifest.json; give the --out folder of a `teleop cohort` run")
    rows, notes = cohort_rows(manifest, thresholds or Thresholds(), progress, folder, mapper)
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
