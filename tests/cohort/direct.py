"""The paper's walking errors computed straight from session files with h5py and numpy, written
apart from app/analysis to check the cohort table against (docs/analysis.md states the rules):
complete cycles heel strike → heel strike lying in the last 30 s, none of whose rows is in the ramp
out, the same count for every trial of a participant (its last n), per-cycle RMS, their mean."""

from __future__ import annotations

from pathlib import Path

import h5py
import numpy as np

WINDOW_S = 30.0


def latest_groups(path: str | Path) -> list[tuple[dict, h5py.Group]]:
    """(attrs, group) of the latest group per block/trial, in plan order; the file stays open."""
    f = h5py.File(path, "r")
    latest: dict[tuple[str, str], h5py.Group] = {}
    for name in sorted(f["trials"]):
        g = f["trials"][name]
        latest[(str(g.attrs["block"]), str(g.attrs["trial"]))] = g
    return [(dict(g.attrs), g) for g in sorted(latest.values(), key=lambda g: int(g.attrs["index"]))]


def _cycles(g: h5py.Group) -> tuple[np.ndarray, list[tuple[int, int]]]:
    t = g["time_s"][:]
    hs = np.flatnonzero(g["heel_strike"][:] > 0)
    events = g["events"][:]
    outs = [float(e["t_s"]) for e in events if e["kind"] in (b"lifecycle:ramp_out", "lifecycle:ramp_out")]
    ramp_out = min([t[-1] - 0.5, *outs])
    safe = g["safe"][:] > 0
    cyc = [(a, b) for a, b in zip(hs[:-1], hs[1:], strict=True)
           if t[a] >= t[-1] - WINDOW_S and t[b] <= t[-1] and t[b - 1] < ramp_out and not safe[a:b].any()]
    return t, cyc


def wrist_errors(paths: list[str]) -> dict[tuple[int, str, bool], float]:
    """(day, block, haptics) → mean per-cycle wrist RMS error (°) over the participant's equal count."""
    trials = []
    for day, p in enumerate(paths, 1):
        for attrs, g in latest_groups(p):
            _, cyc = _cycles(g)
            trials.append((day, attrs, g, cyc))
    n = min(len(c) for *_, c in trials)
    out = {}
    for day, attrs, g, cyc in trials:
        wrist = g["wrist_angle_deg"]  # format 3: the encoder's counts, unpacked as any CF reader does
        err = g["wrist_desired_deg"][:] - (wrist[:] * wrist.attrs.get("scale_factor", 1.0)
                                           + wrist.attrs.get("add_offset", 0.0))
        rms = [np.sqrt(np.mean(err[a:b] ** 2)) for a, b in cyc[len(cyc) - n:]]
        out[(day, str(attrs["block"]), bool(attrs["haptics"]))] = float(np.mean(rms))
    return out
