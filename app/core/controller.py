"""The embedded controller: one `step(t, sensors) -> command` per 1 kHz tick (DESIGN.md §3).

Per tick, in order: watchdog on the sensor sample → gait events → the control law of the active mode
(position: Eq. 1–2; torque: Eq. 3–5) → soft ramp → safety limits → one `ControlOutput` (its `RigCommand` goes to the rig).
Mode, haptics and learning are switches set from outside (the trial timeline); the benchtop test modes
(app/core/benchtop.py, paper Sec. IV) take a reference per tick from `set_reference`. States:

    idle ──start()──▶ ramp_in ──(ramp_s)──▶ running ──stop()──▶ ramp_out ──(ramp_s)──▶ stopped
      any state ──estop() / watchdog trip──▶ safe   (wrist torque 0, drums held; same tick)

No clocks, files or threads: time comes in with each sample, so runs are deterministic.
"""

from __future__ import annotations

import math

from app.core import benchtop as bt
from app.core.gait import GaitEstimator
from app.core.ilc import IterativeLearning
from app.core.kinematics import (
    ankle_to_digits,
    ankle_torque_from_digits,
    digit_torques_from_ankle,
    digits_to_ankle,
    neutral_digit_angles_deg,
    sole_angle_deg,
)
from app.core.params import DeviceParams, Fit, Gains, GaitParams
from app.core.position_control import motor_command_eq1, wrist_torque_eq2
from app.core.safety import SafetyLayer
from app.core.samples import ControlOutput, RigCommand, SafetyEvent, SensorSample, Triple
from app.core.torque_control import ankle_torque_eq3, motor_velocity_eq4, wrist_torque_eq5

IDLE, RAMP_IN, RUNNING, RAMP_OUT, STOPPED, SAFE = "idle", "ramp_in", "running", "ramp_out", "stopped", "safe"
MODES = ("position", "torque")
ALL_MODES = MODES + bt.BENCHTOP_MODES
_NAN = math.nan
_NAN3: Triple = (_NAN, _NAN, _NAN)
_ZERO3: Triple = (0.0, 0.0, 0.0)


def _blend(hold: Triple, target: Triple, ramp: float) -> Triple:
    """The soft ramp: drums at `hold` for ramp 0, at `target` for ramp 1, linear in between."""
    return (hold[0] + ramp * (target[0] - hold[0]), hold[1] + ramp * (target[1] - hold[1]),
            hold[2] + ramp * (target[2] - hold[2]))


class Controller:
    def __init__(self, device: DeviceParams | None = None, gains: Gains | None = None, fit: Fit | None = None,
                 gait: GaitParams | None = None, mode: str = "position") -> None:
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
        # torque mode keeps the drums where the ankle stays within its range (anti-windup of Eq. 4)
        g, d0, dev = self.device.drum_per_digit, self.digit0_deg, self.device
        lo_pose = ankle_to_digits(-dev.ankle_range_deg, self.fit, dev)
        hi_pose = ankle_to_digits(dev.ankle_range_deg, self.fit, dev)
        room = [self.gains.k_c_deg_per_nm * t for t in dev.digit_torque_max_nm]
        self._torque_mode_drum_bounds = tuple(
            (g * (min(lo_pose[i], hi_pose[i]) - d0[i]) - 1.0, g * (max(lo_pose[i], hi_pose[i]) - d0[i]) + room[i])
            for i in range(3))
        self._beta_h, self._beta_t = neutral_digit_angles_deg(self.fit.height_m, dev.heel_length_m, dev.toe_length_m)
        self._half_offset = 0.5 * self.fit.toe_offset_deg
        self._ankle_sat_msg = f"ankle command held at ±{dev.ankle_range_deg:g}°"
        self._lh, self._lt = dev.heel_length_m, dev.toe_length_m
        # plain floats for the hot path (attribute chains cost more than the arithmetic)
        self._alpha, self._ankle_range_deg = self.gains.alpha, dev.ankle_range_deg
        gn = self.gains
        self._drum_per_digit, self._k_c, self._k_t = g, gn.k_c_deg_per_nm, gn.k_t
        self._k_s, self._k_a, self._k_p, self._k_w = gn.k_s_nm_per_deg, gn.k_a_nm_per_deg, gn.k_p_deg_s_per_nm, gn.k_w_nm_per_deg
        self._toe_max_nm, self._heel_min_nm = dev.toe_torque_max_nm, -dev.heel_torque_max_nm
        self._ref = 0.0
        self.set_mode(mode)
        self.haptics_on = False
        self.ilc_on = False
        self.state = IDLE
        self.ramp = 0.0
        self._ramp_t0 = 0.0
        self._hold: Triple = _ZERO3
        self._have_hold = False
        """The drums' pose at the start of the ramp in, captured from the first sample (`_hold`)."""
        self._prev_motor: Triple = _ZERO3
        self._have_prev_motor = False
        """The last drum command (`_prev_motor`), set from the first sample before any command."""
        self._prev_wrist = 0.0
        self._tau_f: list[float] = [0.0, 0.0, 0.0]
        self._filt = 1.0 - math.exp(-2.0 * math.pi * 40.0 * self.dt_s)  # 40 Hz low-pass on the gauges
        self._late_s = 0.0
        self._estopped = False
        self._delay_s = self.gains.ilc_delay_s

    # ---------------------------------------------------------------- switches
    def set_mode(self, mode: str) -> None:
        if mode not in ALL_MODES:
            raise ValueError(f"mode must be one of {ALL_MODES}, got {mode!r}")
        self.mode = mode
        self._bench = mode in bt.BENCHTOP_MODES

    def set_reference(self, value: float) -> None:
        """The benchtop test's input for the next `step` (units per test: `benchtop.REFERENCE_UNITS`);
        ignored by the walking modes."""
        self._ref = value

    def set_haptics(self, on: bool) -> None:
        self.haptics_on = bool(on)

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
        self.safety.report(t_s, "ramp_in", f"ramping in over {self.gains.ramp_s:g} s")

    def stop(self, t_s: float, reason: str = "stop") -> None:
        """Soft ramp out to the passive hold (end of trial, abort)."""
        if self.state in (RAMP_IN, RUNNING):
            self.state = RAMP_OUT
            self._ramp_t0 = t_s - (1.0 - self.ramp) * self.gains.ramp_s
            self.safety.report(t_s, "ramp_out", reason)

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
        return self.state in (STOPPED, SAFE)

    # ---------------------------------------------------------------- the tick
    def step(self, t_s: float, s: SensorSample) -> ControlOutput:
        safety = self.safety
        fault = safety.check_sensors(s)
        if fault is None and self._late_s:
            fault = safety.check_lateness(self._late_s)
            self._late_s = 0.0
        if not self._have_prev_motor:
            self._prev_motor = s.motor_angle_deg if fault is None else _ZERO3
            self._have_prev_motor = True
        if fault is not None:
            if self.state != SAFE:
                self.state = SAFE
                safety.report(t_s, fault[0], fault[1])
                safety.report(t_s, "safe_state", f"safe state after {fault[0]}")
            return self._hold_command(t_s, None)

        dq = s.digit_torque_nm
        hs = self.gait.update(t_s, dq[0], dq[0] + dq[1] + dq[2])
        if hs:
            if self.ilc_on and self.state == RUNNING:
                self.ilc.end_stride()
            else:
                self.ilc.discard_stride()
        f, tf = self._filt, self._tau_f
        tf[0] += f * (dq[0] - tf[0])
        tf[1] += f * (dq[1] - tf[1])
        tf[2] += f * (dq[2] - tf[2])

        state = self.state
        if state in (IDLE, STOPPED, SAFE):
            return self._hold_command(t_s, s, hs)
        if not self._have_hold:
            self._hold = s.motor_angle_deg
            self._have_hold = True
        ramp = 1.0 if state == RUNNING else self._update_ramp(t_s)
        if self.state == STOPPED:
            return self._hold_command(t_s, s, hs)
        ankle = sole_angle_deg(s.digit_angle_deg, self._lh, self._lt)
        if self._bench:
            return self._benchtop_step(t_s, s, hs, ramp, ankle)
        if self.mode == "position":
            return self._position_step(t_s, s, hs, ramp, ankle)
        return self._torque_step(t_s, s, hs, ramp, ankle)

    def _update_ramp(self, t_s: float) -> float:
        x = (t_s - self._ramp_t0) / self.gains.ramp_s
        if self.state == RAMP_IN:
            if x >= 1.0:
                x = 1.0
                self.state = RUNNING
            self.ramp = x if x > 0.0 else 0.0
        elif self.state == RAMP_OUT:
            r = 1.0 - x
            if r <= 0.0:
                r = 0.0
                self.state = STOPPED
                self._prev_wrist = 0.0
            self.ramp = r
        else:
            self.ramp = 1.0
        return self.ramp

    def _position_step(self, t_s: float, s: SensorSample, hs: bool, ramp: float, ankle: float) -> ControlOutput:
        """Position control with torque feedback: Eq. 1 per digit, Eq. 2 at the wrist."""
        raw = self._alpha * s.wrist_angle_deg
        lim = self._ankle_range_deg
        ankle_des = lim if raw > lim else (-lim if raw < -lim else raw)
        if ankle_des != raw or self.safety._active:
            self.safety.note_clamp(t_s, "ankle_sat", ankle_des != raw, self._ankle_sat_msg)
        bt, half = self._beta_t - ankle_des, self._half_offset
        digit_des = (self._beta_h + ankle_des, bt + half, bt - half)  # closed form of ankle_to_digits
        gait = self.gait
        phase = gait.gait_pct(t_s)
        if self.ilc_on and self.state == RUNNING:
            da = s.digit_angle_deg
            self.ilc.record(phase, (digit_des[0] - da[0], digit_des[1] - da[1], digit_des[2] - da[2]))
            corr = self.ilc.correction_deg(phase + 100.0 * self._delay_s / gait.stride_s)
        else:
            corr = _ZERO3
        tf = self._tau_f
        motor = motor_command_eq1(digit_des, self.digit0_deg, self._drum_per_digit, self._k_c,
                                  (tf[0], tf[1], tf[2]), corr)
        if ramp < 1.0:
            motor = _blend(self._hold, motor, ramp)
        wrist_cmd = wrist_torque_eq2(self._k_t, tf[1] + tf[2] - tf[0]) * ramp if self.haptics_on else 0.0
        return self._finish(t_s, s, hs, motor, wrist_cmd, ankle, ankle_des, _NAN, digit_des, _NAN3, phase)

    def _torque_step(self, t_s: float, s: SensorSample, hs: bool, ramp: float, ankle: float) -> ControlOutput:
        """Torque control with a virtual spring: Eq. 3 and 4 in stance, Eq. 5 at the wrist."""
        wrist = s.wrist_angle_deg
        gait = self.gait
        phase = gait.gait_pct(t_s)
        if gait.in_stance:
            raw = ankle_torque_eq3(self._k_s, self._k_a, ankle, wrist) * ramp
            hi, lo = self._toe_max_nm, self._heel_min_nm
            tau_des = hi if raw > hi else (lo if raw < lo else raw)
            if tau_des != raw or self.safety._active:
                self.safety.note_clamp(t_s, "ankle_torque_sat", tau_des != raw, "ankle torque command at device limit")
            digit_tau_des = digit_torques_from_ankle(tau_des)
            v = motor_velocity_eq4(self._k_p, digit_tau_des, s.digit_torque_nm)
            p, dt = self._prev_motor, self.dt_s
            (lo0, hi0), (lo1, hi1), (lo2, hi2) = self._torque_mode_drum_bounds
            m0, m1, m2 = p[0] + v[0] * dt, p[1] + v[1] * dt, p[2] + v[2] * dt
            motor = (lo0 if m0 < lo0 else (hi0 if m0 > hi0 else m0),
                     lo1 if m1 < lo1 else (hi1 if m1 > hi1 else m1),
                     lo2 if m2 < lo2 else (hi2 if m2 > hi2 else m2))
            digit_des = _NAN3
        else:
            # swing: back to the neutral pose (Eq. 1 without learning), blended in by the ramp
            tau_des = 0.0
            digit_tau_des = _ZERO3
            digit_des = self.digit0_deg
            tf = self._tau_f
            target = motor_command_eq1(digit_des, digit_des, self._drum_per_digit, self._k_c,
                                       (tf[0], tf[1], tf[2]), _ZERO3)
            if ramp < 1.0:
                target = _blend(self._hold, target, ramp)
            motor = target
        wrist_cmd = wrist_torque_eq5(self._k_w, wrist) * ramp if self.haptics_on else 0.0
        return self._finish(t_s, s, hs, motor, wrist_cmd, ankle, _NAN, tau_des, digit_des, digit_tau_des, phase)

    def _benchtop_step(self, t_s: float, s: SensorSample, hs: bool, ramp: float, ankle: float) -> ControlOutput:
        """The benchtop tests (app/core/benchtop.py): the reference replaces the wrist as the input.

        ankle_torque_response: Eq. 4 per digit, every digit's desired torque the reference (≥ 0, at most
        the digit's limit), ramped in like torque mode. Every other test: the position chain of Eq. 1
        without learning to the reference angle (position test) or the neutral pose; at the wrist the
        open-loop reference (F/T test), Eq. 5 (static test) or nothing."""
        mode, ref = self.mode, self._ref
        phase = self.gait.gait_pct(t_s)
        if mode == bt.ANKLE_TORQUE_RESPONSE:
            raw = ref * ramp
            tau = tuple(0.0 if raw < 0.0 else (m if raw > m else raw) for m in self.device.digit_torque_max_nm)
            if tau[0] != raw or tau[1] != raw or self.safety._active:
                self.safety.note_clamp(t_s, "digit_torque_sat", tau[0] != raw or tau[1] != raw,
                                       "benchtop digit torque command held at 0 … the digit's limit")
            digit_tau_des: Triple = (tau[0], tau[1], tau[2])
            v = motor_velocity_eq4(self._k_p, digit_tau_des, s.digit_torque_nm)
            p, dt = self._prev_motor, self.dt_s
            drums = tuple(min(max(p[i] + v[i] * dt, lo), hi)
                          for i, (lo, hi) in enumerate(self._torque_mode_drum_bounds))
            return self._finish(t_s, s, hs, (drums[0], drums[1], drums[2]), 0.0, ankle, _NAN,
                                ankle_torque_from_digits(digit_tau_des), _NAN3, digit_tau_des, phase)
        raw = bt.ankle_reference_deg(mode, ref)
        lim = self._ankle_range_deg
        ankle_des = lim if raw > lim else (-lim if raw < -lim else raw)
        if ankle_des != raw or self.safety._active:
            self.safety.note_clamp(t_s, "ankle_sat", ankle_des != raw, self._ankle_sat_msg)
        bt_deg, half = self._beta_t - ankle_des, self._half_offset
        digit_des = (self._beta_h + ankle_des, bt_deg + half, bt_deg - half)
        tf = self._tau_f
        motor = motor_command_eq1(digit_des, self.digit0_deg, self._drum_per_digit, self._k_c,
                                  (tf[0], tf[1], tf[2]), _ZERO3)
        if ramp < 1.0:
            motor = _blend(self._hold, motor, ramp)
        if mode == bt.WRIST_TORQUE_RESPONSE:
            wrist_cmd = bt.wrist_open_loop_nm(ref) * ramp
        elif mode == bt.WRIST_STATIC_TORQUE:
            wrist_cmd = wrist_torque_eq5(self._k_w, s.wrist_angle_deg) * ramp
        else:
            wrist_cmd = 0.0
        return self._finish(t_s, s, hs, motor, wrist_cmd, ankle, ankle_des, _NAN, digit_des, _NAN3, phase)

    def _finish(self, t_s: float, s: SensorSample, hs: bool, motor: Triple, wrist_cmd: float, ankle: float,
                ankle_des: float, tau_des: float, digit_des: Triple, digit_tau_des: Triple,
                phase: float) -> ControlOutput:
        """Safety limits on the (already ramped) commands, then the control output."""
        safety = self.safety
        motor = safety.limit_motors(t_s, motor, self._prev_motor)
        wrist = safety.limit_wrist(t_s, wrist_cmd, self._prev_wrist)
        self._prev_motor = motor
        self._prev_wrist = wrist
        gait = self.gait
        dq = s.digit_torque_nm
        return ControlOutput(
            t_s, RigCommand(wrist, motor, True), ankle_des, tau_des, ankle, dq[1] + dq[2] - dq[0],
            digit_des, digit_tau_des, phase, gait.stance_pct(t_s), gait.in_stance, hs,
            self.ilc_on, self.haptics_on, False, self.ramp)

    def _hold_command(self, t_s: float, s: SensorSample | None, hs: bool = False) -> ControlOutput:
        """The safe/passive hold: wrist torque 0, drums where they were last commanded."""
        self._prev_wrist = 0.0
        motor = self._prev_motor
        if s is not None:
            ankle = digits_to_ankle(s.digit_angle_deg, self.device)
            torque = ankle_torque_from_digits(s.digit_torque_nm)
        else:
            ankle = torque = _NAN
        gait = self.gait
        return ControlOutput(
            t_s, RigCommand(0.0, motor, not self._estopped), _NAN, _NAN, ankle, torque, _NAN3, _NAN3,
            gait.gait_pct(t_s), gait.stance_pct(t_s), gait.in_stance, hs,
            self.ilc_on, self.haptics_on, True, 0.0)
