"""The seeded controller fuzz (tests/core/fuzz.py) over 10^5 ticks: every limit on every tick."""

from tests.core.fuzz import Stats, fuzz


def test_controller_fuzz_keeps_every_limit_on_every_tick():
    stats = Stats()
    for seed in range(50):
        fuzz(seed, 2000, stats)
    assert stats.ticks >= 100_000
    assert stats.faults > 0 and stats.estops > 0 and stats.safe_ticks > 0
