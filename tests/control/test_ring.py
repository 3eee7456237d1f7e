"""The telemetry ring: rows round-trip in order, across the wrap, and an unread row is never lost."""

import numpy as np
import pytest

from app.runtime.control.ring import TelemetryRing, capacity_for


def _row(n: int, width: int = 4) -> tuple:
    return tuple(float(n * 10 + i) for i in range(width))


@pytest.fixture
def ring():
    r = TelemetryRing.create(width=4, capacity=5)
    yield r
    r.close()


def test_rows_round_trip_in_order_with_their_counts(ring):
    for n in range(3):
        assert ring.push(_row(n))
    start, block = ring.read()
    assert start == 0
    np.testing.assert_array_equal(block, [_row(0), _row(1), _row(2)])
    start, block = ring.read()
    assert start == 3 and block.shape == (0, 4)


def test_wraparound_keeps_order_and_counts_monotonic(ring):
    seen = []
    n = 0
    for burst in (3, 4, 5, 2, 5):  # 19 rows through 5 slots, reads in between
        for _ in range(burst):
            assert ring.push(_row(n))
            n += 1
        start, block = ring.read()
        assert start == len(seen)
        seen.extend(map(tuple, block))
    assert seen == [_row(i) for i in range(19)]
    assert ring.written == ring.read_count == 19 and ring.overflows == 0


def test_full_ring_never_overwrites_unread_rows_and_counts_overflows(ring):
    accepted = [ring.push(_row(n)) for n in range(8)]
    assert accepted == [True] * 5 + [False] * 3
    assert ring.overflows == 3
    _, block = ring.read()
    np.testing.assert_array_equal(block, [_row(n) for n in range(5)])
    assert ring.push(_row(99))  # room again once read
    _, block = ring.read()
    np.testing.assert_array_equal(block, [_row(99)])


def test_read_stops_at_limit(ring):
    for n in range(4):
        ring.push(_row(n))
    start, block = ring.read(limit=2)
    assert start == 0 and len(block) == 2
    start, block = ring.read()
    assert start == 2
    np.testing.assert_array_equal(block, [_row(2), _row(3)])


def test_another_mapping_sees_the_producers_rows(ring):
    other = TelemetryRing.attach(ring.name)
    try:
        ring.push((1.0, True, float("nan"), -2.5))
        start, block = other.read()
        assert start == 0 and block[0, 0] == 1.0 and block[0, 1] == 1.0
        assert np.isnan(block[0, 2]) and block[0, 3] == -2.5
        assert ring.push(_row(7)) and other.last(1).tolist() == [list(_row(7))]
    finally:
        other.close()


def test_capacity_for_sixty_seconds_at_1khz():
    assert capacity_for(60.0) == 60_000


def test_attaching_to_something_else_says_so():
    from multiprocessing import shared_memory

    shm = shared_memory.SharedMemory(create=True, size=4096)
    try:
        with pytest.raises(ValueError, match="not a telemetry ring"):
            TelemetryRing.attach(shm.name)
    finally:
        shm.close()
        shm.unlink()
