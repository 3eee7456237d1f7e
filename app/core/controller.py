"""The embedded controller: one `step(t, sensors) -> ControlOutput` per 1 kHz tick.

Per tick, in order: watchdog on the sensor sample → gait events → the control law of the active mode
(app/core/laws/: position control, paper Eq. 1–2; torque control, Eq. 3–5; the benchtop tests, Sec. IV)
→ soft ramp → safety limits → one `ControlOutput` (its `RigCommand` goes to the rig). Mode, haptics and
learning are switches set from outside (the trial timeline); `set_mode` builds the mode's law once.
The benchtop test modes (app/core/benchtop.py) take a reference per tick from `set_reference`. States:

    idle ──start()──▶ ramp_in ──(ramp_s)──▶ running ──stop()──▶ ramp_out ──(ramp_s)──▶ stopped
      any state ──estop() / watchdog trip──▶ safe   (wrist torque 0, drums held; same tick)

No clocks, files or threads: time comes in with each sample, so runs are deterministic.
"""

from __future__ import annotations

import math

from app.core.gait import GaitEstimator
from app.core.ilc import IterativeLearning
from app.core.kinematics import ankle_to_digits, ankle_torque_from_digits, digits_to_ankle, sole_angle_deg
from app.core.laws.base import NAN, NAN3, ZERO3, ControlLaw, Demand, LawInput
from app.core.laws.benchtop import (
    AnklePositionResponseLaw,
    AnkleTorqueResponseLaw,
    NeutralPoseLaw,
    WristStaticTorqueLaw,
    WristTorqueResponseLaw,
)
from app.core.laws.position import PositionLaw
from app.core.laws.torque import TorqueLaw
from app.core.params import DeviceParams, Fit, Gains, GaitParams
from app.core.safety import SafetyLayer
from app.core.samples import ControlOutput, RigCommand, SafetyEvent, SensorSample, Triple
from app.core.vocabulary import BENCHTOP_MODES, WALKING_MODES, Mode

IDLE, RAMP_IN, RUNNING, RAMP_OUT, STOPPED, SAFE = "idle", "ramp_in", "running", "ramp_out", "stopped", "safe"
RAMP_IN_EVENT, RAMP_OUT_EVENT = "lifecycle:ramp_in", "lifecycle:ramp_out"
RAMP_END_EPS = 1e-9
"""A ramp is complete within this fraction of it: the loop's times are k·dt, whose differences carry
float rounding (1.025 − 0.525 = 0.49999999999999994 s), so without it a ramp begun on some ticks ended
one tick late (1e-9 of a 0.5 s ramp is 0.5 ns, far below a tick)."""
"""The ramps' events: the trial's lifecycle, recorded as their own kind (docs/recording_format.md), not
safety events."""
MODES: tuple[Mode, ...] = WALKING_MODES
ALL_MODES: tuple[Mode, ...] = WALKING_MODES + BENCHTOP_MODES

LAWS: dict[Mode, type[ControlLaw]] = {
    Mode.POSITION: PositionLaw,
    Mode.TORQUE: TorqueLaw,
    Mode.ANKLE_TORQUE_RESPONSE: AnkleTorqueResponseLaw,
    Mode.ANKLE_POSITION_RESPONSE: AnklePositionResponseLaw,
    Mode.WRIST_TORQUE_RESPONSE: WristTorqueResponseLaw,
    Mode.WRIST_STATIC_TORQUE: WristStaticTorqueLaw,
    Mode.ANKLE_TORQUE_ACCURACY: NeutralPoseLaw,
}
"""The control law of each mode."""


def _checked_mode(mode: str) -> Mode:
    if mode not in ALL_MODES:
        raise ValueError(f"mode must be one of {', '.join(ALL_MODES)}; got {mode!r}")
    return Mode(mode)


def _blend(hold_deg: Triple, target_deg: Triple, ramp: float) -> Triple:
    """The soft ramp: drums at `hold_deg` for ramp 0, at `target_deg` for ramp 1, linear in between."""
    return (hold_deg[0] + ramp * (target_deg[0] - hold_deg[0]), hold_deg[1] + ramp * (target_deg[1] - hold_deg[1]),
            hold_deg[2] + ramp * (target_deg[2] - hold_deg[2]))


class Controller:
    def __init__(self, device: DeviceParams | None = None, gains: Gains | None = None, fit: Fit | None = None,
                 gait: GaitParams | None = None, mode: str = Mode.POSITION) -> None:
        self.device = device or DeviceParams()
        self.gains = gains or Gains()
        self.fit = fit or Fit()
        self.gains.validate_against(self.device)
        self.fit.validate_against(self.device)
        self.dt_s = self.device.dt_s
        self.digit0_deg: Triple = ankle_to_digits(0.0, self.fit, self.device)
        self.gait = GaitEstimator(gait or GaitParams())
        self.ilc = IterativeLearning(self.gains.ilc_bins, self.gains.k_l,
                                     q_bins=max(1, (self.gains.ilc_bins // 20) | 1))  # Q-filter: ~5 % of the cycle
        self.safety = SafetyLayer(self.device, self.gains, self.digit0_deg)
        self._heel_length_m, self._toe_length_m = self.device.heel_length_m, self.device.toe_length_m
        self._input = LawInput(0.0, SensorSample(0.0, 0, 0.0, ZERO3, ZERO3, ZERO3), NAN, 0.0, 0.0, ZERO3, ZERO3,
                               0.0, False, False)
        """The control law's input, refilled every tick (it also keeps the reference and the haptics switch)."""
        self.mode: Mode = _checked_mode(mode)
        self.law: ControlLaw = self._make_law(self.mode)
        """The active mode's control law (`LAWS`), built when the mode is set."""
        self.haptics_on = False
        self.ilc_on = False
        self.state = IDLE
        self.ramp = 0.0
        self._ramp_t0 = 0.0
        self._hold: Triple = ZERO3
        self._have_hold = False
        """The drums' pose at the start of the ramp in, captured from the first sample (`_hold`)."""
        self._prev_motor: Triple = ZERO3
        self._have_prev_motor = False
        """The last drum command (`_prev_motor`), set from the first sample before any command (within
        the drum range: the first command never lies outside it)."""
        self._prev_wrist = 0.0
        self._tau_f: Triple = ZERO3
        """The digit torques through a 40 Hz low-pass (the cable compensation of Eq. 1, Eq. 2's ankle torque)."""
        self._filt = 1.0 - math.exp(-2.0 * math.pi * 40.0 * self.dt_s)
        self._late_s = 0.0
        self._estopped = False

    # ---------------------------------------------------------------- switches
    def set_mode(self, mode: str) -> None:
        """Switch to `mode` (a `Mode` or its word) and build its control law."""
        self.mode = _checked_mode(mode)
        self.law = self._make_law(self.mode)

    def _make_law(self, mode: Mode) -> ControlLaw:
        return LAWS[mode](self.device, self.gains, self.fit, self.safety, self.gait, self.ilc)

    def set_reference(self, value: float) -> None:
        """The benchtop test's input for the next `step` (units per test: `benchtop.REFERENCE_UNITS`);
        ignored by the walking modes."""
        self._input.reference = value

    def set_haptics(self, on: bool) -> None:
        self.haptics_on = bool(on)
        self._input.haptics_on = self.haptics_on

    def set_ilc(self, on: bool) -> None:
        on = bool(on)
        if on and not self.ilc_on:
            self.ilc.discard_stride()  # learn from whole strides only
        self.ilc_on = on

    def start(self, t_s: float) -> None:
        """Begin the soft ramp in from the current pose (the trial's start)."""
        if self.state == SAFE:
            raise RuntimeError("the controller is in the safe state; make a new controller for a new trial")
        self.ilc.reset()
        self.state = RAMP_IN
        self._ramp_t0 = t_s
        self._have_hold = False  # captured from the next sample
        self.safety.report(t_s, RAMP_IN_EVENT, f"ramping in over {self.gains.ramp_s:g} s")

    def stop(self, t_s: float, reason: str = "stop") -> None:
        """Soft ramp out to the passive hold (end of trial, abort)."""
        if self.state in (RAMP_IN, RUNNING):
            self.state = RAMP_OUT
            self._ramp_t0 = t_s - (1.0 - self.ramp) * self.gains.ramp_s
            self.safety.report(t_s, RAMP_OUT_EVENT, reason)

    def estop(self, t_s: float, reason: str = "E-STOP pressed") -> None:
        """Safe state from the very next command (and this tick's, if called before `step`)."""
        self._estopped = True
        if self.state != SAFE:
            self.state = SAFE
            self.safety.report(t_s, "estop", reason)

    def report_lateness(self, late_s: float) -> None:
        """The loop says how late this tick started; too late trips the watchdog."""
        self._late_s = late_s

    def drain_events(self) -> list[SafetyEvent]:
        return self.safety.drain()

    @property
    def finished(self) -> bool:
        return self.state == SAFE or (self.state == STOPPED and self._prev_wrist == 0.0)

    # ---------------------------------------------------------------- the tick
    def step(self, t_s: float, s: SensorSample) -> ControlOutput:
        safety = self.safety
        fault = safety.check_sensors(s)
        if fault is None and self._late_s:
            fault = safety.check_lateness(self._late_s)
            self._late_s = 0.0
        if not self._have_prev_motor:
            self._prev_motor = safety.within_range(s.motor_angle_deg) if fault is None else ZERO3
            self._have_prev_motor = True
        if fault is not None:
            if self.state != SAFE:
                self.state = SAFE
                safety.report(t_s, fault[0], fault[1])
                safety.report(t_s, "safe_state", f"safe state after {fault[0]}")
            return self._hold_command(t_s, None)

        digit_torque_nm = s.digit_torque_nm
        gait = self.gait
        hs = gait.update(t_s, digit_torque_nm[0], digit_torque_nm[0] + digit_torque_nm[1] + digit_torque_nm[2])
        if hs:
            if self.ilc_on and self.state == RUNNING:
                self.ilc.end_stride()
            else:
                self.ilc.discard_stride()
        f, tau_f_nm = self._filt, self._tau_f
        tau_f_nm = (tau_f_nm[0] + f * (digit_torque_nm[0] - tau_f_nm[0]),
                    tau_f_nm[1] + f * (digit_torque_nm[1] - tau_f_nm[1]),
                    tau_f_nm[2] + f * (digit_torque_nm[2] - tau_f_nm[2]))
        self._tau_f = tau_f_nm

        state = self.state
        if state in (IDLE, STOPPED, SAFE):
            return self._hold_command(t_s, s, hs)
        if not self._have_hold:
            self._hold = self.safety.within_range(s.motor_angle_deg)
            self._have_hold = True
            self._input.drum_hold_deg = self._hold
        ramp = 1.0 if state == RUNNING else self._update_ramp(t_s)
        if self.state == STOPPED:
            return self._hold_command(t_s, s, hs)

        x = self._input
        x.t_s = t_s
        x.sample = s
        x.ankle_deg = sole_angle_deg(s.digit_angle_deg, self._heel_length_m, self._toe_length_m)
        x.phase_pct = gait.gait_pct(t_s)
        x.ramp = ramp
        x.digit_torque_filtered_nm = tau_f_nm
        x.drum_prev_deg = self._prev_motor
        x.learning_on = self.ilc_on and self.state == RUNNING
        return self._finish(x, self.law.demand(x), hs)

    def _update_ramp(self, t_s: float) -> float:
        x = (t_s - self._ramp_t0) / self.gains.ramp_s
        if self.state == RAMP_IN:
            if x >= 1.0 - RAMP_END_EPS:
                x = 1.0
                self.state = RUNNING
            self.ramp = x if x > 0.0 else 0.0
        elif self.state == RAMP_OUT:
            r = 1.0 - x
            if r <= RAMP_END_EPS:
                r = 0.0
                self.state = STOPPED
            self.ramp = r
        else:
            self.ramp = 1.0
        return self.ramp

    def _finish(self, x: LawInput, d: Demand, hs: bool) -> ControlOutput:
        """The soft ramp and the safety limits on the law's demand, then the control output."""
        t_s, ramp = x.t_s, x.ramp
        drum_deg = d.drum_cmd_deg
        if ramp < 1.0 and d.drums_ramp_from_hold:
            drum_deg = _blend(self._hold, drum_deg, ramp)
        safety = self.safety
        drum_deg = safety.limit_motors(t_s, drum_deg, self._prev_motor)
        wrist_nm = safety.limit_wrist(t_s, d.wrist_torque_nm * ramp, self._prev_wrist)
        self._prev_motor = drum_deg
        self._prev_wrist = wrist_nm
        gait = self.gait
        s = x.sample
        return ControlOutput(
            t_s, RigCommand(wrist_nm, drum_deg, True), d.ankle_desired_deg, d.ankle_torque_desired_nm,
            x.ankle_deg, ankle_torque_from_digits(s.digit_torque_nm), d.digit_desired_deg,
            d.digit_torque_desired_nm, x.phase_pct, gait.stance_pct(t_s), gait.in_stance, hs,
            self.ilc_on, self.haptics_on, False, self.ramp)

    def _hold_command(self, t_s: float, s: SensorSample | None, hs: bool = False) -> ControlOutput:
        """The safe/passive hold: wrist torque 0 (in the safe state at once; after a ramp out or before a
        start down at its rate limit, if the ramp left any), drums where they were last commanded."""
        wrist_nm = 0.0
        if self.state != SAFE and s is not None and self._prev_wrist != 0.0:
            wrist_nm = self.safety.limit_wrist(t_s, 0.0, self._prev_wrist)
        self._prev_wrist = wrist_nm
        drum_deg = self._prev_motor
        if s is not None:
            ankle_deg = digits_to_ankle(s.digit_angle_deg, self.device)
            ankle_torque_nm = ankle_torque_from_digits(s.digit_torque_nm)
        else:
            ankle_deg = ankle_torque_nm = NAN
        gait = self.gait
        return ControlOutput(
            t_s, RigCommand(wrist_nm, drum_deg, not self._estopped), NAN, NAN, ankle_deg, ankle_torque_nm, NAN3, NAN3,
            gait.gait_pct(t_s), gait.stance_pct(t_s), gait.in_stance, hs,
            self.ilc_on, self.haptics_on, True, 0.0)
