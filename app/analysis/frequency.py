"""Frequency response from sine tests (paper Sec. IV): sine fit, Bode points, bandwidth.

Pure numpy on arrays, so the benchtop analysis can call it on any recorded input/output pair.
Method (paper Sec. IV): each frequency is commanded for 3 s; input and output are each fitted, by
linear least squares at that known frequency, with  y(t) = offset + A·sin(2π f t + φ);  the amplitude
ratio A_out/A_in gives the magnitude in dB and φ_out − φ_in the phase. Bandwidth is the lowest tested
frequency where the magnitude is below −3 dB or the phase lag exceeds 150°.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

SEGMENT_S = 3.0
"""Each frequency of a sweep is commanded for 3 s (paper Sec. IV)."""
BANDWIDTH_MAGNITUDE_DB = -3.0
BANDWIDTH_PHASE_LAG_DEG = 150.0


@dataclass(frozen=True)
class SineFit:
    """y(t) ≈ offset + amplitude·sin(2π f t + phase_rad), least squares at the fixed frequency."""

    frequency_hz: float
    amplitude: float
    phase_rad: float
    offset: float
    residual_rms: float
    """RMS of y minus the fitted sine: how sine-like the signal was."""

    @property
    def phase_deg(self) -> float:
        return math.degrees(self.phase_rad)


def fit_sine(time_s: np.ndarray, y: np.ndarray, frequency_hz: float) -> SineFit:
    """Least-squares fit of offset, amplitude and phase of a sine of known frequency.

    Linear in (a, b, c) for y = a·sin(ωt) + b·cos(ωt) + c; then A = √(a²+b²), φ = atan2(b, a).
    Works on less than one period (e.g. 0.25 Hz over 3 s) because the offset is fitted jointly.
    """
    t = np.asarray(time_s, dtype=float)
    v = np.asarray(y, dtype=float)
    if t.shape != v.shape or t.ndim != 1:
        raise ValueError(f"time_s and y must be 1-D of the same length, got {t.shape} and {v.shape}")
    if not (frequency_hz > 0.0 and math.isfinite(frequency_hz)):
        raise ValueError(f"frequency_hz must be a positive number, got {frequency_hz!r}")
    ok = np.isfinite(t) & np.isfinite(v)
    t, v = t[ok], v[ok]
    if t.size < 4:
        raise ValueError(f"need at least 4 finite samples to fit a sine, got {t.size}")
    w = 2.0 * math.pi * frequency_hz
    basis = np.column_stack([np.sin(w * t), np.cos(w * t), np.ones_like(t)])
    (a, b, c), *_ = np.linalg.lstsq(basis, v, rcond=None)
    resid = v - basis @ np.array([a, b, c])
    return SineFit(
        frequency_hz=float(frequency_hz),
        amplitude=float(math.hypot(a, b)),
        phase_rad=float(math.atan2(b, a)),
        offset=float(c),
        residual_rms=float(np.sqrt(np.mean(resid * resid))),
    )


@dataclass(frozen=True)
class FrequencyPoint:
    """One Bode point: the output's sine relative to the input's at one frequency."""

    frequency_hz: float
    magnitude_db: float
    phase_deg: float
    """Output phase minus input phase, degrees (negative = output lags)."""
    input_fit: SineFit
    output_fit: SineFit

    @property
    def phase_lag_deg(self) -> float:
        return -self.phase_deg


def _wrap_deg(x: float) -> float:
    """Into (−180, 180]."""
    return -((-x + 180.0) % 360.0 - 180.0)


def frequency_point(
    time_s: np.ndarray, input_: np.ndarray, output: np.ndarray, frequency_hz: float
) -> FrequencyPoint:
    """Fit input and output at `frequency_hz`; magnitude 20·log10(A_out/A_in), phase wrapped to (−180, 180]."""
    fin = fit_sine(time_s, input_, frequency_hz)
    fout = fit_sine(time_s, output, frequency_hz)
    if fin.amplitude <= 0.0:
        raise ValueError(
            f"input has no component at {frequency_hz:g} Hz (amplitude 0); check the input signal"
        )
    mag = 20.0 * math.log10(fout.amplitude / fin.amplitude) if fout.amplitude > 0 else -math.inf
    phase = _wrap_deg(fout.phase_deg - fin.phase_deg)
    return FrequencyPoint(float(frequency_hz), mag, phase, fin, fout)


def unwrap_phase_deg(points: Sequence[FrequencyPoint]) -> np.ndarray:
    """Phases of points in increasing frequency, unwrapped (no 360° jumps), the first one in (−180, 180]."""
    ordered = sorted(points, key=lambda p: p.frequency_hz)
    ph = np.array([p.phase_deg for p in ordered], dtype=float)
    return np.degrees(np.unwrap(np.radians(ph))) if ph.size else ph


def sweep_response(
    time_s: np.ndarray,
    input_: np.ndarray,
    output: np.ndarray,
    frequencies_hz: Sequence[float],
    segment_s: float = SEGMENT_S,
    start_s: float = 0.0,
    settle_s: float = 0.0,
) -> list[FrequencyPoint]:
    """Bode points of a stepped-sine sweep: frequency k is held over [start + k·segment, start + (k+1)·segment).

    `settle_s` seconds at the start of every segment are left out of the fit (0 = the paper's fit over
    the whole 3 s). Returns one point per frequency, in the given order.
    """
    t = np.asarray(time_s, dtype=float)
    points: list[FrequencyPoint] = []
    for k, f in enumerate(frequencies_hz):
        t0 = start_s + k * segment_s
        rows = (t >= t0 + settle_s) & (t < t0 + segment_s)
        if rows.sum() < 4:
            raise ValueError(
                f"segment {k} ({f:g} Hz, from {t0:g} s) holds no data; is the sweep {segment_s:g} s per step?"
            )
        points.append(frequency_point(t[rows], np.asarray(input_)[rows], np.asarray(output)[rows], f))
    return points


def bandwidth_hz(
    frequencies_hz: Sequence[float],
    magnitude_db: Sequence[float],
    phase_lag_deg: Sequence[float],
    magnitude_floor_db: float = BANDWIDTH_MAGNITUDE_DB,
    phase_lag_limit_deg: float = BANDWIDTH_PHASE_LAG_DEG,
) -> float | None:
    """Lowest tested frequency with magnitude < −3 dB or phase lag > 150° (paper Sec. IV).

    None when no tested frequency meets either condition: the bandwidth is above the highest tested
    frequency (report it as "> f_max").
    """
    f = np.asarray(frequencies_hz, dtype=float)
    m = np.asarray(magnitude_db, dtype=float)
    lag = np.asarray(phase_lag_deg, dtype=float)
    if not (f.shape == m.shape == lag.shape):
        raise ValueError("frequencies, magnitudes and phase lags must have the same length")
    order = np.argsort(f)
    for i in order:
        if m[i] < magnitude_floor_db or lag[i] > phase_lag_limit_deg:
            return float(f[i])
    return None


def bode_arrays(points: Sequence[FrequencyPoint]) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(frequency_hz, magnitude_db, unwrapped phase_deg) in increasing frequency."""
    ordered = sorted(points, key=lambda p: p.frequency_hz)
    f = np.array([p.frequency_hz for p in ordered], dtype=float)
    m = np.array([p.magnitude_db for p in ordered], dtype=float)
    return f, m, unwrap_phase_deg(ordered)
