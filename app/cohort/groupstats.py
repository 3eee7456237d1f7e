"""Group statistics across participants: paired comparisons of the cohort table.

- Haptics: per participant and per (control mode, metric), the mean over its walking trials with
  haptics on minus the mean over those with haptics off (same mode, all days).
- Days: per participant and metric, the mean over day k+1's walking trials minus day k's.
For each comparison: the paired t-test (`scipy.stats.ttest_rel`) and the Wilcoxon signed-rank test
(`scipy.stats.wilcoxon`), the mean difference with its t-based 95 % CI, Cohen's d_z = mean(diff) /
SD(diff) with its exact 95 % CI (the noncentral t inverted) and a percentile bootstrap 95 % CI
(participants resampled, 5000 times, seeded), and the
power analysis (app/cohort/power.py): participants needed for α = 0.05 and 80 % power, checked by
resampling the cohort at that size.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from scipy import stats

from app.cohort.power import d_z_interval, n_needed, simulated_power
from app.cohort.table import Row

ALPHA = 0.05
POWER = 0.8
BOOTSTRAP = 5000


@dataclass(frozen=True)
class Comparison:
    """One paired comparison: condition b minus condition a, per participant."""

    name: str
    """e.g. "haptics on − off (position)" or "day 2 − day 1"."""
    metric: str
    label_a: str
    label_b: str
    participants: tuple[str, ...]
    a: tuple[float, ...]
    b: tuple[float, ...]
    mean_diff: float
    sd_diff: float
    ci_diff: tuple[float, float]
    t: float
    p_t: float
    p_wilcoxon: float
    d_z: float
    ci_d_z: tuple[float, float]
    n_needed: int | None
    """Participants for α = 0.05 and 80 % power at this d_z (None: not reachable)."""
    power_simulated: float
    """Fraction of resampled cohorts of `n_needed` participants whose t-test detects the effect."""
    ci_d_z_exact: tuple[float, float] = (math.nan, math.nan)
    """95 % CI of d_z from the noncentral t (exact for normal differences)."""
    note: str = ""
    """Why a statistic is missing (e.g. every participant's difference is the same)."""

    @property
    def n(self) -> int:
        return len(self.participants)


def _mean(values: list[float]) -> float:
    return float(np.mean(values)) if values else math.nan


def _pairs(rows: list[Row], key_a: Callable[[Row], bool],
           key_b: Callable[[Row], bool]) -> tuple[list[str], list[float], list[float]]:
    """Participants with rows in both conditions, and their mean value in each."""
    people = sorted({r.participant for r in rows})
    ids, a, b = [], [], []
    for p in people:
        va = [r.value for r in rows if r.participant == p and key_a(r)]
        vb = [r.value for r in rows if r.participant == p and key_b(r)]
        if va and vb:
            ids.append(p)
            a.append(_mean(va))
            b.append(_mean(vb))
    return ids, a, b


def _bootstrap_dz(diff: np.ndarray, seed: int) -> tuple[float, float]:
    rng = np.random.default_rng(seed)
    sample = rng.choice(diff, size=(BOOTSTRAP, diff.size), replace=True)
    sd = sample.std(axis=1, ddof=1)
    dz = np.where(sd > 0, sample.mean(axis=1) / np.where(sd > 0, sd, 1.0), np.nan)
    dz = dz[np.isfinite(dz)]
    if dz.size == 0:
        return math.nan, math.nan
    return float(np.percentile(dz, 2.5)), float(np.percentile(dz, 97.5))


def compare(name: str, metric: str, label_a: str, label_b: str, ids: list[str], a: list[float],
            b: list[float], seed: int = 0) -> Comparison:
    """The paired statistics of b − a (needs at least 2 participants for any test)."""
    xa, xb = np.asarray(a, float), np.asarray(b, float)
    diff = xb - xa
    n = diff.size
    nan2 = (math.nan, math.nan)
    mean = float(diff.mean()) if n else math.nan
    sd = float(diff.std(ddof=1)) if n > 1 else math.nan
    t = p_t = p_w = d_z = math.nan
    ci, ci_dz, ci_exact, needed, sim = nan2, nan2, nan2, None, math.nan
    if n > 1 and sd > 0:
        res = stats.ttest_rel(xb, xa)
        t, p_t = float(res.statistic), float(res.pvalue)
        half = float(stats.t.ppf(1 - ALPHA / 2, n - 1)) * sd / math.sqrt(n)
        ci = (mean - half, mean + half)
        d_z = mean / sd
        ci_dz = _bootstrap_dz(diff, seed)
        ci_exact = d_z_interval(t, n)
        needed = n_needed(d_z, ALPHA, POWER)
        if needed is not None and needed <= 2000:
            sim = simulated_power(diff, needed, ALPHA, reps=2000, seed=seed)
        if np.any(diff != 0):
            p_w = float(stats.wilcoxon(xb, xa).pvalue)
    note = ""
    if n > 1 and not sd > 0:
        note = ("every participant's difference is the same" + (" (zero: the conditions gave identical values, "
                "as two days do when no learning state carries over between them)" if mean == 0 else "")
                + "; no test or effect size")
    elif needed is not None and needed > 2000:
        note = "the participants needed exceed 2000: the resampling check was not run"
    return Comparison(name, metric, label_a, label_b, tuple(ids), tuple(a), tuple(b), mean, sd, ci, t, p_t, p_w,
                      d_z, ci_dz, needed, sim, ci_exact, note)


def _walking(rows: list[Row]) -> list[Row]:
    return [r for r in rows if r.posture == "walking"]


def comparisons(rows: list[Row], seed: int = 0) -> list[Comparison]:
    """Every haptics and day comparison the table supports (at least 2 paired participants)."""
    walk = _walking(rows)
    out: list[Comparison] = []
    for mode in sorted({r.mode for r in walk}):
        for metric in sorted({r.metric for r in walk if r.mode == mode}):
            sel = [r for r in walk if r.mode == mode and r.metric == metric]
            ids, a, b = _pairs(sel, lambda r: not r.haptics, lambda r: r.haptics)
            if len(ids) >= 2:
                out.append(compare(f"haptics on − off ({mode})", metric, "haptics off", "haptics on", ids, a, b, seed))
    days = sorted({r.day for r in walk})
    for d1, d2 in zip(days, days[1:], strict=False):
        for metric in sorted({r.metric for r in walk if r.day == d1} & {r.metric for r in walk if r.day == d2}):
            sel = [r for r in walk if r.metric == metric]
            ids, a, b = _pairs(sel, lambda r, d=d1: r.day == d, lambda r, d=d2: r.day == d)
            if len(ids) >= 2:
                out.append(compare(f"day {d2} − day {d1}", metric, f"day {d1}", f"day {d2}", ids, a, b, seed))
    return out
