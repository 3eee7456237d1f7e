"""The benchtop tests' control laws (paper Sec. IV, Fig. 5; app/core/benchtop.py describes each test).

The reference replaces the wrist as the input; learning and haptics stay off, as in the paper.
- `AnkleTorqueResponseLaw`: Eq. 4 per digit, every digit's desired torque the reference (≥ 0, at most
  the digit's limit), ramped in like torque control.
- `NeutralPoseLaw` (the ankle torque accuracy test) and its variants: the position chain of Eq. 1
  without learning, holding the neutral pose (ankle 0°); `AnklePositionResponseLaw` follows the
  reference angle instead, `WristTorqueResponseLaw` adds the open-loop reference torque at the wrist
  and `WristStaticTorqueLaw` the wrist's virtual spring (Eq. 5).
"""

from __future__ import annotations

from app.core.benchtop import wrist_open_loop_nm
from app.core.gait import GaitEstimator
from app.core.ilc import IterativeLearning
from app.core.kinematics import (
    ankle_to_digits,
    ankle_to_digits_closed_deg,
    ankle_torque_from_digits,
    clamp_ankle_deg,
    neutral_digit_angles_deg,
)
from app.core.laws.base import NAN, NAN3, ZERO3, ControlLaw, Demand, LawInput
from app.core.laws.torque import anti_windup_drum_bounds
from app.core.params import DeviceParams, Fit, Gains
from app.core.position_control import motor_command_eq1
from app.core.safety import SafetyLayer
from app.core.samples import SensorSample, Triple
from app.core.torque_control import integrate_drums_eq4, motor_velocity_eq4, wrist_torque_eq5


class AnkleTorqueResponseLaw(ControlLaw):
    """Each digit's tip clamped in a rigid frame: Eq. 4 drives every digit toward the reference torque."""

    def __init__(self, device: DeviceParams, gains: Gains, fit: Fit, safety: SafetyLayer,
                 gait: GaitEstimator, ilc: IterativeLearning) -> None:
        self.safety = safety
        self.heel_max_nm, self.toe_lat_max_nm, self.toe_med_max_nm = device.digit_torque_max_nm
        self.k_p_deg_s_per_nm = gains.k_p_deg_s_per_nm
        self.dt_s = device.dt_s
        self.drum_lo_deg, self.drum_hi_deg = anti_windup_drum_bounds(device, gains, fit)

    def demand(self, x: LawInput) -> Demand:
        """Eq. 4 θ̇_pm = k_p·(τ_ref − τ_digit) per digit, τ_ref ramped in and held at 0 … the digit's limit
        (a cable only pulls)."""
        raw_nm = x.reference * x.ramp
        heel_nm = 0.0 if raw_nm < 0.0 else (self.heel_max_nm if raw_nm > self.heel_max_nm else raw_nm)
        lat_nm = 0.0 if raw_nm < 0.0 else (self.toe_lat_max_nm if raw_nm > self.toe_lat_max_nm else raw_nm)
        med_nm = 0.0 if raw_nm < 0.0 else (self.toe_med_max_nm if raw_nm > self.toe_med_max_nm else raw_nm)
        self.safety.note_clamp(x.t_s, "digit_torque_sat", heel_nm != raw_nm or lat_nm != raw_nm or med_nm != raw_nm,
                               "benchtop digit torque command held at 0 … the digit's limit")
        digit_tau_des_nm: Triple = (heel_nm, lat_nm, med_nm)
        drum_velocity_deg_s = motor_velocity_eq4(self.k_p_deg_s_per_nm, digit_tau_des_nm,
                                                 x.sample.digit_torque_nm)
        drum_deg = integrate_drums_eq4(x.drum_prev_deg, drum_velocity_deg_s, self.dt_s,
                                       self.drum_lo_deg, self.drum_hi_deg)
        return Demand(drum_deg, False, 0.0, NAN, ankle_torque_from_digits(digit_tau_des_nm), NAN3,
                      digit_tau_des_nm)


class NeutralPoseLaw(ControlLaw):
    """Eq. 1 without learning to the ankle angle of `ankle_reference_deg` (here the neutral pose, 0°),
    the wrist torque of `wrist_torque_nm` (here none). As is, the ankle torque accuracy test: known
    torques are applied at the digits while the prosthesis holds still."""

    def __init__(self, device: DeviceParams, gains: Gains, fit: Fit, safety: SafetyLayer,
                 gait: GaitEstimator, ilc: IterativeLearning) -> None:
        self.safety = safety
        self.ankle_range_deg = device.ankle_range_deg
        self.heel_neutral_deg, self.toe_neutral_deg = neutral_digit_angles_deg(
            fit.height_m, device.heel_length_m, device.toe_length_m)
        self.toe_offset_deg = fit.toe_offset_deg
        self.digit0_deg: Triple = ankle_to_digits(0.0, fit, device)
        self.drum_per_digit = device.drum_per_digit
        self.k_c_deg_per_nm = gains.k_c_deg_per_nm
        self.k_w_nm_per_deg = gains.k_w_nm_per_deg
        self.ankle_sat_detail = f"ankle command held at ±{device.ankle_range_deg:g}°"

    def ankle_reference_deg(self, reference: float) -> float:
        """The desired ankle angle before the ankle range's clamp."""
        return 0.0

    def wrist_torque_nm(self, reference: float, s: SensorSample) -> float:
        """The wrist torque command before the ramp."""
        return 0.0

    def demand(self, x: LawInput) -> Demand:
        """Eq. 1 per digit with the cable compensation, no learning: θ_pm = θ_pm_des + k_c·τ_digit."""
        raw_deg = self.ankle_reference_deg(x.reference)
        ankle_des_deg = clamp_ankle_deg(raw_deg, self.ankle_range_deg)
        self.safety.note_clamp(x.t_s, "ankle_sat", ankle_des_deg != raw_deg, self.ankle_sat_detail)
        digit_des_deg = ankle_to_digits_closed_deg(ankle_des_deg, self.heel_neutral_deg, self.toe_neutral_deg,
                                                   self.toe_offset_deg)
        drum_deg = motor_command_eq1(digit_des_deg, self.digit0_deg, self.drum_per_digit, self.k_c_deg_per_nm,
                                     x.digit_torque_filtered_nm, ZERO3)
        return Demand(drum_deg, True, self.wrist_torque_nm(x.reference, x.sample), ankle_des_deg, NAN,
                      digit_des_deg, NAN3)


class AnklePositionResponseLaw(NeutralPoseLaw):
    """Prosthesis held in mid-air: the position chain follows the reference ankle angle."""

    def ankle_reference_deg(self, reference: float) -> float:
        return reference


class WristTorqueResponseLaw(NeutralPoseLaw):
    """Exoskeleton grounded on an F/T sensor: the reference is the wrist torque, open loop (as Eq. 2 is)."""

    def wrist_torque_nm(self, reference: float, s: SensorSample) -> float:
        return wrist_open_loop_nm(reference)


class WristStaticTorqueLaw(NeutralPoseLaw):
    """Known masses hang from the wrist base: the wrist's virtual spring, Eq. 5 τ_wrist = −k_w·θ_wrist."""

    def wrist_torque_nm(self, reference: float, s: SensorSample) -> float:
        return wrist_torque_eq5(self.k_w_nm_per_deg, s.wrist_angle_deg)
