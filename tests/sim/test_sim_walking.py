"""The treadmill walker: cadence, stance, heel-strike loading, the normative ankle torque."""

from __future__ import annotations

import math
import statistics

import pytest
from sim_testkit import HOLD, command, make, normative_drum_command

from app.core.kinematics import ankle_torque_from_digits
from app.core.params import GaitParams


@pytest.fixture(scope="module")
def held_walk():
    """60 s of walking with the motors held at calibration: per-tick (sample, truth phase, stance)."""
    sim = make("walking", seed=21)
    rows = []
    for _ in range(60000):
        s = sim.read()
        sim.write(HOLD)
        frac, in_stance, _ = sim._gait.state_at(sim.t_s)
        rows.append((s, 100.0 * frac, in_stance))
    return sim, rows


def test_heel_strikes_come_at_the_configured_cadence(held_walk) -> None:
    sim, _ = held_walk
    hs = sim.truth.true_heel_strike_times_s
    strides = [b - a for a, b in zip(hs, hs[1:], strict=False)]
    p = sim.params.gait
    assert hs[0] == pytest.approx(p.first_heel_strike_delay_s, abs=1e-9)
    assert len(hs) == pytest.approx(60.0 / p.stride_time_mean_s, abs=3)
    assert statistics.fmean(strides) == pytest.approx(p.stride_time_mean_s, rel=0.04)
    cv = statistics.stdev(strides) / statistics.fmean(strides)
    assert 0.01 < cv < 0.05  # natural variability, not a metronome


def test_stance_is_about_63_percent_of_the_stride(held_walk) -> None:
    sim, rows = held_walk
    hs = sim.truth.true_heel_strike_times_s
    dt = sim.device.dt_s
    fractions = []
    for a, b in zip(hs, hs[1:], strict=False):
        ticks = [r for r in rows if a <= r[0].t_s + dt < b]
        fractions.append(sum(1 for r in ticks if r[2]) / len(ticks))
    assert statistics.fmean(fractions) == pytest.approx(0.63, abs=0.01)
    assert all(0.60 <= f <= 0.66 for f in fractions)


def test_heel_gauge_shows_each_heel_strike_sharply(held_walk) -> None:
    sim, rows = held_walk
    dt = sim.device.dt_s
    heel = [(r[0].t_s, r[0].digit_torque_nm[0]) for r in rows]
    for t_hs in sim.truth.true_heel_strike_times_s[:-1]:
        window = [tau for t, tau in heel if t_hs <= t <= t_hs + 0.030 + dt]
        before = [tau for t, tau in heel if t_hs - 0.1 <= t < t_hs]
        assert max(window) > 12.0  # a ~25 N·m loading response, read up to η + the gain error low
        assert max(before) < GaitParams().heel_on_nm  # nothing before the strike that could trigger the detector
    # the lead's detector thresholds find exactly one rising edge per stride
    g = GaitParams()
    armed, edges = True, []
    for t, tau in heel:
        if armed and tau > g.heel_on_nm:
            edges.append(t)
            armed = False
        elif not armed and tau < g.heel_off_nm:
            armed = True
    true_hs = sim.truth.true_heel_strike_times_s
    assert len(edges) == len(true_hs)
    assert all(0.0 <= e - t <= 0.025 for e, t in zip(edges, true_hs, strict=True))


def test_loads_are_zero_in_swing(held_walk) -> None:
    sim, rows = held_walk
    swing = [r[0].digit_torque_nm for r in rows if not r[2] and not math.isnan(r[1])]
    for i in range(3):
        assert abs(statistics.fmean(t[i] for t in swing)) < 0.7  # gauge offset and noise only
    # and the truth is exactly zero there
    bound = 5.0 * sim.params.sensors.strain_gauge_noise_sd_nm + 1.0  # noise, offset and drift; no load
    assert all(max(abs(x) for x in t) < bound for t in swing)


def test_holding_the_ankle_at_neutral_pushes_the_toes_into_the_ground(held_walk) -> None:
    """At mid-stance the normative ankle is dorsiflexed ~13°: a prosthesis locked at 0° has its toes
    lower than the walker expects, so the toe load exceeds the schedule (up to the ground's cap)."""
    sim, rows = held_walk
    mass = sim.params.gait.body_mass_kg
    mid = [ankle_torque_from_digits(r[0].digit_torque_nm) for r in rows if r[2] and 45.0 <= r[1] <= 50.0]
    sp = sim.params.sensors
    low, high = 1.0 - sp.strain_gauge_hysteresis_fraction, 1.0 + sp.strain_gauge_hysteresis_fraction
    assert statistics.fmean(mid) > 1.15 * 1.4 * mass * low  # gauges read loading up to η low
    caps = sim._loads.ground_caps_nm
    assert max(max(r[0].digit_torque_nm[1:]) for r in rows) <= caps[1] * high * (1 + sp.strain_gauge_gain_error_max) + 2.0


def test_ankle_torque_peaks_at_the_normative_moment_when_the_ankle_follows_the_normative_angle() -> None:
    sim = make("walking", seed=22)
    mass = sim.params.gait.body_mass_kg
    peaks = []
    torque_at = []
    for _ in range(20000):
        s = sim.read()
        ph = sim.truth.gait_phase_pct
        torque_at.append((ph, ankle_torque_from_digits(sim.truth.digit_torque_nm)))  # the true loads
        sim.write(command(normative_drum_command(sim, s)))
    hs = sim.truth.true_heel_strike_times_s
    # the peak of each complete stride, and where it falls
    rows = [(k * sim.device.dt_s, ph, tau) for k, (ph, tau) in enumerate(torque_at)]
    for a, b in zip(hs[1:], hs[2:], strict=False):
        stride = [(ph, tau) for t, ph, tau in rows if a <= t < b]
        ph_peak, tau_peak = max(stride, key=lambda x: x[1])
        peaks.append(tau_peak)
        assert 42.0 <= ph_peak <= 57.0  # the shape varies stride to stride (loads.py)
    assert statistics.fmean(peaks) == pytest.approx(1.445 * mass, rel=0.08)
    # net ankle torque ≈ normative over early stance too (heel and toes cancel)
    early = [tau for ph, tau in torque_at if 20.0 <= ph <= 25.0]
    assert statistics.fmean(early) == pytest.approx(0.51 * mass, abs=8.0)


def test_walking_for_five_minutes_with_hold_commands_stays_finite() -> None:
    sim = make("walking", seed=23)
    sim.show_target(10.0)
    bad = 0
    for _ in range(300_000):
        s = sim.read()
        sim.write(HOLD)
        if s.wrist_angle_deg != s.wrist_angle_deg or s.digit_torque_nm[1] != s.digit_torque_nm[1]:
            bad += 1
    s = sim.read()
    assert bad == 0
    assert s.counter == 300_000
    assert all(math.isfinite(x) for x in (*s.digit_angle_deg, *s.digit_torque_nm, *s.motor_angle_deg))
    assert len(sim.truth.true_heel_strike_times_s) == pytest.approx(300 / 1.2, rel=0.05)
