"""A benchtop trial's line in the session tree shows no gait-cycle count: the known loads on the heel
trip the heel-strike detector, and "3 cycles" on a trial without a step misled (seen on the GUI)."""

from __future__ import annotations

from pathlib import Path

from app.analysis.trial_check import check_trial
from app.cli import main
from app.recording.reader import read_session

ROOT = Path(__file__).resolve().parents[2]


def test_a_benchtop_trial_counts_late_ticks_and_safety_but_no_cycles(tmp_path):
    assert main(["run", str(ROOT / "protocols" / "benchtop_ankle_torque_accuracy.yaml"), "--backend", "sim",
                 "--participant", "B", "--out", str(tmp_path), "--quiet"]) == 0
    (path,) = tmp_path.glob("*.h5")
    info = read_session(str(path)).trials[0]
    check = check_trial(str(path), info)
    assert check.heel_strikes > 0  # the detector did fire on the known loads
    text = check.text()
    assert "cycle" not in text
    assert text.endswith(f"{check.late_ticks} late · {check.safety_events} safety")
    assert text.startswith("no error figures for a benchtop trial")
