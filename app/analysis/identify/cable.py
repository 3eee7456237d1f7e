"""The drive's static compliance and the Bowden cable's stiffness, bedding stretch, conduit friction and
slack, from known loads on the digits with the pose held (the loaded-cable and accuracy tests).

Model (the simulated rig's, app/devices/sim/prosthesis.py), per digit, angles in degrees, τ the
known load (N·m, the cable's torque at the digit in steady state):

- drive: the drum stands C_s·τ short of its command, θ = θ_cmd − C_s·τ (drum encoder against command);
- cable: z = (r_pm/r_d)·θ − ψ = −ψ0 + D + c·τ + s_b·(1 − e^{−τ/τ_b}), ψ the digit encoder, c = 1/k the
  linear cable (digit ° per N·m), s_b and τ_b the strands' bedding stretch, ψ0 the calibration pose;
- conduit: D = u − p, the drive point p lagging the drum's pay-out u within the band ±w,
  w = μβ·c·τ + h_p·max(0, 1 − τ/τ_t) (capstan friction, slack taken up by tension):
  D ← clamp(D + Δu, −w, w), from D = 0 when the session starts, run along the recorded path of u and
  τ (decimated to 100 Hz, the transitions between steps included: the drive's own transient moves the
  drum back and forth as a load changes, and a band's state depends on the way there; from the step
  means alone μβ came out 13–18 % low on the simulated rig).

c, s_b, μβ and h_p are fitted (nonlinear least squares, ψ0 per digit and file); τ_b and τ_t are held
at the simulated rig's assumptions (the tests' 10 N·m and 3 N·m steps cannot separate them from s_b
and h_p: their standard errors come out larger than the values). The digit encoder's 0.18° step is
the measurement's resolution: a static digit's reading does not average it away."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares

from app.analysis.identify.fitting import linear_fit
from app.analysis.identify.steps import StepMeans


@dataclass(frozen=True)
class CableFit:
    drive_compliance_deg_per_nm: float
    drive_compliance_se: float
    cable_compliance_deg_per_nm: float
    """c = 1/k, digit degrees per N·m of cable torque."""
    cable_compliance_se: float
    bedding_stretch_deg: float
    bedding_stretch_se: float
    capstan_mu_beta: float
    capstan_mu_beta_se: float
    play_half_width_deg: float
    play_half_width_se: float
    residual_rms_deg: float
    n_steps: int
    bedding_torque_nm: float
    taut_torque_nm: float
    calibration_deg: tuple[tuple[float, float, float], ...] = ()
    """ψ0 per file and digit (the calibration pose the fit found), for drawing the fit."""


def _band_path(s: StepMeans, drum_per_digit: float) -> tuple[list[list[float]], list[float], list[int]]:
    """(u per digit, τ, the index of each step) along the recorded path, or along the step means."""
    src = s.path if s.path is not None else {**s.means, "step_index": np.arange(len(s.values))}
    u = np.asarray(src["motor_angle_deg"], dtype=float) / drum_per_digit
    return ([u[:, i].tolist() for i in range(3)], np.asarray(src["benchtop_measured"], dtype=float).tolist(),
            [int(k) for k in src["step_index"]])


def band_at_steps(u: list[float], tau: list[float], steps: list[int], c: float, mu_beta: float, half_play: float,
                  taut_nm: float) -> np.ndarray:
    """D at each step's index, the band run along the whole path (u, τ: one digit's, plain lists) from D = 0:
    D ← clamp(D + Δu, −w, w), w = μβ·c·τ + h_p·max(0, 1 − τ/τ_t)."""
    out = np.empty(len(u))
    d = 0.0
    prev = u[0]
    a = mu_beta * c
    inv_taut = 1.0 / taut_nm
    for k in range(len(u)):
        x = tau[k]
        slack = 1.0 - x * inv_taut
        w = a * x + (half_play * slack if slack > 0.0 else 0.0)
        d += u[k] - prev
        prev = u[k]
        if d > w:
            d = w
        elif d < -w:
            d = -w
        out[k] = d
    return out[steps]


def model_z(fit: CableFit, steps: StepMeans, file_index: int, drum_per_digit: float) -> np.ndarray:
    """The fitted model's z = (r_pm/r_d)·θ − ψ of each step and digit (shape (steps, 3)), for drawing."""
    tau = steps.means["benchtop_measured"]
    c = fit.cable_compliance_deg_per_nm
    bed = fit.bedding_stretch_deg * (1.0 - np.exp(-np.maximum(tau, 0.0) / fit.bedding_torque_nm))
    u_path, tau_path, idx = _band_path(steps, drum_per_digit)
    out = np.empty((len(tau), 3))
    for i in range(3):
        d = band_at_steps(u_path[i], tau_path, idx, c, fit.capstan_mu_beta, fit.play_half_width_deg,
                          fit.taut_torque_nm)
        out[:, i] = -fit.calibration_deg[file_index][i] + d + c * tau + bed
    return out


def fit_drive(steps: list[StepMeans]) -> tuple[float, float]:
    """C_s (drum ° per N·m) and its SE: θ_cmd − θ against the known load, an intercept per digit and file."""
    rows, ys = [], []
    n = 3 * len(steps)
    for f, s in enumerate(steps):
        lag = s.means["motor_angle_cmd_deg"] - s.means["motor_angle_deg"]
        for i in range(3):
            for k, tau in enumerate(s.means["benchtop_measured"]):
                row = np.zeros(1 + n)
                row[0] = tau
                row[1 + 3 * f + i] = 1.0
                rows.append(row)
                ys.append(lag[k, i])
    coef, _, se = linear_fit(np.asarray(rows), np.asarray(ys))
    return float(coef[0]), float(se[0])


def fit_cable(steps: list[StepMeans], drum_per_digit: float, bedding_torque_nm: float, taut_torque_nm: float,
              start: tuple[float, float, float, float] = (0.06, 0.3, 0.1, 0.2)) -> CableFit:
    """The cable's parameters from known-load steps trials (ValueError when there are none or too few)."""
    if not steps:
        raise ValueError("no known-load steps trial (benchtop_cable_loading or benchtop_ankle_torque_accuracy)")
    cs, cs_se = fit_drive(steps)
    seqs = []
    for s in steps:
        u = s.means["motor_angle_deg"] / drum_per_digit
        seqs.append((s.means["benchtop_measured"], u - s.means["digit_angle_deg"], _band_path(s, drum_per_digit)))
    n_off = 3 * len(steps)

    def residuals(x: np.ndarray) -> np.ndarray:
        c, sb, mb, hp = x[:4]
        out = []
        for f, (tau, z, (u_path, tau_path, idx)) in enumerate(seqs):
            bed = sb * (1.0 - np.exp(-np.maximum(tau, 0.0) / bedding_torque_nm))
            for i in range(3):
                d = band_at_steps(u_path[i], tau_path, idx, c, mb, hp, taut_torque_nm)
                out.append(z[:, i] - (-x[4 + 3 * f + i] + d + c * tau + bed))
        return np.concatenate(out)

    x0 = np.concatenate([np.asarray(start, dtype=float),
                         np.concatenate([-seqs[f][1][0] for f in range(len(steps))])])
    lo = np.concatenate([[1e-4, 0.0, 0.0, 0.0], np.full(n_off, -np.inf)])
    hi = np.concatenate([[1.0, 5.0, 1.0, 2.5], np.full(n_off, np.inf)])
    sol = least_squares(residuals, x0, bounds=(lo, hi), diff_step=1e-4)
    r = sol.fun
    dof = max(len(r) - len(sol.x), 1)
    sigma2 = float(r @ r) / dof
    cov = np.linalg.pinv(sol.jac.T @ sol.jac) * sigma2
    se = np.sqrt(np.maximum(np.diag(cov), 0.0))
    c, sb, mb, hp = (float(v) for v in sol.x[:4])
    return CableFit(cs, cs_se, c, float(se[0]), sb, float(se[1]), mb, float(se[2]), hp, float(se[3]),
                    float(np.sqrt(np.mean(r * r))), int(sum(len(s.values) for s in steps)),
                    bedding_torque_nm, taut_torque_nm,
                    tuple(tuple(float(v) for v in sol.x[4 + 3 * f: 7 + 3 * f]) for f in range(len(steps))))
