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
        got = _hold_wrist(tau, motor_noise_sd_deg=0.0)
        gain = 1.0 + WristSimParams().torque_constant_error  # the motor applies (1 + e)·τ_cmd
        assert got == pytest.approx(math.degrees(gain * tau / k_h), rel=0.12, abs=0.1)
    # a stiffer (more co-contracted) wrist deflects less
    assert _hold_wrist(0.5, motor_noise_sd_deg=0.0, human_stiffness_nm_per_rad=30.0) < 0.6 * _hold_wrist(
        0.5, motor_noise_sd_deg=0.0)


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


def test_a_trained_participant_without_noise_or_lag_tracks_closely() -> None:
    assert _walking_rms(motor_noise_sd_deg=0.0, reaction_lag_s=0.0) < 0.7


def test_the_default_participant_tracks_like_the_paper_and_noise_makes_it_worse() -> None:
    default = _walking_rms()
    assert 1.0 <= default <= 2.5  # paper: 1.55° after training
    assert _walking_rms(motor_noise_sd_deg=3.0) > default + 0.8
    assert _walking_rms(seed=4) == pytest.approx(default, abs=0.3)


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


def test_a_jump_of_the_target_gives_a_fast_finite_move() -> None:
    sim = make("seated", params=_params(motor_noise_sd_deg=0.0))
    vmax = sim.params.wrist.intent_speed_max_deg_s
    fastest = 0.0
    for _ in range(600):
        sim.show_target(40.0)
        sim.write(command())
        fastest = max(fastest, abs(sim.truth.wrist_velocity_deg_s))
    assert sim.truth.wrist_angle_deg == pytest.approx(40.0, abs=0.5)
    assert fastest < 1.3 * vmax
    assert abs(sim.truth.wrist_torque_human_nm) <= sim.params.wrist.human_torque_max_nm
