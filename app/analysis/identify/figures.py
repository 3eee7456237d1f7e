"""One figure of what `teleop identify` fitted: the gauges' readings against the known torques with the
fitted hysteresis loop, the cable's lead of the drum over the digit against the load with the fitted
branches, and the drums' lag behind their commands with the fitted servo (matplotlib's object API)."""

from __future__ import annotations

import numpy as np
from matplotlib.figure import Figure

from app.analysis.identify.cable import CableFit, model_z
from app.analysis.identify.gauges import GaugeFit, play_at_steps
from app.analysis.identify.servo import ServoFit, servo_response
from app.analysis.identify.steps import StepMeans

DIGIT_NAMES = ("heel", "lateral toe", "medial toe")
COLOURS = ("#1f77b4", "#d62728", "#2ca02c")


def identify_figure(loads: list[StepMeans], gauges: GaugeFit | None, cable: CableFit | None,
                    servo_points: tuple[np.ndarray, np.ndarray] | None, servo: ServoFit | None,
                    drum_per_digit: float) -> Figure:
    fig = Figure(figsize=(13.5, 4.2), layout="constrained")
    ax_g, ax_c, ax_s = fig.subplots(1, 3)
    if gauges is not None and loads:
        for f, s in enumerate(loads):
            tau = s.means["benchtop_measured"]
            p = play_at_steps(s, gauges.hysteresis_fraction)
            for i in range(3):
                ax_g.plot(tau, s.means["digit_torque_nm"][:, i] - tau, "o", ms=3, color=COLOURS[i],
                          label=DIGIT_NAMES[i] if f == 0 else None)
                model = gauges.gains[i] * p + gauges.offsets_nm[f][i]
                ax_g.plot(tau, model - tau, "-", lw=0.8, color=COLOURS[i])
        ax_g.set_title(f"gauges: η = {gauges.hysteresis_fraction:.3f} ± {gauges.hysteresis_se:.3f}")
        ax_g.set_xlabel("known torque (N·m)")
        ax_g.set_ylabel("reading − known (N·m)")
        ax_g.legend(fontsize=8)
    if cable is not None and loads:
        for f, s in enumerate(loads):
            tau = s.means["benchtop_measured"]
            z = s.means["motor_angle_deg"] / drum_per_digit - s.means["digit_angle_deg"]
            zm = model_z(cable, s, f, drum_per_digit)
            for i in range(3):
                zero = -cable.calibration_deg[f][i]
                ax_c.plot(tau, z[:, i] - zero, "o", ms=3, color=COLOURS[i], label=DIGIT_NAMES[i] if f == 0 else None)
                ax_c.plot(tau, zm[:, i] - zero, "-", lw=0.8, color=COLOURS[i])
        k = 1.0 / cable.cable_compliance_deg_per_nm
        ax_c.set_title(f"cable: {k:.1f} N·m/°, μβ = {cable.capstan_mu_beta:.3f}, bedding {cable.bedding_stretch_deg:.2f}°")
        ax_c.set_xlabel("known load (N·m)")
        ax_c.set_ylabel("drum pay-out − digit (digit °)")
        ax_c.legend(fontsize=8)
    if servo is not None and servo_points is not None:
        f_hz, h = servo_points
        ax_s.plot(f_hz, -np.degrees(np.angle(h)), "o", ms=3, color="k", label="drums (mean of 3)")
        fine = np.linspace(float(f_hz.min()), float(f_hz.max()), 200)
        model = servo_response(fine, servo.natural_frequency_hz, servo.damping_ratio)
        ax_s.plot(fine, -np.degrees(np.angle(model)), "-", color="C1",
                  label=f"servo {servo.natural_frequency_hz:.1f} Hz, ζ {servo.damping_ratio:g}")
        ax_s.set_title(f"drum servo: {servo.lag_ms_at_1hz:.2f} ms lag at 1 Hz")
        ax_s.set_xlabel("frequency (Hz)")
        ax_s.set_ylabel("drum lag behind command (°)")
        ax_s.legend(fontsize=8)
    for ax in (ax_g, ax_c, ax_s):
        if not ax.has_data():
            ax.text(0.5, 0.5, "not identified: no trial", ha="center", va="center", transform=ax.transAxes)
        ax.grid(alpha=0.3)
    return fig


def save(fig: Figure, path: str) -> None:
    fig.savefig(path, dpi=110)
