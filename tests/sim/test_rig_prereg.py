"""PREREGISTERED predictions for the honest simulated rig (issue 13, items 1-3, the rig's done-when).

Written and committed before the rig model they test was built or run (see the commit history: this
file's first commit precedes every change to app/devices/sim/ it tests). If a prediction fails, the
failure is reported, not tuned away: nothing of the rig is fitted to these walking results.

The walking trials are the shipped protocols' own testing trials (protocols/day1_torque_control.yaml,
protocols/day2_position_control.yaml: their gains, so the k_c the benchtop identified), shortened to
keep the test to minutes in pure Python: 150 s instead of 300 s with iterative learning for the
paper's last 90 s (on at 60 s). Windows: "before learning" is the 30 s before ILC turns on (30-60 s),
"last 30 s" is 120-150 s; the last 0.5 s (the soft ramp out) is left out of both, as the analysis
does. Set TELEOP_PREREG_FULL=1 for the full 300 s trials (needs the compiled build to be quick).
Per-cycle errors are RMS over heel strike to heel strike (the controller's recorded heel strikes).

Predictions (paper figures in brackets):
  R1  day 2, every walking testing trial, with learning: mean per-cycle ankle error over the last
      30 s within 0.4-1.6 deg [0.8 deg];
  R2  its per-cycle SD >= 0.1 deg [the paper's p-values imply 0.2-0.6 deg];
  R3  mean per-cycle ankle error in the 30 s before learning >= 1.3 x the last 30 s;
  R4  a k_c 30 % below the identified value raises the error before learning, measurably: by more
      than 0.05 deg and more than twice the standard error of the difference of the means;
  R5  day 1 (torque control): mean per-cycle stance RMS torque error over the last 30 s within
      4-17 % of the peak torque [8.15 %, 8.59 %];
  R6  day 1: the peak ankle torque (mean of per-cycle peaks, last 30 s) rises from the less- to the
      more-plantarflexion trajectory by 10-25 % [88.3 -> 102.5 N m, +16 %];
  R7  Sec. IV benchtop protocols: strain-gauge RMS measurement error within 1.2-2.2 N m [1.7],
      wrist static torque RMS error within 0.02-0.04 N m [0.0305] with R^2 > 0.99 [0.992].
Several seeds each (walking: SEEDS; benchtop: BENCH_SEEDS).

RESULT of the first run (compiled build, after the rig was built; the predictions above are unchanged,
the failures are marked `xfail(strict=True)` with what was measured, so a rig that meets them turns
them into errors to be unmarked): R3, R5, R7 held for every seed; R6 held for seed 31 only;
R1, R2, R4 FAILED — the rig's remaining error repeats every stride and the ILC removes it:
  R1 last-30-s ankle error 0.15-0.18 deg (predicted 0.4-1.6); R2 per-cycle SD 0.013-0.024 deg
  (predicted >= 0.1); R4 a 30 % low k_c raised the pre-learning error by 0.022 and 0.045 deg
  (predicted > 0.05); R6 seed 32: +26.5 % (predicted 10-25 %).
Run again on the merged simulator (this rig with the learning participant of docs/simulation.md,
"The participant", whose wrist drives the torque-control law): R1 0.163-0.187 deg, R2 0.015-0.017 deg,
R4 +0.006 and +0.042 deg — still failed; R3 2.10-2.44x, R5 5.6-7.0 % — held; R6 +19.2 % (seed 31) and
+20.2 % (seed 32) — now held for both, so seed 32's mark was removed (the prediction itself unchanged).
Run again on the final simulator (issue 13's last error source added: the digits' mass on a stiff,
damped ground contact, prosthesis.py; nothing fitted to these results), compiled, 150 s trials, the
development seeds 31, 32 and hold-out seeds 51, 52, 53 never run before (`python bench/rig_prereg.py
--seeds 31,32,51,52,53 --bench-seeds 1,2,51,52`):
  R1 0.160-0.187 deg (dev), 0.163-0.180 deg (hold-out) — still FAILED; R2 SD 0.015-0.018 deg (dev),
  0.014-0.025 deg (hold-out) — still FAILED; R3 2.08-2.42x (dev), 2.16-2.48x (hold-out) — held;
  R4 seed 31 +0.013 deg (2 SE 0.020) FAILED, seed 32 +0.0503 deg (2 SE 0.017) now HELD, just above its
  0.05 deg (so its mark was removed), hold-out +0.042, +0.016, +0.016 deg — FAILED; R5 5.6-7.0 % (dev),
  5.5-6.9 % (hold-out) — held; R6 +19.2 %, +20.1 % (dev), +18.9 to +20.5 % (hold-out) — held;
  R7 gauge 1.78, 1.75 N m (seeds 1, 2), 1.42, 1.61 N m (hold-out 51, 52), wrist static 0.0305 N m,
  R^2 0.9997 — held. The digits' mass changed the day-2 errors by less than 0.01 deg
  (bench/digit_dynamics.py): what R1, R2, R4 need is not in it.
"""

from __future__ import annotations

import dataclasses
import os
import subprocess
import sys
from functools import cache
from pathlib import Path

import numpy as np
import pytest

from app.analysis.command import run_analysis
from app.core.params import Fit
from app.protocol.loader import load_plan
from app.protocol.spec import TrialSpec
from app.runtime.dryrun import simulate

ROOT = Path(__file__).resolve().parents[2]
SEEDS = (31, 32)
BENCH_SEEDS = (1, 2)
FULL = os.environ.get("TELEOP_PREREG_FULL") == "1"
DURATION_S = 300.0 if FULL else 150.0
ILC_LAST_S = 90.0
RAMP_S = 0.5
BENCH_RIG = ""
"""A simulated rig file for `benchtop` (bench/rig_prereg.py --rig); empty: the built-in simulated rig."""


def _walking_tests(protocol: str) -> list[TrialSpec]:
    plan = load_plan(ROOT / "protocols" / protocol)
    return [dataclasses.replace(t, duration_s=DURATION_S, ilc_last_s=ILC_LAST_S if t.mode == "position" else None)
            for t in plan.trials if t.kind == "testing" and t.posture == "walking"]


def _per_cycle(cols: dict, desired: str, measured: str, t_from: float, t_to: float,
               stance_only: bool = False) -> tuple[np.ndarray, np.ndarray]:
    """(per-cycle RMS error, per-cycle peak of `measured`) of whole cycles inside [t_from, t_to)."""
    t = cols["time_s"]
    hs = np.flatnonzero(cols["heel_strike"])
    rms, peak = [], []
    for a, b in zip(hs[:-1], hs[1:], strict=True):
        if t[a] >= t_from and t[b - 1] < t_to:
            keep = cols["in_stance"][a:b] > 0.5 if stance_only else slice(None)
            e = (cols[desired][a:b] - cols[measured][a:b])[keep]
            rms.append(float(np.sqrt(np.mean(e ** 2))))
            peak.append(float(np.max(cols[measured][a:b])))
    assert len(rms) >= 15, f"only {len(rms)} whole cycles in {t_from}-{t_to} s"
    return np.asarray(rms), np.asarray(peak)


@cache
def ankle_errors(seed: int, index: int, k_c_scale: float = 1.0) -> tuple[np.ndarray, np.ndarray]:
    """Day-2 testing trial `index`: (per-cycle ankle errors before learning, over the last 30 s)."""
    spec = _walking_tests("day2_position_control.yaml")[index]
    if k_c_scale != 1.0:
        spec = dataclasses.replace(spec, gains=dataclasses.replace(
            spec.gains, k_c_deg_per_nm=spec.gains.k_c_deg_per_nm * k_c_scale))
    sink, _, _ = simulate(spec, seed=seed, fit=Fit())
    cols = sink.columns()
    on = spec.ilc_on_at_s
    before, _ = _per_cycle(cols, "ankle_desired_deg", "ankle_angle_deg", on - 30.0, on)
    last, _ = _per_cycle(cols, "ankle_desired_deg", "ankle_angle_deg", DURATION_S - 30.0, DURATION_S - RAMP_S)
    return before, last


@cache
def torque_errors(seed: int, index: int) -> tuple[float, float, str]:
    """Day-1 testing trial `index`: (error % of peak, mean per-cycle peak torque N m, trajectory)."""
    spec = _walking_tests("day1_torque_control.yaml")[index]
    sink, _, _ = simulate(spec, seed=seed, fit=Fit())
    rms, peaks = _per_cycle(sink.columns(), "ankle_torque_desired_nm", "ankle_torque_nm",
                            DURATION_S - 30.0, DURATION_S - RAMP_S, stance_only=True)
    return 100.0 * float(rms.mean()) / float(peaks.max()), float(peaks.mean()), spec.trial


def _day2_cases() -> list[tuple[int, int]]:
    return [(s, i) for s in SEEDS for i in range(len(_walking_tests("day2_position_control.yaml")))]


def test_the_walking_trials_are_the_shipped_testing_trials() -> None:
    day2 = _walking_tests("day2_position_control.yaml")
    day1 = _walking_tests("day1_torque_control.yaml")
    assert len(day2) == 4 and {t.mode for t in day2} == {"position"} and {t.haptics for t in day2} == {False, True}
    assert len(day1) == 2 and {t.mode for t in day1} == {"torque"}


@pytest.mark.xfail(strict=True, reason="prediction failed when run: 0.15-0.18 deg; final simulator 0.160-0.187 deg, "
                                        "hold-out seeds 0.163-0.180 deg (predicted 0.4-1.6 deg)")
@pytest.mark.parametrize(("seed", "index"), _day2_cases())
def test_R1_day2_ankle_error_with_learning_is_0_4_to_1_6_deg(seed: int, index: int) -> None:
    _, last = ankle_errors(seed, index)
    assert 0.4 <= last.mean() <= 1.6


@pytest.mark.xfail(strict=True, reason="prediction failed when run: SD 0.013-0.024 deg; final simulator 0.015-0.018 "
                                        "deg, hold-out seeds 0.014-0.025 deg (predicted >= 0.1 deg)")
@pytest.mark.parametrize(("seed", "index"), _day2_cases())
def test_R2_day2_per_cycle_sd_is_at_least_0_1_deg(seed: int, index: int) -> None:
    _, last = ankle_errors(seed, index)
    assert last.std(ddof=1) >= 0.1


@pytest.mark.parametrize(("seed", "index"), _day2_cases())
def test_R3_learning_lowers_the_error_by_at_least_1_3x(seed: int, index: int) -> None:
    before, last = ankle_errors(seed, index)
    assert before.mean() >= 1.3 * last.mean()


@pytest.mark.parametrize("seed", [
    pytest.param(31, marks=pytest.mark.xfail(strict=True, reason=(
        "prediction failed when run: +0.022 deg; final simulator +0.013 deg, 2 SE 0.020 (predicted > 0.05 deg)"))),
    32,  # failed on the first runs (+0.045, +0.042 deg); held on the final simulator: +0.0503 deg, 2 SE 0.017
])
def test_R4_a_30_pct_k_c_error_raises_the_error_before_learning(seed: int) -> None:
    good, _ = ankle_errors(seed, 0)
    bad, _ = ankle_errors(seed, 0, 0.7)
    diff = bad.mean() - good.mean()
    se = float(np.sqrt(bad.var(ddof=1) / len(bad) + good.var(ddof=1) / len(good)))
    assert diff > 0.05 and diff > 2.0 * se


@pytest.mark.parametrize("seed", SEEDS)
def test_R5_day1_torque_error_is_4_to_17_pct_of_peak(seed: int) -> None:
    for index in (0, 1):
        pct, _, _ = torque_errors(seed, index)
        assert 4.0 <= pct <= 17.0


@pytest.mark.parametrize("seed", SEEDS)
def test_R6_peak_torque_rises_10_to_25_pct_from_less_to_more_plantarflexion(seed: int) -> None:
    peaks = {traj: peak for _, peak, traj in (torque_errors(seed, 0), torque_errors(seed, 1))}
    assert set(peaks) == {"less_plantarflexion", "more_plantarflexion"}
    rise = peaks["more_plantarflexion"] / peaks["less_plantarflexion"] - 1.0
    assert 0.10 <= rise <= 0.25


@cache
def benchtop(protocol: str, seed: int) -> dict:
    """`teleop run` of a shipped benchtop protocol, then the analysis; the trial's benchtop record."""
    out = Path(os.environ.get("TMPDIR", "/tmp")) / f"rig_prereg_{os.getpid()}" / f"{protocol}_{seed}"
    done = subprocess.run(
        [sys.executable, "-m", "app", "run", str(ROOT / "protocols" / f"{protocol}.yaml"),
         *(["--rig", BENCH_RIG] if BENCH_RIG else ["--backend", "sim"]),
         "--out", str(out), "--seed", str(seed), "--participant", "bench", "--quiet"],
        cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    analysis = run_analysis(done.stdout.strip().splitlines()[-1], str(out / "analysis"))
    (record,) = analysis.summary["trials"]
    assert record["analysis"] == "analysed", record["note"]
    return record["benchtop"]


@pytest.mark.parametrize("seed", BENCH_SEEDS)
def test_R7_gauge_error_is_1_2_to_2_2_nm(seed: int) -> None:
    m = benchtop("benchtop_ankle_torque_accuracy", seed)["metrics"]
    assert 1.2 <= m["rms_error_nm"] <= 2.2


@pytest.mark.parametrize("seed", BENCH_SEEDS)
def test_R7_wrist_static_error_is_0_02_to_0_04_nm(seed: int) -> None:
    s = benchtop("benchtop_wrist_static", seed)["static_accuracy"]
    assert 0.02 <= s["rms_error"] <= 0.04 and s["r_squared"] > 0.99
