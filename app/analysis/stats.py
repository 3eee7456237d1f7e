"""Perception thresholds and the one-sided one-sample t-tests against them (paper Sec. IV, V-C).

Default thresholds:
- wrist proprioception: 2.985°, the average of the literature range 1.33–4.64° (paper Sec. II), which
  is what Sec. V-C says it compared against ("the average human proprioceptive or kinesthetic error
  taken from literature"). It is the value that reproduces the paper's own verdicts from its own
  figures: its day-2 trials (1.55° on average, p = 6e-9 … 4e-14) are significantly below it with
  per-cycle SDs of 0.3–0.9° (n = 20–25 cycles), whereas 1.33° would fail them (mean above threshold)
  and any value below ≈ 2.1° would need per-cycle SDs under the encoder's 0.18° resolution.
  docs/analysis.md gives the derivation; `--thresholds` tests against another value.
- ankle proprioception: 2.3° (paper Sec. IV, ref. [46]).
- ankle torque: 12 % of the maximum ankle torque (paper Sec. IV, stiffness perception, ref. [47]).
"""

from __future__ import annotations

import json
import math
import os
import warnings
from dataclasses import asdict, dataclass

import numpy as np
import yaml
from scipy import stats as sps

WRIST_LITERATURE_RANGE_DEG = (1.33, 4.64)
"""Wrist proprioceptive error reported in the literature, degrees (paper Sec. II, refs. [41]–[43])."""
WRIST_DEFAULT_DEG = round(sum(WRIST_LITERATURE_RANGE_DEG) / 2.0, 3)
"""2.985°: the average of the literature range, the comparison the paper's Sec. V-C describes."""


class ThresholdsError(ValueError):
    """The thresholds file is unreadable or holds a bad value; the message names the key."""


@dataclass(frozen=True)
class Thresholds:
    """Human perception thresholds the per-cycle RMS errors are tested against."""

    wrist_deg: float = WRIST_DEFAULT_DEG
    """Wrist proprioceptive error, degrees (literature 1.33–4.64°; default their average, 2.985°)."""
    ankle_deg: float = 2.3
    """Ankle proprioceptive error, degrees (paper ref. [46])."""
    ankle_torque_pct: float = 12.0
    """Ankle torque (stiffness) perception, percent of the maximum ankle torque (paper ref. [47])."""

    def as_dict(self) -> dict[str, float]:
        return asdict(self)


def load_thresholds(path: str | None) -> Thresholds:
    """Defaults, overridden by the keys of a YAML or JSON mapping file (`wrist_deg`, `ankle_deg`,
    `ankle_torque_pct`). Unknown keys and non-positive values are errors."""
    if path is None:
        return Thresholds()
    if not os.path.isfile(path):
        raise ThresholdsError(f"{path}: thresholds file not found")
    try:
        with open(path, encoding="utf-8") as fh:
            text = fh.read()
        data = json.loads(text) if path.lower().endswith(".json") else yaml.safe_load(text)
    except (OSError, UnicodeDecodeError, json.JSONDecodeError, yaml.YAMLError) as exc:
        first = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise ThresholdsError(f"{path}: cannot read thresholds ({first})") from exc
    if data is None:
        data = {}
    if not isinstance(data, dict):
        raise ThresholdsError(f"{path}: expected a mapping of threshold names to numbers")
    allowed = set(Thresholds.__dataclass_fields__)
    unknown = sorted(str(k) for k in data if k not in allowed)
    if unknown:
        raise ThresholdsError(
            f"{path}: unknown key(s) {', '.join(unknown)}; allowed: {', '.join(sorted(allowed))}"
        )
    values: dict[str, float] = {}
    for key, value in data.items():
        if (
            isinstance(value, bool)
            or not isinstance(value, (int, float))
            or not math.isfinite(value)
            or value <= 0
        ):
            raise ThresholdsError(f"{path}: {key} must be a positive number, got {value!r}")
        values[key] = float(value)
    return Thresholds(**values)


@dataclass(frozen=True)
class MeanSd:
    """Mean and sample standard deviation (ddof = 1, as in the t-test) of per-cycle values."""

    mean: float
    sd: float
    n: int

    def as_dict(self) -> dict[str, float | None]:
        return {"mean": finite_or_none(self.mean), "sd": finite_or_none(self.sd)}


def mean_sd(values: np.ndarray) -> MeanSd:
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    if v.size == 0:
        return MeanSd(math.nan, math.nan, 0)
    sd = float(np.std(v, ddof=1)) if v.size > 1 else math.nan
    return MeanSd(float(np.mean(v)), sd, int(v.size))


def p_less_than(values: np.ndarray, threshold: float) -> float:
    """One-sided one-sample t-test, H1: the mean of `values` is less than `threshold`.

    scipy.stats.ttest_1samp(values, threshold, alternative='less'). NaN if fewer than two finite
    values; with zero spread the p-value is 0 (all below) or 1 (not below), as the limit of the test.
    """
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    if v.size < 2:
        return math.nan
    if np.all(v == v[0]):
        return 0.0 if v[0] < threshold else 1.0
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        result = sps.ttest_1samp(v, threshold, alternative="less")
    return float(result.pvalue)


def finite_or_none(x: float | None) -> float | None:
    """JSON has no NaN: a non-finite number is written as null."""
    if x is None or not math.isfinite(x):
        return None
    return float(x)
