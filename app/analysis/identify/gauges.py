"""The strain gauges' hysteresis η, per-digit gains and noise, from known torques (Sec. IV-A's test and the
loaded-cable test: known torques at every digit, loading up and down).

Model (the simulated rig's, app/devices/sim/sensors.py): the gauge reads g·P + o + noise, P a play
operator of the true load τ of half-width η·|τ| (on loading it reads up to η·τ low, on unloading up
to η·τ high), started at P = 0 with the session (the gauges are tared unloaded). Per steady step the
load is the known torque; the recursion P_k = clamp(P_{k−1}, τ_k − η|τ_k|, τ_k + η|τ_k|) is exact for
the step sequence when each step's load settles monotonically, and it is run along the recorded path
of the known torque (100 Hz) when the steps carry one, so a load that overshoots is followed. For each η the gains g (per digit,
the same gauges in every file) and offsets o (per digit and file: each session is tared anew) are
solved linearly; η is the minimum of the summed squared error over [0, 0.45]."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from app.analysis.identify.fitting import linear_fit, profile_fit
from app.analysis.identify.steps import StepMeans


@dataclass(frozen=True)
class GaugeFit:
    hysteresis_fraction: float
    hysteresis_se: float
    gains: tuple[float, float, float]
    gain_se: tuple[float, float, float]
    noise_sd_nm: float
    """The readings' SD within each steady window, pooled (white noise plus the ADC step)."""
    residual_rms_nm: float
    n_steps: int
    offsets_nm: tuple[tuple[float, float, float], ...] = ()
    """o per file and digit (each session's residual zero), for drawing the fit."""


def play_sequence(load_nm: np.ndarray, eta: float) -> np.ndarray:
    """P_k of the play operator over the steps' loads, from P = 0."""
    out = np.empty_like(load_nm)
    p = 0.0
    for k, tau in enumerate(load_nm):
        w = eta * abs(tau)
        p = min(max(p, tau - w), tau + w)
        out[k] = p
    return out


def play_at_steps(s: StepMeans, eta: float) -> np.ndarray:
    """P at each step: the play operator run along the recorded path of the known torque when there is one
    (a load that overshoots on its way pushes the operator further than its step value), else over the steps."""
    if s.path is None:
        return play_sequence(s.means["benchtop_measured"], eta)
    return play_sequence(np.asarray(s.path["benchtop_measured"], dtype=float), eta)[s.path["step_index"]]


def _design(steps: list[StepMeans], eta: float) -> tuple[np.ndarray, np.ndarray]:
    """Rows (file f, step k, digit i): reading = g_i·P_fk + o_fi; columns g_0..g_2, then o per file and digit."""
    n_files = len(steps)
    rows, ys = [], []
    for f, s in enumerate(steps):
        p = play_at_steps(s, eta)
        reading = s.means["digit_torque_nm"]
        for i in range(3):
            for k in range(len(p)):
                row = np.zeros(3 + 3 * n_files)
                row[i] = p[k]
                row[3 + 3 * f + i] = 1.0
                rows.append(row)
                ys.append(reading[k, i])
    return np.asarray(rows), np.asarray(ys)


def fit_gauges(steps: list[StepMeans]) -> GaugeFit:
    """η, gains and noise from one or more known-torque steps trials (ValueError when the loads do not vary)."""
    if not steps:
        raise ValueError("no known-torque steps trial (benchtop_ankle_torque_accuracy or benchtop_cable_loading)")
    loads = np.concatenate([s.means["benchtop_measured"] for s in steps])
    if np.ptp(loads) < 1.0:
        raise ValueError(f"the known torques span {np.ptp(loads):.2f} N·m; the gauges need loads that differ")
    n_params = 1 + 3 + 3 * len(steps)

    def sse(eta: float) -> float:
        a, y = _design(steps, eta)
        return linear_fit(a, y)[1]

    n_obs = 3 * int(sum(len(s.values) for s in steps))
    eta, eta_se, rms = profile_fit(sse, 0.0, 0.45, n_obs, n_params)
    a, y = _design(steps, eta)
    coef, _, se = linear_fit(a, y)
    sds = np.concatenate([s.sds["digit_torque_nm"] for s in steps])
    return GaugeFit(eta, eta_se, (float(coef[0]), float(coef[1]), float(coef[2])),
                    (float(se[0]), float(se[1]), float(se[2])), float(np.sqrt(np.mean(sds ** 2))), rms, n_obs // 3,
                    tuple(tuple(float(v) for v in coef[3 + 3 * f: 6 + 3 * f]) for f in range(len(steps))))
