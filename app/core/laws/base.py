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

from app.core.gait import GaitEstimator
from app.core.ilc import IterativeLearning
from app.core.params import DeviceParams, Fit, Gains
from app.core.safety import SafetyLayer
from app.core.samples import SensorSample, Triple

NAN = math.nan
NAN3: Triple = (NAN, NAN, NAN)
ZERO3: Triple = (0.0, 0.0, 0.0)


class LawInput:
    """One tick's input to a control law; the controller owns one and refills it every tick.

    A plain class, not a dataclass: compiled by mypyc, its attributes are C struct fields."""

    def __init__(self, t_s: float, sample: SensorSample, ankle_deg: float, phase_pct: float, ramp: float,
                 digit_torque_filtered_nm: Triple, drum_prev_deg: Triple, reference: float, haptics_on: bool,
                 learning_on: bool, drum_hold_deg: Triple = (0.0, 0.0, 0.0)) -> None:
        self.t_s = t_s
        """Time of the sample."""
        self.sample = sample
        """The tick's sensor sample (already through the watchdog)."""
        self.ankle_deg = ankle_deg
        """Measured ankle angle from the digit encoders (`kinematics.sole_angle_deg`)."""
        self.phase_pct = phase_pct
        """Estimated percent gait cycle."""
        self.ramp = ramp
        """Soft-ramp factor, 0 (passive hold) to 1 (full control)."""
        self.digit_torque_filtered_nm = digit_torque_filtered_nm
        """Strain-gauge digit torques through the controller's 40 Hz low-pass."""
        self.drum_prev_deg = drum_prev_deg
        """The drums' last (limited) command: where a velocity command (Eq. 4) integrates from."""
        self.reference = reference
        """The benchtop test's reference (units: `benchtop.REFERENCE_UNITS`); unused by the walking laws."""
        self.haptics_on = haptics_on
        """Haptic feedback at the wrist (Eq. 2, Eq. 5) switched on."""
        self.learning_on = learning_on
        """Iterative learning (Eq. 1) switched on and the controller running (not ramping)."""
        self.drum_hold_deg = drum_hold_deg
        """The drums' pose held at the start of the ramp in (within the drum range): where a law that
        shapes its own drum command (`drums_ramp_from_hold` False) ramps its position target from."""


class Demand:
    """A control law's result for one tick, before the soft ramp and the safety limits; not changed after
    it is made. A plain class, not a frozen dataclass: made every tick, its compiled constructor is a C
    call (a frozen dataclass's generated `__init__` sets each field through `object.__setattr__`)."""

    def __init__(self, drum_cmd_deg: Triple, drums_ramp_from_hold: bool, wrist_torque_nm: float,
                 ankle_desired_deg: float, ankle_torque_desired_nm: float, digit_desired_deg: Triple,
                 digit_torque_desired_nm: Triple) -> None:
        self.drum_cmd_deg = drum_cmd_deg
        """Position command of each motor drum."""
        self.drums_ramp_from_hold = drums_ramp_from_hold
        """True: `drum_cmd_deg` is a position target that the soft ramp blends in from the held pose.
        False: the law integrated it from the last command and ramped its torque target itself."""
        self.wrist_torque_nm = wrist_torque_nm
        """Wrist torque command before the ramp (0 without haptics)."""
        self.ankle_desired_deg = ankle_desired_deg
        """Desired ankle angle, or NaN."""
        self.ankle_torque_desired_nm = ankle_torque_desired_nm
        """Desired ankle torque, or NaN."""
        self.digit_desired_deg = digit_desired_deg
        """Desired digit angles, or NaN."""
        self.digit_torque_desired_nm = digit_torque_desired_nm
        """Desired digit torques, or NaN."""


class ControlLaw:
    """The interface of a control law: built from the parameters once, `demand` every tick."""

    def __init__(self, device: DeviceParams, gains: Gains, fit: Fit, safety: SafetyLayer,
                 gait: GaitEstimator, ilc: IterativeLearning) -> None:
        pass

    def demand(self, x: LawInput) -> Demand:
        """This tick's commands and desired values."""
        raise NotImplementedError
