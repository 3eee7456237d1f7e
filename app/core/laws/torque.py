"""Torque control with a virtual spring (paper Sec. III-B, Fig. 3B): the wrist adds ankle torque.

In stance: Eq. 3 gives the desired ankle torque, held within the device's limits and split over the
digits; Eq. 4 drives each drum toward its digit's torque, integrated within the anti-windup bounds
of `anti_windup_drum_bounds`. In swing ("the user acts in stance") the digits return to the neutral
pose by Eq. 1 without learning, so the foot meets the ground in a known pose. At the wrist, with
haptics on, the virtual spring of Eq. 5.
"""

from __future__ import annotations

from app.core.gait import GaitEstimator
from app.core.ilc import IterativeLearning
from app.core.kinematics import ankle_to_digits, digit_torques_from_ankle
from app.core.laws.base import NAN, NAN3, ZERO3, ControlLaw, Demand, LawInput
from app.core.params import DeviceParams, Fit, Gains
from app.core.position_control import motor_command_eq1
from app.core.safety import SafetyLayer
from app.core.samples import Triple
from app.core.torque_control import (
    ankle_torque_eq3,
    integrate_drums_eq4,
    motor_velocity_eq4,
    wrist_torque_eq5,
)

SWING_RETURN_TAU_S = 0.02
"""Time constant of the drums' return to the neutral pose in swing (first order: 95 % in 60 ms, well
inside a ~0.45 s swing)."""
SHAPED_VELOCITY_FRACTION = 0.5
"""The torque law's own drum velocity bound, as a fraction of the drum velocity limit: the swing return
and Eq. 4 stay below the safety layer's rate limit, which then only catches faults."""


def anti_windup_drum_bounds(device: DeviceParams, gains: Gains, fit: Fit) -> tuple[Triple, Triple]:
    """(lowest, highest) drum command of each digit under Eq. 4: the drum poses of the ankle range's two
    ends, 1° of slack below, and above the cable stretch of the digit's torque limit (k_c·τ_max)."""
    g = device.drum_per_digit
    d0 = ankle_to_digits(0.0, fit, device)
    lo_pose = ankle_to_digits(-device.ankle_range_deg, fit, device)
    hi_pose = ankle_to_digits(device.ankle_range_deg, fit, device)
    tau_max_nm = device.digit_torque_max_nm
    room_deg = (gains.k_c_deg_per_nm * tau_max_nm[0], gains.k_c_deg_per_nm * tau_max_nm[1],
                gains.k_c_deg_per_nm * tau_max_nm[2])
    lo = (g * (min(lo_pose[0], hi_pose[0]) - d0[0]) - 1.0, g * (min(lo_pose[1], hi_pose[1]) - d0[1]) - 1.0,
          g * (min(lo_pose[2], hi_pose[2]) - d0[2]) - 1.0)
    hi = (g * (max(lo_pose[0], hi_pose[0]) - d0[0]) + room_deg[0],
          g * (max(lo_pose[1], hi_pose[1]) - d0[1]) + room_deg[1],
          g * (max(lo_pose[2], hi_pose[2]) - d0[2]) + room_deg[2])
    return lo, hi


class TorqueLaw(ControlLaw):
    """Eq. 3 and 4 in stance, Eq. 1 back to neutral in swing, Eq. 5 at the wrist."""

    def __init__(self, device: DeviceParams, gains: Gains, fit: Fit, safety: SafetyLayer,
                 gait: GaitEstimator, ilc: IterativeLearning) -> None:
        self.safety = safety
        self.gait = gait
        self.k_s_nm_per_deg = gains.k_s_nm_per_deg
        self.k_a_nm_per_deg = gains.k_a_nm_per_deg
        self.k_p_deg_s_per_nm = gains.k_p_deg_s_per_nm
        self.k_w_nm_per_deg = gains.k_w_nm_per_deg
        self.k_c_deg_per_nm = gains.k_c_deg_per_nm
        self.toe_max_nm = device.toe_torque_max_nm
        self.heel_min_nm = -device.heel_torque_max_nm
        self.dt_s = device.dt_s
        self.drum_per_digit = device.drum_per_digit
        self.digit0_deg: Triple = ankle_to_digits(0.0, fit, device)
        self.drum_lo_deg, self.drum_hi_deg = anti_windup_drum_bounds(device, gains, fit)
        self.shaped_step_deg = SHAPED_VELOCITY_FRACTION * device.motor_velocity_max_deg_s * device.dt_s
        """The law's largest drum step per tick (stance: Eq. 4's velocity bound; swing: the return's)."""
        self.swing_gain = device.dt_s / SWING_RETURN_TAU_S if device.dt_s < SWING_RETURN_TAU_S else 1.0

    def demand(self, x: LawInput) -> Demand:
        """Stance: Eq. 3 τ_ankle_des = k_s·θ_ankle + k_a·θ_wrist (ramped, within the device's limits),
        then Eq. 4 θ̇_pm = k_p·(τ_digit_des − τ_digit) per digit. Swing: Eq. 1 to the neutral pose.
        Wrist (with haptics): Eq. 5 τ_wrist = −k_w·θ_wrist.

        The stance/swing transition is shaped, not left to the safety layer's rate limit: Eq. 4's drum
        velocity is bounded at `SHAPED_VELOCITY_FRACTION` of the drum limit, and in swing the drums
        approach the Eq. 1 neutral-pose command (ramped from the held pose) in first order with time
        constant `SWING_RETURN_TAU_S`, within the same velocity bound."""
        s = x.sample
        wrist_deg = s.wrist_angle_deg
        if self.gait.in_stance:
            raw_nm = ankle_torque_eq3(self.k_s_nm_per_deg, self.k_a_nm_per_deg, x.ankle_deg, wrist_deg) * x.ramp
            hi_nm, lo_nm = self.toe_max_nm, self.heel_min_nm
            tau_des_nm = hi_nm if raw_nm > hi_nm else (lo_nm if raw_nm < lo_nm else raw_nm)
            self.safety.note_clamp(x.t_s, "ankle_torque_sat", tau_des_nm != raw_nm,
                                   "ankle torque command at device limit")
            digit_tau_des_nm = digit_torques_from_ankle(tau_des_nm)
            v_deg_s = motor_velocity_eq4(self.k_p_deg_s_per_nm, digit_tau_des_nm, s.digit_torque_nm)
            v_max_deg_s = self.shaped_step_deg / self.dt_s
            drum_velocity_deg_s = (_bounded(v_deg_s[0], v_max_deg_s), _bounded(v_deg_s[1], v_max_deg_s),
                                   _bounded(v_deg_s[2], v_max_deg_s))
            drum_deg = integrate_drums_eq4(x.drum_prev_deg, drum_velocity_deg_s, self.dt_s,
                                           self.drum_lo_deg, self.drum_hi_deg)
            wrist_nm = wrist_torque_eq5(self.k_w_nm_per_deg, wrist_deg) if x.haptics_on else 0.0
            return Demand(drum_deg, False, wrist_nm, NAN, tau_des_nm, NAN3, digit_tau_des_nm)
        digit0_deg = self.digit0_deg
        target_deg = motor_command_eq1(digit0_deg, digit0_deg, self.drum_per_digit, self.k_c_deg_per_nm,
                                       x.digit_torque_filtered_nm, ZERO3)
        ramp = x.ramp
        if ramp < 1.0:  # the soft ramp, from the held pose (the law shapes its drums itself: no blend after)
            hold_deg = x.drum_hold_deg
            target_deg = (hold_deg[0] + ramp * (target_deg[0] - hold_deg[0]),
                          hold_deg[1] + ramp * (target_deg[1] - hold_deg[1]),
                          hold_deg[2] + ramp * (target_deg[2] - hold_deg[2]))
        prev_deg, a, step = x.drum_prev_deg, self.swing_gain, self.shaped_step_deg
        drum_deg = (prev_deg[0] + _bounded(a * (target_deg[0] - prev_deg[0]), step),
                    prev_deg[1] + _bounded(a * (target_deg[1] - prev_deg[1]), step),
                    prev_deg[2] + _bounded(a * (target_deg[2] - prev_deg[2]), step))
        wrist_nm = wrist_torque_eq5(self.k_w_nm_per_deg, wrist_deg) if x.haptics_on else 0.0
        return Demand(drum_deg, False, wrist_nm, NAN, 0.0, digit0_deg, ZERO3)


def _bounded(v: float, bound: float) -> float:
    """`v` within ±`bound` (a NaN stays NaN: the safety layer holds the drum then)."""
    return bound if v > bound else (-bound if v < -bound else v)
