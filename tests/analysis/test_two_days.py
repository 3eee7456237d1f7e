"""`teleop analyze DAY1.h5 DAY2.h5`: the equal-count rule spans both files, one Fig. 7 for both days."""

from __future__ import annotations

import contextlib
import io
import json
import os

import numpy as np

from app.analysis.command import analyze_main
from app.analysis.figures import rms_bars
from app.analysis.session import analyse_session, analyse_sessions
from app.analysis.stats import Thresholds

from .fixtures import SynthSession, SynthTrial, write_session


def _days(tmp_path):
    d1, d2 = str(tmp_path / "day1.h5"), str(tmp_path / "day2.h5")
    t1 = write_session(d1, SynthSession(protocol_name="day1", trials=[
        SynthTrial("torque", "less_pf", mode="torque", x_axis="stance", seed=1, duration_s=40.0,
                   stride_s=[1.45] * 40),  # the fewest cycles of both days
        SynthTrial("torque", "more_pf", mode="torque", x_axis="stance", seed=2, duration_s=40.0)]))
    t2 = write_session(d2, SynthSession(protocol_name="day2", trials=[
        SynthTrial("pos", "passive", seed=3, duration_s=40.0, stride_s=[1.1] * 40),
        SynthTrial("posh", "passive", haptics=True, seed=4, duration_s=40.0)]))
    return d1, d2, t1, t2


def test_cycle_count_is_the_fewest_of_either_day(tmp_path):
    d1, d2, t1, t2 = _days(tmp_path)
    fewest = min(len(t.cycles_in_last_30s()) for truths in (t1, t2) for t in truths.values())
    assert fewest == len(t1["torque/less_pf"].cycles_in_last_30s())
    alone = analyse_session(d2, Thresholds())
    assert alone.cycles_compared["testing"] > fewest  # day 2 alone would use more
    a1, a2 = analyse_sessions([d1, d2], Thresholds())
    for a, truths in ((a1, t1), (a2, t2)):
        for o in a.outcomes:
            truth = truths[o.info.key]
            idx = truth.cycles_in_last_30s()[-fewest:]
            err = truth.torque_error_nm if o.info.mode == "torque" else truth.wrist_error_deg
            assert len(o.walking.cycles) == fewest
            if o.info.mode == "position":
                np.testing.assert_allclose(o.walking.wrist_rms_deg, np.abs(err[idx]), rtol=1e-12)


def test_command_with_two_files_writes_one_fig7_and_a_summary_of_both(tmp_path):
    d1, d2, t1, _ = _days(tmp_path)
    out = str(tmp_path / "both")
    so, se = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(so), contextlib.redirect_stderr(se):
        code = analyze_main([d1, d2, "--out", out])
    assert code == 0, se.getvalue()
    fewest = len(t1["torque/less_pf"].cycles_in_last_30s())
    with open(os.path.join(out, "summary.json"), encoding="utf-8") as fh:
        s = json.load(fh)
    assert [f["session"]["protocol"] for f in s["files"]] == ["day1", "day2"]
    assert s["cycles_compared"] == {"testing": fewest}
    assert all(t["cycles"] == fewest for f in s["files"] for t in f["trials"])
    for name in ("fig7_rms_errors.png", "report_d1.html", "report_d2.html", "d1_cycles_000_torque__less_pf.png",
                 "d2_cycles_000_pos__passive.png"):
        assert os.path.getsize(os.path.join(out, name)) > 0, name
    assert "day 1" in so.getvalue() and "day 2" in so.getvalue()


def test_fig7_labels_say_which_day_each_bar_is_from(tmp_path):
    d1, d2, _, _ = _days(tmp_path)
    analyses = analyse_sessions([d1, d2], Thresholds())
    results = [o.walking for a in analyses for o in a.outcomes]
    fig = rms_bars(results, Thresholds(), ["day 1", "day 1", "day 2", "day 2"])
    labels = [t.get_text() for t in fig.axes[0].get_xticklabels()]
    assert [lab.split("\n")[0] for lab in labels] == ["day 1", "day 1", "day 2", "day 2"]
