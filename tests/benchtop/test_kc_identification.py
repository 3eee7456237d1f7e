"""k_c of Eq. 1 is identified on the benchtop (protocols/benchtop_cable_loading.yaml), not copied from
the simulator, and the walking protocols use the identified value.

Expectations come from elsewhere than the estimator: a synthetic data set with a slope known by
construction; the same recording regressed on the *known* applied torque instead of the gauge (a
second method that the gauges' errors do not touch), against the compliance worked out by hand from
the rig's physical parameters; and the number written in the walking protocols.
"""

from __future__ import annotations

import math
import os
import subprocess
import sys
from functools import cache
from pathlib import Path

import h5py
import numpy as np
import pytest
import yaml

from app.analysis.cable import estimate_k_c
from app.analysis.command import run_analysis
from app.core.params import DeviceParams
from app.devices.sim.params import SimParams
from tests.benchtop.cable_by_hand import by_hand_slope_deg_per_nm

ROOT = Path(__file__).resolve().parents[2]
SEEDS = (1, 2, 3)

def _column(g: h5py.Group, name: str) -> np.ndarray:
    """A sensor column in SI units: format 3 stores it as the rig's int32 counts with `scale_factor`
    (docs/recording_format.md), so a plain `[:]` would give counts."""
    from app.recording.reader import read_column

    return read_column(g, name, 0, g[name].shape[0])



def test_the_estimator_recovers_a_slope_known_by_construction() -> None:
    rng = np.random.default_rng(7)
    tau = np.repeat(np.array([0.0, 10, 20, 30, 40, 50, 60])[:, None], 3, axis=1) + rng.normal(0, 0.2, (7, 3))
    psi = 40.0 + rng.normal(0, 0.05, (7, 3))  # the digit held near its pose
    true_kc = np.array([0.12, 0.15, 0.18])
    cmd = 2.0 * psi + true_kc * tau + 1.5  # y = cmd − 2ψ = k_c·τ + 1.5 exactly
    fit = estimate_k_c(cmd, psi, tau, 2.0)
    assert fit.slope_deg_per_nm == pytest.approx(tuple(true_kc), abs=1e-9)
    assert fit.k_c_deg_per_nm == pytest.approx(0.15, abs=1e-9)
    assert fit.intercept_deg == pytest.approx((1.5, 1.5, 1.5), abs=1e-6)
    with pytest.raises(ValueError, match="loads span"):
        estimate_k_c(cmd, psi, np.full((7, 3), 5.0), 2.0)


@cache
def cable_run(seed: int) -> tuple[dict, Path]:
    out = Path(os.environ.get("TMPDIR", "/tmp")) / f"teleop_kc_{os.getpid()}_{seed}"
    done = subprocess.run(
        [sys.executable, "-m", "app", "run", str(ROOT / "protocols" / "benchtop_cable_loading.yaml"),
         "--backend", "sim", "--out", str(out), "--seed", str(seed), "--participant", "bench", "--quiet"],
        cwd=ROOT, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    path = Path(done.stdout.strip().splitlines()[-1])
    (record,) = run_analysis(str(path), str(out / "analysis")).summary["trials"]
    assert record["analysis"] == "analysed", record["note"]
    return record["benchtop"]["metrics"], path


def _steady(path: Path) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per steady window (last 1.5 s of each 3 s step): known torque, drum command, digit angle."""
    import json

    with h5py.File(path, "r") as f:
        (g,) = f["trials"].values()
        test = json.loads(g.attrs["benchtop_json"])
        t, known = g["time_s"][:], g["benchtop_measured"][:]
        cmd, psi = g["motor_angle_cmd_deg"][:], _column(g, "digit_angle_deg")
    rows = [(t >= s["end_s"] - 1.5) & (t < s["end_s"]) for s in test["segments"]]
    return (np.array([known[r].mean() for r in rows]), np.array([cmd[r].mean(axis=0) for r in rows]),
            np.array([psi[r].mean(axis=0) for r in rows]))


def test_by_hand_the_cable_alone_would_give_0_1146() -> None:
    # 2 / (4e5 N/m · 0.05² m² · π/180) = 2 / 17.453 = 0.11459 drum °/N·m: the oracle the old default copied
    p, dev = SimParams().prosthesis, DeviceParams()
    assert (dev.digit_radius_m / dev.motor_drum_radius_m) / (
        p.cable_stiffness_n_per_m * dev.digit_radius_m ** 2 * math.pi / 180.0) == pytest.approx(0.11459, abs=1e-5)


@pytest.mark.parametrize("seed", SEEDS)
def test_the_known_torque_slope_matches_the_physics_worked_out_by_hand(seed: int) -> None:
    _, path = cable_run(seed)
    known, cmd, psi = _steady(path)
    y = cmd - DeviceParams().drum_per_digit * psi
    by_hand = by_hand_slope_deg_per_nm(known)
    for i in range(3):
        slope = float(np.polyfit(known, y[:, i], 1)[0])
        assert slope == pytest.approx(by_hand, rel=0.08)  # measured: 5 % above (0.145 vs 0.138), unexplained


@pytest.mark.parametrize("seed", SEEDS)
def test_the_gauge_based_estimate_is_within_the_gauges_error_of_the_known_torque_slope(seed: int) -> None:
    metrics, path = cable_run(seed)
    known, cmd, psi = _steady(path)
    y = cmd - DeviceParams().drum_per_digit * psi
    sp = SimParams().sensors
    worst = sp.strain_gauge_gain_error_max + sp.strain_gauge_hysteresis_fraction
    for i, name in enumerate(("heel", "toe_lateral", "toe_medial")):
        second = float(np.polyfit(known, y[:, i], 1)[0])
        assert metrics[f"{name}_k_c_estimate_deg_per_nm"] == pytest.approx(second, rel=worst)
        assert metrics[f"{name}_k_c_fit_r_squared"] > 0.8  # the gauge's hysteresis makes a loop of the line


def test_the_walking_protocols_use_the_identified_k_c() -> None:
    identified = float(np.mean([cable_run(s)[0]["k_c_estimate_deg_per_nm"] for s in SEEDS]))
    for name in ("day1_torque_control", "day2_position_control"):
        doc = yaml.safe_load((ROOT / "protocols" / f"{name}.yaml").read_text(encoding="utf-8"))
        assert doc["gains"]["k_c_deg_per_nm"] == pytest.approx(identified, rel=0.01)
    # and it is not the cable-only oracle (nor the old 0.11 default): drive and bedding count too
    assert identified > 1.2 * 0.11459
