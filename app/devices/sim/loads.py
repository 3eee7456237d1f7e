"""Ground loads on the digits for each posture: what the floor or treadmill does to the foot.

For each digit the loads model gives, per tick, a scheduled load S (N·m), a nominal digit angle ψ_n
(degrees) and whether the digit is in contact; the prosthesis model (prosthesis.py) turns them into
L = clip(S + K_g·(ψ − ψ_n), 0, L_max) for a digit in contact, solved together with the cable; L_max
is the largest ground force (ground_force_max_body_weights) at that digit's tip.

walking: over stance, the normative moment curve (normative.py, Fukuchi et al. 2018, CC BY 4.0) times
    body mass, time-scaled: a stride's stance maps onto 0 … normative_toe_off_pct of the normative
    cycle. Heel early, toes late: the heel carries an explicit loading-response load (raised-cosine
    rise to heel_load_peak_nm over heel_load_rise_pct, fading out by heel_load_end_pct), at least any
    dorsiflexion moment; the toes carry the net moment plus the heel's load, split equally, so the
    net ankle torque τ_toes − τ_heel equals the normative moment × mass. ψ_n is
    `ankle_to_digits(normative ankle angle)`. The heel is in contact until heel rise, the toes over
    the whole stance; nothing in swing.
standing: half the body weight (standing_weight_share) on the foot, split between heel and toes by a
    centre of pressure ahead of the pivot that sways (Ornstein–Uhlenbeck); ψ_n = calibration pose.
seated: tiny constant loads, a soft ground (the shank lifts) and a load cap.
benchtop: the foot in mid-air, no contact here; the benchtop fixtures (rigid frame, known applied
torques, …) are in `benchtop.py`.

The loads of one tick are a ground row (S per digit, ψ_n per digit, contact per digit), three tuples.
While walking, `walking_ticks` hands out the rows of whole strides, built per stride from the gait
fractions of gait.py with the same floats a per-tick `update_walking` would use.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterator
from math import floor

import numpy as np

from app.core.kinematics import ankle_to_digits
from app.core.params import DeviceParams, Fit
from app.devices.sim.gait import GaitSchedule
from app.devices.sim.normative import (
    ANKLE_ANGLE_DEG,
    ANKLE_ANGLE_SD_DEG,
    ANKLE_MOMENT_NM_PER_KG,
    ANKLE_MOMENT_SD_NM_PER_KG,
)
from app.devices.sim.params import GaitSimParams, PostureSimParams, ProsthesisSimParams
from app.devices.sim.sensors import NormalStream

TABLE_BINS = 2000
"""Walking tables hold TABLE_BINS + 1 samples over stance: ~0.4 ms apart at a 0.75 s stance."""

_BINS = float(TABLE_BINS)  # a float, so progress × bins is a float product (the same value)
_ZERO = (0.0, 0.0, 0.0)
_NO_CONTACT = (False, False, False)
_ALL_CONTACT = (True, True, True)
_TOES_CONTACT = (False, True, True)

Triple = tuple[float, float, float]
GroundRow = tuple[Triple, Triple, tuple[bool, bool, bool], float]
"""(scheduled load S in N·m, nominal digit angle ψ_n in degrees, in contact) each per digit, and the
Bowden conduits' μβ now (the routing's friction, the same for the three cables)."""

KNEE_FLEXION_DEG: tuple[tuple[float, float], ...] = (
    (0.0, 5.0), (15.0, 18.0), (40.0, 3.0), (60.0, 35.0), (73.0, 60.0), (100.0, 5.0))
"""Knee flexion over the gait cycle, (percent gait, degrees): the textbook shape of level walking
(loading-response peak ~18° at 15 %, near extension at 40 %, swing peak ~60° at 73 %; Perry &
Burnfield, Gait Analysis, 2nd ed., ch. 8), piecewise linear. It bends the conduits that run down the leg."""
SEATED_KNEE_DEG = 90.0
"""Seated: the knee at a right angle (its bend adds to the conduits' routing)."""


def mu_beta(prosthesis: ProsthesisSimParams, knee_deg: float) -> float:
    """μβ of the conduit with the knee flexed by `knee_deg`: the fixed routing plus μ·knee (radians)."""
    return prosthesis.bowden_capstan_mu_beta + prosthesis.bowden_mu_routing * math.radians(knee_deg)


def walking_tables(gait: GaitSimParams, device: DeviceParams, fit: Fit,
                   prosthesis: ProsthesisSimParams | None = None) -> dict[str, list[float]]:
    """Per-stance-progress tables (TABLE_BINS + 1 samples, progress 0 … 1) of the scheduled loads and
    nominal digit angles: keys heel_nm, toe_nm (each toe), nominal_heel_deg, nominal_toe_lat_deg,
    nominal_toe_med_deg, ankle_deg (normative angle), ankle_torque_nm (normative moment × mass); the
    per-stride variation's profiles toe_shape_nm (½·SD of the moment × mass: a unit shape draw's
    change of each toe's load), pose_heel_deg, pose_toe_lat_deg, pose_toe_med_deg (the digits' change
    for one SD of the ankle angle, by the kinematics' slope); mu_beta (the conduits' μβ by knee flexion)."""
    u = np.linspace(0.0, 1.0, TABLE_BINS + 1)
    pct = u * gait.normative_toe_off_pct
    grid = np.arange(101.0)
    moment = np.interp(pct, grid, np.asarray(ANKLE_MOMENT_NM_PER_KG)) * gait.body_mass_kg
    angle = np.interp(pct, grid, np.asarray(ANKLE_ANGLE_DEG))
    rise, end, peak = gait.heel_load_rise_pct, gait.heel_load_end_pct, gait.heel_load_peak_nm
    heel = np.where(pct < rise, 0.5 * peak * (1.0 - np.cos(np.pi * pct / rise)),
                    np.where(pct < end, 0.5 * peak * (1.0 + np.cos(np.pi * (pct - rise) / (end - rise))), 0.0))
    heel = np.maximum(heel, -moment)  # the heel also carries any dorsiflexion moment
    toe = 0.5 * (moment + heel)
    digits = [ankle_to_digits(float(a), fit, device) for a in angle]
    sd_moment = np.interp(pct, grid, np.asarray(ANKLE_MOMENT_SD_NM_PER_KG)) * gait.body_mass_kg
    sd_angle = np.interp(pct, grid, np.asarray(ANKLE_ANGLE_SD_DEG))
    h = 0.01  # central difference of the (smooth) kinematics, degrees
    slope = np.asarray([[(b - a) / (2.0 * h) for a, b in zip(ankle_to_digits(float(x) - h, fit, device),
                                                            ankle_to_digits(float(x) + h, fit, device), strict=True)]
                        for x in angle])
    pose = slope * sd_angle[:, None]
    knee_pct, knee_deg = zip(*KNEE_FLEXION_DEG, strict=True)
    knee = np.interp(pct, np.asarray(knee_pct), np.asarray(knee_deg))
    pros = prosthesis or ProsthesisSimParams()
    return {
        "toe_shape_nm": (0.5 * sd_moment).tolist(),
        "pose_heel_deg": pose[:, 0].tolist(),
        "pose_toe_lat_deg": pose[:, 1].tolist(),
        "pose_toe_med_deg": pose[:, 2].tolist(),
        "mu_beta": [mu_beta(pros, float(k)) for k in knee],
        "heel_nm": heel.tolist(),
        "toe_nm": toe.tolist(),
        "nominal_heel_deg": [d[0] for d in digits],
        "nominal_toe_lat_deg": [d[1] for d in digits],
        "nominal_toe_med_deg": [d[2] for d in digits],
        "ankle_deg": angle.tolist(),
        "ankle_torque_nm": moment.tolist(),
    }


class GroundLoads:
    """Scheduled loads, nominal angles and contact flags of the three digits, updated per tick."""

    def __init__(self, gait: GaitSimParams, postures: PostureSimParams, device: DeviceParams, fit: Fit,
                 sway: NormalStream, prosthesis: ProsthesisSimParams | None = None) -> None:
        self._gait = gait
        self._post = postures
        pros = prosthesis or ProsthesisSimParams()
        self.digit0_deg = ankle_to_digits(0.0, fit, device)
        t = walking_tables(gait, device, fit, pros)
        self.tables = t
        # per bin: the mean stride's loads and pose, the variation's profiles (lists for the per-tick
        # formula, the same as arrays for a stride at a time: the same IEEE products and sums)
        names = ("heel_nm", "toe_nm", "toe_shape_nm", "nominal_heel_deg", "nominal_toe_lat_deg",
                 "nominal_toe_med_deg", "pose_heel_deg", "pose_toe_lat_deg", "pose_toe_med_deg", "mu_beta")
        self._cols: tuple[list[float], ...] = tuple(t[n] for n in names)
        self._arrays: tuple[np.ndarray, ...] = tuple(np.asarray(t[n]) for n in names)
        self.mu_beta_stand = mu_beta(pros, 0.0)
        self.mu_beta_seated = mu_beta(pros, SEATED_KNEE_DEG)
        self.mu_beta_swing = mu_beta(pros, max(k for _, k in KNEE_FLEXION_DEG))
        """μβ in swing (the cables carry no load there, so it hardly matters: the swing's knee peak)."""
        self._heel_end = gait.heel_contact_end_pct_stance / 100.0
        # standing: horizontal lever arms of the digit tips at the calibration pose
        self._lever_heel_m = math.sqrt(device.heel_length_m ** 2 - fit.height_m ** 2)
        self._lever_toe_m = math.sqrt(device.toe_length_m ** 2 - fit.height_m ** 2)
        self._weight_n = postures.standing_weight_share * gait.body_mass_kg * postures.gravity_m_s2
        f_max = gait.ground_force_max_body_weights * gait.body_mass_kg * postures.gravity_m_s2
        toe_cap = 0.5 * f_max * self._lever_toe_m
        self.ground_caps_nm = (f_max * self._lever_heel_m, toe_cap, toe_cap)
        """Per-digit load caps when walking or standing: the largest ground force at the digit tips."""
        a = math.exp(-device.dt_s / postures.standing_cop_sway_tau_s)
        self._sway_a = a
        self._sway = sway.floats(postures.standing_cop_sway_sd_m * math.sqrt(1.0 - a * a))
        """The OU sway's innovations, b·n with b = σ·√(1 − a²)."""
        self._cop_forward_m = postures.standing_cop_forward_m
        self._lever_sum_m = self._lever_heel_m + self._lever_toe_m
        self.cop_sway_m = 0.0
        self.row: GroundRow = (_ZERO, self.digit0_deg, _NO_CONTACT, self.mu_beta_stand)
        """The ground row now (rebound when it changes)."""
        self.posture = "benchtop"

    def set_posture(self, posture: str) -> tuple[float, tuple[float, float, float]]:
        """Switch posture; returns (K_g in N·m/°, per-digit load caps in N·m) for the prosthesis model."""
        self.posture = posture
        d0 = self.digit0_deg
        if posture == "walking":
            self.row = (_ZERO, d0, _NO_CONTACT, self.mu_beta_swing)
            return self._gait.ground_stiffness_nm_per_deg, self.ground_caps_nm
        if posture == "standing":
            self.row = (_ZERO, d0, _ALL_CONTACT, self.mu_beta_stand)
            self.update_standing()
            return self._gait.ground_stiffness_nm_per_deg, self.ground_caps_nm
        if posture == "seated":
            p = self._post
            self.row = ((p.seated_heel_load_nm, p.seated_toe_load_nm, p.seated_toe_load_nm), d0, _ALL_CONTACT,
                        self.mu_beta_seated)
            cap = p.seated_load_max_nm
            return p.seated_ground_stiffness_nm_per_deg, (cap, cap, cap)
        self.row = (_ZERO, d0, _NO_CONTACT, self.mu_beta_stand)
        return 0.0, (math.inf, math.inf, math.inf)

    @property
    def sched_nm(self) -> Triple:
        return self.row[0]

    @property
    def nominal_deg(self) -> Triple:
        return self.row[1]

    @property
    def contact(self) -> tuple[bool, bool, bool]:
        return self.row[2]

    def update_walking(self, in_stance: bool, stance_progress: float,
                       variation: tuple[float, float, float] = (1.0, 0.0, 0.0)) -> None:
        """Loads at this point of the stride (the heel's contact ends at heel rise); in swing no
        contact, no load, and ψ_n stays at the last stance pose. `variation`: the stride's
        (amplitude factor a, shape z_s, pose z_p) of gait.py: S_heel = a·S̄_heel, S_toe = a·S̄_toe +
        z_s·shape, ψ_n = ψ̄_n + z_p·pose (walking_tables' profiles)."""
        if not in_stance:
            self.row = (_ZERO, self.row[1], _NO_CONTACT, self.mu_beta_swing)
            return
        i = floor(stance_progress * _BINS + 0.5)  # nearest bin (progress is 0 … 1)
        a, zs, zp = variation
        h, t, ts, nh, nl, nm, ph, pl, pm, mu = self._cols
        toe = t[i] * a + zs * ts[i]
        self.row = ((h[i] * a, toe, toe), (nh[i] + zp * ph[i], nl[i] + zp * pl[i], nm[i] + zp * pm[i]),
                    _ALL_CONTACT if stance_progress < self._heel_end else _TOES_CONTACT, mu[i])

    def walking_ticks(self, gait: GaitSchedule, k0: int, dt_s: float) -> Iterator[GroundRow]:
        """The ground row of every tick from k0 on (`next()` once per tick), as `update_walking` at
        `gait.advance(k·dt)` would set it: built a stride at a time, the next stride drawn
        (`gait.heel_strike()`) when its first row is taken. Starts from the current `row`."""
        return itertools.chain.from_iterable(self._strides(gait, k0, dt_s))

    def _strides(self, gait: GaitSchedule, k: int, dt_s: float) -> Iterator[list[GroundRow]]:
        nominal = self.row[1]  # ψ_n carried into a swing before any stance
        while True:
            k, frac = gait.stride_fractions(k, dt_s)
            rows, nominal = self._stride_rows(frac, gait.stance_fraction, nominal, gait.load_variation)
            yield rows
            gait.heel_strike()

    def _stride_rows(self, frac: np.ndarray, stance_fraction: float, nominal_deg: Triple,
                     variation: tuple[float, float, float]) -> tuple[list[GroundRow], Triple]:
        """Rows for one stride's gait fractions (non-decreasing: stance, then swing) and the ψ_n it
        leaves for the swing. In stance progress = frac / f and the bin floor(progress·bins + ½), as in
        `update_walking`; the heel's contact, progress < heel rise, is a prefix of the stance."""
        n_stance = int(np.count_nonzero(frac < stance_fraction))
        progress = frac[:n_stance] / stance_fraction
        b = np.floor(progress * _BINS + 0.5).astype(np.intp)
        n_heel = int(np.count_nonzero(progress < self._heel_end))
        a, zs, zp = variation
        h, t, ts, nh, nl, nm, ph, pl, pm, mu = self._arrays
        toe = (t[b] * a + zs * ts[b]).tolist()
        contact = [_ALL_CONTACT] * n_heel + [_TOES_CONTACT] * (n_stance - n_heel)
        rows: list[GroundRow] = list(zip(zip((h[b] * a).tolist(), toe, toe, strict=True),
                                         zip((nh[b] + zp * ph[b]).tolist(), (nl[b] + zp * pl[b]).tolist(),
                                             (nm[b] + zp * pm[b]).tolist(), strict=True),
                                         contact, mu[b].tolist(), strict=True))
        if n_stance:
            nominal_deg = rows[-1][1]
        rows += [(_ZERO, nominal_deg, _NO_CONTACT, self.mu_beta_swing)] * (len(frac) - n_stance)
        return rows, nominal_deg

    def update_standing(self) -> None:
        """Half the body weight split by the swaying centre of pressure (one OU step)."""
        x = self._sway_a * self.cop_sway_m + next(self._sway)
        self.cop_sway_m = x
        lh = self._lever_heel_m
        lt = self._lever_toe_m
        share = (self._cop_forward_m + x + lh) / self._lever_sum_m
        share = 0.0 if share < 0.0 else (1.0 if share > 1.0 else share)
        w = self._weight_n
        toe = 0.5 * share * w * lt
        self.row = (((1.0 - share) * w * lh, toe, toe), self.row[1], _ALL_CONTACT, self.mu_beta_stand)
