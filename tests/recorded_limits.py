"""Every recorded command against the limits, for any test that has a recording (a session file, or
the rows a `MemorySink` or the ring collected): the dry runs, the control process, the GUI sessions.

The limits come from the parameters alone (`tests/core/limits.py`: DeviceParams, Gains, the fit), not
from the safety layer that enforces them. Checked on every row:
- wrist torque |τ| ≤ min(Gains.wrist_torque_limit_nm, DeviceParams.wrist_torque_max_nm), and its change
  from the row before ≤ Gains.wrist_torque_rate_max_nm_s · dt, except the drop to 0 in a safe row;
- in a safe row the wrist torque is exactly 0;
- each drum command within its range, from the first row, and its change from the row before
  ≤ the drum velocity limit · dt.
"""

from __future__ import annotations

import json

import numpy as np

from app.core.params import DeviceParams, Fit, Gains
from app.recording.schema import ROW_FIELDS
from tests.core.limits import EPS, Limits

_DRUM_CMD = [ROW_FIELDS.index(f"motor_angle_cmd_deg[{i}]") for i in range(3)]


def check_commands(wrist_nm: np.ndarray, drum_cmd_deg: np.ndarray, safe: np.ndarray, lim: Limits,
                   where: str = "") -> int:
    """Assert every row's commands within `lim`; the number of rows checked."""
    wrist_nm = np.asarray(wrist_nm, dtype=float)
    drum = np.asarray(drum_cmd_deg, dtype=float).reshape(-1, 3)
    safe = np.asarray(safe).astype(bool)
    n = len(wrist_nm)
    assert n == len(drum) == len(safe) and n > 0, where
    assert np.all(np.isfinite(wrist_nm)) and np.all(np.isfinite(drum)), f"{where}: a non-finite command"
    bad = np.flatnonzero(np.abs(wrist_nm) > lim.wrist_nm + EPS)
    assert not bad.size, f"{where}: wrist torque {wrist_nm[bad[0]]!r} N·m beyond ±{lim.wrist_nm} at row {bad[0]}"
    assert not np.any(wrist_nm[safe] != 0.0), f"{where}: wrist torque in a safe row"
    step = np.abs(np.diff(wrist_nm))
    drop = safe[1:] & (wrist_nm[1:] == 0.0)
    bad = np.flatnonzero((step > lim.wrist_step_nm + EPS) & ~drop)
    assert not bad.size, (f"{where}: wrist torque changed {step[bad[0]]:.4g} N·m in one tick at row {bad[0] + 1} "
                          f"(rate limit {lim.wrist_step_nm:.4g})")
    lo, hi = np.asarray(lim.drum_lo), np.asarray(lim.drum_hi)
    bad = np.argwhere((drum < lo - EPS) | (drum > hi + EPS))
    assert not bad.size, (f"{where}: drum {bad[0][1]} command {drum[tuple(bad[0])]:.4g}° outside "
                          f"[{lo[bad[0][1]]:.4g}, {hi[bad[0][1]]:.4g}] at row {bad[0][0]}")
    dstep = np.abs(np.diff(drum, axis=0))
    bad = np.argwhere(dstep > lim.drum_step_deg + EPS)
    assert not bad.size, (f"{where}: drum {bad[0][1]} moved {dstep[tuple(bad[0])]:.4g}° in one tick at row "
                          f"{bad[0][0] + 1} (velocity limit {lim.drum_step_deg:.4g}°/tick)")
    return n


def check_rows(rows: np.ndarray, lim: Limits, where: str = "") -> int:
    """Rows in `ROW_FIELDS` order (a MemorySink trial, ring rows)."""
    rows = np.asarray(rows, dtype=float)
    return check_commands(rows[:, ROW_FIELDS.index("wrist_torque_cmd_nm")], rows[:, _DRUM_CMD],
                          rows[:, ROW_FIELDS.index("safe")] == 1.0, lim, where)


def limits_of_group(attrs, gains: Gains | None = None, device: DeviceParams | None = None,
                    fit: Fit | None = None) -> Limits:
    """The limits of a recorded trial: the given parameters (e.g. from the protocol, compiled anew),
    else the group's `gains_json` / `device_json`; the fit from the session's root attributes."""
    gains = gains or Gains(**json.loads(attrs["gains_json"]))
    device = device or DeviceParams(**json.loads(attrs["device_json"]))
    return Limits(device, gains, fit or Fit())


def session_fit(root_attrs) -> Fit:
    return Fit(float(root_attrs["fit_toe_offset_deg"]), float(root_attrs["fit_height_m"]),
               str(root_attrs["wrist_side"]))


def check_session_file(path, plan=None) -> int:
    """Every row of every trial of a session file; with `plan` (the protocol compiled anew), its
    trials' gains and device are the limits and must equal what the file recorded. Rows checked."""
    import h5py

    total = 0
    with h5py.File(path, "r") as f:
        fit = session_fit(f.attrs)
        groups = [f["trials"][k] for k in sorted(f["trials"])]
        specs = {s.key: s for s in plan.trials} if plan is not None else {}
        for g in groups:
            n = int(g.attrs["n_rows"])
            if n == 0:
                continue
            spec = specs.get(f"{g.attrs['block']}/{g.attrs['trial']}")
            if plan is not None:
                assert spec is not None, f"{g.name}: not in the plan"
                assert Gains(**json.loads(g.attrs["gains_json"])) == spec.gains, f"{g.name}: gains differ"
                assert DeviceParams(**json.loads(g.attrs["device_json"])) == spec.device, f"{g.name}: device"
            lim = limits_of_group(g.attrs, spec.gains if spec else None, spec.device if spec else None, fit)
            total += check_commands(g["wrist_torque_cmd_nm"][:n], g["motor_angle_cmd_deg"][:n], g["safe"][:n],
                                    lim, f"{path}:{g.name}")
    return total
