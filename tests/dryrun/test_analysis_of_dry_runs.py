"""`teleop analyze` on the dry run of every shipped protocol (issue 5): exit 0, the outputs, the
acceptance figures of the core, and the same numbers recomputed straight from the HDF5 datasets."""

from __future__ import annotations

import json
from pathlib import Path

import h5py
import numpy as np
import pytest

from app.analysis.command import analyze_main
from tests.dryrun.conftest import PROTOCOLS


def session_file(sessions, protocol: str) -> Path:
    return Path(sessions[protocol][1].strip().splitlines()[-1])


@pytest.fixture(scope="module")
def analyses(sessions, tmp_path_factory):
    out = tmp_path_factory.mktemp("analyses")
    done = {}
    for p in PROTOCOLS:
        d = out / p.stem
        rc = analyze_main([str(session_file(sessions, p.stem)), "--out", str(d)])
        done[p.stem] = (rc, d)
    return done


@pytest.mark.parametrize("protocol", [p.stem for p in PROTOCOLS])
def test_analyze_exits_0_and_writes_summary_figures_and_report(analyses, protocol):
    rc, d = analyses[protocol]
    assert rc == 0
    summary = json.loads((d / "summary.json").read_text())
    assert summary["trials"]
    html = (d / "report.html").read_text()
    assert "<img" in html and summary["session"]["participant"] == "CI"
    assert list(d.glob("*.png")) and list(d.glob("*.svg"))


def _text(v) -> str:
    return v.decode() if isinstance(v, bytes) else str(v)


def _usable_cycles(g: h5py.Group, ramp_s: float = 0.5) -> list[tuple[int, int]]:
    """The paper's cycle selection done again from the datasets alone (docs/analysis.md, Method 2–5):
    heel strike to the row before the next; wholly inside the last 30 s; no row in a soft ramp (from
    the ramp_in event for ramp_s; from the ramp_out event, at the latest ramp_s before the last row,
    to the end); no row in the safe state. Row ranges [a, b)."""
    n = int(g.attrs["n_rows"])
    time = g["time_s"][:n]
    safe = g["safe"][:n].astype(bool)
    hs = np.flatnonzero(g["heel_strike"][:n])
    ev = g["events"][: int(g.attrs["n_events"])]
    kinds, ev_t = [_text(k) for k in ev["kind"]], ev["t_s"]
    t_in = [t for k, t in zip(kinds, ev_t, strict=True) if k.endswith("ramp_in")]
    t_out = [t for k, t in zip(kinds, ev_t, strict=True) if k.endswith("ramp_out")]
    out_from = min([time[-1] - ramp_s, *t_out])
    cycles = []
    for a, b in zip(hs[:-1], hs[1:], strict=True):
        ta, tb = time[a], time[b - 1]
        if ta < time[-1] - 30.0:
            continue
        if any(ta <= t0 + ramp_s and tb >= t0 for t0 in t_in) or tb >= out_from:
            continue
        if safe[a:b].any():
            continue
        cycles.append((int(a), int(b)))
    return cycles


def _recompute(f: h5py.File, t: dict, n_cycles: int) -> tuple[float, list[float]]:
    """Mean per-cycle ankle RMS (deg, position) or stance torque RMS (% of the maximum measured ankle
    torque over the cycles used), over the last `n_cycles` usable cycles; and those cycles' start times."""
    g = f["trials"][t["group"]]
    time = g["time_s"][: int(g.attrs["n_rows"])]
    cycles = _usable_cycles(g)[-n_cycles:]
    vals = []
    for a, b in cycles:
        if t["mode"] == "position":
            e = g["ankle_desired_deg"][a:b] - g["ankle_angle_deg"][a:b]
        else:
            st = np.flatnonzero(g["in_stance"][a:b])
            first_run = st[: np.argmax(np.diff(np.append(st, st[-1] + 2)) != 1) + 1]  # the first stance
            e = (g["ankle_torque_desired_nm"][a:b] - g["ankle_torque_nm"][a:b])[first_run]
        vals.append(np.sqrt(np.nanmean(e ** 2)))
    vals = np.asarray(vals)
    starts = [float(time[a]) for a, _ in cycles]
    if t["mode"] == "position":
        return float(vals.mean()), starts
    peak = max(float(np.nanmax(g["ankle_torque_nm"][a:b])) for a, b in cycles)
    return float(100.0 * vals.mean() / peak), starts


@pytest.mark.parametrize("protocol", ["day1_torque_control", "day2_position_control", "demo"])
def test_reported_errors_meet_the_core_figures_and_match_the_datasets(sessions, analyses, protocol):
    """The selection is redone here (not taken from the summary under test): the equal cycle count is
    the fewest usable cycles of any walking trial in its group (testing / training)."""
    _, d = analyses[protocol]
    summary = json.loads((d / "summary.json").read_text())
    walking = [t for t in summary["trials"] if t["posture"] == "walking"]
    assert walking
    with h5py.File(session_file(sessions, protocol), "r") as f:
        usable = {t["group"]: len(_usable_cycles(f["trials"][t["group"]])) for t in walking}
        fewest = {kind: min(usable[t["group"]] for t in walking if t["kind"] == kind)
                  for kind in {t["kind"] for t in walking}}
        for t in walking:
            n = fewest[t["kind"]]
            assert t["cycles"] == n >= 20, (t["group"], t["cycles"], n)
            direct, starts = _recompute(f, t, n)
            np.testing.assert_allclose(t["cycle_start_s"], starts, atol=1e-9)
            if t["mode"] == "position":
                assert t["ankle_rms_deg"]["mean"] < 2.3  # human ankle proprioception
                assert direct == pytest.approx(t["ankle_rms_deg"]["mean"], rel=1e-6)
            else:
                assert t["ankle_torque_rms_pct"]["mean"] < 12.0  # ankle stiffness perception
                assert direct == pytest.approx(t["ankle_torque_rms_pct"]["mean"], rel=1e-6)
