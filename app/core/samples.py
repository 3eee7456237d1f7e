"""One sensor sample in, one rig command (inside the control output) out: the contract between the core and every backend.

Digit tuples are ordered (heel, lateral toe, medial toe). Plain floats only: these cross the 1 kHz
hot path (pure-Python floats cost a fraction of small numpy arrays per tick).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

Triple = tuple[float, float, float]


@dataclass(slots=True)
class SensorSample:
    """What the rig measured in one tick."""

    t_s: float
    """The rig's time stamp of the sample, s: the real-time target's clock over a hardware link, the
    simulated rig's own otherwise (recorded per row as `target_time_s`)."""
    counter: int
    """The rig's tick counter of the sample (recorded per row as `target_tick`); a counter that stops
    advancing means a stale sensor stream."""
    wrist_angle_deg: float
    """Wrist exoskeleton encoder, extension positive."""
    digit_angle_deg: Triple
    """Digit encoders: angle of each digit below the shank frame's horizontal (tip down positive)."""
    digit_torque_nm: Triple
    """Digit strain gauges: ground load torque about each digit pivot (loading positive)."""
    motor_angle_deg: Triple
    """Off-board motor drum encoders."""


class RigCommand:
    """What goes to the rig in one tick: all a backend's `write` receives.

    A plain class, not a dataclass: one is made per tick, and a compiled class's own `__init__` is a C
    call where a dataclass's generated `__init__` runs as Python (measured: ~10 % of a tick)."""

    FIELDS: ClassVar[tuple[str, ...]] = ("wrist_torque_cmd_nm", "motor_angle_cmd_deg", "drives_enabled")

    wrist_torque_cmd_nm: float
    """Wrist exoskeleton torque at the joint, extension positive."""
    motor_angle_cmd_deg: Triple
    """Position command of each off-board motor drum."""
    drives_enabled: bool
    """False once the controller has been E-STOPped: a hardware target disables its drives (the
    simulated drives hold their last command either way, as the safe state asks)."""

    def __init__(self, wrist_torque_cmd_nm: float, motor_angle_cmd_deg: Triple, drives_enabled: bool = True) -> None:
        self.wrist_torque_cmd_nm = wrist_torque_cmd_nm
        self.motor_angle_cmd_deg = motor_angle_cmd_deg
        self.drives_enabled = drives_enabled

    def __repr__(self) -> str:
        return _repr(self, RigCommand.FIELDS)


class ControlOutput:
    """One tick's result: the rig command, plus what the controller computed on the way (telemetry).
    A plain class for the same reason as `RigCommand`."""

    FIELDS: ClassVar[tuple[str, ...]] = ("t_s", "command", "ankle_desired_deg", "ankle_torque_desired_nm", "ankle_angle_deg",
              "ankle_torque_nm", "digit_desired_deg", "digit_torque_desired_nm", "gait_phase_pct",
              "stance_phase_pct", "in_stance", "heel_strike", "ilc_on", "haptics_on", "safe", "ramp")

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

    def __init__(self, t_s: float, command: RigCommand, ankle_desired_deg: float, ankle_torque_desired_nm: float,
                 ankle_angle_deg: float, ankle_torque_nm: float, digit_desired_deg: Triple,
                 digit_torque_desired_nm: Triple, gait_phase_pct: float, stance_phase_pct: float, in_stance: bool,
                 heel_strike: bool, ilc_on: bool, haptics_on: bool, safe: bool, ramp: float) -> None:
        self.t_s = t_s
        self.command = command
        self.ankle_desired_deg = ankle_desired_deg
        self.ankle_torque_desired_nm = ankle_torque_desired_nm
        self.ankle_angle_deg = ankle_angle_deg
        self.ankle_torque_nm = ankle_torque_nm
        self.digit_desired_deg = digit_desired_deg
        self.digit_torque_desired_nm = digit_torque_desired_nm
        self.gait_phase_pct = gait_phase_pct
        self.stance_phase_pct = stance_phase_pct
        self.in_stance = in_stance
        self.heel_strike = heel_strike
        self.ilc_on = ilc_on
        self.haptics_on = haptics_on
        self.safe = safe
        self.ramp = ramp

    def __repr__(self) -> str:
        return _repr(self, ControlOutput.FIELDS)


def _repr(obj: object, names: tuple[str, ...]) -> str:
    return f"{type(obj).__name__}({', '.join(f'{n}={getattr(obj, n)!r}' for n in names)})"


@dataclass(frozen=True, slots=True)
class SafetyEvent:
    """A safety action or a lifecycle step, reported by the controller and written to the recording's
    events table."""

    t_s: float
    kind: str
    """One of: saturation, rate_limit, watchdog_nan, watchdog_stale, watchdog_range, watchdog_overrun,
    estop, safe_state; or a lifecycle step, with its prefix: lifecycle:ramp_in, lifecycle:ramp_out."""
    detail: str
