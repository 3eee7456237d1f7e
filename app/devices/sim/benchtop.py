"""The simulated benchtop rigs (paper Sec. IV): what holds or loads the devices in each benchtop test.

One `BenchtopRigs` per SimBackend; `configure(mode)` mounts the devices for a test and returns the
ground the prosthesis model (prosthesis.py) sees; per tick the backend passes the test's reference
(`set_reference`), takes the digits' ground row for the prosthesis step (`before_step`, `ground`:
loads S, nominal angles ψ_n, contact, as loads.py), then advances the rig (`step`) and reads what the
sensors see (`digit_deg` in mid-air, `wrist_rad`) and the rig's own measurement (`measured_nm`).
Parameters: benchtop_params.py.

ankle_torque_response — rigid frame: every digit's tip clamped; ground stiffness K_g = the clamped
    digit's bending (`frame_stiffness_nm_per_deg`), no load cap, nominal pose the calibration pose.
    The cable and the frame are springs in series (prosthesis.py solves it, Bowden friction included).
ankle_torque_accuracy — known torques: the test's value applied at every digit tip as a dead load
    (K_g = 0: the weight does not depend on the digit's small deflection), changed over
    `load_change_s`; the controller holds the neutral pose. Measured: the applied torque.
ankle_position_response — mid-air: no ground. Each digit is a bar of inertia J = m·L²/3 on its
    pivot, pulled toward +ψ (tip down) by the cable k·(p − ψ) (slack when p < ψ: a cable cannot
    push) and by its weight m·g·(L/2)·cos ψ, lifted by a return spring τ_r0 + k_r·(ψ − ψ0), damped
    with ratio ζ; p is the cable's drive point after the conduit friction (prosthesis.py). With the
    default cable the mode is at 140 Hz (toe) and 300 Hz (heel), far above the test; a softer cable
    brings it down and lowers the position bandwidth.
wrist_static_torque — hanging masses: the wrist base (no hand) under the exoskeleton's torque, a
    signed mass m (positive: the device upright, the mass pulls into flexion) at lever r:
    τ_g = −m·g·r·cos θ, hung over `mass_change_s`; J = rotor·27² + exoskeleton + |m|·r²·cos²θ; Coulomb
    friction of the motor (×27), viscous bearing damping, the torque-constant error and the capstan's
    torque ripple, as wrist.py.
    Measured: the torque the exoskeleton must supply to hold the mass, m·g·r·cos θ (the paper's known
    torque, angle-compensated).
wrist_torque_response — F/T sensor rig: the main frame grounded, the hand base held by the Nano17 at
    the joint opposite the capstan. Rotor (×27²) and sector/base inertia J on the series stiffness K of
    capstan cable, printed hand base and sensor, with the base's material damping c:
    J·θ̈ = τ_exo − K·θ − (c + b)·θ̇ − τ_c·sign(θ̇); the sensor reads K·θ + c·θ̇ (+ its noise, counts).
    The resonance sqrt(K/J) (≈ 32 Hz) is why the magnitude rises toward 10 Hz (the paper's Fig. 5B).
In the ankle tests the wrist sits unloaded on the bench; in the wrist tests the prosthesis hangs in
mid-air (its quasi-static model).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from math import cos, sin

from app.core import benchtop as bt
from app.core.params import DeviceParams
from app.core.samples import Triple
from app.devices.sim.benchtop_params import BenchtopSimParams
from app.devices.sim.params import ProsthesisSimParams, WristSimParams
from app.devices.sim.sensors import NormalStream

_RAD = math.pi / 180.0
_DEG = 180.0 / math.pi
_INF3 = (math.inf, math.inf, math.inf)
_ZERO3: Triple = (0.0, 0.0, 0.0)
_ALL = (True, True, True)
_NONE = (False, False, False)


def _raised_cosine(x: float) -> float:
    """0 → 1 smoothly over x ∈ [0, 1]."""
    return 1.0 if x >= 1.0 else (0.0 if x <= 0.0 else 0.5 - 0.5 * cos(math.pi * x))


def _oscillator_step(stiffness: float, damping: float, inertia: float, dt_s: float) -> tuple[float, ...]:
    """Exact transition (f11, f12, f21, f22) over dt of J·ẍ + c·ẋ + K·x = 0 (underdamped)."""
    wn = math.sqrt(stiffness / inertia)
    zeta = damping / (2.0 * inertia * wn)
    if zeta >= 1.0:
        raise ValueError("the mid-air digit mode must be underdamped (lower midair_damping_ratio)")
    wd = wn * math.sqrt(1.0 - zeta * zeta)
    e, c, s = math.exp(-zeta * wn * dt_s), cos(wd * dt_s), sin(wd * dt_s)
    a = zeta * wn / wd
    return (e * (c + a * s), e * s / wd, -e * wn * wn / wd * s, e * (c - a * s))


class _Ramp:
    """A load that moves from its current value to a new target over `duration_s` (raised cosine)."""

    def __init__(self, duration_s: float) -> None:
        self.duration_s = duration_s
        self.value = self.start = self.target = 0.0
        self._t0 = 0.0

    def set_target(self, t_s: float, target: float) -> None:
        if target != self.target:
            self.start, self.target, self._t0 = self.value, target, t_s

    def advance(self, t_s: float) -> float:
        x = (t_s - self._t0) / self.duration_s if self.duration_s > 0 else 1.0
        self.value = self.start + (self.target - self.start) * _raised_cosine(x)
        return self.value


class BenchtopRigs:
    """Every benchtop rig of the simulated lab; one test mounted at a time (`configure`)."""

    def __init__(self, params: BenchtopSimParams, prosthesis: ProsthesisSimParams, wrist: WristSimParams,
                 device: DeviceParams, digit0_deg: Triple, noise: NormalStream) -> None:
        self.params = params
        self._dt = device.dt_s
        self._device = device
        self._digit0 = digit0_deg
        self._frame_kg = params.frame_stiffness_nm_per_deg(device)
        self._mu_beta = prosthesis.bowden_capstan_mu_beta
        """On the bench the conduits lie in their fixed routing (no leg bends them)."""
        # mid-air digits (radians inside)
        self._k_cable = prosthesis.digit_stiffness_nm_per_deg(device) * _DEG  # N·m/rad
        self._j = params.digit_inertia_kg_m2(device)
        masses = (params.heel_digit_mass_kg, params.toe_digit_mass_kg, params.toe_digit_mass_kg)
        lengths = (device.heel_length_m, device.toe_length_m, device.toe_length_m)
        self._weight_nm = tuple(m * params.gravity_m_s2 * 0.5 * L for m, L in zip(masses, lengths, strict=True))
        self._c_digit = tuple(2.0 * params.midair_damping_ratio * math.sqrt(self._k_cable * j) for j in self._j)
        self._k_return = params.return_spring_stiffness_nm_per_deg * _DEG
        self._psi_lo, self._psi_hi = device.digit_angle_min_deg * _RAD, device.digit_angle_max_deg * _RAD
        self._psi0 = tuple(d * _RAD for d in digit0_deg)
        self._phi = tuple(_oscillator_step(self._k_cable + self._k_return, c, j, self._dt)
                          for c, j in zip(self._c_digit, self._j, strict=True))
        # wrist rigs
        ratio = device.capstan_ratio
        self._ratio = ratio
        self._j_wrist = wrist.motor_rotor_inertia_kg_m2 * ratio ** 2 + wrist.exo_inertia_kg_m2
        self._coulomb_nm = wrist.motor_friction_nm * ratio
        self._b_wrist = wrist.joint_viscous_nm_s_per_rad
        self._ripple = wrist.torque_ripple_fraction
        self._gain = 1.0 + wrist.torque_constant_error
        self._tmax = device.wrist_torque_max_nm
        self._range_rad = device.wrist_range_deg * _RAD
        self._k_ft = params.ft_chain_stiffness_nm_per_rad(device)
        self._c_ft = params.structure_loss_factor * math.sqrt(self._k_ft * self._j_wrist)  # ζ = η/2
        self._ft_noise = noise.floats(params.ft_noise_sd_nm)
        self.mode = ""
        self.configure("", digit0_deg)

    # ---------------------------------------------------------------- mounting
    def configure(self, mode: str, drive_deg: Sequence[float]) -> tuple[float, Triple]:
        """Mount the devices for `mode` (a fresh rig: loads off, wrist at rest); returns the prosthesis
        model's ground (K_g in N·m/°, per-digit load caps in N·m)."""
        self.mode = mode
        self._k = 0
        self.reference = 0.0
        self._load = _Ramp(self.params.load_change_s)
        self._mass = _Ramp(self.params.mass_change_s)
        self.measured_nm = math.nan
        self.theta_rad = self.omega_rad_s = 0.0
        self.tau_exo_nm = 0.0
        self.tau_human_nm = 0.0
        """No hand in the exoskeleton on the bench (for SimTruth)."""
        self.midair = mode == bt.ANKLE_POSITION_RESPONSE
        self.digit_deg: Triple = (drive_deg[0], drive_deg[1], drive_deg[2])
        self._psi = [d * _RAD for d in drive_deg]
        self._omega = [0.0, 0.0, 0.0]
        if self.midair:  # start at rest: the cable stretched by the return spring's preload less the weight
            self._psi = [self._equilibrium(i, drive_deg[i] * _RAD) for i in range(3)]
            self.digit_deg = (self._psi[0] * _DEG, self._psi[1] * _DEG, self._psi[2] * _DEG)
        if mode == bt.ANKLE_TORQUE_RESPONSE:
            self.ground = (_ZERO3, self._digit0, _ALL, self._mu_beta)
            return self._frame_kg, _INF3
        if mode == bt.ANKLE_TORQUE_ACCURACY:
            self.ground = (_ZERO3, self._digit0, _ALL, self._mu_beta)
            self.measured_nm = 0.0
            return 0.0, _INF3
        self.ground = (_ZERO3, self._digit0, _NONE, self._mu_beta)
        if mode == bt.WRIST_STATIC_TORQUE or mode == bt.WRIST_TORQUE_RESPONSE:
            self.measured_nm = 0.0
        return 0.0, _INF3

    def set_reference(self, value: float) -> None:
        self.reference = value

    # ---------------------------------------------------------------- per tick
    def before_step(self) -> None:
        """Loads for the coming tick: the known torque (accuracy test) ramps toward the reference."""
        if self.mode == bt.ANKLE_TORQUE_ACCURACY:
            t = self._k * self._dt
            self._load.set_target(t, self.reference)
            tau = self._load.advance(t)
            if tau != self.measured_nm:
                self.ground = ((tau, tau, tau), self._digit0, _ALL, self._mu_beta)
            self.measured_nm = tau

    def step(self, drive_deg: Sequence[float], wrist_cmd_nm: float) -> None:
        """Advance the rig one tick (after the prosthesis' own step has moved the drums and drive points)."""
        self._k += 1
        if self.midair:
            self._step_digits(drive_deg)
        if self.mode == bt.WRIST_TORQUE_RESPONSE:
            self._step_ft(wrist_cmd_nm)
        else:
            self._step_hanging(wrist_cmd_nm)

    # ---------------------------------------------------------------- mid-air digits
    def _equilibrium(self, i: int, p_rad: float) -> float:
        """ψ where cable, weight and return spring balance for a drive point p (taut cable)."""
        psi = p_rad
        for _ in range(20):  # fixed point: the cable stretch is small
            lift = self.params.return_spring_preload_nm + self._k_return * (psi - self._psi0[i])
            stretch = (lift - self._weight_nm[i] * cos(psi)) / self._k_cable
            psi = p_rad - max(stretch, 0.0)
        return psi

    def _step_digits(self, drive_deg: Sequence[float]) -> None:
        """One tick of the three mid-air digits. With the cable taut the digit is a linear oscillator
        about ψ_eq = (k·p + weight·cos ψ − τ_r0 + k_r·ψ0)/(k + k_r) (the weight's cos ψ held over the
        tick), stepped exactly (`_phi`); if the cable would go slack or a hard stop is reached, the tick
        is integrated in substeps with the nonlinear forces instead."""
        k, kr, pre = self._k_cable, self._k_return, self.params.return_spring_preload_nm
        for i in range(3):
            p = drive_deg[i] * _RAD
            psi, w = self._psi[i], self._omega[i]
            weight = self._weight_nm[i]
            eq = (k * p + weight * cos(psi) - pre + kr * self._psi0[i]) / (k + kr)
            f11, f12, f21, f22 = self._phi[i]
            x = psi - eq
            x, w2 = f11 * x + f12 * w, f21 * x + f22 * w
            psi2 = eq + x
            if p - psi2 <= 0.0 or p - psi <= 0.0 or not self._psi_lo <= psi2 <= self._psi_hi:
                psi2, w2 = self._substeps(i, p, psi, w)
            self._psi[i], self._omega[i] = psi2, w2
        self.digit_deg = (self._psi[0] * _DEG, self._psi[1] * _DEG, self._psi[2] * _DEG)

    def _substeps(self, i: int, p: float, psi: float, w: float) -> tuple[float, float]:
        """The tick in `midair_substeps` semi-implicit steps: slack cable, hard stops."""
        n = self.params.midair_substeps
        h = self._dt / n
        k, kr, pre = self._k_cable, self._k_return, self.params.return_spring_preload_nm
        inv_j, c, weight, psi0 = 1.0 / self._j[i], self._c_digit[i], self._weight_nm[i], self._psi0[i]
        lo, hi = self._psi_lo, self._psi_hi
        for _ in range(n):
            stretch = p - psi
            cable = k * stretch if stretch > 0.0 else 0.0
            torque = cable + weight * cos(psi) - pre - kr * (psi - psi0)
            w = (w + h * inv_j * torque) / (1.0 + h * inv_j * c)  # damping implicit
            psi += h * w
            if psi < lo or psi > hi:
                psi, w = (lo if psi < lo else hi), 0.0
        return psi, w

    # ---------------------------------------------------------------- wrist rigs
    def _exo_torque(self, cmd_nm: float) -> float:
        tc = cmd_nm if cmd_nm - cmd_nm == 0.0 else 0.0  # NaN/inf: the amplifier is off
        tc = self._tmax if tc > self._tmax else (-self._tmax if tc < -self._tmax else tc)
        return self._gain * tc * (1.0 + self._ripple * sin(self._ratio * self.theta_rad))

    def _coulomb(self, v: float, dv: float) -> float:
        """Implicit stick–slip: friction stops the joint rather than reversing it."""
        if v > dv:
            return v - dv
        if v < -dv:
            return v + dv
        return 0.0

    def _step_hanging(self, cmd_nm: float) -> None:
        p = self.params
        t = self._k * self._dt
        if self.mode == bt.WRIST_STATIC_TORQUE:
            self._mass.set_target(t, self.reference)
        elif cmd_nm == 0.0 and self.omega_rad_s == 0.0 and self._mass.value == 0.0:
            return  # the unloaded wrist at rest on the bench during an ankle test stays at rest
        m = self._mass.advance(t)
        tau_exo = self.tau_exo_nm = self._exo_torque(cmd_nm)
        n = p.wrist_substeps
        h = self._dt / n
        th, w = self.theta_rad, self.omega_rad_s
        r, g = p.mass_lever_m, p.gravity_m_s2
        for _ in range(n):
            c = cos(th)
            j = self._j_wrist + abs(m) * r * r * c * c
            tau = tau_exo - m * g * r * c
            den = 1.0 + h * self._b_wrist / j
            w = self._coulomb((w + h * tau / j) / den, self._coulomb_nm * h / j / den)
            th += h * w
            if th > self._range_rad or th < -self._range_rad:
                th, w = (self._range_rad if th > 0 else -self._range_rad), 0.0
        self.theta_rad, self.omega_rad_s = th, w
        if self.mode == bt.WRIST_STATIC_TORQUE:
            self.measured_nm = m * g * r * cos(th)

    def _step_ft(self, cmd_nm: float) -> None:
        p = self.params
        tau_exo = self.tau_exo_nm = self._exo_torque(cmd_nm)
        n = p.wrist_substeps
        h = self._dt / n
        th, w = self.theta_rad, self.omega_rad_s
        k, c, j = self._k_ft, self._c_ft, self._j_wrist
        den = 1.0 + h * (c + self._b_wrist) / j
        dv = self._coulomb_nm * h / j / den
        for _ in range(n):
            w = self._coulomb((w + h * (tau_exo - k * th) / j) / den, dv)
            th += h * w
        self.theta_rad, self.omega_rad_s = th, w
        q = p.ft_resolution_nm
        self.measured_nm = q * math.floor((k * th + c * w + next(self._ft_noise)) / q + 0.5)

    @property
    def wrist_rad(self) -> float:
        return self.theta_rad
