"""The cohort's long table (`cohort.csv`): one row per participant × trial × metric.

Each participant's session files (its days, in order) are analysed together by the same code as
`teleop analyze` (`app.analysis.session.analyse_sessions`: the last 30 s of cycles, the equal cycle
count across the participant's days, paper Sec. V-C). A row's `value` is the trial's mean over those
cycles of the per-cycle RMS error — the height of the trial's bar in the paper's Fig. 7.
"""

from __future__ import annotations

import csv
import math
from collections.abc import Callable, Iterator
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

from app.analysis.session import ANALYSED, AnalysisInputError, analyse_sessions
from app.analysis.stats import Thresholds

METRICS: tuple[str, ...] = ("wrist_rms_deg", "ankle_rms_deg", "ankle_torque_rms_pct")
"""Per-cycle RMS errors of the paper's Fig. 7: wrist (°), ankle angle (°, position control), ankle
torque (% of the maximum, torque control)."""


@dataclass(frozen=True)
class Row:
    participant: str
    seed: int
    day: int
    protocol: str
    block: str
    trial: str
    kind: str
    mode: str
    haptics: bool
    posture: str
    trajectory: str
    metric: str
    value: float
    n_cycles: int
    gains: str = ""
    """The participant's varied gains, `k_t=0.0051;alpha=0.6` (empty when none is varied)."""


FIELDS: tuple[str, ...] = tuple(Row.__dataclass_fields__)


def session_file(folder: str | Path, session: dict[str, Any]) -> str:
    """The session's file: by its path relative to the cohort folder (the folder may have been moved
    or copied), else the absolute path the run recorded."""
    rel = session.get("file")
    if rel and (Path(folder) / rel).exists():
        return str(Path(folder) / rel)
    return str(session["path"])


def participant_rows(person: dict[str, Any], thresholds: Thresholds, folder: str | Path = ".") -> list[Row]:
    """Rows of one completed participant of the manifest (its `sessions` in day order)."""
    sessions = sorted((s for s in person.get("sessions", []) if s.get("path")), key=lambda s: int(s["day"]))
    analyses = analyse_sessions([session_file(folder, s) for s in sessions], thresholds)
    gains = ";".join(f"{k}={v:.6g}" for k, v in sorted((person.get("gains") or {}).items()))
    rows: list[Row] = []
    for s, a in zip(sessions, analyses, strict=True):
        for o in a.outcomes:
            w = o.walking
            if o.state != ANALYSED or w is None:
                continue
            values = {"wrist_rms_deg": w.wrist_rms_deg, "ankle_rms_deg": w.ankle_rms_deg,
                      "ankle_torque_rms_pct": w.ankle_torque_rms_pct}
            for metric in METRICS:
                arr = values[metric]
                if arr is None or len(arr) == 0:
                    continue
                rows.append(Row(str(person["id"]), int(person["seed"]), int(s["day"]), str(s["protocol"]),
                                o.info.block, o.info.trial, o.info.kind, o.info.mode, bool(o.info.haptics),
                                o.info.posture, o.info.trajectory, metric, float(sum(arr) / len(arr)),
                                len(arr), gains))
    return rows


def rows_or_note(person: dict[str, Any], thresholds: Thresholds, folder: str) -> tuple[list[Row], str]:
    """One participant's rows, or ([], why it is left out): the unit of work a Dask worker takes."""
    if person.get("status") != "completed":
        err = person.get("error") or {}
        return [], (f"{person.get('id')} (seed {person.get('seed')}) left out: {person.get('status')}"
                    + (f" — {err.get('type')}: {err.get('message')}" if err else ""))
    try:
        return participant_rows(person, thresholds, folder), ""
    except (AnalysisInputError, OSError) as exc:
        return [], f"{person['id']} (seed {person['seed']}) left out: {exc}"


Mapper = Callable[[Callable[..., Any], list[dict[str, Any]], Thresholds, str], Iterator[tuple[int, Any]]]
"""Runs `fn(person, thresholds, folder)` for every person; yields (index, result) as each finishes."""


def serial_map(fn: Callable[..., Any], people: list[dict[str, Any]], thresholds: Thresholds,
               folder: str) -> Iterator[tuple[int, Any]]:
    for i, person in enumerate(people):
        yield i, fn(person, thresholds, folder)


def cohort_rows(manifest: dict[str, Any], thresholds: Thresholds, progress: Callable[[str], None],
                folder: str | Path = ".", mapper: Mapper = serial_map) -> tuple[list[Row], list[str]]:
    """Rows of every completed participant (in the manifest's order, however the work was spread),
    and one note per participant left out (and why)."""
    people = list(manifest.get("participants", []))
    results: dict[int, tuple[list[Row], str]] = {}
    for done, (i, result) in enumerate(mapper(rows_or_note, people, thresholds, str(folder)), 1):
        results[i] = result
        progress(f"analysed participant {done}/{len(people)}: {people[i].get('id')}")
    rows = [r for i in sorted(results) for r in results[i][0]]
    return rows, [results[i][1] for i in sorted(results) if results[i][1]]


def write_csv(rows: list[Row], path: Path) -> None:
    with open(path, "w", newline="", encoding="utf-8") as fh:
        w = csv.DictWriter(fh, fieldnames=FIELDS)
        w.writeheader()
        for r in rows:
            d = asdict(r)
            d["value"] = repr(r.value) if math.isfinite(r.value) else ""
            w.writerow(d)
