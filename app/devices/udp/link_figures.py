"""The host's link figures of one trial (docs/hardware.md §4): counters, the round-trip histogram, and the
attributes the session file records. UdpBackend (backend.py) counts; this turns the counts into figures."""

from __future__ import annotations

import math

RTT_BIN_US = 10
RTT_BINS = 10_000
"""RTT histogram: 10 µs bins up to 100 ms (the last bin holds everything above)."""


class LinkFigures:
    """The counters UdpBackend updates per datagram, reset at each trial's start."""

    lost: int
    superseded: int
    out_of_order: int
    duplicate: int
    corrupt: int
    stale: int
    rtt_hist: list[int]
    rtt_n: int
    rtt_max_us: int
    _target_counters: tuple[int, int, int]
    _target_base: tuple[int, int, int]

    def _reset_stats(self, target_counters: tuple[int, int, int]) -> None:
        self.lost = self.superseded = self.out_of_order = self.duplicate = self.corrupt = self.stale = 0
        self.rtt_hist = [0] * RTT_BINS
        self.rtt_n = 0
        self.rtt_max_us = 0
        self._target_counters = target_counters
        self._target_base = target_counters

    def rtt_percentile_ms(self, q: float) -> float:
        """The q-quantile (0–1) of the target-measured round trip this trial (bin upper edge), NaN if none."""
        if not self.rtt_n:
            return math.nan
        want = q * self.rtt_n
        acc = 0
        for i, c in enumerate(self.rtt_hist):
            acc += c
            if acc >= want and c:
                return (i + 1) * RTT_BIN_US / 1000.0
        return self.rtt_max_us / 1000.0

    def link_stats(self) -> dict[str, float]:
        """This trial's link figures (docs/hardware.md §4): the four recorded as trial attributes first."""
        missed, late, rxc = (a - b for a, b in zip(self._target_counters, self._target_base, strict=True))
        return {
            "link_packets_lost": float(self.lost),
            "link_packets_late": float(self.superseded + self.out_of_order + late),
            "link_packets_corrupt": float(self.corrupt + rxc),
            "link_rtt_p99_ms": self.rtt_percentile_ms(0.99),
            "link_packets_duplicate": float(self.duplicate),
            "link_stale_ticks": float(self.stale),
            "link_commands_missed": float(missed),
            "link_rtt_p50_ms": self.rtt_percentile_ms(0.5),
            "link_rtt_p999_ms": self.rtt_percentile_ms(0.999),
            "link_rtt_max_ms": self.rtt_max_us / 1000.0,
        }
