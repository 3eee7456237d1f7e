"""Power of the paired t-test (two-sided), the participants needed, and a simulation check.

With n participants and a standardised paired effect d_z = mean(diff) / SD(diff), the test statistic
follows a noncentral t with n − 1 degrees of freedom and noncentrality d_z·√n; power is the chance it
falls beyond ±t_crit (Cohen 1988, ch. 2; the exact computation G*Power uses). The participants needed
is the smallest n ≥ 2 reaching the target power (d_z = 0.5 at α = 0.05, 80 % → 34).
"""

from __future__ import annotations

import math

import numpy as np
from scipy import stats

N_MAX = 100_000
"""Above this the effect counts as undetectable in practice (`n_needed` returns None)."""


def paired_power(d_z: float, n: int, alpha: float = 0.05) -> float:
    """Power of the two-sided paired (one-sample) t-test with n pairs at effect d_z."""
    if n < 2:
        return math.nan
    df = n - 1
    nc = abs(d_z) * math.sqrt(n)
    t_crit = stats.t.ppf(1.0 - alpha / 2.0, df)
    return float(stats.nct.sf(t_crit, df, nc) + stats.nct.cdf(-t_crit, df, nc))


def n_needed(d_z: float, alpha: float = 0.05, power: float = 0.8) -> int | None:
    """The fewest pairs (≥ 2) whose paired t-test reaches `power`; None for d_z 0, NaN or n > N_MAX."""
    if not math.isfinite(d_z) or d_z == 0.0:
        return None
    if paired_power(d_z, N_MAX, alpha) < power:
        return None
    lo, hi = 2, 2
    while paired_power(d_z, hi, alpha) < power:
        lo, hi = hi, min(hi * 2, N_MAX)
    while lo < hi:  # power grows with n: the first n at or above the target
        mid = (lo + hi) // 2
        if paired_power(d_z, mid, alpha) >= power:
            hi = mid
        else:
            lo = mid + 1
    return lo


def simulated_power(diffs: np.ndarray, n: int, alpha: float = 0.05, reps: int = 2000, seed: int = 0) -> float:
    """How often the paired t-test detects the effect in `reps` cohorts of `n` participants drawn with
    replacement from the observed per-participant differences `diffs` (the cohort resampled)."""
    d = np.asarray(diffs, dtype=float)
    d = d[np.isfinite(d)]
    if d.size < 2 or n < 2:
        return math.nan
    rng = np.random.default_rng(seed)
    sample = rng.choice(d, size=(reps, n), replace=True)
    mean = sample.mean(axis=1)
    sd = sample.std(axis=1, ddof=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = mean / (sd / math.sqrt(n))
    p = 2.0 * stats.t.sf(np.abs(t), n - 1)
    p = np.where(sd > 0, p, np.where(mean != 0, 0.0, 1.0))  # a resample of equal values: no variance
    return float(np.mean(p < alpha))


def d_z_interval(t_obs: float, n: int, level: float = 0.95) -> tuple[float, float]:
    """Exact CI of d_z from the observed paired t: the noncentralities λ for which t_obs sits at the
    upper and lower (1 − level)/2 tails of a noncentral t (df = n − 1), divided by √n (Steiger &
    Fouladi 1997: inverting the noncentral t). Exact for normal differences, also for small n."""
    from scipy.optimize import brentq

    if n < 2 or not math.isfinite(t_obs):
        return math.nan, math.nan
    df, tail = n - 1, (1.0 - level) / 2.0

    def cdf(nc: float) -> float:
        v = float(stats.nct.cdf(t_obs, df, nc))
        if math.isfinite(v):
            return v
        return 1.0 if nc < t_obs else 0.0  # scipy's nct fails far in a tail: the limit there

    def at(p: float) -> float:
        f = lambda nc: cdf(nc) - p  # noqa: E731 - decreasing in nc
        lo, hi = t_obs - 10.0, t_obs + 10.0
        while f(lo) < 0:
            lo -= 10.0 + abs(lo)
        while f(hi) > 0:
            hi += 10.0 + abs(hi)
        return brentq(f, lo, hi, xtol=1e-10)

    return at(1.0 - tail) / math.sqrt(n), at(tail) / math.sqrt(n)
