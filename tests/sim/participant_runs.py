"""Runs of the simulated participant shared by the tests and bench/participant_prereg.py: one
participant held at a fixed anticipation skill, and haptics off vs on."""

from __future__ import annotations

import dataclasses
from functools import cache

import numpy as np

from app.core.params import Fit
from app.devices.sim.backend import SimBackend
from app.devices.sim.params import SimParams
from app.runtime.clock import VirtualClock
from app.runtime.dryrun import walking_spec
from app.runtime.memory import MemorySink
from app.runtime.trial import StopRequest, run_trial


def held_skill(skill: float, **wrist: float) -> SimParams:
    """The default participant with w held at `skill` (no learning) and any other wrist fields."""
    p = SimParams()
    return dataclasses.replace(p, wrist=dataclasses.replace(p.wrist, ff_initial_skill_fraction=skill,
                                                            ff_learning_rate_per_s=0.0, **wrist))


def last_cycles(cols: dict, window_s: float = 30.0, stance_only: bool = False) -> list[np.ndarray]:
    """Row indices of each gait cycle (heel strike to heel strike) starting in the last `window_s` and
    ending before the last 0.5 s (the ramp out), as the preregistered tests read them; `stance_only`:
    only the cycle's rows in stance."""
    t = cols["time_s"]
    end = t[-1]
    hs = np.flatnonzero(cols["heel_strike"])
    out = []
    for a, b in zip(hs[:-1], hs[1:], strict=True):
        if t[a] >= end - window_s and t[b - 1] < end - 0.5:
            idx = np.arange(a, b)
            out.append(idx[cols["in_stance"][a:b] > 0.5] if stance_only else idx)
    return out


def cycle_profiles(cols: dict, key: str, window_s: float = 30.0) -> np.ndarray:
    """(cycles, 101): `key` per gait cycle of `last_cycles`, resampled to 0–100 % gait."""
    return np.array([np.interp(np.linspace(0.0, 1.0, 101), np.linspace(0.0, 1.0, len(idx)), cols[key][idx])
                     for idx in last_cycles(cols, window_s)])


@cache
def haptics_off_on(seed: int = 21, skill: float = 0.6, duration_s: float = 60.0) -> dict[bool, dict[str, np.ndarray]]:
    """{haptics: {column: per-cycle profiles}} of one passive-walking position trial without and with
    haptics, same participant (skill held), same seed."""
    res: dict[bool, dict[str, np.ndarray]] = {}
    for haptics in (False, True):
        backend = SimBackend(seed=seed, params=held_skill(skill))
        backend.open()
        sink = MemorySink()
        spec = walking_spec(mode="position", haptics=haptics, traj="passive_walking.csv", duration_s=duration_s,
                            ilc_last_s=duration_s / 3.0)
        run_trial(0, spec, backend, Fit(), sink, VirtualClock(), StopRequest())
        backend.close()
        cols = sink.columns()
        res[haptics] = {k: cycle_profiles(cols, k) for k in ("ankle_torque_nm", "wrist_angle_deg", "ankle_angle_deg")}
    return res


def days(seed: int, params: SimParams, duration_s: float = 300.0) -> tuple[list[float], list[float]]:
    """Per-trial wrist errors (°) of one participant (`params`) on the prereg's day-1 then day-2
    testing trials, one backend (learning carried), computed as test_participant_prereg does."""
    import test_participant_prereg as prereg

    backend = SimBackend(seed=seed, params=params)
    backend.open()
    out = [day_errors(backend, day, duration_s) for day in (prereg.DAY1, prereg.DAY2)]
    backend.close()
    return out[0], out[1]


def day_errors(backend: SimBackend, day: list, duration_s: float) -> list[float]:
    """Each testing trial of `day` walked by `backend`'s participant (its learning carried on), in order:
    its last-30-s wrist error, as test_participant_prereg computes it."""
    import test_participant_prereg as prereg

    errs = []
    for i, (mode, haptics, traj) in enumerate(day):
        spec = walking_spec(mode=mode, haptics=haptics or mode == "torque", traj=traj, duration_s=duration_s,
                            ilc_last_s=90.0 * duration_s / prereg.FULL_S)
        sink = MemorySink()
        run_trial(i, spec, backend, Fit(), sink, VirtualClock(), StopRequest())
        errs.append(prereg._wrist_rms(sink.columns(), stance_only=mode == "torque"))  # noqa: SLF001
    return errs
