"""What every control law shares: the tick's input, the demand it returns, and the interface.

A law is built once per mode (`Controller.set_mode`) from the device, the gains, the fit and the
controller's shared parts (safety layer, gait estimator, iterative learning); per tick the controller
fills one `LawInput` and calls `law.demand(x)`. The law returns a `Demand`: the drum and wrist
commands before the soft ramp and the safety limits, and the desired values it computed on the way
(the telemetry of paper Fig. 8-9). The controller then ramps and limits the commands: a drum command
that is a position target (`drums_ramp_from_hold`) is blended in from the pose held at the start of
the ramp; the wrist torque is scaled by the ramp. A law whose drum command integrates a velocity (Eq. 4)
ramps its torque target itself, with `LawInput.ramp`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from app.core.gait import GaitEstimator
from app.core.ilc import IterativeLearning
from app.core.params import DeviceParams, Fit, Gains
from app.core.safety import SafetyLayer
from app.core.samples import SensorSample, Triple

NAN = math.nan
NAN3: Triple = (NAN, NAN, NAN)
ZERO3: Triple = (0.0, 0.0, 0.0)


@dataclass(slots=True)
class LawInput:
    """One tick's input to a control law; the controller owns one and refills it every tick."""

    t_s: float
    """Time of the sample."""
    sample: SensorSample
    """The tick's sensor sample (already through the watchdog)."""
    ankle_deg: float
    """Measured ankle angle from the digit encoders (`kinematics.sole_angle_deg`)."""
    phase_pct: float
    """Estimated percent gait cycle."""
    ramp: float
    """Soft-ramp factor, 0 (passive hold) to 1 (full control)."""
    digit_torque_filtered_nm: Triple
    """Strain-gauge digit torques through the controller's 40 Hz low-pass."""
    drum_prev_deg: Triple
    """The drums' last (limited) command: where a velocity command (Eq. 4) integrates from."""
    reference: float
    """The benchtop test's reference (units: `benchtop.REFERENCE_UNITS`); unused by the walking laws."""
    haptics_on: bool
    """Haptic feedback at the wrist (Eq. 2, Eq. 5) switched on."""
    learning_on: bool
    """Iterative learning (Eq. 1) switched on and the controller running (not ramping)."""


@dataclass(frozen=True, slots=True)
class Demand:
    """A control law's result for one tick, before the soft ramp and the safety limits."""

    drum_cmd_deg: Triple
    """Position command of each motor drum."""
    drums_ramp_from_hold: bool
    """True: `drum_cmd_deg` is a position target that the soft ramp blends in from the held pose.
    False: the law integrated it from the last command and ramped its torque target itself."""
    wrist_torque_nm: float
    """Wrist torque command before the ramp (0 without haptics)."""
    ankle_desired_deg: float
    """Desired ankle angle, or NaN."""
    ankle_torque_desired_nm: float
    """Desired ankle torque, or NaN."""
    digit_desired_deg: Triple
    """Desired digit angles, or NaN."""
    digit_torque_desired_nm: Triple
    """Desired digit torques, or NaN."""


class ControlLaw:
    """The interface of a control law: built from the parameters once, `demand` every tick."""

    def __init__(self, device: DeviceParams, gains: Gains, fit: Fit, safety: SafetyLayer,
                 gait: GaitEstimator, ilc: IterativeLearning) -> None:
        pass

    def demand(self, x: LawInput) -> Demand:
        """This tick's commands and desired values."""
        raise NotImplementedError
