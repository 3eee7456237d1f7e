"""The simulated participant: a person who sees the screen, corrects what they see, learns, and feels.

The participant drives the wrist with impedance control around an aim θ_d (the equilibrium-
trajectory view of the arm):

    τ_human = τ_ff + K_h·(θ_d + n − θ) − B_h·(θ̇ − θ̇_d),     |τ_human| ≤ human_torque_max_nm

- The screen: a new frame every 1/display_frame_rate_hz (held between refreshes), seen
  visual_delay_s later (target and wrist trace alike).
- The aim mixes anticipation and chasing: aim = w·target(t − lag) + (1 − w)·seen target + c.
  w (`skill`) is the fraction of the periodic target the person anticipates; the rest chases the
  delayed view. c integrates the error seen on the screen (gain visual_feedback_gain_per_s, leak
  visual_feedback_leak_s): the visual correction.
- Learning: while walking, dw/dt = ff_learning_rate_per_s·(1 − w), from w = ff_initial_skill_fraction
  when naive. `skill` and the walking practice are carried from trial to trial (one instance is one
  person for a session) and from session to session (`learned_state` / `restore_learned_state`).
- Feeling: the felt exoskeleton torque (haptics, or torque control's virtual spring) is countered in
  feed-forward by the fraction haptic_use() = haptic_use_max_fraction·(w − w0)/(1 − w0): nothing when
  naive, so it deflects the wrist by about τ/K_h; the learned part is anticipated.
- n: colored motor noise, an Ornstein–Uhlenbeck process (SD motor_noise_sd_deg, time constant
  motor_noise_tau_s), its innovations scaled by 1 + motor_noise_speed_gain_s_per_deg·|θ̇_d|
  (signal-dependent noise).
- τ_ff = g·J·θ̈_d, smoothed by muscle activation (activation_tau_s): the internal model of the hand +
  device inertia (g = internal_model_gain), plus the learned haptic counter-torque.
θ̇_d is clipped to the fastest voluntary wrist speed so a jump of the target gives a fast, finite move.
"""

from __future__ import annotations

import math
from collections import deque

from app.core.params import DeviceParams
from app.devices.sim.params import WristSimParams
from app.devices.sim.sensors import NormalStream

_RAD = math.pi / 180.0


class Participant:
    """The intent generator. `show_target` each tick, then `step` once per tick before the wrist.

    One instance is one person for a whole session: its learned anticipation `skill` is carried from
    trial to trial (the backend keeps it), and grows only while walking (`set_walking`).
    """

    def __init__(self, params: WristSimParams, device: DeviceParams, joint_inertia_kg_m2: float,
                 noise: NormalStream) -> None:
        dt = device.dt_s
        self._dt = dt
        self._inv_dt = 1.0 / dt
        lag = max(0, round(params.reaction_lag_s / dt))
        self._shown = deque([0.0] * lag)
        """The targets shown over the last `lag` ticks, oldest first (a blank screen before)."""
        delay = max(1, round(params.visual_delay_s / dt))
        self._seen_target: deque[float] = deque([0.0] * delay)
        self._seen_wrist: deque[float] = deque([0.0] * delay)
        """What the screen showed `visual_delay_s` ago, oldest first: the view a correction acts on."""
        self._frame_ticks = max(1, round(1.0 / (params.display_frame_rate_hz * dt)))
        self._frame_count = 0
        self._frame_target = 0.0
        self._frame_wrist = 0.0
        """The screen's current frame (held between refreshes)."""
        self._fb_gain = params.visual_feedback_gain_per_s * dt
        self._fb_keep = 1.0 - dt / params.visual_feedback_leak_s
        self.correction_rad = 0.0
        """The aim's correction integrated from the error seen on the screen."""
        self._w0 = params.ff_initial_skill_fraction
        self._learn = params.ff_learning_rate_per_s * dt
        self.skill = 1.0 - (1.0 - self._w0) * math.exp(-params.ff_learning_rate_per_s
                                                      * params.prior_walking_practice_s)
        """w: the fraction of the target anticipated (learned while walking, carried across trials)."""
        self.walking_practice_s = params.prior_walking_practice_s
        """Walking-while-tracking practice so far (s), this session's and before (carried with `skill`)."""
        self._haptic_max = params.haptic_use_max_fraction
        self._walking = False
        a = math.exp(-dt / params.motor_noise_tau_s)
        self._ou_a = a
        self._noise = noise.floats(params.motor_noise_sd_deg * _RAD * math.sqrt(1.0 - a * a))
        """The OU process's innovations, b·n with b = σ·√(1 − a²)."""
        self._sdn = params.motor_noise_speed_gain_s_per_deg / _RAD
        self._ff_alpha = dt / (params.activation_tau_s + dt)
        self._j_ff = params.internal_model_gain * joint_inertia_kg_m2
        self._vmax = params.intent_speed_max_deg_s * _RAD
        self._range = device.wrist_range_deg * _RAD
        self._nvmax = -self._vmax
        self._nrange = -self._range
        self.target_rad = 0.0
        """What the screen shows now."""
        self.planned_rad = 0.0
        """θ_d: the aim (anticipated + seen target + correction) before motor noise."""
        self.noise_rad = 0.0
        self.intent_rad = 0.0
        """θ_d + n: the impedance's equilibrium angle this tick."""
        self.omega_d_rad_s = 0.0
        self.tau_ff_nm = 0.0
        self.tau_haptic_ff_nm = 0.0
        """The learned counter-torque to the felt haptic torque (part of tau_ff_nm)."""

    def show_target(self, wrist_target_deg: float) -> None:
        if wrist_target_deg - wrist_target_deg == 0.0:  # ignore NaN/inf: the screen keeps its last target
            self.target_rad = wrist_target_deg * _RAD

    def set_walking(self, walking: bool) -> None:
        """Whether this trial is walking: only then does the anticipation learn."""
        self._walking = walking

    def learned_state(self) -> dict[str, float]:
        """What this person has learned so far: carried to the next trial (same instance) and to the
        next session (`restore_learned_state`, through a participant-state file)."""
        return {"anticipation_skill": self.skill, "walking_practice_s": self.walking_practice_s}

    def restore_learned_state(self, state: dict[str, float]) -> None:
        """Continue from `learned_state()` of an earlier session of this participant."""
        w = float(state["anticipation_skill"])
        p = float(state["walking_practice_s"])
        if not (0.0 <= w <= 1.0) or not (p >= 0.0 and p < math.inf):
            raise ValueError(f"learned state: anticipation_skill must be within 0-1 and walking_practice_s >= 0, "
                             f"got {w!r}, {p!r}")
        self.skill = w
        self.walking_practice_s = p

    def haptic_use(self) -> float:
        """The fraction of the felt haptic torque counteracted now (0 when naive, max when fully trained)."""
        w0 = self._w0
        span = 1.0 - w0
        if span <= 0.0:
            return self._haptic_max
        f = (self.skill - w0) / span
        return self._haptic_max * (f if f > 0.0 else 0.0)

    def step(self, wrist_rad: float = 0.0, tau_haptic_nm: float = 0.0) -> None:
        """One tick: the screen (frame, delay), the aim, the noise. `wrist_rad`: the wrist angle the
        screen shows; `tau_haptic_nm`: the exoskeleton's torque on the hand last tick (felt)."""
        shown = self._shown
        shown.append(self.target_rad)
        lagged = shown.popleft()  # shown `lag` ticks ago (the current target when lag = 0)
        # the screen: a new frame every frame_ticks, seen visual_delay later
        c = self._frame_count + 1
        if c >= self._frame_ticks:
            c = 0
            self._frame_target = self.target_rad
            self._frame_wrist = wrist_rad
        self._frame_count = c
        st = self._seen_target
        sw = self._seen_wrist
        st.append(self._frame_target)
        sw.append(self._frame_wrist)
        seen_t = st.popleft()
        seen_w = sw.popleft()
        corr = self._fb_keep * self.correction_rad + self._fb_gain * (seen_t - seen_w)
        self.correction_rad = corr
        w = self.skill
        if self._walking:
            self.walking_practice_s += self._dt
            if self._learn > 0.0:
                w += self._learn * (1.0 - w)
                self.skill = w
        aim = w * lagged + (1.0 - w) * seen_t + corr
        # the plan follows the aim, at most at vmax (it chases a jump of the target)
        inv_dt = self._inv_dt
        planned = self.planned_rad
        v = (aim - planned) * inv_dt
        vmax = self._vmax
        if v > vmax:
            v = vmax
        elif v < self._nvmax:
            v = self._nvmax
        planned += v * self._dt
        acc = (v - self.omega_d_rad_s) * inv_dt
        ff = self.tau_ff_nm - self.tau_haptic_ff_nm
        ff = ff + self._ff_alpha * (self._j_ff * acc - ff)
        h = -self.haptic_use() * tau_haptic_nm
        self.tau_haptic_ff_nm = h
        self.tau_ff_nm = ff + h
        self.omega_d_rad_s = v
        self.planned_rad = planned
        speed = v if v > 0.0 else -v
        n = self._ou_a * self.noise_rad + next(self._noise) * (1.0 + self._sdn * speed)
        self.noise_rad = n
        x = planned + n
        r = self._range
        self.intent_rad = r if x > r else (self._nrange if x < self._nrange else x)
