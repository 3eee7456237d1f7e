"""Static accuracy (RMS error, R²), the t-tests, and the thresholds file."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from scipy import stats as sps

from app.analysis.static import static_accuracy
from app.analysis.stats import (
    WRIST_LITERATURE_RANGE_DEG,
    Thresholds,
    ThresholdsError,
    load_thresholds,
    mean_sd,
    p_less_than,
)


def test_static_accuracy_of_known_errors():
    known = np.array([0.1, 0.2, 0.3, 0.4, 0.5] * 3)
    err = np.array([0.03, -0.03] * 7 + [0.03])  # |error| 0.03 everywhere
    acc = static_accuracy(known, known + err)
    assert acc.n == 15
    assert acc.rms_error == pytest.approx(0.03, rel=1e-12)
    assert acc.rms_error_pct_of_max == pytest.approx(100 * 0.03 / 0.5)
    ref = sps.linregress(known, known + err)
    assert acc.r_squared == pytest.approx(ref.rvalue**2, rel=1e-9)
    assert acc.slope == pytest.approx(ref.slope) and acc.intercept == pytest.approx(ref.intercept, abs=1e-12)


def test_static_accuracy_r2_distinguishes_fit_from_identity():
    known = np.linspace(1.0, 15.0, 10)
    measured = 1.2 * known  # perfectly linear, but 20 % off
    acc = static_accuracy(known, measured)
    assert acc.r_squared == pytest.approx(1.0)
    assert acc.r_squared_identity < 0.99
    assert acc.rms_error == pytest.approx(float(np.sqrt(np.mean((0.2 * known) ** 2))))


def test_static_accuracy_rejects_mismatched_and_too_few():
    with pytest.raises(ValueError, match="same length"):
        static_accuracy([1, 2, 3], [1, 2])
    with pytest.raises(ValueError, match="at least 2"):
        static_accuracy([1.0, np.nan], [1.0, 2.0])


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_p_less_than_matches_textbook_one_sided_t_test(seed):
    rng = np.random.default_rng(seed)
    values = rng.normal(1.0, 0.3, 23)
    threshold = 1.33
    n = values.size
    t_stat = (values.mean() - threshold) / (values.std(ddof=1) / math.sqrt(n))
    assert p_less_than(values, threshold) == pytest.approx(sps.t.cdf(t_stat, n - 1), rel=1e-9)
    assert p_less_than(values, threshold) == pytest.approx(
        sps.ttest_1samp(values, threshold, alternative="less").pvalue, rel=1e-12
    )


def test_p_less_than_is_large_when_mean_above_threshold_and_nan_when_untestable():
    assert p_less_than(np.array([2.0, 2.5, 3.0]), 1.33) > 0.95
    assert math.isnan(p_less_than(np.array([1.0]), 1.33))
    assert p_less_than(np.array([1.0, 1.0, 1.0]), 1.33) == 0.0
    assert p_less_than(np.array([2.0, 2.0]), 1.33) == 1.0


def test_mean_sd_uses_sample_sd():
    m = mean_sd(np.array([1.0, 2.0, 3.0, np.nan]))
    assert (m.mean, m.sd, m.n) == (2.0, 1.0, 3)


def test_thresholds_defaults_and_files(tmp_path):
    assert load_thresholds(None) == Thresholds(2.985, 2.3, 12.0)
    y = tmp_path / "t.yaml"
    y.write_text("wrist_deg: 4.64\n")
    assert load_thresholds(str(y)) == Thresholds(4.64, 2.3, 12.0)
    j = tmp_path / "t.json"
    j.write_text(json.dumps({"ankle_deg": 3, "ankle_torque_pct": 10}))
    assert load_thresholds(str(j)) == Thresholds(2.985, 3.0, 10.0)


@pytest.mark.parametrize(
    ("text", "match"),
    [
        ("wrist: 2\n", "unknown key.*wrist.*allowed"),
        ("wrist_deg: -1\n", "wrist_deg must be a positive number"),
        ("wrist_deg: abc\n", "wrist_deg must be a positive number"),
        ("- 1\n- 2\n", "expected a mapping"),
        ("wrist_deg: [1\n", "cannot read thresholds"),
    ],
)
def test_bad_thresholds_files_name_the_problem(tmp_path, text, match):
    p = tmp_path / "t.yaml"
    p.write_text(text)
    with pytest.raises(ThresholdsError, match=match):
        load_thresholds(str(p))
    with pytest.raises(ThresholdsError, match="not found"):
        load_thresholds(str(tmp_path / "missing.yaml"))


# The paper's own figures (Sec. V-D): the day-2 wrist p-values (Pos less/more PF, PosH less/more PF),
# all trials "significantly less than human wrist proprioceptive error", 1.55° average after training.
PAPER_DAY2_WRIST_P = (1.18e-8, 6.04e-9, 1.25e-14, 4.10e-14)
PAPER_DAY2_WRIST_MEAN_DEG = 1.55
ENCODER_RESOLUTION_DEG = 0.18  # paper Sec. II: RM08 encoder


def _implied_sd(threshold, p, n):
    """The per-cycle SD a trial of mean 1.55° and n cycles must have for the paper's p at `threshold`."""
    t = -sps.t.ppf(p, n - 1)
    return (threshold - PAPER_DAY2_WRIST_MEAN_DEG) * math.sqrt(n) / t


@pytest.mark.parametrize("n_cycles", [20, 25])
def test_default_wrist_threshold_reproduces_the_papers_day2_verdicts_from_its_own_figures(n_cycles):
    """At the default, the paper's p-values imply per-cycle SDs a walking human can have (above the
    encoder's resolution, below 1°); at the literature minimum 1.33° a 1.55° mean cannot be below it."""
    default = Thresholds().wrist_deg
    lo, hi = WRIST_LITERATURE_RANGE_DEG
    assert lo < default < hi
    for p in PAPER_DAY2_WRIST_P:
        assert ENCODER_RESOLUTION_DEG < _implied_sd(default, p, n_cycles) < 1.0
    # 1.33°: a sample with mean 1.55° is never significantly below it, whatever its SD
    rng = np.random.default_rng(0)
    sample = PAPER_DAY2_WRIST_MEAN_DEG + 0.5 * rng.standard_normal(n_cycles)
    sample += PAPER_DAY2_WRIST_MEAN_DEG - sample.mean()
    assert p_less_than(sample, lo) > 0.5
    assert p_less_than(sample, default) < 1e-6
