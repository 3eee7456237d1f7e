"""The wrist exoskeleton with the simulated participant's hand in it."""

from __future__ import annotations

import math
import statistics
from dataclasses import replace

import pytest
from sim_testkit import command, make, walking_target_deg

from app.devices.sim.params import SimParams, WristSimParams


def _params(**wrist: float) -> SimParams:
    return SimParams(wrist=replace(WristSimParams(), **wrist))


def _hold_wrist(torque_nm: float, posture: str = "seated", seed: int = 1, **wrist: float) -> float:
    """Mean wrist angle over the last 0.5 s of 1.5 s with a constant exo torque and target 0."""
    sim = make(posture, seed=seed, params=_params(**wrist))
    angles = []
    for k in range(1500):
        s = sim.read()
        sim.show_target(0.0)
        sim.write(command(wrist_nm=torque_nm))
        if k >= 1000:
            angles.append(s.wrist_angle_deg)
    return statistics.fmean(angles)


def test_a_haptic_torque_deflects_the_wrist_in_its_direction_by_about_tau_over_k_h() -> None:
    k_h = WristSimParams().human_stiffness_nm_per_rad
    for tau in (0.5, -0.5, 0.25):
        # the impedance alone: no visual correction of the deflection (the participant would see it)
        got = _hold_wrist(tau, motor_noise_sd_deg=0.0, visual_feedback_gain_per_s=0.0)
        gain = 1.0 + WristSimParams().torque_constant_error  # the motor applies (1 + e)·τ_cmd
        assert got == pytest.approx(math.degrees(gain * tau / k_h), rel=0.12, abs=0.1)
    # a stiffer (more co-contracted) wrist deflects less
    assert _hold_wrist(0.5, motor_noise_sd_deg=0.0, human_stiffness_nm_per_rad=30.0,
                       visual_feedback_gain_per_s=0.0) < 0.6 * _hold_wrist(
        0.5, motor_noise_sd_deg=0.0, visual_feedback_gain_per_s=0.0)


def test_wrist_torque_saturates_at_the_device_maximum_and_nan_gives_none() -> None:
    sim = make("seated", params=_params(motor_noise_sd_deg=0.0))
    tmax = sim.device.wrist_torque_max_nm
    ripple = sim.params.wrist.torque_ripple_fraction
    for _ in range(200):
        sim.write(command(wrist_nm=5.0))
        gain = 1.0 + sim.params.wrist.torque_constant_error
        assert 0.0 < sim.truth.wrist_torque_exo_nm <= gain * tmax * (1 + ripple) + 1e-12
    sim.write(command(wrist_nm=math.nan))
    assert sim.truth.wrist_torque_exo_nm == 0.0


def _walking_rms(ticks: int = 30000, seed: int = 3, **wrist: float) -> float:
    sim = make("walking", seed=seed, params=_params(**wrist))
    err = []
    shown = 0.0
    for k in range(ticks):
        s = sim.read()
        if k > 3000:
            err.append(s.wrist_angle_deg - shown)
        shown = walking_target_deg(sim)
        sim.show_target(shown)
        sim.write(command())
    return math.sqrt(statistics.fmean(e * e for e in err))


TRAINED = {"ff_initial_skill_fraction": 1.0, "ff_learning_rate_per_s": 0.0}
"""A participant who anticipates the whole periodic target (w = 1) and learns no further."""


def test_a_trained_participant_without_noise_or_lag_tracks_closely() -> None:
    # what is left: friction, the feed-forward's activation smoothing, the encoder, the 60 Hz frame
    assert _walking_rms(motor_noise_sd_deg=0.0, reaction_lag_s=0.0, **TRAINED) < 0.7


def _delayed_target_rms(delay_s: float, ticks: int = 30000, seed: int = 3) -> float:
    """RMS of target(t) − target(t − delay): the error of someone who follows exactly what they saw
    `delay_s` ago, from the target alone (no participant model involved)."""
    sim = make("walking", seed=seed)
    shown: list[float] = []
    for _ in range(ticks):
        shown.append(walking_target_deg(sim))
        sim.write(command())
    d = round(delay_s / sim.device.dt_s)
    err = [shown[k] - shown[k - d] for k in range(3001, ticks)]
    return math.sqrt(statistics.fmean(e * e for e in err))


def test_a_naive_participant_chases_the_target_by_the_visual_delay() -> None:
    """w = 0, no noise, no learning: the wrist follows the screen's view, which is `visual_delay_s`
    old plus half a 60 Hz frame on average; its error is that of the delayed target."""
    p = WristSimParams()
    naive = _walking_rms(motor_noise_sd_deg=0.0, ff_initial_skill_fraction=0.0, ff_learning_rate_per_s=0.0)
    expected = _delayed_target_rms(p.visual_delay_s + 0.5 / p.display_frame_rate_hz)
    assert naive == pytest.approx(expected, rel=0.3)
    # and anticipation is what removes it
    assert _walking_rms(motor_noise_sd_deg=0.0, **TRAINED) < 0.25 * naive


def test_a_trained_participant_tracks_like_the_paper_and_noise_makes_it_worse() -> None:
    default = _walking_rms(**TRAINED)
    assert 1.0 <= default <= 2.5  # paper: 1.55° after training
    assert _walking_rms(motor_noise_sd_deg=3.0, **TRAINED) > default + 0.8
    assert _walking_rms(seed=4, **TRAINED) == pytest.approx(default, abs=0.3)


def test_the_anticipation_is_learned_while_walking_and_only_then() -> None:
    fast = {"ff_learning_rate_per_s": 1.0 / 10.0}
    sim = make("walking", seed=3, params=_params(**fast))
    for _ in range(20000):
        sim.show_target(walking_target_deg(sim))
        sim.write(command())
    learned = sim.participant_learned_state()
    assert learned["walking_practice_s"] == pytest.approx(20.0, abs=0.01)
    w0 = WristSimParams().ff_initial_skill_fraction
    learned_fraction = (learned["anticipation_skill"] - w0) / (1.0 - w0)
    assert 0.8 < learned_fraction < 0.9  # 20 s at 1/10 per s: two time constants, 1 − e⁻² = 0.86
    seated = make("seated", seed=3, params=_params(**fast))
    for _ in range(20000):
        seated.show_target(10.0)
        seated.write(command())
    assert seated.participant_learned_state() == {"anticipation_skill": pytest.approx(w0), "walking_practice_s": 0.0}


def test_wrist_reading_is_quantized_to_the_encoder_resolution() -> None:
    sim = make("seated", seed=2)
    q = sim.device.wrist_encoder_resolution_deg
    for _ in range(300):
        sim.show_target(7.0)
        sim.write(command())
        a = sim.read().wrist_angle_deg
        assert a / q == pytest.approx(round(a / q), abs=1e-6)
    assert sim.read().wrist_angle_deg == pytest.approx(7.0, abs=2.5)
    assert abs(sim.read().wrist_angle_deg - sim.truth.wrist_angle_deg) <= 0.5 * q + 1e-9


def test_a_jump_of_the_target_gives_a_fast_finite_move_that_settles() -> None:
    """The plan chases the jump at most at the fastest voluntary speed; the correction of the error
    seen 200 ms late overshoots, then settles."""
    sim = make("seated", params=_params(motor_noise_sd_deg=0.0))
    vmax = sim.params.wrist.intent_speed_max_deg_s
    fastest = 0.0
    angles = []
    for _ in range(3000):
        sim.show_target(40.0)
        sim.write(command())
        fastest = max(fastest, abs(sim.truth.wrist_velocity_deg_s))
        angles.append(sim.truth.wrist_angle_deg)
        assert abs(sim.truth.wrist_torque_human_nm) <= sim.params.wrist.human_torque_max_nm
    assert fastest < 1.3 * vmax
    assert max(angles) < 40.0 * 1.25
    assert all(a == pytest.approx(40.0, abs=0.5) for a in angles[1500:])
