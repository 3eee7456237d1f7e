"""The power analysis against textbook values (Cohen 1988 / G*Power, paired t-test, two-sided,
α = 0.05, 80 % power) and against simulation."""

from __future__ import annotations

import numpy as np
import pytest

from app.cohort.power import n_needed, paired_power, simulated_power


@pytest.mark.parametrize(("d_z", "n"), [(0.2, 199), (0.3, 90), (0.5, 34), (0.8, 15), (1.0, 10)])
def test_participants_needed_match_the_textbook(d_z: float, n: int) -> None:
    assert n_needed(d_z) == n
    assert n_needed(-d_z) == n  # the sign of the effect does not matter to a two-sided test
    assert paired_power(d_z, n) >= 0.8 > paired_power(d_z, n - 1)


def test_no_effect_needs_no_number() -> None:
    assert n_needed(0.0) is None
    assert n_needed(float("nan")) is None
    assert n_needed(1e-4) is None  # beyond any study


def test_analytic_power_agrees_with_simulated_cohorts() -> None:
    """Cohorts of 34 drawn from a population with d_z = 0.5: the test detects it ~80 % of the time."""
    population = np.random.default_rng(7).normal(0.5, 1.0, 200_000)
    assert 0.77 <= simulated_power(population, 34, reps=4000, seed=1) <= 0.84


def test_resampling_a_cohort_at_its_n_needed_gives_about_80_percent() -> None:
    """The report's check: resample the observed differences at the n the analysis asks for."""
    diffs = np.random.default_rng(3).normal(0.6, 1.0, 40)
    d_z = diffs.mean() / diffs.std(ddof=1)
    n = n_needed(float(d_z))
    assert n is not None and 10 <= n <= 60
    assert 0.72 <= simulated_power(diffs, n, reps=4000, seed=2) <= 0.88
    assert simulated_power(diffs, max(2, n // 3), reps=4000, seed=2) < 0.6  # a third of n is underpowered


def test_the_exact_d_z_interval_covers_the_true_effect_95_percent_of_the_time() -> None:
    import math

    from app.cohort.power import d_z_interval

    rng = np.random.default_rng(5)
    n, reps, hits = 10, 600, 0
    for _ in range(reps):
        x = rng.normal(0.5, 1.0, n)
        t = x.mean() / (x.std(ddof=1) / math.sqrt(n))
        lo, hi = d_z_interval(float(t), n)
        assert lo < t / math.sqrt(n) < hi
        hits += lo <= 0.5 <= hi
    assert 0.92 <= hits / reps <= 0.98
    lo, hi = d_z_interval(40.0, 4)  # a huge effect of 4 participants, where scipy's nct is fragile
    assert 0 < lo < 20.0 < hi
