"""The wrist exoskeleton joint with the participant's hand in it.

    J·θ̈ = τ_exo + τ_human − b·θ̇ − τ_c·sign(θ̇)

J = hand + exoskeleton + RE-25 rotor × 27² (WristSimParams.joint_inertia_kg_m2);
τ_exo = (1 + e)·sat(τ_cmd, ±wrist_torque_max_nm)·(1 + r·sin(27·θ)), the commanded joint torque
through the capstan with the motor's torque-constant error e and a once-per-motor-revolution ripple r; a NaN/inf command gives no torque (amplifier off);
τ_c = motor Coulomb friction × 27 (reflected through the capstan); b = device viscous damping;
τ_human from participant.py (impedance around the participant's intent).

Integration per 1 ms tick, semi-implicit Euler: both dampings (b and the participant's B_h) are
implicit, the Coulomb friction is an implicit stick–slip step (it stops the joint rather than
reversing it), stiffness explicit (K_h·dt²/J ≈ 0.004, far inside the stability limit). The joint
stops at ±wrist_range_deg.
"""

from __future__ import annotations

import math
from math import sin

from app.core.params import DeviceParams
from app.devices.sim.params import WristSimParams
from app.devices.sim.participant import Participant


class WristExoskeleton:
    """Joint state (radians) and the torques of the last tick, all public and read-only."""

    def __init__(self, params: WristSimParams, device: DeviceParams) -> None:
        self.inertia_kg_m2 = params.joint_inertia_kg_m2(device)
        self._dt = device.dt_s
        self._dt_j = device.dt_s / self.inertia_kg_m2
        self._ratio = device.capstan_ratio
        self._tmax = device.wrist_torque_max_nm
        self._ripple = params.torque_ripple_fraction
        self._gain = 1.0 + params.torque_constant_error
        self._coulomb = params.motor_friction_nm * device.capstan_ratio
        self._b = params.joint_viscous_nm_s_per_rad
        self._kh = params.human_stiffness_nm_per_rad
        self._bh = params.human_damping_nm_s_per_rad
        self._hmax = params.human_torque_max_nm
        self._range = device.wrist_range_deg * math.pi / 180.0
        self.range_rad = self._range
        """The joint's stops, ±range_rad."""
        # the implicit step's denominators 1 + dt/J·(damping) and Coulomb steps dt/J·τ_c / den, for the
        # participant's torque within its limit (damping b + B_h) and saturated (damping b)
        self._nhmax = -self._hmax
        self._den_free = 1.0 + self._dt_j * (self._bh + self._b)
        self._dv_free = self._coulomb * self._dt_j / self._den_free
        self._den_sat = 1.0 + self._dt_j * self._b
        self._dv_sat = self._coulomb * self._dt_j / self._den_sat
        self.theta_rad = 0.0
        self.omega_rad_s = 0.0
        self.tau_exo_nm = 0.0
        self._drive = 0.0
        """The participant's torque, less its damping when not saturated (tau_human_nm)."""
        self._saturated = False

    def step(self, tau_cmd_nm: float, person: Participant) -> None:
        """Advance one tick under the held torque command, with the participant's torque of this tick
        (call `person.step()` first)."""
        tc = tau_cmd_nm
        if tc - tc != 0.0:
            tc = 0.0
        tmax = self._tmax
        if tc > tmax:
            tc = tmax
        elif tc < -tmax:
            tc = -tmax
        th = self.theta_rad
        w = self.omega_rad_s
        tau_exo = self._gain * tc * (1.0 + self._ripple * sin(self._ratio * th))
        bh = self._bh
        # human: feed-forward + stiffness about the intent + damping about the planned velocity
        h_explicit = person.tau_ff_nm + self._kh * (person.intent_rad - th) + bh * person.omega_d_rad_s
        h_now = h_explicit - bh * w
        hmax = self._hmax
        dt_j = self._dt_j
        if h_now <= hmax and h_now >= self._nhmax:  # both dampings implicit
            drive = h_explicit
            v = (w + dt_j * (tau_exo + drive)) / self._den_free
            dv = self._dv_free
            saturated = False
        else:  # at the participant's strongest the torque is a constant
            drive = hmax if h_now > hmax else -hmax
            v = (w + dt_j * (tau_exo + drive)) / self._den_sat
            dv = self._dv_sat
            saturated = True
        if v > dv:
            v -= dv
        elif v < -dv:
            v += dv
        else:
            v = 0.0
        th2 = th + self._dt * v
        r = self._range
        if th2 > r:
            th2 = r
            v = 0.0
        elif th2 < -r:
            th2 = -r
            v = 0.0
        self.theta_rad = th2
        self.omega_rad_s = v
        self.tau_exo_nm = tau_exo
        self._drive = drive
        self._saturated = saturated

    @property
    def tau_human_nm(self) -> float:
        """The participant's torque of the last tick (its damping with the velocity the tick ended at)."""
        return self._drive if self._saturated else self._drive - self._bh * self.omega_rad_s
