"""The control laws as objects (app/core/laws/): each law's demand for one hand-made sample, against
values worked out by hand from the paper's equations (not from the code under test)."""

from __future__ import annotations

import math

import pytest

from app.core.controller import LAWS, Controller
from app.core.gait import GaitEstimator
from app.core.ilc import IterativeLearning
from app.core.kinematics import ankle_to_digits
from app.core.laws.base import ControlLaw, Demand, LawInput
from app.core.laws.benchtop import (
    AnklePositionResponseLaw,
    AnkleTorqueResponseLaw,
    NeutralPoseLaw,
    WristStaticTorqueLaw,
    WristTorqueResponseLaw,
)
from app.core.laws.position import PositionLaw
from app.core.laws.torque import TorqueLaw, anti_windup_drum_bounds
from app.core.params import DeviceParams, Fit, Gains, GaitParams
from app.core.safety import SafetyLayer
from app.core.samples import SensorSample
from app.core.vocabulary import Mode

DEV, GAINS = DeviceParams(), Gains()
FIT = Fit(toe_offset_deg=4.0, height_m=0.08)
# by hand: digits 0.10 m (heel) and 0.18 m (toe), height 0.08 m, drum/digit r_d/r_pm = 0.05/0.025 = 2
HEEL0 = math.degrees(math.asin(0.08 / 0.10))
TOE0 = math.degrees(math.asin(0.08 / 0.18))
DIGIT0 = (HEEL0, TOE0 + 2.0, TOE0 - 2.0)
G = 2.0


def make(law_cls: type[ControlLaw], gains: Gains = GAINS):
    digit0 = ankle_to_digits(0.0, FIT, DEV)
    safety = SafetyLayer(DEV, gains, digit0)
    gait = GaitEstimator(GaitParams())
    ilc = IterativeLearning(gains.ilc_bins, gains.k_l)
    return law_cls(DEV, gains, FIT, safety, gait, ilc), safety, gait, ilc


def tick(wrist_deg=0.0, digits=DIGIT0, torque=(0.0, 0.0, 0.0), *, ankle_deg=0.0, phase_pct=0.0, ramp=1.0,
         tau_f=(0.0, 0.0, 0.0), drum_prev=(0.0, 0.0, 0.0), reference=0.0, haptics=False, learning=False):
    s = SensorSample(1.0, 1000, wrist_deg, digits, torque, drum_prev)
    return LawInput(1.0, s, ankle_deg, phase_pct, ramp, tau_f, drum_prev, reference, haptics, learning)


# ---------------------------------------------------------------- position control (Sec. III-A)
def test_position_law_is_eq1_and_eq2_by_hand():
    law, safety, _, _ = make(PositionLaw)
    d = law.demand(tick(wrist_deg=16.0, tau_f=(10.0, 30.0, 20.0), haptics=True))
    assert isinstance(d, Demand)
    # α = 0.5: 16° of wrist extension is 8° of dorsiflexion
    assert d.ankle_desired_deg == 8.0
    # closed form: the heel digit turns down by the ankle angle, both toes up by it, offset kept
    assert d.digit_desired_deg == pytest.approx((HEEL0 + 8.0, TOE0 - 8.0 + 2.0, TOE0 - 8.0 - 2.0), abs=1e-9)
    # Eq. 1: θ_pm = (r_d/r_pm)(ψ_des − ψ0) + k_c·τ_digit = ±16° + 0.11·τ
    assert d.drum_cmd_deg == pytest.approx((16.0 + 1.1, -16.0 + 3.3, -16.0 + 2.2), abs=1e-9)
    assert d.drums_ramp_from_hold
    # Eq. 2: k_t·τ_ankle, τ_ankle = 30 + 20 − 10 = 40 N·m of plantarflexion → wrist extension
    assert d.wrist_torque_nm == pytest.approx(0.006 * 40.0)
    assert math.isnan(d.ankle_torque_desired_nm) and all(math.isnan(v) for v in d.digit_torque_desired_nm)
    assert safety.drain() == []


def test_position_law_without_haptics_leaves_the_wrist_alone_and_clamps_the_ankle():
    law, safety, _, _ = make(PositionLaw)
    d = law.demand(tick(wrist_deg=-60.0, tau_f=(10.0, 30.0, 20.0)))
    assert d.wrist_torque_nm == 0.0
    assert d.ankle_desired_deg == -19.0  # −30° asked, the ankle range is ±19°
    events = safety.drain()
    assert [e.kind for e in events] == ["saturation"] and "ankle" in events[0].detail
    law.demand(tick(wrist_deg=-60.0))
    assert safety.drain() == []  # edge-triggered: one event while the clamp holds


def test_position_law_adds_the_learned_correction_at_the_delayed_phase():
    law, _, gait, ilc = make(PositionLaw)
    for b in range(ilc.bins):  # a learned table of +0.5° heel, −0.25° lateral toe, 0 medial toe
        ilc.table_deg[0][b], ilc.table_deg[1][b], ilc.table_deg[2][b] = 0.5, -0.25, 0.0
    d = law.demand(tick(wrist_deg=0.0, learning=True, phase_pct=40.0))
    # Eq. 1's learning term: (r_d/r_pm)·c_ILC = 2·c
    assert d.drum_cmd_deg == pytest.approx((1.0, -0.5, 0.0), abs=1e-9)
    assert sum(ilc._count) == 1  # and this tick's digit angle error was recorded
    off = law.demand(tick(wrist_deg=0.0, learning=False, phase_pct=40.0))
    assert off.drum_cmd_deg == pytest.approx((0.0, 0.0, 0.0), abs=1e-9)


# ---------------------------------------------------------------- torque control (Sec. III-B)
def test_torque_law_in_stance_is_eq3_eq4_eq5_by_hand():
    law, _, gait, _ = make(TorqueLaw)
    gait.in_stance = True
    d = law.demand(tick(wrist_deg=-10.0, torque=(2.0, 20.0, 25.0), ankle_deg=5.0, drum_prev=(1.0, 2.0, 3.0),
                        haptics=True))
    # Eq. 3: k_s·θ_ankle + k_a·θ_wrist = 6·5 + (−1.5)(−10) = 45 N·m, shared by the toes
    assert d.ankle_torque_desired_nm == pytest.approx(45.0)
    assert d.digit_torque_desired_nm == pytest.approx((0.0, 22.5, 22.5))
    # Eq. 4: θ̇ = k_p·(τ_des − τ) = 50·(−2, 2.5, −2.5) °/s, over 1 ms from the last command
    assert d.drum_cmd_deg == pytest.approx((1.0 - 0.1, 2.0 + 0.125, 3.0 - 0.125))
    assert not d.drums_ramp_from_hold
    # Eq. 5: −k_w·θ_wrist
    assert d.wrist_torque_nm == pytest.approx(0.2)
    assert math.isnan(d.ankle_desired_deg)


def test_torque_law_ramps_its_target_and_holds_the_device_limits():
    law, safety, gait, _ = make(TorqueLaw)
    gait.in_stance = True
    half = law.demand(tick(wrist_deg=-10.0, ankle_deg=5.0, ramp=0.5))
    assert half.ankle_torque_desired_nm == pytest.approx(22.5)
    toe = law.demand(tick(wrist_deg=-75.0, ankle_deg=19.0))  # 114 + 112.5 N·m asked
    assert toe.ankle_torque_desired_nm == DEV.toe_torque_max_nm
    assert [e.kind for e in safety.drain()] == ["saturation"]
    heel = law.demand(tick(wrist_deg=75.0, ankle_deg=-19.0))
    assert heel.ankle_torque_desired_nm == -DEV.heel_torque_max_nm
    assert heel.digit_torque_desired_nm == (DEV.heel_torque_max_nm, 0.0, 0.0)


def test_torque_law_anti_windup_keeps_the_drums_within_the_ankle_range():
    law, _, gait, _ = make(TorqueLaw)
    gait.in_stance = True
    lo, hi = anti_windup_drum_bounds(DEV, GAINS, FIT)
    # by hand: the heel digit covers ψ0 ± 19°, i.e. drum ±38°; 1° of slack below, k_c·τ_max above
    assert lo[0] == pytest.approx(-38.0 - 1.0, abs=1e-9)
    assert hi[0] == pytest.approx(38.0 + 0.11 * 100.0, abs=1e-9)
    d = law.demand(tick(ankle_deg=19.0, wrist_deg=-75.0, drum_prev=hi))  # large torque error, already at the bound
    assert d.drum_cmd_deg[1] == hi[1] and d.drum_cmd_deg[2] == hi[2]


def test_torque_law_in_swing_returns_to_the_neutral_pose_by_eq1():
    law, _, gait, _ = make(TorqueLaw)
    gait.in_stance = False
    d = law.demand(tick(wrist_deg=-30.0, ankle_deg=10.0, tau_f=(1.0, 2.0, 3.0), haptics=True))
    # the Eq. 1 target: drums at neutral plus the cable compensation (0.11, 0.22, 0.33)°, approached in
    # first order (τ = 20 ms): one tick from 0° covers dt/τ = 1/20 of the way
    assert d.drum_cmd_deg == pytest.approx((0.11 / 20, 0.22 / 20, 0.33 / 20))
    assert not d.drums_ramp_from_hold  # the law shapes (and ramps) its drum command itself
    assert d.digit_desired_deg == pytest.approx(DIGIT0, abs=1e-9)
    assert d.ankle_torque_desired_nm == 0.0 and d.digit_torque_desired_nm == (0.0, 0.0, 0.0)
    assert d.wrist_torque_nm == pytest.approx(0.6)  # the virtual spring stays on in swing
    drum = (0.0, 0.0, 0.0)
    for _ in range(200):  # 200 ms: 10 time constants
        drum = law.demand(tick(tau_f=(1.0, 2.0, 3.0), drum_prev=drum)).drum_cmd_deg
    assert drum == pytest.approx((0.11, 0.22, 0.33), abs=1e-4)  # 0.95^200 of the way left


def test_torque_law_swing_return_from_far_stays_below_the_drum_velocity_limit():
    law, _, gait, _ = make(TorqueLaw)
    gait.in_stance = False
    step_max = 0.5 * DEV.motor_velocity_max_deg_s * DEV.dt_s  # half the drum limit: 1.2° per tick
    d = law.demand(tick(drum_prev=(-60.0, 60.0, 30.0)))
    assert d.drum_cmd_deg == pytest.approx((-60.0 + step_max, 60.0 - step_max, 30.0 - step_max))


# ---------------------------------------------------------------- benchtop tests (Sec. IV)
def test_ankle_torque_response_law_drives_every_digit_to_the_ramped_reference():
    law, safety, _, _ = make(AnkleTorqueResponseLaw)
    d = law.demand(tick(reference=10.0, ramp=0.5, torque=(1.0, 5.0, 9.0)))
    assert d.digit_torque_desired_nm == (5.0, 5.0, 5.0)
    assert d.drum_cmd_deg == pytest.approx((50.0 * 4.0e-3, 0.0, -50.0 * 4.0e-3))
    assert d.ankle_torque_desired_nm == pytest.approx(5.0)  # 5 + 5 − 5
    assert d.wrist_torque_nm == 0.0 and not d.drums_ramp_from_hold
    big = law.demand(tick(reference=80.0))  # heel limit 100 N·m, each toe 70 N·m
    assert big.digit_torque_desired_nm == (80.0, 70.0, 70.0)
    assert [e.kind for e in safety.drain()] == ["saturation"]
    assert law.demand(tick(reference=-5.0)).digit_torque_desired_nm == (0.0, 0.0, 0.0)  # a cable only pulls


def test_pose_laws_follow_the_reference_or_hold_neutral_and_set_the_wrist_per_test():
    sample = dict(wrist_deg=-5.0, tau_f=(1.0, 2.0, 3.0), reference=7.5, haptics=False)
    pos = make(AnklePositionResponseLaw)[0].demand(tick(**sample))
    assert pos.ankle_desired_deg == 7.5
    assert pos.drum_cmd_deg == pytest.approx((15.0 + 0.11, -15.0 + 0.22, -15.0 + 0.33), abs=1e-9)
    assert pos.wrist_torque_nm == 0.0
    for cls, wrist_nm in ((NeutralPoseLaw, 0.0), (WristTorqueResponseLaw, 7.5), (WristStaticTorqueLaw, 0.1)):
        d = make(cls)[0].demand(tick(**sample))
        assert d.ankle_desired_deg == 0.0 and d.drums_ramp_from_hold
        assert d.drum_cmd_deg == pytest.approx((0.11, 0.22, 0.33), abs=1e-9)
        assert d.wrist_torque_nm == pytest.approx(wrist_nm)  # none / open loop / Eq. 5 −k_w·θ_wrist


# ---------------------------------------------------------------- the controller's choice
def test_the_controller_builds_each_modes_law_once():
    assert set(LAWS) == set(Mode)
    for mode in Mode:
        c = Controller(DEV, mode=mode.value)
        assert c.mode is mode and type(c.law) is LAWS[mode]
    c = Controller(DEV, mode="position")
    law = c.law
    c.start(0.0)
    c.step(0.0, SensorSample(0.0, 0, 0.0, ankle_to_digits(0.0, Fit(), DEV), (0.0, 0.0, 0.0), (0.0, 0.0, 0.0)))
    assert c.law is law
    c.set_mode(Mode.TORQUE)
    assert isinstance(c.law, TorqueLaw) and c.mode == "torque"
    with pytest.raises(ValueError, match="position, torque"):
        c.set_mode("velocity")
