"""Dry runs of every shipped protocol, headless against the simulated rig, checked from the HDF5 file
with nothing but h5py — what CI promises the lab (issue 3).

The protocols run as `teleop run` subprocesses, all at once (the machine has two cores), once per test
session; each test then reads the files.
"""

from __future__ import annotations

from pathlib import Path

import h5py
import numpy as np
import pytest

from app.protocol.loader import load_plan

ROOT = Path(__file__).resolve().parents[2]
PROTOCOLS = sorted((ROOT / "protocols").glob("*.yaml"))


def trials(path: Path) -> list[h5py.Group]:
    f = h5py.File(path, "r")
    return [f["trials"][k] for k in sorted(f["trials"])]


@pytest.mark.parametrize("protocol", [p.stem for p in PROTOCOLS])
def test_dry_run_completes_and_prints_the_file(sessions, protocol):
    rc, stdout, stderr, d = sessions[protocol]
    assert rc == 0, stderr[-2000:]
    path = Path(stdout.strip().splitlines()[-1])
    assert path.exists() and path.parent == d
    assert path.name.startswith(f"CI_{protocol}_")
    with h5py.File(path, "r") as f:
        assert f.attrs["format"] == "teleop-session"
        assert f.attrs["participant"] == "CI"
        assert f.attrs["session_status"] == "completed"
        assert f.attrs["protocol_yaml"] == (ROOT / "protocols" / f"{protocol}.yaml").read_text()
        plan = load_plan(ROOT / "protocols" / f"{protocol}.yaml")
        assert len(f["trials"]) == len(plan.trials)


def _session_file(sessions, protocol) -> Path:
    _, stdout, _, _ = sessions[protocol]
    return Path(stdout.strip().splitlines()[-1])


@pytest.mark.parametrize("protocol", [p.stem for p in PROTOCOLS])
def test_every_trial_is_recorded_as_the_plan_says(sessions, protocol):
    plan = load_plan(ROOT / "protocols" / f"{protocol}.yaml")
    groups = trials(_session_file(sessions, protocol))
    for spec, g in zip(plan.trials, groups, strict=True):
        a = g.attrs
        assert (a["block"], a["trial"], a["mode"], a["posture"], a["x_axis"]) == \
            (spec.block, spec.trial, spec.mode, spec.posture, spec.x_axis)
        assert bool(a["haptics"]) == spec.haptics
        assert a["status"] == "completed" and a["reason"] == ""
        assert a["planned_duration_s"] == spec.duration_s
        n = g["time_s"].shape[0]
        assert abs(n - spec.duration_s * 1000) <= 1  # every tick at 1 kHz, ±1 sample
        assert np.all(np.diff(g["time_s"][:]) > 0)
        for name in ("wrist_angle_deg", "ankle_angle_deg", "digit_torque_nm", "heel_strike", "ilc_on"):
            assert g[name].shape[0] == n and "units" in g[name].attrs
        haptics = g["haptics_on"][:]
        assert haptics.all() if spec.haptics else not haptics.any()
        t = g["time_s"][:]
        ilc = g["ilc_on"][:].astype(bool)
        if spec.ilc_on_at_s is None:
            assert not ilc.any() and np.isnan(a["ilc_on_at_s"])
        else:
            assert a["ilc_on_at_s"] == pytest.approx(spec.ilc_on_at_s)
            assert not ilc[t < spec.ilc_on_at_s - 1e-9].any() and ilc[t >= spec.ilc_on_at_s + 1e-9].all()
        if spec.posture == "walking":
            hs = t[g["heel_strike"][:].astype(bool)]
            strides = np.diff(hs)
            # the simulated participant walks at a 1.2 s mean stride (0.8-1.0 m/s, the paper Sec. V)
            assert len(hs) >= spec.duration_s / 1.4
            assert 1.1 < np.median(strides) < 1.4 and strides.min() > 0.6
            kinds = [k.decode() if isinstance(k, bytes) else k for k in g["events"]["kind"][:]]
            assert kinds.count("heel_strike") == len(hs)


def test_day2_has_ilc_at_210_s_in_every_position_walking_trial(sessions):
    groups = trials(_session_file(sessions, "day2_position_control"))
    walking = [g for g in groups if g.attrs["posture"] == "walking"]
    assert len(walking) == 4  # Fig. 6, day 2: testing without, then with haptics, two trajectories each
    for g in walking:
        assert g.attrs["ilc_on_at_s"] == 210.0
        assert g["time_s"].shape[0] == 300_000
