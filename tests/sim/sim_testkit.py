"""Helpers for the simulator tests: command samples and small drivers of the simulated rig."""

from __future__ import annotations

import math

from app.core.kinematics import ankle_to_digits, digit_to_motor_deg
from app.core.samples import RigCommand, SensorSample
from app.devices.sim.backend import SimBackend
from app.devices.sim.normative import ANKLE_ANGLE_DEG, interp_pct

NAN = math.nan
ALPHA = 0.5
"""Wrist-to-ankle scale of the walking targets (Gains.alpha's default)."""


def command(motor_deg: tuple[float, float, float] = (0.0, 0.0, 0.0), wrist_nm: float = 0.0) -> RigCommand:
    return RigCommand(wrist_nm, motor_deg)


HOLD = command()


def make(posture: str, seed: int = 0, **kwargs: object) -> SimBackend:
    b = SimBackend(seed=seed, **kwargs)  # type: ignore[arg-type]
    b.open()
    b.set_condition(posture, "position")
    return b


def walking_target_deg(sim: SimBackend) -> float:
    """The normative ankle trajectory at the true gait phase, scaled to the wrist (position-control
    walking target); 0 before walking."""
    ph = sim.truth.gait_phase_pct
    return 0.0 if ph != ph else interp_pct(ANKLE_ANGLE_DEG, ph) / ALPHA


def normative_drum_command(sim: SimBackend, sample: SensorSample) -> tuple[float, float, float]:
    """Drums that put the ankle on the normative curve at the true phase, with the cable model's
    stretch compensation from the measured digit torques (Eq. 1 without learning)."""
    ph = sim.truth.gait_phase_pct
    ankle = 0.0 if ph != ph else interp_pct(ANKLE_ANGLE_DEG, ph)
    digits = ankle_to_digits(ankle, sim.fit, sim.device)
    d0 = sim.calibration_digit_deg
    r = sim.device.drum_per_digit
    kc = sim.nominal_k_c_deg_per_nm
    tau = sample.digit_torque_nm
    return tuple(digit_to_motor_deg(digits[i], d0[i], 0.0, r) + kc * max(tau[i], 0.0)  # type: ignore[return-value]
                 for i in range(3))
