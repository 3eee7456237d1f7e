"""Position control with torque feedback (paper Sec. III-A, Fig. 3A): the wrist sets the ankle angle.

Per tick: θ_ankle_des = α·θ_wrist within the ankle range → the digit angles of that ankle angle (the
closed-form inverse map) → Eq. 1 per digit (cable-stretch compensation and, when it is on, the
iterative learning correction) → Eq. 2 at the wrist when haptics are on.
"""

from __future__ import annotations

from app.core.gait import GaitEstimator
from app.core.ilc import IterativeLearning
from app.core.kinematics import (
    ankle_to_digits,
    ankle_to_digits_closed_deg,
    ankle_torque_from_digits,
    neutral_digit_angles_deg,
    wrist_to_ankle_deg,
)
from app.core.laws.base import NAN, NAN3, ZERO3, ControlLaw, Demand, LawInput
from app.core.params import DeviceParams, Fit, Gains
from app.core.position_control import motor_command_eq1, wrist_torque_eq2
from app.core.safety import SafetyLayer
from app.core.samples import Triple


class PositionLaw(ControlLaw):
    """Eq. 1 per digit, Eq. 2 at the wrist."""

    def __init__(self, device: DeviceParams, gains: Gains, fit: Fit, safety: SafetyLayer,
                 gait: GaitEstimator, ilc: IterativeLearning) -> None:
        self.safety = safety
        self.gait = gait
        self.ilc = ilc
        self.alpha = gains.alpha
        self.ankle_range_deg = device.ankle_range_deg
        self.heel_neutral_deg, self.toe_neutral_deg = neutral_digit_angles_deg(
            fit.height_m, device.heel_length_m, device.toe_length_m)
        self.toe_offset_deg = fit.toe_offset_deg
        self.digit0_deg: Triple = ankle_to_digits(0.0, fit, device)
        """The calibration pose: motor drums at 0° (Eq. 1's θ_pm_des is about it)."""
        self.drum_per_digit = device.drum_per_digit
        self.k_c_deg_per_nm = gains.k_c_deg_per_nm
        self.k_t = gains.k_t
        self.ilc_delay_s = gains.ilc_delay_s
        self.ankle_sat_detail = f"ankle command held at ±{device.ankle_range_deg:g}°"

    def demand(self, x: LawInput) -> Demand:
        """Eq. 1: θ_pm_cmd = θ_pm_des + k_c·τ_digit + (r_d/r_pm)·c_ILC(φ + t_delay) per digit;
        Eq. 2: τ_wrist = k_t·τ_ankle (with haptics)."""
        s = x.sample
        ankle_des_deg = wrist_to_ankle_deg(s.wrist_angle_deg, self.alpha, self.ankle_range_deg)
        self.safety.note_clamp(x.t_s, "ankle_sat", ankle_des_deg != self.alpha * s.wrist_angle_deg,
                               self.ankle_sat_detail)
        digit_des_deg = ankle_to_digits_closed_deg(ankle_des_deg, self.heel_neutral_deg, self.toe_neutral_deg,
                                                   self.toe_offset_deg)
        if x.learning_on:
            digit_deg = s.digit_angle_deg
            phase_pct = x.phase_pct
            self.ilc.record(phase_pct, (digit_des_deg[0] - digit_deg[0], digit_des_deg[1] - digit_deg[1],
                                        digit_des_deg[2] - digit_deg[2]))
            ilc_deg = self.ilc.correction_deg(phase_pct + 100.0 * self.ilc_delay_s / self.gait.stride_s)
        else:
            ilc_deg = ZERO3
        tau_f_nm = x.digit_torque_filtered_nm
        drum_deg = motor_command_eq1(digit_des_deg, self.digit0_deg, self.drum_per_digit, self.k_c_deg_per_nm,
                                     tau_f_nm, ilc_deg)
        wrist_nm = wrist_torque_eq2(self.k_t, ankle_torque_from_digits(tau_f_nm)) if x.haptics_on else 0.0
        return Demand(drum_deg, True, wrist_nm, ankle_des_deg, NAN, digit_des_deg, NAN3)
