"""What the compiled trial loop samples once per tick: trajectory tables and functions of time.

`periodic_interp` is the periodic linear interpolation of a desired-trajectory table (percent gait or
stance → wrist °). The `Sampler` classes are native (compiled with the trial loop, app/compiled.py),
so the loop's per-tick call is a C call; each trajectory of `app/protocol/spec.py` hands the loop its
samplers (`target_sampler`, `reference_sampler`), and its own `wrist_target_deg` is the same function.
"""

from __future__ import annotations

import math
from bisect import bisect_right
from collections.abc import Callable


def periodic_interp(x_pct: float, pct: tuple[float, ...], values: tuple[float, ...]) -> float:
    """values at x_pct (taken modulo 100 %), linearly between the rows of `pct` (ascending, 0 … 100);
    before the first row the first value, from the last row on the last value."""
    x = x_pct % 100.0
    hi = bisect_right(pct, x)
    if hi == 0:
        return values[0]
    if hi >= len(pct):
        return values[-1]
    lo = hi - 1
    return values[lo] + (x - pct[lo]) / (pct[hi] - pct[lo]) * (values[hi] - values[lo])


class Sampler:
    """A function of one float sampled once per tick by the compiled trial loop: a trajectory's wrist
    target (x = percent gait/stance, or seconds) or a benchtop test's reference (x = seconds).

    A native class: the loop's call of `at` is a C call. This base samples nothing (NaN)."""

    def at(self, x: float) -> float:
        return math.nan


class PeriodicTable(Sampler):
    """A trajectory CSV's table, periodic over 0 … 100 % (`periodic_interp`)."""

    def __init__(self, pct: tuple[float, ...], values: tuple[float, ...]) -> None:
        self.pct = pct
        self.values = values

    def at(self, x: float) -> float:
        return periodic_interp(x, self.pct, self.values)


class SineWave(Sampler):
    """offset + amplitude · sin(2π f x), x in seconds."""

    def __init__(self, amplitude: float, frequency_hz: float, offset: float) -> None:
        self.amplitude = amplitude
        self.frequency_hz = frequency_hz
        self.offset = offset

    def at(self, x: float) -> float:
        return self.offset + self.amplitude * math.sin(2.0 * math.pi * self.frequency_hz * x)


class FunctionSampler(Sampler):
    """Any Python function of x (the benchtop tests' references: a Python call per tick, which their
    short trials can afford)."""

    def __init__(self, fn: Callable[[float], float]) -> None:
        self.fn = fn

    def at(self, x: float) -> float:
        return self.fn(x)
