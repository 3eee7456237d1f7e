"""The command limits, computed from the parameters alone (DeviceParams, Gains, the fit's calibration
pose) — not read from the safety layer under test — for the tests that check every tick against them.

- wrist torque: |τ| ≤ min(Gains.wrist_torque_limit_nm, DeviceParams.wrist_torque_max_nm); a change per
  tick ≤ Gains.wrist_torque_rate_max_nm_s · dt (except the drop to 0 in the safe state);
- each drum: the range that keeps its digit within [digit_angle_min_deg, digit_angle_max_deg], about
  the calibration pose (drums at 0° at ankle 0°), widened by the cable-stretch compensation's headroom
  k_c·max τ_digit + 5° of digit (safety.py's module docstring); a change per tick ≤ the drum velocity
  limit · dt.
"""

from __future__ import annotations

from app.core.kinematics import ankle_to_digits
from app.core.params import DeviceParams, Fit, Gains

EPS = 1e-9


class Limits:
    def __init__(self, device: DeviceParams, gains: Gains, fit: Fit) -> None:
        dt = 1.0 / device.sample_rate_hz
        self.wrist_nm = min(gains.wrist_torque_limit_nm, device.wrist_torque_max_nm)
        self.wrist_step_nm = gains.wrist_torque_rate_max_nm_s * dt
        self.drum_step_deg = device.motor_velocity_max_deg_s * dt
        g = device.digit_radius_m / device.motor_drum_radius_m
        d0 = ankle_to_digits(0.0, fit, device)
        torque_max = max(device.heel_torque_max_nm, 0.5 * device.toe_torque_max_nm)
        headroom = gains.k_c_deg_per_nm * torque_max + 5.0 * g
        self.drum_lo = tuple(g * (device.digit_angle_min_deg - d) - headroom for d in d0)
        self.drum_hi = tuple(g * (device.digit_angle_max_deg - d) + headroom for d in d0)

    def drum_in_range(self, drum_deg) -> bool:
        return all(self.drum_lo[i] - EPS <= drum_deg[i] <= self.drum_hi[i] + EPS for i in range(3))
