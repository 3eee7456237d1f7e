"""Checks on a session file's data before `teleop analyze` computes anything: a damaged or forged
file is one clear message (exit 2), never a traceback nor meaningless numbers with exit 0.
Read through app/recording/reader.py like the rest of the analysis.

- every counted trial's `time_s` is one column of finite numbers;
- a walking trial's measured signals (`MEASURED`) are finite numbers in every committed row (a
  desired signal may be NaN where the mode has none);
- heel strikes no closer together than `MIN_STRIDE_S` on average (a strike on every tick is no gait).
"""

from __future__ import annotations

import numpy as np

from app.analysis.session import AnalysisInputError
from app.recording.reader import SessionFileError, read_session, read_signals

MEASURED = ("wrist_angle_deg", "wrist_torque_cmd_nm", "ankle_angle_deg", "ankle_torque_nm")
"""Recorded on every tick of every walking trial."""
MIN_STRIDE_S = 0.3
"""No one walks with strides shorter than this on average (a brisk stride is about 1 s)."""
_DAMAGED = "the file is damaged or not written by `teleop run`"


def check_session_data(path: str) -> None:
    """Raise `AnalysisInputError` naming the first trial and dataset that cannot be analysed."""
    try:
        session = read_session(path)
    except SessionFileError:
        return  # the analysis reports it in the reader's own words
    for info in session.counted:
        walking = info.posture == "walking"
        names = [n for n in (*MEASURED, "heel_strike") if walking]
        try:
            sig = read_signals(path, info, [])
        except (ValueError, TypeError):
            raise AnalysisInputError(f"{path}: trial {info.key}: time_s does not hold numbers; {_DAMAGED}") from None
        except SessionFileError:
            continue  # reported by the analysis itself
        t = np.asarray(sig.time_s)
        if t.ndim != 1:
            raise AnalysisInputError(f"{path}: trial {info.key}: time_s has shape {t.shape}, expected one column "
                                     f"of times; {_DAMAGED}")
        if not np.isfinite(t).all():
            raise AnalysisInputError(f"{path}: trial {info.key}: time_s holds {int((~np.isfinite(t)).sum())} "
                                     f"non-finite value(s); {_DAMAGED}")
        for name in names:
            try:
                values = np.asarray(read_signals(path, info, [name]).signals[name], dtype=float)
            except (ValueError, TypeError):
                raise AnalysisInputError(f"{path}: trial {info.key}: {name} does not hold numbers; "
                                         f"{_DAMAGED}") from None
            except SessionFileError:
                continue  # a missing dataset: the analysis names it
            if name == "heel_strike":
                strikes, span = int(np.count_nonzero(values)), float(t[-1] - t[0]) if t.size else 0.0
                if strikes > 1 and span / (strikes - 1) < MIN_STRIDE_S:
                    raise AnalysisInputError(f"{path}: trial {info.key}: heel_strike marks {strikes} strikes in "
                                             f"{span:.1f} s (strides under {MIN_STRIDE_S:g} s); no gait cycles "
                                             "can be found in it")
            elif not np.isfinite(values).all():
                rows = int((~np.isfinite(values)).reshape(values.shape[0], -1).any(axis=1).sum())
                raise AnalysisInputError(f"{path}: trial {info.key}: {name} is NaN or infinite in {rows} of "
                                         f"{values.shape[0]} rows; the recording is damaged, nothing can be "
                                         "computed from it")
