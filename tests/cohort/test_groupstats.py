"""Paired comparisons of the cohort table against hand computation."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy import stats

from app.cohort.groupstats import compare, comparisons
from app.cohort.table import Row


def _row(p: str, day: int, haptics: bool, value: float, metric: str = "wrist_rms_deg") -> Row:
    return Row(p, 1, day, f"d{day}", "b_on" if haptics else "b_off", "t", "testing", "position", haptics,
               "walking", "x.csv", metric, value, 20)


def test_paired_statistics_by_hand() -> None:
    off = [2.0, 2.4, 1.8, 2.2, 2.6]
    on = [2.3, 2.5, 2.4, 2.3, 3.1]
    c = compare("h", "wrist_rms_deg", "off", "on", list("ABCDE"), off, on)
    d = np.array(on) - np.array(off)  # 0.3 0.1 0.6 0.1 0.5
    mean, sd = 0.32, math.sqrt(((d - 0.32) ** 2).sum() / 4)
    assert c.mean_diff == pytest.approx(mean)
    assert c.sd_diff == pytest.approx(sd)
    assert c.t == pytest.approx(mean / (sd / math.sqrt(5)))
    assert c.p_t == pytest.approx(2 * stats.t.sf(mean / (sd / math.sqrt(5)), 4))
    assert c.d_z == pytest.approx(mean / sd)
    half = stats.t.ppf(0.975, 4) * sd / math.sqrt(5)
    assert c.ci_diff == pytest.approx((mean - half, mean + half))
    assert c.ci_d_z[0] < c.d_z < c.ci_d_z[1]
    assert c.ci_d_z_exact[0] < c.d_z < c.ci_d_z_exact[1]
    assert c.p_wilcoxon == pytest.approx(0.0625)  # all 5 differences positive: exact 2/2^5


def test_table_pairs_conditions_within_each_participant() -> None:
    rows = []
    for i, p in enumerate("ABCD"):
        rows += [_row(p, 1, False, 2.0 + i), _row(p, 1, True, 2.5 + i), _row(p, 2, False, 1.8 + i),
                 _row(p, 2, True, 2.1 + i + 0.1 * i)]
    comps = {c.name: c for c in comparisons(rows)}
    h = comps["haptics on − off (position)"]
    # per participant: on mean − off mean over both days = ((0.5) + (0.3 + 0.1 i)) / 2
    assert list(np.round(np.array(h.b) - np.array(h.a), 9)) == [0.4, 0.45, 0.5, 0.55]
    day = comps["day 2 − day 1"]
    assert list(np.round(np.array(day.b) - np.array(day.a), 9)) == [-0.3, -0.25, -0.2, -0.15]
    assert day.n == 4 and h.n == 4


def test_a_participant_missing_a_condition_is_not_paired() -> None:
    rows = [_row("A", 1, False, 1.0), _row("A", 1, True, 2.0), _row("B", 1, False, 1.0),
            _row("B", 1, True, 2.5), _row("C", 1, False, 1.0)]
    (h,) = comparisons(rows)
    assert h.participants == ("A", "B")


def test_identical_conditions_say_why_there_is_no_test() -> None:
    c = compare("day 2 − day 1", "wrist_rms_deg", "day 1", "day 2", ["A", "B", "C"], [1.0, 2.0, 3.0], [1.0, 2.0, 3.0])
    assert c.mean_diff == 0.0 and math.isnan(c.t) and c.n_needed is None
    assert "identical values" in c.note
