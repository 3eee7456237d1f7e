"""The walking schedule of the simulated treadmill walker: when each true heel strike happens.

Stride k lasts T_k = T_mean·(1 + d_k)·(1 + cv·g_k) and spends a fraction f_k of it in stance, where
g_k is white Gaussian (stride-to-stride variability), d_k a slow AR(1) drift over strides,
d_{k+1} = ρ·d_k + √(1 − ρ²)·σ_d·g'_k with ρ = exp(−1/N_drift), and f_k = f_mean + σ_f·g''_k clipped.
All draws come from one `random.Random`, in a fixed order, at each heel strike.
The true gait phase is the time since the latest true heel strike over that stride's duration:
at tick k (t = k·dt) of a stride that began at t_hs and lasts T, the gait fraction is (t − t_hs)/T,
the foot is in stance while it is below f, and the stance progress is that fraction over f.

The simulator takes the ticks one stride at a time: `stride_fractions` gives every tick's gait
fraction up to the next heel strike in one numpy expression (the same IEEE operations, so the same
floats, as the per-tick `advance`), and `heel_strike` starts the next stride when its first tick
comes. Per tick that leaves the simulator a list lookup instead of the arithmetic.
"""

from __future__ import annotations

import math
import random

import numpy as np

from app.devices.sim.params import GaitSimParams


class GaitSchedule:
    """Stride timing. `start(t)` when walking begins; then either `advance(t)` once per tick, or the
    stride-at-a-time pair `stride_fractions` / `heel_strike` (the same schedule); `state_at(t)` is
    the phase at a time within the current stride."""

    def __init__(self, params: GaitSimParams, rng: random.Random) -> None:
        self._p = params
        self._rng = rng
        self._rho = math.exp(-1.0 / params.stride_drift_strides)
        self._drift = params.stride_drift_sd * rng.gauss(0.0, 1.0)  # start anywhere in the drift's range
        self.heel_strike_times_s: list[float] = []
        """Every true heel strike (initial contact) since construction, in backend seconds."""
        self.walking = False
        self.heel_strike_s = 0.0
        """The current stride's heel strike (a virtual one, in the past, for the stride walking starts in)."""
        self.stride_time_s = params.stride_time_mean_s
        self.stance_fraction = params.stance_fraction_mean
        self.next_heel_strike_s = math.inf
        self._load_rng = random.Random(rng.getrandbits(64))
        self.load_variation: tuple[float, float, float] = (1.0, 0.0, 0.0)
        """This stride's ground variation (loads.py): (amplitude factor 1 + cv·z₁, shape z₂·fraction,
        pose z₃·fraction), z standard normal clipped at ±2.5, drawn with the stride."""

    def _draw_variation(self) -> None:
        p = self._p
        g = self._load_rng.gauss
        z1, z2, z3 = g(0.0, 1.0), g(0.0, 1.0), g(0.0, 1.0)
        z1 = min(max(z1, -2.5), 2.5)
        z2 = min(max(z2, -2.5), 2.5)
        z3 = min(max(z3, -2.5), 2.5)
        self.load_variation = (1.0 + p.load_amplitude_cv * z1, p.load_shape_sd_fraction * z2, p.pose_sd_fraction * z3)

    def _draw_stride(self) -> None:
        p = self._p
        self._draw_variation()
        g = self._rng.gauss
        self._drift = self._rho * self._drift + math.sqrt(1.0 - self._rho ** 2) * p.stride_drift_sd * g(0.0, 1.0)
        t = p.stride_time_mean_s * (1.0 + self._drift) * (1.0 + p.stride_time_cv * g(0.0, 1.0))
        self.stride_time_s = min(max(t, 0.7 * p.stride_time_mean_s), 1.3 * p.stride_time_mean_s)
        f = p.stance_fraction_mean + p.stance_fraction_sd * g(0.0, 1.0)
        self.stance_fraction = min(max(f, p.stance_fraction_min), p.stance_fraction_max)

    def start(self, t_s: float) -> None:
        """Begin walking at t_s, in swing: the first heel strike comes `first_heel_strike_delay_s` later."""
        self._draw_stride()
        self.walking = True
        self.next_heel_strike_s = t_s + self._p.first_heel_strike_delay_s
        # a virtual previous heel strike places t_s in the swing of the stride before
        self.heel_strike_s = self.next_heel_strike_s - self.stride_time_s
        if t_s - self.heel_strike_s < self.stance_fraction * self.stride_time_s:
            self.heel_strike_s = t_s - self.stance_fraction * self.stride_time_s
            self.stride_time_s = self.next_heel_strike_s - self.heel_strike_s

    def stop(self) -> None:
        self.walking = False
        self.next_heel_strike_s = math.inf

    def heel_strike(self) -> None:
        """The true heel strike that ends the current stride: the next stride starts exactly then."""
        self.heel_strike_s = self.next_heel_strike_s
        self.heel_strike_times_s.append(self.heel_strike_s)
        self._draw_stride()
        self.next_heel_strike_s = self.heel_strike_s + self.stride_time_s

    def state_at(self, t_s: float) -> tuple[float, bool, float]:
        """(gait fraction, in stance, stance progress) at t_s within the current stride; the stance
        progress is 0–1 in stance and 1 in swing; (NaN, False, 0) when not walking."""
        if not self.walking:
            return math.nan, False, 0.0
        frac = (t_s - self.heel_strike_s) / self.stride_time_s
        f = self.stance_fraction
        if frac < f:
            return frac, True, frac / f
        return frac, False, 1.0

    def advance(self, t_s: float) -> tuple[float, bool, float]:
        """Per tick: start a new stride if its heel strike is due, then `state_at(t_s)`."""
        if t_s >= self.next_heel_strike_s:
            self.heel_strike()
        return self.state_at(t_s)

    def stride_fractions(self, k0: int, dt_s: float) -> tuple[int, np.ndarray]:
        """The gait fraction (k·dt − heel strike)/stride time of every tick k from k0 up to (not
        including) k_end, the first tick at or after the next heel strike: returns (k_end, fractions),
        the floats `advance(k·dt)` gives."""
        nxt = self.next_heel_strike_s
        k_end = max(k0, math.ceil(nxt / dt_s))
        while k_end > k0 and (k_end - 1) * dt_s >= nxt:
            k_end -= 1
        while k_end * dt_s < nxt:
            k_end += 1
        frac = (np.arange(k0, k_end) * dt_s - self.heel_strike_s) / self.stride_time_s
        return k_end, frac
