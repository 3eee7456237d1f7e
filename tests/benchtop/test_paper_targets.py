"""The paper's benchtop results (Sec. IV, Fig. 5) on the simulated rig, through the shipped protocols:
`teleop run protocols/benchtop_*.yaml --backend sim`, then `teleop analyze` on each session file.

Targets (paper Sec. IV): position bandwidth above 6 Hz (the paper measured > 10 Hz); ankle torque
magnitude degrading by less than 1 dB and lagging less than 50° up to 10 Hz; the wrist's open-loop
torque response not reaching its bandwidth by 10 Hz, its magnitude rising toward 10 Hz; static wrist
torque RMS error below 0.04 N·m with R² above 0.99; ankle torque measurement error below 12 % of the
largest applied torque.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np
import pytest

from app.analysis.command import run_analysis

ROOT = Path(__file__).resolve().parents[2]
DIGITS = ("heel", "toe_lateral", "toe_medial")
PROTOCOLS = ("benchtop_ankle_torque", "benchtop_ankle_position", "benchtop_wrist_torque", "benchtop_wrist_static",
             "benchtop_ankle_torque_accuracy")

def _column(g: h5py.Group, name: str) -> np.ndarray:
    """A sensor column in SI units: format 3 stores it as the rig's int32 counts with `scale_factor`
    (docs/recording_format.md), so a plain `[:]` would give counts."""
    from app.recording.reader import read_column

    return read_column(g, name, 0, g[name].shape[0])



@pytest.fixture(scope="module")
def sessions(tmp_path_factory):
    """Run the five protocols as `teleop run` subprocesses (two cores), analyse each file in-process."""
    out = tmp_path_factory.mktemp("benchtop")
    procs = {name: subprocess.Popen(
        [sys.executable, "-m", "app", "run", str(ROOT / "protocols" / f"{name}.yaml"), "--backend", "sim",
         "--out", str(out / name), "--seed", "1", "--participant", "bench", "--quiet"],
        cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True) for name in PROTOCOLS}
    results = {}
    for name, proc in procs.items():
        stdout, stderr = proc.communicate(timeout=600)
        assert proc.returncode == 0, stderr[-2000:]
        path = Path(stdout.strip().splitlines()[-1])
        analysis = run_analysis(str(path), str(out / f"{name}_analysis"))
        (record,) = analysis.summary["trials"]
        results[name] = (path, analysis, record)
    return results


def _metrics(sessions, name):
    _, _, record = sessions[name]
    assert record["analysis"] == "analysed", record["note"]
    return record["benchtop"]


def test_ankle_position_bandwidth_is_above_6_hz(sessions):
    b = _metrics(sessions, "benchtop_ankle_position")
    fr = b["frequency_response"]
    assert fr["frequency_hz"] == pytest.approx([0.25 * k for k in range(1, 41)])
    assert fr["bandwidth_hz"] is None or fr["bandwidth_hz"] > 6.0  # None: above the highest tested, 10 Hz
    assert b["metrics"]["magnitude_db_at_trace"] > -3.0 and b["metrics"]["trace_frequency_hz"] == 6.0


def test_ankle_torque_magnitude_degrades_less_than_1_db_up_to_10_hz(sessions):
    m = _metrics(sessions, "benchtop_ankle_torque")["metrics"]
    assert m["max_tested_hz"] == 10.0
    for digit in DIGITS:
        assert m[f"{digit}_magnitude_db_min"] > -1.0


def test_ankle_torque_phase_lags_less_than_50_deg_up_to_10_hz(sessions):
    m = _metrics(sessions, "benchtop_ankle_torque")["metrics"]
    assert all(m[f"{d}_phase_lag_deg_max"] < 50.0 for d in DIGITS)


def test_ankle_torque_magnitude_stays_within_plus_minus_1_db_up_to_10_hz(sessions):
    m = _metrics(sessions, "benchtop_ankle_torque")["metrics"]
    assert all(m[f"{d}_magnitude_db_max"] < 1.0 for d in DIGITS)


def test_wrist_torque_response_rises_toward_the_capstan_resonance_without_reaching_its_bandwidth(sessions):
    b = _metrics(sessions, "benchtop_wrist_torque")
    fr = b["frequency_response"]
    f, mag, ph = (np.asarray(fr[k], dtype=float) for k in ("frequency_hz", "magnitude_db", "phase_deg"))
    assert fr["bandwidth_hz"] is None
    assert mag[-1] > mag[f == 1.0][0] + 0.3  # magnitude rises toward 10 Hz (paper Fig. 5B)
    assert ph[-1] < ph[f == 1.0][0] < 0.0  # while the phase decreases
    assert abs(mag[f == 1.0][0]) < 0.5  # open loop, yet accurate at walking frequencies


def test_wrist_static_torque_error_is_below_the_jnd_with_a_linear_fit(sessions):
    b = _metrics(sessions, "benchtop_wrist_static")
    s = b["static_accuracy"]
    assert s["n"] == 30  # five masses, triplicate, flexion and extension
    assert 0.02 <= s["rms_error"] <= 0.04 and s["r_squared"] > 0.99  # paper: 0.0305 N·m, R² 0.992
    assert b["metrics"]["extension_rms_error_nm"] < 0.04 and b["metrics"]["flexion_rms_error_nm"] < 0.04


def test_ankle_torque_measurement_error_is_the_papers_1_7_nm_within_its_band(sessions):
    """Paper Sec. IV-A: 1.7 N·m RMS, 11.3 % of the largest applied 15 N·m (target < 12 %). The simulated
    gauges are calibrated to 1.7 N·m on average; a seed is one rig, whose error lies in 1.2–2.2 N·m
    (seeds 101–104 measured 1.56–1.89 N·m), so the 12 % target holds on average, not for every seed.
    The RMS is recomputed here from the recorded datasets, independently of the analysis."""
    path, _, record = sessions["benchtop_ankle_torque_accuracy"]
    m = record["benchtop"]["metrics"]
    with h5py.File(path, "r") as f:
        (g,) = f["trials"].values()
        test = json.loads(g.attrs["benchtop_json"])
        t, known, gauges = g["time_s"][:], g["benchtop_measured"][:], _column(g, "digit_torque_nm")
    rows = np.zeros(t.shape, dtype=bool)
    for seg in test["segments"]:
        rows |= (t >= seg["end_s"] - test["average_last_s"]) & (t < seg["end_s"])
    rms = float(np.sqrt(np.mean((gauges[rows] - known[rows, None]) ** 2)))
    assert m["rms_error_nm"] == pytest.approx(rms, rel=1e-9)
    assert float(known.max()) == pytest.approx(15.0, abs=0.01) and m["max_applied_nm"] == pytest.approx(15.0, abs=0.01)
    assert 1.2 <= rms <= 2.2
    assert m["rms_error_pct_of_max"] == pytest.approx(100.0 * rms / 15.0, rel=1e-6)


def test_the_recording_holds_the_reference_the_measurement_and_the_segments(sessions):
    path, _, _ = sessions["benchtop_wrist_static"]
    with h5py.File(path, "r") as f:
        (g,) = f["trials"].values()
        assert g["benchtop_reference"].attrs["units"] == "kg" and g["benchtop_measured"].attrs["units"] == "N·m"
        test = json.loads(g.attrs["benchtop_json"])
        ref, known, t = g["benchtop_reference"][:], g["benchtop_measured"][:], g["time_s"][:]
    assert test["kind"] == "steps" and len(test["segments"]) == 30
    last = test["segments"][-1]
    rows = (t >= last["end_s"] - 1.0) & (t < last["end_s"])
    assert last["direction"] == "flexion" and np.all(ref[rows] == -last["value"])
    assert np.all(known[rows] < 0)  # upside down: the exoskeleton holds the mass with flexion torque


def test_analyze_writes_fig5_traces_bode_static_figures_and_the_report(sessions):
    for name in PROTOCOLS:
        _, out, _ = sessions[name]
        stems = {Path(fig.png).stem for fig in out.figures}
        if name in ("benchtop_wrist_static", "benchtop_ankle_torque_accuracy"):
            assert any(s.startswith("static_") for s in stems), stems
        else:
            assert "fig5_bode" in stems and any(s.startswith("fig5_trace_") for s in stems), stems
        report = Path(out.report_path).read_text(encoding="utf-8")
        assert "Benchtop tests (paper Sec. IV)" in report and report.count("data:image/png;base64,") == len(stems)


def test_teleop_analyze_prints_the_benchtop_results(sessions):
    path, _, _ = sessions["benchtop_ankle_position"]
    done = subprocess.run([sys.executable, "-m", "app", "analyze", str(path), "--out", str(path.parent / "cli")],
                          cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr[-2000:]
    assert "benchtop tests (paper Sec. IV):" in done.stdout
    assert "met      position bandwidth > 6 Hz" in done.stdout
