"""One sensor sample in, one rig command (inside the control output) out: the contract between the core and every backend.

Digit tuples are ordered (heel, lateral toe, medial toe). Plain floats only: these cross the 1 kHz
hot path (pure-Python floats cost a fraction of small numpy arrays per tick).
"""

from __future__ import annotations

from dataclasses import dataclass

Triple = tuple[float, float, float]


@dataclass(slots=True)
class SensorSample:
    """What the rig measured in one tick."""

    t_s: float
    """Backend time stamp of the sample."""
    counter: int
    """Sample counter; a counter that stops advancing means a stale sensor stream."""
    wrist_angle_deg: float
    """Wrist exoskeleton encoder, extension positive."""
    digit_angle_deg: Triple
    """Digit encoders: angle of each digit below the shank frame's horizontal (tip down positive)."""
    digit_torque_nm: Triple
    """Digit strain gauges: ground load torque about each digit pivot (loading positive)."""
    motor_angle_deg: Triple
    """Off-board motor drum encoders."""


@dataclass(slots=True)
class RigCommand:
    """What goes to the rig in one tick: all a backend's `write` receives."""

    wrist_torque_cmd_nm: float
    """Wrist exoskeleton torque at the joint, extension positive."""
    motor_angle_cmd_deg: Triple
    """Position command of each off-board motor drum."""
    drives_enabled: bool = True
    """False once the controller has been E-STOPped: a hardware target disables its drives (the
    simulated drives hold their last command either way, as the safe state asks)."""


@dataclass(slots=True)
class ControlOutput:
    """One tick's result: the rig command, plus what the controller computed on the way (telemetry)."""

    t_s: float
    command: RigCommand
    ankle_desired_deg: float
    """Desired ankle angle (position mode); NaN in torque mode."""
    ankle_torque_desired_nm: float
    """Desired ankle torque (torque mode, Eq. 3); NaN in position mode."""
    ankle_angle_deg: float
    """Measured ankle angle from the digit encoders (forward kinematics)."""
    ankle_torque_nm: float
    """Measured ankle torque from the strain gauges (plantarflexion positive)."""
    digit_desired_deg: Triple
    """Desired digit angles (position mode) or NaN."""
    digit_torque_desired_nm: Triple
    """Desired digit torques (torque mode) or NaN."""
    gait_phase_pct: float
    """Estimated percent gait cycle since the last heel strike."""
    stance_phase_pct: float
    """Estimated percent stance (100 once in swing)."""
    in_stance: bool
    heel_strike: bool
    """True on the tick a heel strike was detected."""
    ilc_on: bool
    haptics_on: bool
    safe: bool
    """True when the safety layer holds the rig in the safe state."""
    ramp: float
    """Soft-start/stop blend factor, 0 (safe hold) to 1 (full control)."""


@dataclass(frozen=True, slots=True)
class SafetyEvent:
    """A safety action, reported by the controller and written to the recording's events table."""

    t_s: float
    kind: str
    """One of: saturation, rate_limit, watchdog_nan, watchdog_stale, watchdog_range, watchdog_overrun,
    estop, ramp_in, ramp_out, safe_state."""
    detail: str
