"""`teleop analyze` end to end on synthetic sessions, and its bad-input errors (exit 2)."""

from __future__ import annotations

import json
import os

import h5py
import numpy as np
import pytest
from scipy import stats as sps

from app.analysis.command import analyze_main, default_out_dir

from .fixtures import SynthSession, SynthTrial, paper_like_session, write_session

SCHEMA_KEYS = {
    "block",
    "trial",
    "mode",
    "haptics",
    "status",
    "cycles",
    "wrist_rms_deg",
    "ankle_rms_deg",
    "ankle_torque_rms_pct",
    "p_wrist",
    "p_ankle",
}


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    """One full run with the default output folder, shared by the end-to-end checks."""
    d = tmp_path_factory.mktemp("e2e")
    path = str(d / "P01_synthetic_20240501-100000.h5")
    truths = write_session(path, paper_like_session())
    import contextlib
    import io

    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        code = analyze_main([path])
    return path, truths, code, out.getvalue(), err.getvalue()


def test_exit_0_and_outputs_in_the_default_folder(run):
    path, _, code, _, _ = run
    assert code == 0
    out = default_out_dir(path)
    assert out == os.path.join(os.path.dirname(path), "P01_synthetic_20240501-100000_analysis")
    for name in ("summary.json", "report.html", "fig7_rms_errors.png", "fig7_rms_errors.svg"):
        assert os.path.getsize(os.path.join(out, name)) > 0, name
    for group in ("001_pos__passive", "002_pos__active", "003_posh__passive", "004_torque__less_pf"):
        with open(os.path.join(out, f"cycles_{group}.png"), "rb") as fh:
            assert fh.read(8) == b"\x89PNG\r\n\x1a\n"
        with open(os.path.join(out, f"cycles_{group}.svg"), encoding="utf-8") as fh:
            assert "<svg" in fh.read(2000)


def test_summary_json_schema_and_numbers(run):
    path, truths, _, _, _ = run
    with open(os.path.join(default_out_dir(path), "summary.json"), encoding="utf-8") as fh:
        s = json.load(fh)
    sess = s["session"]
    assert sess["participant"] == "P01" and sess["protocol"] == "synthetic"
    assert sess["software_version"] == "0.1.0-test"
    assert sess["late_ticks"] == 2
    assert sess["safety_events"] == {"total": 1, "by_kind": {"safety:saturation": 1}}
    assert sess["thresholds"] == {"wrist_deg": 2.985, "ankle_deg": 2.3, "ankle_torque_pct": 12.0}
    trials = {f"{t['block']}/{t['trial']}": t for t in s["trials"]}
    assert list(trials) == [
        "train_seated/sine",
        "pos/passive",
        "pos/active",
        "posh/passive",
        "torque/less_pf",
        "bench/sweep",
    ]
    for t in trials.values():
        assert set(t) >= SCHEMA_KEYS
    n = sess["cycles_compared"]["testing"]
    assert n == min(
        len(truths[k].cycles_in_last_30s())
        for k in ("pos/passive", "pos/active", "posh/passive", "torque/less_pf")
    )
    pos = trials["pos/passive"]
    idx = truths["pos/passive"].cycles_in_last_30s()[-n:]
    expected = np.abs(truths["pos/passive"].wrist_error_deg[idx])
    assert pos["cycles"] == n and pos["analysis"] == "analysed" and pos["ankle_torque_rms_pct"] is None
    assert pos["wrist_rms_deg"]["mean"] == pytest.approx(expected.mean())
    assert pos["wrist_rms_deg"]["sd"] == pytest.approx(expected.std(ddof=1))
    assert pos["p_wrist"] == pytest.approx(
        sps.ttest_1samp(expected, 2.985, alternative="less").pvalue, rel=1e-9
    )
    assert trials["torque/less_pf"]["ankle_rms_deg"] is None
    assert trials["torque/less_pf"]["ankle_torque_rms_pct"]["mean"] > 0
    assert trials["posh/passive"]["safety_events"] == {"total": 1, "by_kind": {"safety:saturation": 1}}
    assert trials["pos/passive"]["safety_events"]["total"] == 0
    assert trials["pos/active"]["status"] == "aborted"
    assert trials["pos/active"]["flags"] == ["aborted: participant discomfort"]
    bench = trials["bench/sweep"]
    assert bench["analysis"] == "not_analysed" and bench["cycles"] is None and bench["wrist_rms_deg"] is None
    assert "benchtop analysis not available" in bench["note"]


def test_printed_table_and_progress(run):
    _, _, _, out, err = run
    lines = out.splitlines()
    header = lines[0]
    for col in (
        "block/trial",
        "mode",
        "haptics",
        "cycles",
        "wrist RMS",
        "ankle RMS",
        "p wrist",
        "p ankle",
        "status",
    ):
        assert col in header
    row = next(line for line in lines if line.startswith("torque/less_pf"))
    assert " %" in row and "torque" in row and "completed" in row
    assert "aborted (participant discomfort)" in next(line for line in lines if line.startswith("pos/active"))
    assert "not analysed (benchtop analysis not available)" in out
    assert "teleop analyze: reading trial" in err and "report.html" in err


def test_report_html_is_self_contained_with_metadata(run):
    path, _, _, _, _ = run
    out = default_out_dir(path)
    with open(os.path.join(out, "report.html"), encoding="utf-8") as fh:
        page = fh.read()
    n_png = len([f for f in os.listdir(out) if f.endswith(".png")])
    assert page.count('src="data:image/png;base64,') == n_png == 5
    assert 'src="http' not in page and "<link" not in page
    for text in (
        "P01",
        "synthetic",
        "0.1.0-test",
        "late ticks",
        "saturation: 1",
        "pos/active",
        "benchtop analysis not available",
    ):
        assert text in page, text


def test_thresholds_file_changes_the_tests(tmp_path, capsys):
    path = str(tmp_path / "s.h5")
    write_session(path, SynthSession(trials=[SynthTrial("pos", "a", seed=1), SynthTrial("pos", "b", seed=2)]))
    thr = tmp_path / "thr.yaml"
    thr.write_text("wrist_deg: 0.2\n")  # below every per-cycle wrist error (0.4–1.2°)
    assert analyze_main([path, "--out", str(tmp_path / "o"), "--thresholds", str(thr)]) == 0
    s = json.loads((tmp_path / "o" / "summary.json").read_text())
    assert s["session"]["thresholds"]["wrist_deg"] == 0.2
    assert all(t["p_wrist"] > 0.99 for t in s["trials"])
    assert "wrist 0.2 deg" in capsys.readouterr().out


def _expect_exit_2(argv, capsys, match):
    code = analyze_main(argv)
    err = capsys.readouterr().err
    assert code == 2
    last = err.strip().splitlines()[-1]
    assert last.startswith("teleop analyze: error:") and match in last, err
    assert "Traceback" not in err


def test_not_an_hdf5_file(tmp_path, capsys):
    p = tmp_path / "notes.h5"
    p.write_text("hello")
    _expect_exit_2([str(p)], capsys, "not an HDF5 file")
    _expect_exit_2([str(tmp_path / "missing.h5")], capsys, "no such file")


def test_hdf5_of_another_format_or_version(tmp_path, capsys):
    p = str(tmp_path / "other.h5")
    with h5py.File(p, "w") as f:
        f.create_dataset("x", data=np.arange(3))
    _expect_exit_2([p], capsys, "another format")
    p2 = str(tmp_path / "newer.h5")
    write_session(p2, SynthSession(trials=[SynthTrial("pos", "a")]))
    with h5py.File(p2, "a") as f:
        f.attrs["format_version"] = 4
    _expect_exit_2([p2], capsys, "format version 4")


def test_no_completed_trial(tmp_path, capsys):
    p = str(tmp_path / "s.h5")
    write_session(
        p,
        SynthSession(
            trials=[
                SynthTrial("pos", "a", status="aborted", reason="estop"),
                SynthTrial("pos", "b", status="interrupted"),
            ]
        ),
    )
    _expect_exit_2([p], capsys, "no completed trial")


def test_every_trial_too_short(tmp_path, capsys):
    p = str(tmp_path / "s.h5")
    write_session(
        p,
        SynthSession(
            trials=[SynthTrial("pos", "a", duration_s=25.0), SynthTrial("pos", "b", duration_s=10.0)]
        ),
    )
    _expect_exit_2([p], capsys, "too short")


def test_one_short_trial_among_good_ones_is_flagged_not_fatal(tmp_path, capsys):
    p = str(tmp_path / "s.h5")
    write_session(
        p, SynthSession(trials=[SynthTrial("pos", "a", seed=1), SynthTrial("pos", "b", duration_s=12.0)])
    )
    out_dir = tmp_path / "o"
    assert analyze_main([p, "--out", str(out_dir)]) == 0
    row = next(line for line in capsys.readouterr().out.splitlines() if line.startswith("pos/b"))
    assert "EXCLUDED: too short" in row
    s = json.loads((out_dir / "summary.json").read_text())
    assert [t["analysis"] for t in s["trials"]] == ["analysed", "excluded"]


def test_bad_thresholds_file_and_bad_arguments(tmp_path, capsys):
    p = str(tmp_path / "s.h5")
    write_session(p, SynthSession(trials=[SynthTrial("pos", "a")]))
    thr = tmp_path / "t.json"
    thr.write_text('{"wrist": 1}')
    _expect_exit_2([p, "--thresholds", str(thr)], capsys, "unknown key")
    assert analyze_main([]) == 2  # argparse: missing SESSION.h5
    assert "usage" in capsys.readouterr().err


def test_session_of_only_unanalysed_kinds_is_listed_not_failed(tmp_path, capsys):
    p = str(tmp_path / "s.h5")
    write_session(
        p,
        SynthSession(
            trials=[
                SynthTrial(
                    "bench",
                    "sweep",
                    mode="wrist_torque_response",
                    posture="benchtop",
                    kind="benchtop",
                    x_axis="time",
                    duration_s=2.0,
                ),
            ]
        ),
    )
    assert analyze_main([p, "--out", str(tmp_path / "o")]) == 0
    captured = capsys.readouterr()
    assert "not analysed (benchtop analysis not available)" in captured.out
    assert "note: no trial of a kind this version analyses" in captured.err


def test_cycles_csv_holds_every_per_cycle_error_in_long_format(run):
    """cycles.csv (for R/JASP): one row per trial, cycle and measure, the values of summary.json."""
    import csv

    path, _, code, stdout, _ = run
    assert code == 0 and "cycles.csv" in stdout
    out = default_out_dir(path)
    with open(os.path.join(out, "cycles.csv"), newline="", encoding="utf-8") as fh:
        rows = list(csv.DictReader(fh))
    with open(os.path.join(out, "summary.json"), encoding="utf-8") as fh:
        summary = json.load(fh)
    assert rows and set(rows[0]) == {"session", "participant", "protocol", "group", "block", "trial", "kind",
                                     "mode", "haptics", "cycle", "t_start_s", "measure", "value"}
    expected = 0
    for rec in summary["trials"]:
        for measure, values in (rec.get("per_cycle") or {}).items():
            if values is None:
                continue
            got = [r for r in rows if (r["block"], r["trial"], r["measure"]) == (rec["block"], rec["trial"], measure)]
            assert [int(r["cycle"]) for r in got] == list(range(1, len(values) + 1))
            assert [float(r["value"]) for r in got] == values  # 17 digits: the same floats
            assert [float(r["t_start_s"]) for r in got] == pytest.approx(rec["cycle_start_s"], abs=5e-4)
            assert {r["haptics"] for r in got} == {str(int(rec["haptics"]))}
            expected += len(values)
    assert expected == len(rows) and expected > 0
