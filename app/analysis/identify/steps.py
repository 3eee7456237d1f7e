"""Per steady step of a benchtop steps test, the means of the recorded signals (the last
`average_last_s` seconds of each step, as the paper's static analyses average them)."""

from __future__ import annotations

import json
from dataclasses import dataclass

import numpy as np

from app.recording.reader import TrialInfo, read_signals


@dataclass(frozen=True)
class StepMeans:
    """One steps trial, per step: the applied value (`values`, the test's units), its direction, and the
    steady-state mean (and SD) of every signal read, each of shape (steps,) or (steps, 3)."""

    trial: str
    values: np.ndarray
    directions: tuple[str, ...]
    means: dict[str, np.ndarray]
    sds: dict[str, np.ndarray]
    path: dict[str, np.ndarray] | None = None
    """The recorded signals `path_names` decimated to `PATH_HZ` over the whole trial (the transitions
    between steps included: a band or play operator's state depends on the way there), with
    `path["step_index"]` the path sample at each step's window end; None when not asked for."""


PATH_HZ = 100.0
"""Rate of the decimated path (the load ramps between steps take ~0.5 s; the drive's transients 0.1–0.3 s)."""


def step_means(path: str, info: TrialInfo, names: tuple[str, ...], path_names: tuple[str, ...] = ()) -> StepMeans:
    """The steady-state means of `names` per step of the trial's `benchtop_json` segments (and, for
    `path_names`, their decimated path through the whole trial).

    Raises ValueError naming the trial when it is not a steps test or a step holds too few rows."""
    test = json.loads(info.benchtop_json) if info.benchtop_json else {}
    if test.get("kind") != "steps" or not test.get("segments"):
        raise ValueError(f"{path}: trial {info.key} is not a benchtop steps test (no steady steps to average)")
    sig = read_signals(path, info, tuple(dict.fromkeys(names + path_names)))
    t = sig.time_s
    data = {k: np.asarray(v, dtype=float) for k, v in sig.signals.items()}
    avg = float(test["average_last_s"])
    means: dict[str, list] = {k: [] for k in names}
    sds: dict[str, list] = {k: [] for k in names}
    values, directions = [], []
    for seg in test["segments"]:
        rows = (t >= seg["end_s"] - avg) & (t < seg["end_s"])
        if rows.sum() < 10:
            break  # the trial ended before this step was steady (aborted): the steps before it count
        for k in names:
            means[k].append(np.mean(data[k][rows], axis=0))
            sds[k].append(np.std(data[k][rows], axis=0))
        values.append(float(seg["value"]))
        directions.append(str(seg.get("direction", "")))
    if len(values) < 3:
        raise ValueError(f"{path}: trial {info.key} has {len(values)} steady steps; at least 3 are needed "
                         f"(status {info.status})")
    trace = None
    if path_names:
        stride = max(1, round(1.0 / (PATH_HZ * float(np.median(np.diff(t))))) if t.size > 1 else 1)
        ends = [seg["end_s"] for seg in test["segments"][:len(values)]]
        last = np.searchsorted(t, ends, side="left") - 1  # each window's last row
        keep = np.union1d(np.arange(0, t.size, stride), last)
        trace = {k: data[k][keep] for k in path_names}
        trace["step_index"] = np.searchsorted(keep, last)
    return StepMeans(info.key, np.asarray(values), tuple(directions),
                     {k: np.asarray(v) for k, v in means.items()}, {k: np.asarray(v) for k, v in sds.items()}, trace)
