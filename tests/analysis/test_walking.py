"""Walking analysis on synthetic recordings whose per-cycle errors are known exactly."""

from __future__ import annotations

import h5py
import numpy as np
import pytest
from scipy import stats as sps

from app.analysis.session import ANALYSED, EXCLUDED, analyse_session
from app.analysis.stats import Thresholds

from .fixtures import TORQUE_PEAK_NM, SynthSession, SynthTrial, write_session


def _by_key(analysis):
    return {o.info.key: o for o in analysis.outcomes}


def _used(truth, n):
    return truth.cycles_in_last_30s()[-n:]


@pytest.fixture(scope="module")
def paperish(tmp_path_factory):
    path = str(tmp_path_factory.mktemp("walk") / "s.h5")
    session = SynthSession(
        trials=[
            SynthTrial("pos", "a", seed=1, duration_s=45.0),
            SynthTrial("pos", "b", seed=2, duration_s=36.0, stride_s=[1.35] * 40),  # fewest cycles
            SynthTrial("posh", "a", haptics=True, seed=3, safe_cycles=(20,)),
            SynthTrial("tq", "a", mode="torque", x_axis="stance", seed=4),
            SynthTrial("short", "a", seed=5, duration_s=20.0),
        ]
    )
    truths = write_session(path, session)
    return path, truths, analyse_session(path, Thresholds())


def test_cycle_count_is_the_fewest_any_usable_trial_has(paperish):
    _, truths, a = paperish
    fewest = min(len(truths[k].cycles_in_last_30s()) for k in ("pos/a", "pos/b", "posh/a", "tq/a"))
    assert fewest == len(truths["pos/b"].cycles_in_last_30s())
    assert a.cycles_compared == {"testing": fewest}
    for key in ("pos/a", "pos/b", "posh/a", "tq/a"):
        assert len(_by_key(a)[key].walking.cycles) == fewest


def test_position_trial_per_cycle_rms_are_the_known_errors_of_the_last_cycles(paperish):
    _, truths, a = paperish
    n = a.cycles_compared["testing"]
    for key in ("pos/a", "pos/b"):
        w, truth = _by_key(a)[key].walking, truths[key]
        idx = _used(truth, n)
        assert [w.row_offset + c.start for c in w.cycles] == [int(truth.strikes[k]) for k in idx]
        np.testing.assert_allclose(w.wrist_rms_deg, np.abs(truth.wrist_error_deg[idx]), rtol=1e-12)
        np.testing.assert_allclose(w.ankle_rms_deg, np.abs(truth.ankle_error_deg[idx]), rtol=1e-12)
        assert w.ankle_torque_rms_pct is None
        assert w.p_wrist == pytest.approx(
            sps.ttest_1samp(np.abs(truth.wrist_error_deg[idx]), 2.985, alternative="less").pvalue, rel=1e-9
        )
        assert w.p_ankle == pytest.approx(
            sps.ttest_1samp(np.abs(truth.ankle_error_deg[idx]), 2.3, alternative="less").pvalue, rel=1e-9
        )


def test_torque_trial_errors_are_over_stance_and_in_percent_of_the_maximum_measured_torque(paperish):
    _, truths, a = paperish
    n = a.cycles_compared["testing"]
    w, truth = _by_key(a)["tq/a"].walking, truths["tq/a"]
    idx = _used(truth, n)
    e_t = truth.torque_error_nm[idx]
    max_nm = TORQUE_PEAK_NM + e_t.max()  # flat-topped desired profile, measured = desired + e in stance
    assert w.ankle_torque_max_nm == pytest.approx(max_nm)
    np.testing.assert_allclose(w.ankle_torque_rms_pct, 100.0 * np.abs(e_t) / max_nm, rtol=1e-12)
    # the swing error (7°) is not part of the wrist RMS of a stance-displayed trial
    np.testing.assert_allclose(w.wrist_rms_deg, np.abs(truth.wrist_error_deg[idx]), rtol=1e-12)
    assert w.ankle_rms_deg is None
    assert w.p_ankle == pytest.approx(
        sps.ttest_1samp(100.0 * np.abs(e_t) / max_nm, 12.0, alternative="less").pvalue, rel=1e-9
    )


def test_cycles_in_the_safe_state_are_left_out_and_counted(paperish):
    _, truths, a = paperish
    o = _by_key(a)["posh/a"]
    truth = truths["posh/a"]
    end = truth.time_s[-1]
    assert truth.time_s[truth.strikes[20]] >= end - 30.0  # precondition: the safe cycle is in the window
    assert int(truth.strikes[20]) not in [o.walking.row_offset + c.start for c in o.walking.cycles]
    assert o.walking.excluded_safe == 1
    assert any("safe state" in f for f in o.flags)


def test_too_short_trial_is_excluded_not_fatal(paperish):
    _, _, a = paperish
    o = _by_key(a)["short/a"]
    assert o.state == EXCLUDED and o.walking is None
    assert "too short" in o.note and "30 s" in o.note
    assert sum(x.state == ANALYSED for x in a.outcomes) == 4


def test_direct_computation_from_the_hdf5_datasets_agrees(paperish):
    """The same numbers computed straight from the file with h5py, without the analysis code."""
    path, _, a = paperish
    n = a.cycles_compared["testing"]
    with h5py.File(path, "r") as f:
        g = f["trials"]["000_pos__a"]
        t = g["time_s"][...]
        hs = np.flatnonzero(g["heel_strike"][...])
        err = g["wrist_desired_deg"][...] - g["wrist_angle_deg"][...]
        aerr = g["ankle_desired_deg"][...] - g["ankle_angle_deg"][...]
    # cycles in the last 30 s, none of whose rows is in the last 0.5 s (the soft ramp out)
    pairs = [(s, e) for s, e in zip(hs[:-1], hs[1:], strict=True)
             if t[s] >= t[-1] - 30.0 and t[e - 1] < t[-1] - 0.5][-n:]
    wrist = [np.sqrt(np.mean(err[s:e] ** 2)) for s, e in pairs]
    ankle = [np.sqrt(np.mean(aerr[s:e] ** 2)) for s, e in pairs]
    w = _by_key(a)["pos/a"].walking
    np.testing.assert_allclose(w.wrist_rms_deg, wrist, rtol=1e-12)
    np.testing.assert_allclose(w.ankle_rms_deg, ankle, rtol=1e-12)
    assert w.wrist.mean == pytest.approx(np.mean(wrist)) and w.wrist.sd == pytest.approx(
        np.std(wrist, ddof=1)
    )


def test_aborted_trial_is_analysed_over_what_it_holds_and_flagged(tmp_path):
    path = str(tmp_path / "s.h5")
    truths = write_session(
        path,
        SynthSession(
            trials=[
                SynthTrial("pos", "a", seed=1),
                SynthTrial("pos", "b", seed=2, duration_s=38.0, status="aborted", reason="discomfort"),
            ]
        ),
    )
    o = _by_key(analyse_session(path, Thresholds()))["pos/b"]
    assert o.state == ANALYSED and o.flags == ("aborted: discomfort",)
    last_used = o.walking.cycles[-1]
    truth = truths["pos/b"]
    assert o.walking.row_offset + last_used.start == truth.strikes[truth.cycles_in_last_30s()[-1]]


def test_training_and_testing_walking_trials_are_equalised_separately(tmp_path):
    path = str(tmp_path / "s.h5")
    write_session(
        path,
        SynthSession(
            trials=[
                SynthTrial("train", "a", kind="training", seed=1, stride_s=[1.4] * 40),
                SynthTrial("test", "a", seed=2, stride_s=[1.1] * 50),
                SynthTrial("test", "b", seed=3, stride_s=[1.2] * 50),
            ]
        ),
    )
    a = analyse_session(path, Thresholds())
    assert a.cycles_compared["training"] == len(_by_key(a)["train/a"].walking.cycles)
    assert a.cycles_compared["testing"] == len(_by_key(a)["test/b"].walking.cycles)
    assert a.cycles_compared["training"] < a.cycles_compared["testing"]


def test_a_rerun_trial_replaces_the_earlier_group(tmp_path):
    path = str(tmp_path / "s.h5")
    write_session(
        path,
        SynthSession(
            trials=[
                SynthTrial("pos", "a", seed=1, status="interrupted", duration_s=31.0),
                SynthTrial("pos", "a", seed=2),
            ]
        ),
    )
    a = analyse_session(path, Thresholds())
    assert [o.info.name for o in a.outcomes] == ["001_pos__a"]
    assert a.session.superseded_groups == ("000_pos__a",)


def test_trial_missing_a_dataset_is_excluded_with_its_name(tmp_path):
    path = str(tmp_path / "s.h5")
    write_session(
        path,
        SynthSession(
            trials=[
                SynthTrial("pos", "a", seed=1),
                SynthTrial("pos", "b", seed=2, drop_datasets=("in_stance",)),
            ]
        ),
    )
    o = _by_key(analyse_session(path, Thresholds()))["pos/b"]
    assert o.state == EXCLUDED and "in_stance" in o.note


def test_rows_past_the_committed_n_rows_are_ignored(tmp_path):
    """A crash mid-write leaves rows past `n_rows` (recording_format.md, crash safety)."""
    clean, dirty = str(tmp_path / "clean.h5"), str(tmp_path / "dirty.h5")
    trials = [SynthTrial("pos", "a", seed=1), SynthTrial("tq", "a", mode="torque", x_axis="stance", seed=2)]
    write_session(clean, SynthSession(trials=trials))
    for t in trials:
        t.uncommitted_rows = 5000
    write_session(dirty, SynthSession(trials=trials))
    a, b = analyse_session(clean, Thresholds()), analyse_session(dirty, Thresholds())
    for oa, ob in zip(a.outcomes, b.outcomes, strict=True):
        np.testing.assert_array_equal(oa.walking.wrist_rms_deg, ob.walking.wrist_rms_deg)
        assert oa.info.n_rows == ob.info.n_rows
        assert ob.info.event_counts == oa.info.event_counts  # the uncommitted estop events are not counted
    np.testing.assert_array_equal(
        a.outcomes[1].walking.ankle_torque_rms_pct, b.outcomes[1].walking.ankle_torque_rms_pct
    )


@pytest.mark.parametrize("mode, x_axis", [("position", "gait"), ("torque", "stance")])
def test_an_error_confined_to_the_last_half_second_leaves_per_cycle_statistics_unchanged(tmp_path, mode, x_axis):
    """The soft ramp out (last 0.5 s) is not tracking: a heel strike at 44.8 s of a 45 s trial puts
    the cycle 43.6–44.8 s partly into it; a 10° / 10 N·m error there must not reach the statistics."""
    strides = [1.2] * 60  # strikes at 0.4 + 1.2 k: one at 44.8 s, inside the last 0.5 s
    stats = []
    for tail in (0.0, 10.0):
        path = str(tmp_path / f"tail{tail:g}_{mode}.h5")
        write_session(path, SynthSession(trials=[SynthTrial("t", "a", mode=mode, x_axis=x_axis, duration_s=45.0,
                                                            stride_s=strides, tail_error=tail, seed=3)]))
        w = _by_key(analyse_session(path, Thresholds()))["t/a"].walking
        stats.append((w.wrist_rms_deg, w.ankle_rms_deg if mode == "position" else w.ankle_torque_rms_pct,
                      [c.t_start_s for c in w.cycles]))
    (w0, a0, c0), (w1, a1, c1) = stats
    assert c0 == c1
    assert 43.6 not in [round(t, 6) for t in c1] and 42.4 in [round(t, 6) for t in c1]  # the cycle reaching into the ramp is left out
    np.testing.assert_array_equal(w0, w1)
    np.testing.assert_array_equal(a0, a1)
