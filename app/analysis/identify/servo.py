"""The drum servo's natural frequency from the mid-air position sweep (Sec. IV-B's test): each drum's
encoder against its own command, a stepped-sine fit per frequency.

Model (the simulated rig's, app/devices/sim/prosthesis.py): each drum follows its command as the
2nd-order servo ω_n²/(s² + 2ζω_n·s + ω_n²) with the command held over the tick (zero-order hold); a
recorded row holds a tick's command and the drum's angle at the end of that tick (the simulated rig's
recording matches this model to 0.01° of phase at 10 Hz). Over the test's
0.25–10 Hz a servo of tens of Hz only lags: its phase is ≈ 2ζ·f/f_n and its magnitude stays within
0.1 % of 1, so only the ratio ζ/f_n is seen. ζ is held at the simulated rig's assumption and f_n is
fitted; a real rig's further delays (its drives' own loops, the link) come out as a lower f_n."""

from __future__ import annotations

import json
import math
from dataclasses import dataclass

import numpy as np
from scipy.signal import cont2discrete

from app.analysis.frequency import sweep_response
from app.analysis.identify.fitting import profile_fit
from app.recording.reader import TrialInfo, read_signals

DT_S = 0.001


@dataclass(frozen=True)
class ServoFit:
    natural_frequency_hz: float
    natural_frequency_se: float
    damping_ratio: float
    """Held, not fitted (see the module docstring)."""
    lag_ms_at_1hz: float
    """The drum's lag behind its command at 1 Hz as measured (phase / 360° · 1000 ms), for the record."""
    residual_rms: float
    n_points: int


def servo_response(f_hz: np.ndarray, fn_hz: float, zeta: float, delay_ticks: int = 0) -> np.ndarray:
    """The sampled servo's frequency response at f_hz: ZOH-discretized 2nd-order system, `delay_ticks` late."""
    wn = 2.0 * math.pi * fn_hz
    num, den, _ = cont2discrete(([wn * wn], [1.0, 2.0 * zeta * wn, wn * wn]), DT_S, method="zoh")
    z = np.exp(1j * 2.0 * math.pi * np.asarray(f_hz) * DT_S)
    b = np.ravel(num)
    h = np.polyval(b, z) / np.polyval(den, z)
    return h * z ** (-delay_ticks)


def measured_response(path: str, info: TrialInfo) -> tuple[np.ndarray, np.ndarray]:
    """Frequencies (Hz) and the complex response drum/command, averaged over the three drums."""
    test = json.loads(info.benchtop_json) if info.benchtop_json else {}
    if test.get("kind") != "sweep":
        raise ValueError(f"{path}: trial {info.key} is not a benchtop sweep (benchtop_ankle_position)")
    sig = read_signals(path, info, ("motor_angle_cmd_deg", "motor_angle_deg"))
    t = sig.time_s
    cmd = np.asarray(sig.signals["motor_angle_cmd_deg"], dtype=float)
    drum = np.asarray(sig.signals["motor_angle_deg"], dtype=float)
    segs = test["segments"]
    done = [s for s in segs if s["end_s"] <= t[-1] + DT_S] if t.size else []
    if len(done) < 3:
        raise ValueError(f"{path}: trial {info.key} recorded {len(done)} whole sweep segments; at least 3 are needed")
    freqs = [float(s["frequency_hz"]) for s in done]
    h = np.zeros(len(freqs), dtype=complex)
    for i in range(3):
        pts = sweep_response(t, cmd[:, i], drum[:, i], freqs, segment_s=float(test["seconds_each"]),
                             start_s=float(done[0]["start_s"]))
        h += np.array([10.0 ** (p.magnitude_db / 20.0) * np.exp(1j * math.radians(p.phase_deg)) for p in pts])
    return np.asarray(freqs), h / 3.0


def fit_servo(f: np.ndarray, h: np.ndarray, damping_ratio: float) -> ServoFit:
    """f_n (ζ held) from the measured drum/command response h at frequencies f (`measured_response`)."""

    def sse(fn: float) -> float:
        r = h - servo_response(f, fn, damping_ratio)
        return float(np.sum(np.abs(r) ** 2))

    fn, se, rms = profile_fit(sse, 5.0, 150.0, 2 * len(f), 1, grid=146)
    k1 = int(np.argmin(np.abs(f - 1.0)))
    lag_ms = -math.degrees(math.atan2(h[k1].imag, h[k1].real)) / 360.0 / f[k1] * 1000.0
    return ServoFit(fn, se, damping_ratio, lag_ms, rms, len(f))
