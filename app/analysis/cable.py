"""k_c of Eq. 1 estimated from a loaded-cable benchtop test (known torques on the digits, the pose held).

Eq. 1 adds k_c·τ_digit to each motor drum command so that the digit reaches its desired angle in spite
of the cable's stretch under load (and whatever else yields between the drive's setpoint and the
digit: the drive, the shaft, the drum). On a benchtop test that holds the neutral pose under known
loads, every steady step gives, per digit,
    y = θ_pm_cmd − (r_d/r_pm)·ψ_measured   (drum degrees the command leads the digit by)
against the gauge's torque τ. The controller's own k_c cancels out of y (a wrong k_c moves the digit
instead, and the digit's encoder sees it), so the least-squares slope dy/dτ is the k_c the hardware
needs, whatever k_c the test ran with. The gauge's reading is the regressor because the controller
multiplies the gauge's reading by k_c. Reported per digit and as their mean (the one k_c of Eq. 1).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class CableFit:
    """Per digit (heel, lateral toe, medial toe): slope (°/N·m), intercept (°), R², and the mean slope."""

    slope_deg_per_nm: tuple[float, float, float]
    intercept_deg: tuple[float, float, float]
    r_squared: tuple[float, float, float]
    k_c_deg_per_nm: float
    n_steps: int


def estimate_k_c(cmd_deg: np.ndarray, digit_deg: np.ndarray, gauge_nm: np.ndarray,
                 drum_per_digit: float) -> CableFit:
    """Fit y = θ_pm_cmd − (r_d/r_pm)·ψ against τ, per digit; inputs are the steady-step means, shape (steps, 3).

    Raises ValueError with what is wrong when there are too few steps or the loads do not vary."""
    cmd, psi, tau = (np.asarray(a, dtype=float) for a in (cmd_deg, digit_deg, gauge_nm))
    if cmd.shape != psi.shape or cmd.shape != tau.shape or cmd.ndim != 2 or cmd.shape[1] != 3:
        raise ValueError(f"estimate_k_c: need three (steps, 3) arrays, got {cmd.shape}, {psi.shape}, {tau.shape}")
    if cmd.shape[0] < 3:
        raise ValueError(f"estimate_k_c: need at least 3 steady steps, got {cmd.shape[0]}")
    slopes, intercepts, r2 = [], [], []
    for i in range(3):
        x, y = tau[:, i], cmd[:, i] - drum_per_digit * psi[:, i]
        if np.ptp(x) < 1.0:
            raise ValueError(f"estimate_k_c: digit {i}'s loads span {np.ptp(x):.2f} N·m; apply loads that differ")
        slope, intercept = (float(v) for v in np.polyfit(x, y, 1))
        resid = y - (slope * x + intercept)
        ss = float(np.sum((y - y.mean()) ** 2))
        slopes.append(slope)
        intercepts.append(intercept)
        r2.append(1.0 - float(np.sum(resid ** 2)) / ss if ss > 0 else float("nan"))
    return CableFit((slopes[0], slopes[1], slopes[2]), (intercepts[0], intercepts[1], intercepts[2]),
                    (r2[0], r2[1], r2[2]), float(np.mean(slopes)), int(cmd.shape[0]))
