"""`teleop identify` recovers a simulated rig's physical parameters from its benchtop sessions, along the
user's path: a rig file with known (non-default) parameters, the benchtop protocols run on it with
`teleop run --rig`, `teleop identify ... --out TWIN.yaml`, and the twin run again.

Preregistered (written before this rig was ever run): the bands are the measurement's resolution,
worked out from the instruments, not from the estimator's output —
- the digit encoder's 0.18° step q is not averaged away on a static digit, so a band of half-width w
  read at a step's largest load τ_max = 60 N·m is known to about q/2: the cable compliance c to
  (q/2)/τ_max, i.e. k to ±(q/2)/(τ_max·c) relative (±2.6 % here, taken as ±4 %); the conduit's μβ
  (band μβ·c·τ) to q/(c·τ_max) = ±0.033; the bedding stretch and the play's half-width to ±q/2 (the
  play's full width to ±q);
- the drum encoder's 0.044° step over 60 N·m bounds the drive's compliance to ±0.0005 drum °/N·m
  (±0.001 taken);
- the gauges' zero drift (OU, SD 0.3 N·m, 30 s) is not averaged away within a 1.5 s window: per
  step ±0.3 N·m on bands of 2η·τ with τ up to 60 N·m over ~40 steps → η to ±0.01, gains to ±0.02;
- the servo's phase at 1–10 Hz is read to ~0.1° against its 4–20° of lag → f_n to ±5 %.
The twin then gives the same benchtop accuracy figure as the rig it was identified on (gauge RMS error
within ±0.15 N·m: the drift's own scatter between two runs of one rig is ~0.1 N·m).
"""

from __future__ import annotations

import json
import math
from functools import cache
from pathlib import Path

import numpy as np
import pytest
import yaml

from app.cli import main
from app.recording.reader import read_session

ROOT = Path(__file__).resolve().parents[2]
TRUTH = {
    "prosthesis": {"cable_stiffness_n_per_m": 2.5e5, "drive_static_compliance_deg_per_nm": 0.008,
                   "cable_bedding_stretch_deg": 0.5, "bowden_capstan_mu_beta": 0.2, "bowden_play_deg": 0.6,
                   "servo_natural_frequency_hz": 40.0},
    "sensors": {"strain_gauge_hysteresis_fraction": 0.08, "strain_gauge_gain_heel": 0.95,
                "strain_gauge_gain_lateral": 1.04, "strain_gauge_gain_medial": 1.10},
}
PROTOCOLS = ("benchtop_ankle_torque_accuracy", "benchtop_cable_loading", "benchtop_ankle_position")
Q_DIGIT_DEG = 0.18
TAU_MAX_NM = 60.0
R_DIGIT_M = 0.05


def _c_deg_per_nm(k_n_per_m: float) -> float:
    return 1.0 / (k_n_per_m * R_DIGIT_M ** 2 * math.pi / 180.0)


def _rig(path: Path, name: str, sim: dict) -> Path:
    path.write_text(yaml.safe_dump({"rig": name, "backend": "sim", "arming": "none", "sim": sim}), encoding="utf-8")
    return path


def _run(rig: Path, protocol: str, out: Path, seed: int) -> str:
    before = set(out.glob("*.h5")) if out.exists() else set()
    code = main(["run", str(ROOT / "protocols" / f"{protocol}.yaml"), "--rig", str(rig), "--participant", "B",
                 "--seed", str(seed), "--out", str(out), "--quiet"])
    assert code == 0
    (new,) = set(out.glob("*.h5")) - before
    return str(new)


@cache
def _identified(tmp: str) -> tuple[dict, dict, list[str]]:
    d = Path(tmp)
    rig = _rig(d / "truth.yaml", "bench-truth", TRUTH)
    files = [_run(rig, p, d / "truth", seed=3) for p in PROTOCOLS]
    twin = d / "twin.yaml"
    assert main(["identify", *files, "--out", str(twin)]) == 0
    text = yaml.safe_load(twin.read_text(encoding="utf-8"))
    return text["sim"], text, files


@pytest.fixture(scope="module")
def identified(tmp_path_factory):
    return _identified(str(tmp_path_factory.mktemp("identify")))


def test_the_twin_is_a_simulated_rig_file_that_names_its_sources(identified):
    sim, text, files = identified
    assert text["backend"] == "sim"
    assert set(sim) == {"prosthesis", "sensors"}
    assert main(["rig", "check", str(Path(files[0]).parents[1] / "twin.yaml")]) == 0


def test_the_cable_and_drive_are_recovered_within_the_encoders_resolution(identified):
    sim = identified[0]["prosthesis"]
    t = TRUTH["prosthesis"]
    c = _c_deg_per_nm(t["cable_stiffness_n_per_m"])
    k_rel = (Q_DIGIT_DEG / 2) / (TAU_MAX_NM * c)
    assert k_rel < 0.04
    assert sim["cable_stiffness_n_per_m"] == pytest.approx(t["cable_stiffness_n_per_m"], rel=0.04)
    assert sim["bowden_capstan_mu_beta"] == pytest.approx(t["bowden_capstan_mu_beta"], abs=Q_DIGIT_DEG / (c * TAU_MAX_NM))
    assert sim["cable_bedding_stretch_deg"] == pytest.approx(t["cable_bedding_stretch_deg"], abs=Q_DIGIT_DEG / 2)
    assert sim["bowden_play_deg"] == pytest.approx(t["bowden_play_deg"], abs=Q_DIGIT_DEG)
    assert sim["drive_static_compliance_deg_per_nm"] == pytest.approx(t["drive_static_compliance_deg_per_nm"], abs=0.001)


def test_the_gauges_are_recovered_within_their_drift(identified):
    sim = identified[0]["sensors"]
    t = TRUTH["sensors"]
    assert sim["strain_gauge_hysteresis_fraction"] == pytest.approx(t["strain_gauge_hysteresis_fraction"], abs=0.01)
    for digit in ("heel", "lateral", "medial"):
        assert sim[f"strain_gauge_gain_{digit}"] == pytest.approx(t[f"strain_gauge_gain_{digit}"], abs=0.02)


def test_the_servo_is_recovered_from_the_drums_lag(identified):
    sim = identified[0]["prosthesis"]
    assert sim["servo_natural_frequency_hz"] == pytest.approx(TRUTH["prosthesis"]["servo_natural_frequency_hz"], rel=0.05)


def _gauge_rms_nm(path: str) -> float:
    from app.analysis.benchtop_tests import ankle_torque_accuracy

    info = read_session(path).trials[0]
    return float(ankle_torque_accuracy(path, info).metrics["rms_error_nm"])


def test_the_twin_reproduces_the_benchtop_accuracy_of_the_rig_it_came_from(identified, tmp_path):
    _, _, files = identified
    twin = Path(files[0]).parents[1] / "twin.yaml"
    again = _run(twin, "benchtop_ankle_torque_accuracy", tmp_path / "twin", seed=4)
    assert _gauge_rms_nm(again) == pytest.approx(_gauge_rms_nm(files[0]), abs=0.15)
    recorded = json.loads(str(read_session(again).attrs.get("rig_sim_json", "{}")) or "{}")
    assert recorded, "the session file records the rig file's sim parameters"
    assert np.isfinite(_gauge_rms_nm(again))


def test_identify_reports_the_same_k_c_as_teleop_analyze_of_the_loaded_cable_test(identified, capsys):
    """(Added after the preregistered tests above.) The k_c line is the protocols' value for this rig."""
    from app.analysis.command import run_analysis

    _, _, files = identified
    cable = next(f for f in files if "cable_loading" in f)
    capsys.readouterr()
    assert main(["identify", *files]) == 0
    line = next(x for x in capsys.readouterr().out.splitlines() if x.startswith("k_c of Eq. 1"))
    shown = float(line.split(": ")[1].split()[0])
    record = run_analysis(cable, str(Path(cable).with_suffix("")) + "_analysis").summary["trials"][0]
    assert shown == pytest.approx(record["benchtop"]["metrics"]["k_c_estimate_deg_per_nm"], abs=5e-5)
