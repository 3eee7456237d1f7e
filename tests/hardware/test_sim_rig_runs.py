"""A simulated rig from a rig file, end to end: `teleop run --rig R.yaml` simulates the rig its `sim:`
section describes, `teleop analyze` sees it, the GUI's in-process link and the control process build
the same rig, and the session file records which values were used.

Expectations come from the physics, not from the code under test: the gauge error with the
hysteresis and the gain errors taken out is noise, offset and drift (their parameters' root sum of
squares); the loaded-cable k_c estimate moves with the cable's 1/k as the stretch and conduit-friction
terms worked out by hand predict (tests/benchtop/test_kc_identification.py has the same by-hand model).
"""

from __future__ import annotations

import contextlib
import io
import json
import math
import re
import time
from functools import cache
from pathlib import Path

import h5py
import numpy as np
import pytest

from app.analysis.command import run_analysis
from app.cli import main
from app.devices.sim.params import SimParams
from app.recording.reader import read_column
from app.recording.schema import FIELD_INDEX
from app.runtime.control.api import ControlStatus, StartTrial
from app.runtime.setup import SessionSetup, open_recorder, resolve
from app.runtime.stream import TrialEnd
from app.ui.main import make_link
from tests.benchtop.cable_by_hand import by_hand_slope_deg_per_nm

ROOT = Path(__file__).resolve().parents[2]
ACCURACY = ROOT / "protocols" / "benchtop_ankle_torque_accuracy.yaml"
SEED = 1
IDEAL_GAUGES = """rig: ideal-gauges
description: the simulated rig with its gauges' hysteresis and gain errors identified away
backend: sim
sim:
  sensors:
    strain_gauge_hysteresis_fraction: 0.0
    strain_gauge_gain_heel: 1.0
    strain_gauge_gain_lateral: 1.0
    strain_gauge_gain_medial: 1.0
"""
CABLE_STEPS = """name: cable_short
description: the loaded-cable test, one pass up and down
blocks:
  - name: cable_loading
    kind: benchtop
    posture: benchtop
    mode: ankle_torque_accuracy
    haptics: false
    trials:
      - name: loaded_cable
        trajectory:
          steps: {values: [0, 20, 40, 60, 40, 20], seconds_each: 3, repeats: 1, average_last_s: 1.5}
"""
SHORT_ACCURACY = CABLE_STEPS.replace("[0, 20, 40, 60, 40, 20]", "[0, 5, 10, 15]").replace("seconds_each: 3",
                                                                                        "seconds_each: 1.5")


def _cable_rig(k_n_per_m: float) -> str:
    return IDEAL_GAUGES.replace("ideal-gauges", f"cable-{k_n_per_m:g}") + f"""  prosthesis:
    cable_stiffness_n_per_m: {k_n_per_m:g}
"""


@cache
def _dir() -> Path:
    import tempfile

    return Path(tempfile.mkdtemp(prefix="teleop_simrig_"))


def _file(name: str, text: str) -> Path:
    p = _dir() / name
    p.write_text(text)
    return p


def _cli(*argv: str) -> tuple[int, str]:
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        code = main(list(argv))
    return code, out.getvalue()


@cache
def teleop_run(protocol: Path, rig_name: str, rig_text: str) -> Path:
    """`teleop run PROTOCOL --rig R.yaml --seed 1` (rig_text "" : the shipped rigs/sim.yaml): the session file."""
    rig = _file(rig_name, rig_text) if rig_text else ROOT / "rigs" / "sim.yaml"
    out = _dir() / f"out_{protocol.stem}_{rig_name}"
    code, stdout = _cli("run", str(protocol), "--rig", str(rig), "--seed", str(SEED), "--participant", "bench",
                        "--out", str(out), "--quiet")
    assert code == 0
    return Path(stdout.strip().splitlines()[-1])


def _steady(path: Path) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(time s, known N·m, gauges N·m ×3) of the steady windows (each step's last average_last_s)."""
    with h5py.File(path, "r") as f:
        (g,) = f["trials"].values()
        test = json.loads(g.attrs["benchtop_json"])
        t, known = g["time_s"][:], g["benchtop_measured"][:]
        gauges = read_column(g, "digit_torque_nm", 0, g["digit_torque_nm"].shape[0])
    avg = float(test["average_last_s"])
    rows = np.zeros(t.shape, dtype=bool)
    for seg in test["segments"]:
        rows |= (t >= seg["end_s"] - avg) & (t < seg["end_s"])
    return t[rows], known[rows], gauges[rows]


def _rms_metric(path: Path) -> float:
    (record,) = run_analysis(str(path), str(path.parent / "analysis")).summary["trials"]
    return float(record["benchtop"]["metrics"]["rms_error_nm"])


def test_a_rig_without_gauge_hysteresis_and_gain_errors_measures_what_noise_offset_and_drift_predict():
    ideal = teleop_run(ACCURACY, "ideal.yaml", IDEAL_GAUGES)
    shipped = teleop_run(ACCURACY, "shipped", "")
    s = SimParams().sensors
    t, known, gauges = _steady(ideal)
    # E[error²] = σ_n² + σ_o² + σ_d²·mean(1 − e^{−2t/τ_d}) (the drift starts at 0 when the gauges are
    # tared) + q²/12; the band: the 5th–95th percentile of three gauges' offsets and drifts (χ²₃/3: 0.12–2.6)
    drift_share = float(np.mean(1.0 - np.exp(-2.0 * t / s.strain_gauge_drift_tau_s)))
    floor = s.strain_gauge_noise_sd_nm ** 2 + s.strain_gauge_resolution_nm ** 2 / 12.0
    slow = s.strain_gauge_offset_sd_nm ** 2 + s.strain_gauge_drift_sd_nm ** 2 * drift_share
    low, high = math.sqrt(floor + 0.12 * slow), math.sqrt(floor + 2.6 * slow)
    rms = _rms_metric(ideal)
    assert low <= rms <= high, (low, rms, high)  # measured 0.489 N·m (band 0.42–0.63)
    assert 1.2 <= _rms_metric(shipped) <= 2.2  # the same seed on the shipped rig: the paper's 1.7 N·m
    # no load-proportional error left: the error's slope against the known torque is noise-small per
    # gauge (the shipped rig's gauges read low on loading: slope −η + gain error ≈ −0.165)
    for i in range(3):
        assert abs(np.polyfit(known, gauges[:, i] - known, 1)[0]) < 0.03
    _, known_s, gauges_s = _steady(shipped)
    assert np.mean([np.polyfit(known_s, gauges_s[:, i] - known_s, 1)[0] for i in range(3)]) < -0.06


def test_the_draws_of_the_seed_are_the_same_on_either_rig():
    # unloaded, neither the gain nor the hysteresis acts: the same seed reads the same offsets, drifts
    # and noise, bit for bit, whatever the rig file fixed
    _, known, ideal = _steady(teleop_run(ACCURACY, "ideal.yaml", IDEAL_GAUGES))
    _, known_s, shipped = _steady(teleop_run(ACCURACY, "shipped", ""))
    unloaded = known == 0.0
    assert np.array_equal(known, known_s) and unloaded.sum() > 1000
    assert np.array_equal(ideal[unloaded], shipped[unloaded])
    assert not np.array_equal(ideal[~unloaded], shipped[~unloaded])


def _by_hand_k_c(k_n_per_m: float, steps_nm: np.ndarray) -> float:
    """The loaded-cable slope from the physical parameters alone, for a cable of `k_n_per_m`
    (tests/benchtop/test_kc_identification.py's model)."""
    return by_hand_slope_deg_per_nm(steps_nm, k_n_per_m)


def _k_c_printed(path: Path) -> float:
    code, out = _cli("analyze", str(path), "--out", str(path.parent / "analysis"))
    assert code == 0
    (m,) = re.findall(r"k_c estimate \(Eq\. 1, drum °/N·m of gauge torque, 6 steps\): (\d+\.\d+)", out)
    return float(m)


def test_a_softer_cable_in_the_rig_file_raises_the_k_c_that_teleop_analyze_estimates_as_1_over_k_predicts():
    protocol = _file("cable_short.yaml", CABLE_STEPS)
    steps = np.array([0.0, 20, 40, 60, 40, 20])
    got = {k: _k_c_printed(teleop_run(protocol, f"cable_{k:g}.yaml", _cable_rig(k))) for k in (4.0e5, 2.0e5)}
    for k, estimate in got.items():
        assert estimate == pytest.approx(_by_hand_k_c(k, steps), rel=0.03)  # measured: 0.1367, 0.2610
    # halving k doubles the cable's own stretch per N·m (0.1146 → 0.2292 drum °/N·m) and its friction band
    assert got[2.0e5] - got[4.0e5] == pytest.approx(_by_hand_k_c(2.0e5, steps) - _by_hand_k_c(4.0e5, steps), rel=0.05)


def test_the_session_file_records_the_rig_file_and_its_sim_values():
    path = teleop_run(ACCURACY, "ideal.yaml", IDEAL_GAUGES)
    with h5py.File(path, "r") as f:
        a = f.attrs
        assert a["rig_path"] == str(_dir() / "ideal.yaml") and a["rig_yaml"] == IDEAL_GAUGES
        assert json.loads(a["rig_sim_json"]) == {"sensors": {
            "strain_gauge_hysteresis_fraction": 0.0, "strain_gauge_gain_heel": 1.0, "strain_gauge_gain_lateral": 1.0,
            "strain_gauge_gain_medial": 1.0}}
    with h5py.File(teleop_run(ACCURACY, "shipped", ""), "r") as f:
        assert f.attrs["rig_sim_json"] == "" and f.attrs["rig_path"].endswith("rigs/sim.yaml")


def _gui_session(tmp_path: Path, rig: Path, protocol: Path, speed: float = 1.0):
    return resolve(SessionSetup(participant="bench", protocol_path=str(protocol), out_dir=str(tmp_path / "gui"),
                                rig_path=str(rig), seed=SEED, speed=speed))


def _link_rows(link, spec, timeout_s: float = 60.0) -> np.ndarray:
    link.send(StartTrial(0, spec))
    blocks, deadline = [], time.monotonic() + timeout_s
    while True:
        items = link.poll()
        blocks += [x for x in items if isinstance(x, np.ndarray)]
        if any(isinstance(x, TrialEnd) for x in items):
            return np.concatenate(blocks)
        assert time.monotonic() < deadline, "the trial did not end"
        time.sleep(0.005)  # polling, as the GUI's frame timer does


@pytest.mark.parametrize("kind", ["inprocess", "process"])
def test_the_gui_links_simulate_the_rig_file_as_teleop_run_does(tmp_path, kind):
    protocol = _file("short_accuracy.yaml", SHORT_ACCURACY)
    rig = _file("ideal.yaml", IDEAL_GAUGES)
    session = _gui_session(tmp_path, rig, protocol, speed=50.0)
    link = make_link(session, kind)  # as `teleop gui --rig ideal.yaml` builds it
    if kind == "inprocess":
        link.speed = math.inf
    try:
        status = link.start()
        assert status.rig_error == "" and status.rig == "ideal-gauges"
        rows = _link_rows(link, session.plan.trials[0])
    finally:
        link.close()
    columns = [FIELD_INDEX[f"digit_torque_nm[{i}]"] for i in range(3)]
    sensed = rows[:, columns]
    with h5py.File(teleop_run(protocol, "ideal.yaml", IDEAL_GAUGES), "r") as f:
        (g,) = f["trials"].values()
        headless = read_column(g, "digit_torque_nm", 0, g["digit_torque_nm"].shape[0])
    with h5py.File(teleop_run(protocol, "shipped", ""), "r") as f:
        (g,) = f["trials"].values()
        shipped = read_column(g, "digit_torque_nm", 0, g["digit_torque_nm"].shape[0])
    assert sensed.shape == headless.shape
    assert np.allclose(sensed, headless, rtol=0, atol=1e-9)  # the same rig, tick for tick
    assert np.abs(sensed - shipped).max() > 1.0  # not the shipped rig's gauges


def test_the_guis_session_file_records_the_rig_file_too(tmp_path):
    rig = _file("ideal.yaml", IDEAL_GAUGES)
    session = _gui_session(tmp_path, rig, _file("short_accuracy.yaml", SHORT_ACCURACY))
    recorder = open_recorder(session, ControlStatus("none: test", 0))
    recorder.close()
    with h5py.File(recorder.path, "r") as f:
        assert f.attrs["rig_path"] == str(rig) and f.attrs["rig_yaml"] == IDEAL_GAUGES
        assert json.loads(f.attrs["rig_sim_json"])["sensors"]["strain_gauge_gain_medial"] == 1.0
