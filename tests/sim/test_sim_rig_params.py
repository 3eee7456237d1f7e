"""The two parameter changes a rig identified on the bench needs: fixed per-digit gauge gains (that
leave every random stream of the seed as it was) and a signed torque-constant error of the wrist motor."""

from __future__ import annotations

import random
from dataclasses import replace

import pytest
from sim_testkit import command, make

from app.core.params import ParameterError
from app.devices.sim.params import SensorSimParams, SimParams, WristSimParams
from app.devices.sim.sensors import StrainGauges


def test_a_fixed_gain_replaces_the_draw_and_every_other_number_stays_the_seeds():
    fixed = SensorSimParams(strain_gauge_gain_lateral=1.07)
    for seed in (1, 2, 3):
        rng_drawn, rng_fixed = random.Random(seed), random.Random(seed)
        drawn, got = StrainGauges(SensorSimParams(), rng_drawn), StrainGauges(fixed, rng_fixed)
        assert got.gain == (drawn.gain[0], 1.07, drawn.gain[2])
        assert got.offset_nm == drawn.offset_nm
        assert rng_fixed.random() == rng_drawn.random()  # the same numbers were consumed
        # the draw itself, as documented: 1 + clip(σ_e·n, ±e_max) per gauge, then σ_o·n per offset
        s, r = SensorSimParams(), random.Random(seed)
        lim = s.strain_gauge_gain_error_max
        gains = [1.0 + min(max(s.strain_gauge_gain_error_sd * r.gauss(0.0, 1.0), -lim), lim) for _ in range(3)]
        offsets = [s.strain_gauge_offset_sd_nm * r.gauss(0.0, 1.0) for _ in range(3)]
        assert drawn.gain == tuple(gains) and drawn.offset_nm == tuple(offsets) and gains[1] != 1.07


def test_all_three_fixed_at_one_read_the_true_load_without_a_gain_error():
    # zero load and zero hysteresis aside, a gauge reads gain·τ + offset + drift + noise: with the gains
    # fixed at 1 and every other source off, the reading is the true load to the ADC step
    quiet = SensorSimParams(strain_gauge_gain_heel=1.0, strain_gauge_gain_lateral=1.0, strain_gauge_gain_medial=1.0,
                            strain_gauge_hysteresis_fraction=0.0, strain_gauge_noise_sd_nm=0.0,
                            strain_gauge_offset_sd_nm=0.0, strain_gauge_drift_sd_nm=0.0)
    sim = make("standing", seed=4, params=SimParams(sensors=quiet))
    for _ in range(400):
        sim.write(command())
    sample, truth = sim.read(), sim.truth
    assert min(truth.digit_torque_nm) > 5.0  # standing loads every digit
    for got, true in zip(sample.digit_torque_nm, truth.digit_torque_nm, strict=True):
        assert got == pytest.approx(true, abs=quiet.strain_gauge_resolution_nm / 2 + 1e-12)


@pytest.mark.parametrize("name", ["strain_gauge_gain_heel", "strain_gauge_gain_lateral", "strain_gauge_gain_medial"])
@pytest.mark.parametrize("value, ok", [(0.5, True), (1.5, True), (1.0, True), (0.49, False), (1.51, False),
                                       (-1.0, False), (float("nan"), False)])
def test_gain_factors_are_checked(name, value, ok):
    if ok:
        assert getattr(SensorSimParams(**{name: value}), name) == value
    else:
        with pytest.raises(ParameterError, match=rf"SensorSimParams\.{name}: "):
            SensorSimParams(**{name: value})


@pytest.mark.parametrize("value, ok", [(-0.3, True), (-0.1, True), (0.3, True), (-0.31, False), (0.31, False)])
def test_the_torque_constant_error_may_be_low_as_well_as_high(value, ok):
    if ok:
        assert WristSimParams(torque_constant_error=value).torque_constant_error == value
    else:
        with pytest.raises(ParameterError, match=r"torque_constant_error: must be within −0\.3–0\.3"):
            WristSimParams(torque_constant_error=value)
    # the exemption is this field's alone: the other magnitudes still refuse a sign
    with pytest.raises(ParameterError, match="must not be negative"):
        WristSimParams(torque_ripple_fraction=-0.01)


@pytest.mark.parametrize("posture", ["seated", "benchtop"])
@pytest.mark.parametrize("error", [-0.2, 0.15])
def test_the_wrist_applies_one_plus_the_signed_error_times_the_command(posture, error):
    # ripple off: the exoskeleton's torque is (1 + e)·τ_cmd exactly, on the participant's wrist and on the bench
    wrist = replace(WristSimParams(), torque_constant_error=error, torque_ripple_fraction=0.0)
    sim = make("seated", params=SimParams(wrist=wrist))
    if posture == "benchtop":
        sim.set_condition("benchtop", "wrist_static_torque")
    for _ in range(5):
        sim.write(command(wrist_nm=0.5))
        assert sim.truth.wrist_torque_exo_nm == pytest.approx((1.0 + error) * 0.5, rel=1e-12)
