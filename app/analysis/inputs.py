"""Checks on a session file's data before `teleop analyze` computes anything: a damaged or forged
file is one clear message (exit 2), never a traceback nor meaningless numbers with exit 0.

- every trial's `time_s` is a 1-D array of finite numbers;
- a walking trial's analysed signals (`walking.WALKING_SIGNALS`) are numeric, and its measured
  ones (`MEASURED`) finite in every committed row;
- heel strikes no closer together than `MIN_STRIDE_S` on average (a strike on every tick is no gait).
"""

from __future__ import annotations

import h5py
import numpy as np

from app.analysis.session import AnalysisInputError
from app.analysis.walking import WALKING_SIGNALS

MEASURED = ("wrist_angle_deg", "wrist_torque_cmd_nm", "ankle_angle_deg", "ankle_torque_nm")
"""Recorded on every tick of every walking trial (a desired signal may be NaN where the mode has none)."""
MIN_STRIDE_S = 0.3
"""No one walks with strides shorter than this on average (a brisk stride is about 1 s)."""


def check_session_data(path: str) -> None:
    """Raise `AnalysisInputError` naming the first trial and dataset that cannot be analysed."""
    try:
        f = h5py.File(path, "r")
    except OSError:
        return  # the reader reports a file that is not HDF5 or not ours in its own words
    with f:
        trials = f.get("trials")
        if not isinstance(trials, h5py.Group):
            return
        for name, g in trials.items():
            if isinstance(g, h5py.Group) and "time_s" in g:
                _check_trial(path, name, g)


def _numeric(path: str, name: str, g: h5py.Group, ds_name: str, n: int | None) -> np.ndarray:
    ds = g[ds_name]
    if not isinstance(ds, h5py.Dataset) or ds.dtype.kind not in "biuf" or ds.ndim < 1:
        what = f"{ds.dtype}" if isinstance(ds, h5py.Dataset) else "a group"
        raise AnalysisInputError(f"{path}: trial {name}: dataset {ds_name} holds {what}, not numbers; "
                                 "the file is damaged or not written by `teleop run`")
    if ds_name == "time_s" and ds.ndim != 1:
        raise AnalysisInputError(f"{path}: trial {name}: dataset time_s has shape {ds.shape}, expected one "
                                 "column of times; the file is damaged or not written by `teleop run`")
    return np.asarray(ds[: n if n is not None else ds.shape[0]])


def _check_trial(path: str, name: str, g: h5py.Group) -> None:
    n_attr = g.attrs.get("n_rows")
    n = int(n_attr) if n_attr is not None and np.isscalar(n_attr) else None
    t = _numeric(path, name, g, "time_s", n).astype(float)
    if not np.isfinite(t).all():
        raise AnalysisInputError(f"{path}: trial {name}: time_s holds {int((~np.isfinite(t)).sum())} "
                                 "non-finite value(s); the file is damaged")
    posture = g.attrs.get("posture")
    if (posture.decode() if isinstance(posture, bytes) else str(posture)) != "walking":
        return
    for signal in WALKING_SIGNALS:
        if signal not in g:
            continue  # the reader names a missing dataset
        values = _numeric(path, name, g, signal, n)
        if values.shape[0] != t.shape[0]:
            continue  # the reader reports short datasets
        bad = ~np.isfinite(values.astype(float))
        if signal in MEASURED and bad.any():
            raise AnalysisInputError(f"{path}: trial {name}: dataset {signal} is NaN or infinite in "
                                     f"{int(bad.any(axis=tuple(range(1, bad.ndim))).sum())} of {t.shape[0]} rows; "
                                     "the recording is damaged, nothing can be computed from it")
    if "heel_strike" in g and t.size > 1:
        strikes = int(np.count_nonzero(_numeric(path, name, g, "heel_strike", n)))
        span = float(t[-1] - t[0])
        if strikes > 1 and span / (strikes - 1) < MIN_STRIDE_S:
            raise AnalysisInputError(f"{path}: trial {name}: heel_strike marks {strikes} strikes in {span:.1f} s "
                                     f"(a stride under {MIN_STRIDE_S:g} s); no gait cycles can be found in it")
