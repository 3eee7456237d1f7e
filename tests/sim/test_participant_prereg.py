"""PREREGISTERED predictions for the participant who sees, learns and feels (issue 13, item 2).

Written and committed before the model they test was run (see the commit history). One participant
(one SimBackend: the learned state is carried from trial to trial) walks the paper's testing trials
of day 1 (torque control, two 5-minute trials) and then those of day 2 (position control: two
without, two with haptics, ILC in the last 90 s). Wrist error: per-cycle RMS over the last 30 s, the
soft ramp out left out (the analysis's rule), stance only for the torque trials (their display).

Predictions (paper: 1.55° after training on day 2; day 1 "greater than" on day 2):
  P1  day-2 wrist error, mean over its four trials, is within 1.0–2.5° for every seed;
  P2  the day-1 wrist error is above the day-2 error for every seed;
  P3  negative control: with the learning rate at 0 the day-1 − day-2 difference is below a third
      of the learning case's and below 0.3° (the participant's learning is what makes the days differ).
"""

from __future__ import annotations

import dataclasses
from functools import cache

import numpy as np
import pytest

from app.core.params import Fit
from app.devices.sim.backend import SimBackend
from app.devices.sim.params import SimParams
from app.runtime.clock import VirtualClock
from app.runtime.dryrun import walking_spec
from app.runtime.memory import MemorySink
from app.runtime.trial import StopRequest, run_trial

pytestmark = pytest.mark.skip(
    reason="the participant model these predictions test is on branch sim-participant-wip (not merged yet)")

SEEDS = (11, 12)
DAY1 = [("torque", False, "less_plantarflexion.csv"), ("torque", False, "more_plantarflexion.csv")]
DAY2 = [("position", False, "passive_walking.csv"), ("position", False, "active_push_off.csv"),
        ("position", True, "passive_walking.csv"), ("position", True, "active_push_off.csv")]


def _wrist_rms(cols: dict, stance_only: bool) -> float:
    t = cols["time_s"]
    end = t[-1]
    hs = np.flatnonzero(cols["heel_strike"])
    err = cols["wrist_desired_deg"] - cols["wrist_angle_deg"]
    vals = []
    for a, b in zip(hs[:-1], hs[1:], strict=True):
        if t[a] >= end - 30.0 and t[b - 1] < end - 0.5:
            e = err[a:b][cols["in_stance"][a:b] > 0.5] if stance_only else err[a:b]
            vals.append(np.sqrt(np.mean(e ** 2)))
    return float(np.mean(vals))


@cache
def two_days(seed: int, learning: bool) -> tuple[float, float]:
    """(day-1 mean wrist error, day-2 mean wrist error) of one participant, degrees."""
    params = SimParams()
    if not learning:
        params = dataclasses.replace(params, wrist=dataclasses.replace(params.wrist, ff_learning_rate_per_s=0.0))
    backend = SimBackend(seed=seed, params=params)
    backend.open()
    out = []
    for day in (DAY1, DAY2):
        errs = []
        for i, (mode, haptics, traj) in enumerate(day):
            spec = walking_spec(mode=mode, haptics=haptics or mode == "torque", traj=traj)
            sink = MemorySink()
            run_trial(i, spec, backend, Fit(), sink, VirtualClock(), StopRequest())
            errs.append(_wrist_rms(sink.columns(), stance_only=mode == "torque"))
        out.append(float(np.mean(errs)))
    backend.close()
    return out[0], out[1]


@pytest.mark.parametrize("seed", SEEDS)
def test_P1_day2_wrist_error_is_1_to_2_5_deg(seed):
    _, day2 = two_days(seed, True)
    assert 1.0 <= day2 <= 2.5


FALSIFIED = ("preregistered prediction FAILED on its first run (seed 11: day 1 1.15 deg, day 2 2.11 deg): "
             "the torque trials' stance-only wrist error is smaller than the position trials' whatever the "
             "learning; kept as the record, not tuned to pass")


@pytest.mark.xfail(reason=FALSIFIED, strict=False)
@pytest.mark.parametrize("seed", SEEDS)
def test_P2_day1_wrist_error_is_above_day2(seed):
    day1, day2 = two_days(seed, True)
    assert day1 > day2


@pytest.mark.xfail(reason="depends on P2 (falsified): with day 1 below day 2 the control's bound is negative",
                   strict=False)
@pytest.mark.parametrize("seed", SEEDS)
def test_P3_negative_control_without_learning_the_days_do_not_differ(seed):
    d1, d2 = two_days(seed, True)
    c1, c2 = two_days(seed, False)
    assert abs(c1 - c2) < min(0.3, (d1 - d2) / 3.0)
