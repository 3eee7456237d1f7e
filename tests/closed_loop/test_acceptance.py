"""Issue 2's acceptance figures on the simulated rig: 5-minute walking trials, as the paper ran them.

Each trial is simulated once per module (about 5-10 s of wall time each) and checked for what the lab
relies on: ankle position error below human ankle proprioception, the learning removing the cyclic
error, torque error below the 12 % stiffness-perception threshold, and exact heel-strike detection.

Besides the thresholds, each figure the README states ("Measured on the simulated rig", seeds 11-15:
ankle 0.139-0.154 deg, cyclic 0.328-0.369 -> 0.089-0.093 deg, torque 5.69-6.00 % of peak) is held in a
two-sided band about 30 % wider than that seed-to-seed spread, so a change that makes a result
suspiciously better fails as surely as one that makes it worse.
"""

import numpy as np
import pytest

from app.runtime.dryrun import simulate, walking_spec
from tests.closed_loop.metrics import cyclic_error_deg, per_cycle_rms


@pytest.fixture(scope="module")
def position_trial():
    sink, result, backend = simulate(walking_spec(mode="position", haptics=True, duration_s=300.0,
                                                  ilc_last_s=90.0), seed=11)
    return sink.columns(), result, backend


@pytest.fixture(scope="module")
def torque_trial():
    sink, result, backend = simulate(walking_spec(mode="torque", haptics=True, duration_s=300.0), seed=12)
    return sink.columns(), result, backend


def test_position_control_ankle_error_below_proprioception(position_trial):
    cols, result, _ = position_trial
    assert result.status == "completed" and result.n_ticks == 300_000
    rms = per_cycle_rms(cols, "ankle_desired_deg", "ankle_angle_deg", 270.0, 300.0)
    assert len(rms) >= 20  # ~24 strides in 30 s at 1.2 s
    assert rms.mean() < 2.3  # human ankle proprioception (paper: 0.8° measured)
    assert 0.10 <= rms.mean() <= 0.20  # README: 0.139-0.154 deg over seeds 11-15


def test_learning_halves_the_cyclic_error(position_trial):
    cols, _, _ = position_trial
    ilc = cols["ilc_on"]
    t = cols["time_s"]
    assert not ilc[t < 210.0].any() and ilc[t >= 210.0].all()
    before = cyclic_error_deg(cols, 180.0, 210.0)
    after = cyclic_error_deg(cols, 270.0, 300.0)
    assert after <= 0.5 * before
    assert 0.25 <= before <= 0.45 and 0.065 <= after <= 0.12  # README: 0.328-0.369 -> 0.089-0.093 deg
    # and the per-cycle RMS drops too, though it also holds the participant's non-repeating motion
    assert per_cycle_rms(cols, "ankle_desired_deg", "ankle_angle_deg", 270, 300).mean() < \
        per_cycle_rms(cols, "ankle_desired_deg", "ankle_angle_deg", 180, 210).mean()


def test_haptic_feedback_is_eq2_of_the_measured_ankle_torque(position_trial):
    cols, _, _ = position_trial
    # outside the soft ramps (first and last 0.5 s), where the wrist torque is scaled down on purpose
    stance = cols["in_stance"] & (cols["time_s"] > 1.0) & (cols["time_s"] < 299.5)
    k_t = walking_spec().gains.k_t
    # extension torque at the wrist while the toes carry the push-off
    push = stance & (cols["ankle_torque_nm"] > 60.0)
    assert np.all(cols["wrist_torque_cmd_nm"][push] > 0.3)
    corr = np.corrcoef(cols["wrist_torque_cmd_nm"][stance], k_t * cols["ankle_torque_nm"][stance])[0, 1]
    assert corr > 0.98


def test_torque_control_error_below_stiffness_perception(torque_trial):
    cols, result, _ = torque_trial
    assert result.status == "completed"
    last = cols["time_s"] >= 270.0
    peak = np.nanmax(cols["ankle_torque_nm"][last])
    assert 60.0 < peak < 140.0
    rms = per_cycle_rms(cols, "ankle_torque_desired_nm", "ankle_torque_nm", 270.0, 300.0, stance_only=True)
    assert 100.0 * rms.mean() / peak < 12.0  # paper: 8.4 %
    assert 4.5 <= 100.0 * rms.mean() / peak <= 7.5  # README: 5.69-6.00 % over seeds 11-15


def test_every_heel_strike_detected_within_20_ms_none_false(position_trial, torque_trial):
    for cols, _, backend in (position_trial, torque_trial):
        # the last 0.5 s is the soft ramp out to the neutral pose, which changes how the heel lands
        truth = np.asarray(backend.truth.true_heel_strike_times_s)
        truth = truth[truth < 299.5]
        detected = cols["time_s"][cols["heel_strike"]]
        detected = detected[detected < 299.5 + 0.02]
        assert len(truth) > 230
        assert len(detected) == len(truth)
        lag = detected - truth
        assert lag.min() >= 0.0 and lag.max() <= 0.020


def test_learning_stays_converged_to_the_end_of_the_trial(position_trial):
    """Robust ILC: the Q-filter keeps the learned correction from slowly filling with noise."""
    cols, _, _ = position_trial
    settled = per_cycle_rms(cols, "ankle_desired_deg", "ankle_angle_deg", 225.0, 255.0).mean()
    last = per_cycle_rms(cols, "ankle_desired_deg", "ankle_angle_deg", 270.0, 300.0).mean()
    assert last <= 1.25 * settled
