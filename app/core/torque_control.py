"""Torque control with a virtual spring (paper Sec. III-B, Fig. 3B).

Eq. 3:  τ_ankle_des = k_s·θ_ankle + k_a·θ_wrist (k_a < 0 by default: wrist flexion adds plantarflexion).
        Applied in stance only ("the user acts in stance"); in swing the digits are position-controlled
        back to the neutral ankle so the foot meets the ground in a known pose.
Eq. 4:  θ̇_pm_cmd = k_p·(τ_digit_des − τ_digit) per digit (velocity control, integrated into the drum
        position command the off-board motors take, within the anti-windup bounds: `integrate_drums_eq4`).
Eq. 5:  τ_wrist_cmd = −k_w·θ_wrist (the wrist's virtual spring, felt as the added torque).
"""

from __future__ import annotations

from app.core.samples import Triple


def ankle_torque_eq3(k_s_nm_per_deg: float, k_a_nm_per_deg: float, ankle_deg: float, wrist_deg: float) -> float:
    """Eq. 3: the desired ankle torque of the virtual spring plus the user's added torque."""
    return k_s_nm_per_deg * ankle_deg + k_a_nm_per_deg * wrist_deg


def motor_velocity_eq4(k_p_deg_s_per_nm: float, digit_torque_desired_nm: Triple, digit_torque_nm: Triple) -> Triple:
    """Eq. 4: drum velocity commands from the digit torque errors."""
    k = k_p_deg_s_per_nm
    return (k * (digit_torque_desired_nm[0] - digit_torque_nm[0]),
            k * (digit_torque_desired_nm[1] - digit_torque_nm[1]),
            k * (digit_torque_desired_nm[2] - digit_torque_nm[2]))


def wrist_torque_eq5(k_w_nm_per_deg: float, wrist_deg: float) -> float:
    """Eq. 5: the wrist virtual spring about the neutral (zero) angle."""
    return -k_w_nm_per_deg * wrist_deg


def integrate_drums_eq4(drum_prev_deg: Triple, drum_velocity_deg_s: Triple, dt_s: float,
                        drum_lo_deg: Triple, drum_hi_deg: Triple) -> Triple:
    """Eq. 4 integrated over one tick: θ_pm_cmd = θ_pm_prev + θ̇_pm_cmd·dt per drum, held within
    [drum_lo_deg, drum_hi_deg] (anti-windup: the integrator cannot run away while a limit holds)."""
    d0 = drum_prev_deg[0] + drum_velocity_deg_s[0] * dt_s
    d1 = drum_prev_deg[1] + drum_velocity_deg_s[1] * dt_s
    d2 = drum_prev_deg[2] + drum_velocity_deg_s[2] * dt_s
    lo0, lo1, lo2 = drum_lo_deg
    hi0, hi1, hi2 = drum_hi_deg
    return (lo0 if d0 < lo0 else (hi0 if d0 > hi0 else d0),
            lo1 if d1 < lo1 else (hi1 if d1 > hi1 else d1),
            lo2 if d2 < lo2 else (hi2 if d2 > hi2 else d2))
