"""Sensor models of the rig (encoders, strain gauges) and the seeded noise they draw from.

Encoders quantize to their resolution (nearest count): x_meas = q·floor(x/q + 1/2). Each digit
strain gauge reads
    τ_meas = q·round(((1 + e_i)·H(τ_true) + o_i + d_i(t) + σ·n) / q)
with H a load-proportional hysteresis (a play operator: the reading stays within τ·(1 ± η)), a
per-seed gain error e_i (or a fixed gain 1 + e_i the parameters name, `strain_gauge_gain_heel` …) and
zero offset o_i, a slow zero drift d_i (Ornstein–Uhlenbeck, from 0 at
taring), white Gaussian noise σ·n and the ADC step q. Per-tick Gaussian numbers come from `NormalStream`: blocks of numpy standard normals,
seeded from the backend's `random.Random(seed)`, scaled in numpy (σ·n is the same IEEE product as
in Python) and handed out as Python floats by a C iterator — per-tick `random.gauss` costs ~0.5 µs a
number, a Python method ~70 ns, `next(iterator)` ~20 ns.
"""

from __future__ import annotations

import itertools
import math
import random
from collections.abc import Iterator
from math import floor

import numpy as np

from app.core.params import DeviceParams
from app.devices.sim.params import SensorSimParams

_BLOCK = 4096


class NormalStream:
    """Normal numbers, deterministic for a seed, for exactly one consumer: `floats` or `triples`.

    Numbers come in blocks of 4096 standard normals; `triples` hands out a block's first 1365 triples
    and skips its last number (the stream's historical layout, kept so seeds give the same runs)."""

    def __init__(self, seed: int) -> None:
        self._gen = np.random.Generator(np.random.PCG64(seed))
        self._taken = False

    def _take(self) -> None:
        if self._taken:
            raise RuntimeError("NormalStream: already handed to a consumer; give each consumer its own stream")
        self._taken = True

    def _blocks(self, scale: float) -> Iterator[list[float]]:
        gen = self._gen
        while True:
            yield (scale * gen.standard_normal(_BLOCK)).tolist()

    def floats(self, scale: float = 1.0) -> Iterator[float]:
        """scale·n per `next()`, n standard normal (scale·n rounded once, as in Python)."""
        self._take()
        return itertools.chain.from_iterable(self._blocks(scale))

    def triples(self, scale: float = 1.0) -> Iterator[tuple[float, float, float]]:
        """(scale·n1, scale·n2, scale·n3) per `next()`."""
        self._take()
        return itertools.chain.from_iterable(_triples_of(self._blocks(scale)))


def _triples_of(blocks: Iterator[list[float]]) -> Iterator[list[tuple[float, float, float]]]:
    """Each block as its consecutive triples (a generator function: a generator expression here would be
    built eagerly, forever, by the compiled build)."""
    for b in blocks:
        yield list(zip(b[0::3], b[1::3], b[2::3], strict=False))


def quantize(x: float, step: float) -> float:
    """Nearest multiple of `step` (an encoder count or ADC step)."""
    return step * math.floor(x / step + 0.5)


def count_table(step: float, inv_step: float, lo: float, hi: float) -> list[float]:
    """`step·n` for every count n = floor(x·inv_step + 1/2) of an encoder whose x stays in [lo, hi],
    indexed by n itself: negative counts sit at the end of the list (Python's negative indices).
    `table[n]` is the very float `step * n` is, without the int-to-float product per tick."""
    n_lo = math.floor(lo * inv_step + 0.5)
    n_hi = math.floor(hi * inv_step + 0.5)
    return [step * n for n in range(0, n_hi + 1)] + [step * n for n in range(n_lo, 0)]


class StrainGauges:
    """The three digit strain gauges' per-seed calibration errors. A gain the parameters fix
    (`SensorSimParams.strain_gauge_gain_heel` …, a rig file's identified value) replaces that gauge's
    drawn gain; the draw is made all the same, so the offsets and every later stream get the numbers
    they get without it."""

    def __init__(self, params: SensorSimParams, rng: random.Random) -> None:
        lim = params.strain_gauge_gain_error_max
        drawn = [1.0 + min(max(params.strain_gauge_gain_error_sd * rng.gauss(0.0, 1.0), -lim), lim) for _ in range(3)]
        fixed = params.fixed_gauge_gains()
        gains: list[float] = []
        for i in range(3):
            g = fixed[i]
            gains.append(drawn[i] if g is None else float(g))
        self.gain: tuple[float, ...] = tuple(gains)
        self.offset_nm: tuple[float, ...] = tuple(params.strain_gauge_offset_sd_nm * rng.gauss(0.0, 1.0)
                                                  for _ in range(3))


class RigSensors:
    """Every sensor of the rig, sampled together once per tick by `sample` (results are public):
    digit encoders, motor drum encoders, digit strain gauges, wrist encoder."""

    def __init__(self, params: SensorSimParams, device: DeviceParams, gauge_rng: random.Random,
                 gauge_noise: NormalStream, digit_span_deg: tuple[float, float], wrist_range_rad: float,
                 truth: tuple[list[float], list[float], list[float]]) -> None:
        """digit_span_deg: the lowest and highest true digit angle there can be (the hard stops, and
        the calibration pose should a fit put it beyond them); wrist_range_rad: the wrist's stops
        (±); the encoder tables cover these and a turn beyond. truth: the true digit angles (°), drum angles
        (°) and digit loads (N·m), lists the prosthesis model updates in place."""
        self._digit_true, self._drum_true, self._load_true = truth
        self.gauges = StrainGauges(params, gauge_rng)
        self._noise = gauge_noise.triples(params.strain_gauge_noise_sd_nm)
        a = math.exp(-device.dt_s / params.strain_gauge_drift_tau_s)
        self._drift_a = a
        self._drift_b = params.strain_gauge_drift_sd_nm * math.sqrt(1.0 - a * a)
        self._drift_noise: Iterator[tuple[float, float, float]] = itertools.repeat((0.0, 0.0, 0.0))
        """The OU drift's innovations, b·n with b = σ_d·√(1 − a²) (none until `set_drift_noise`)."""
        self._eta = params.strain_gauge_hysteresis_fraction
        self.hysteresis_nm = [0.0, 0.0, 0.0]
        """Each gauge's hysteretic reading of the true load (the play operator's output)."""
        self.drift_nm = [0.0, 0.0, 0.0]
        """Each gauge's zero drift now (starts at 0: the gauges are tared when the session starts)."""
        self._q_digit = params.digit_encoder_resolution_deg
        self._q_motor = params.motor_encoder_resolution_deg
        self._q_wrist = device.wrist_encoder_resolution_deg
        self._iq_digit = 1.0 / self._q_digit
        self._iq_motor = 1.0 / self._q_motor
        self._iq_wrist_per_rad = (180.0 / math.pi) / self._q_wrist
        self._iq_gauge = 1.0 / params.strain_gauge_resolution_nm
        # digits and wrist stay within their hard stops, so their counts are bounded: look them up. The
        # tables reach a turn beyond the stops, so that a model that overshoots them still reads true.
        self._digit_counts = count_table(self._q_digit, self._iq_digit, digit_span_deg[0] - 360.0,
                                         digit_span_deg[1] + 360.0)
        turn = 2.0 * math.pi
        self._wrist_counts = count_table(self._q_wrist, self._iq_wrist_per_rad, -wrist_range_rad - turn,
                                         wrist_range_rad + turn)
        g, o = self.gauges.gain, self.gauges.offset_nm
        self._consts: tuple[list[float], float, float, float, float, float, float, float, float, float, float] = (
            self._digit_counts, self._iq_digit, self._q_motor, self._iq_motor, self._iq_gauge,
            g[0], g[1], g[2], o[0], o[1], o[2])
        """Everything `sample` needs that never changes, unpacked in one go."""
        self.digit_deg: tuple[float, float, float] = (0.0, 0.0, 0.0)
        self.motor_deg: tuple[float, float, float] = (0.0, 0.0, 0.0)
        self.torque_nm: tuple[float, float, float] = (0.0, 0.0, 0.0)
        self.wrist_deg = 0.0

    def _play(self, r: float, tau: float) -> float:
        """The hysteretic reading: r kept within τ·(1 ± η) (a play operator of half-width η·|τ|)."""
        w = self._eta * (tau if tau > 0.0 else -tau)
        if r < tau - w:
            return tau - w
        if r > tau + w:
            return tau + w
        return r

    def set_drift_noise(self, noise: NormalStream) -> None:
        """The stream the gauges' drift draws from (the backend seeds it after every older stream)."""
        self._drift_noise = noise.triples(self._drift_b)

    def sample(self, wrist_rad: float) -> None:
        """Quantize the true digit and drum angles and the wrist angle (radians in, degrees out), and
        read the gauges, drawing this tick's gauge noise."""
        dq, iqd, qm, iqm, iq, g0, g1, g2, o0, o1, o2 = self._consts
        d0, d1, d2 = self._digit_true
        self.digit_deg = (dq[floor(d0 * iqd + 0.5)], dq[floor(d1 * iqd + 0.5)], dq[floor(d2 * iqd + 0.5)])
        d0, d1, d2 = self._drum_true
        self.motor_deg = (qm * floor(d0 * iqm + 0.5), qm * floor(d1 * iqm + 0.5), qm * floor(d2 * iqm + 0.5))
        n0, n1, n2 = next(self._noise)
        m0, m1, m2 = next(self._drift_noise)
        dr = self.drift_nm
        a = self._drift_a
        x0 = a * dr[0] + m0
        x1 = a * dr[1] + m1
        x2 = a * dr[2] + m2
        dr[0] = x0
        dr[1] = x1
        dr[2] = x2
        o0 = o0 + x0
        o1 = o1 + x1
        o2 = o2 + x2
        d0, d1, d2 = self._load_true
        hy = self.hysteresis_nm
        d0 = hy[0] = self._play(hy[0], d0)
        d1 = hy[1] = self._play(hy[1], d1)
        d2 = hy[2] = self._play(hy[2], d2)
        # count / (1/q): 0.05 N·m steps come out as 9.95, not 9.950000000000001
        self.torque_nm = (floor((g0 * d0 + o0 + n0) * iq + 0.5) / iq, floor((g1 * d1 + o1 + n1) * iq + 0.5) / iq,
                          floor((g2 * d2 + o2 + n2) * iq + 0.5) / iq)
        self.wrist_deg = self._wrist_counts[floor(wrist_rad * self._iq_wrist_per_rad + 0.5)]
