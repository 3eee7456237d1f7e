"""Synthetic session files in the documented format (docs/recording_format.md), written with h5py.

Walking trials have heel strikes at known rows and, in every gait cycle k, a constant known error
(desired − measured = −e_k) over the part of the cycle the analysis uses, so each per-cycle RMS is
exactly |e_k|. Outside that part (swing of stance-displayed trials, the partial strides before the
first and after the last heel strike, rows the safety layer held) the error is made deliberately
different, so an analysis using the wrong rows gives wrong numbers.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import h5py
import numpy as np

RATE_HZ = 1000
SWING_ERROR_DEG = 7.0
"""Wrist error in swing of stance-displayed trials (must not enter their wrist RMS)."""
SWING_TORQUE_ERROR_NM = 4.0
OUTSIDE_ERROR = 25.0
"""Error before the first and after the last heel strike (partial strides)."""
TORQUE_PEAK_NM = 100.0


@dataclass
class SynthTrial:
    block: str
    trial: str
    mode: str = "position"
    haptics: bool = False
    posture: str = "walking"
    kind: str = "testing"
    x_axis: str = "gait"
    duration_s: float = 45.0
    status: str = "completed"
    reason: str = ""
    stride_s: Sequence[float] | None = None
    """Stride times in order; default: seeded random 1.1–1.3 s."""
    first_strike_s: float = 0.4
    stance_frac: float = 0.62
    wrist_error_deg: Sequence[float] | None = None
    """Per-cycle wrist error (default: seeded random 0.4–1.2°)."""
    ankle_error_deg: Sequence[float] | None = None
    torque_error_nm: Sequence[float] | None = None
    safe_cycles: Sequence[int] = ()
    """Cycle numbers (0 = first complete cycle) in which the `safe` flag is raised for a few rows."""
    late_ticks: int = 0
    safety_events: Sequence[str] = ()
    """Kinds (without the `safety:` prefix) written to the events table."""
    drop_datasets: Sequence[str] = ()
    uncommitted_rows: int = 0
    """Rows of garbage appended past the committed `n_rows` (what a crash mid-write leaves)."""
    seed: int = 0
    tail_error: float = 0.0
    """Added to the wrist, ankle and torque errors over the last `tail_s` of the trial (what the
    controller's soft ramp out does to the tracking: it blends the command to the passive hold)."""
    tail_s: float = 0.5


RAMP_S = 0.5
"""The controller's soft ramp (app.core.params.Gains.ramp_s default): the analysis leaves out cycles
with rows in the first or the last RAMP_S of a trial."""


@dataclass
class Truth:
    """What the fixture put in a trial: the rows of its heel strikes and each cycle's errors."""

    group: str
    time_s: np.ndarray
    strikes: np.ndarray
    stance_stop: np.ndarray
    """Exclusive end row of stance of each complete cycle."""
    wrist_error_deg: np.ndarray
    ankle_error_deg: np.ndarray
    torque_error_nm: np.ndarray
    safe_cycles: tuple[int, ...] = ()

    def cycles_in_last_30s(self) -> list[int]:
        """Indices of complete cycles lying wholly in the last 30 s, not in the safe state and with no
        row in the soft ramp in (first RAMP_S) or ramp out (last RAMP_S)."""
        end = self.time_s[-1]
        out = []
        for k in range(len(self.strikes) - 1):
            t0, t1 = self.time_s[self.strikes[k]], self.time_s[self.strikes[k + 1]]
            last_row_t = self.time_s[self.strikes[k + 1] - 1]
            in_ramp = t0 < RAMP_S or last_row_t >= end - RAMP_S
            if t0 >= end - 30.0 and t1 <= end and k not in self.safe_cycles and not in_ramp:
                out.append(k)
        return out


@dataclass
class SynthSession:
    participant: str = "P01"
    protocol_name: str = "synthetic"
    trials: list[SynthTrial] = field(default_factory=list)
    seed: int = 7


def _ds(g: h5py.Group, name: str, data: np.ndarray, units: str, drop: Sequence[str]) -> None:
    if name in drop:
        return
    d = g.create_dataset(name, data=data, chunks=True, maxshape=(None, *data.shape[1:]))
    d.attrs["units"] = units


def _strikes(t: SynthTrial, n: int, rng: np.random.Generator) -> np.ndarray:
    rows = []
    row = int(round(t.first_strike_s * RATE_HZ))
    k = 0
    while row < n:
        rows.append(row)
        if t.stride_s is not None:
            if k >= len(t.stride_s):
                break
            stride = t.stride_s[k]
        else:
            stride = rng.uniform(1.1, 1.3)
        row += int(round(stride * RATE_HZ))
        k += 1
    return np.array(rows, dtype=int)


def _per_cycle(
    values: Sequence[float] | None, n: int, rng: np.random.Generator, lo: float, hi: float
) -> np.ndarray:
    if values is None:
        return rng.uniform(lo, hi, n)
    v = np.asarray(values, dtype=float)
    if v.size < n:
        v = np.resize(v, n)
    return v[:n]


def write_trial(f: h5py.File, index: int, t: SynthTrial) -> Truth:
    rng = np.random.default_rng(t.seed + 1000 * index)
    n = int(round(t.duration_s * RATE_HZ))
    time_s = np.arange(n) / RATE_HZ
    group = f"{index:03d}_{t.block}__{t.trial}"
    g = f["trials"].create_group(group)
    for key, val in {
        "block": t.block,
        "trial": t.trial,
        "kind": t.kind,
        "mode": t.mode,
        "haptics": t.haptics,
        "posture": t.posture,
        "x_axis": t.x_axis,
        "trajectory": "synthetic.csv",
        "planned_duration_s": 300.0,
        "duration_s": t.duration_s,
        "status": t.status,
        "reason": t.reason,
        "ilc_on_at_s": float("nan"),
        "late_ticks": t.late_ticks,
        "notes": "",
        "index": index,
        "gains_json": "{}",
        "device_json": "{}",
    }.items():
        g.attrs[key] = val

    strikes = _strikes(t, n, rng)
    ncyc = max(len(strikes) - 1, 0)
    e_w = _per_cycle(t.wrist_error_deg, ncyc, rng, 0.4, 1.2)
    e_a = _per_cycle(t.ankle_error_deg, ncyc, rng, 0.3, 1.0)
    e_t = _per_cycle(t.torque_error_nm, ncyc, rng, 2.0, 9.0)

    pct = np.zeros(n)
    stance = np.zeros(n, dtype=bool)
    heel = np.zeros(n, dtype=bool)
    heel[strikes] = True
    wrist_err = np.full(n, OUTSIDE_ERROR)
    ankle_err = np.full(n, OUTSIDE_ERROR)
    torque_des = np.zeros(n)
    torque_err = np.full(n, OUTSIDE_ERROR)
    safe = np.zeros(n, dtype=bool)
    stance_stop = []
    for k in range(ncyc):
        a, b = strikes[k], strikes[k + 1]
        s_end = a + int(round(t.stance_frac * (b - a)))
        stance_stop.append(s_end)
        pct[a:b] = 100.0 * np.arange(b - a) / (b - a)
        stance[a:s_end] = True
        ankle_err[a:b] = e_a[k]
        if t.x_axis == "stance":
            wrist_err[a:s_end] = e_w[k]
            wrist_err[s_end:b] = SWING_ERROR_DEG
        else:
            wrist_err[a:b] = e_w[k]
        m = s_end - a  # trapezoid: ramp up 30 %, flat peak 40 %, ramp down 30 % of stance
        ramp = max(int(0.3 * m), 1)
        prof = np.full(m, TORQUE_PEAK_NM)
        prof[:ramp] = np.linspace(0.0, TORQUE_PEAK_NM, ramp, endpoint=False)
        prof[m - ramp :] = np.linspace(TORQUE_PEAK_NM, 0.0, ramp)
        torque_des[a:s_end] = prof
        torque_err[a:s_end] = e_t[k]
        torque_err[s_end:b] = SWING_TORQUE_ERROR_NM
        if k in t.safe_cycles:
            safe[a + 10 : a + 20] = True
    if t.tail_error:
        tail = time_s >= time_s[-1] - t.tail_s
        wrist_err[tail] += t.tail_error
        ankle_err[tail] += t.tail_error
        torque_err[tail] += t.tail_error
    wrist_des = 10.0 * np.sin(2 * np.pi * pct / 100.0)
    wrist = wrist_des + wrist_err
    if t.mode == "position":
        ankle_des = 0.8 * wrist_des
        ankle = ankle_des + ankle_err
        torque = torque_des + 3.0  # measured torque exists; its error is not analysed in position mode
        torque_des_rec = np.full(n, np.nan)
    else:
        ankle_des = np.full(n, np.nan)
        ankle = 0.1 * wrist_des
        torque = torque_des + torque_err
        torque_des_rec = torque_des
    drop = t.drop_datasets
    _ds(g, "time_s", time_s, "s", drop)
    for name, data, units in [
        ("wrist_angle_deg", wrist, "deg"),
        ("wrist_desired_deg", wrist_des, "deg"),
        ("wrist_torque_cmd_nm", 0.01 * torque, "N·m"),
        ("ankle_angle_deg", ankle, "deg"),
        ("ankle_desired_deg", ankle_des, "deg"),
        ("ankle_torque_nm", torque, "N·m"),
        ("ankle_torque_desired_nm", torque_des_rec, "N·m"),
        ("digit_angle_deg", np.zeros((n, 3)), "deg"),
        ("digit_desired_deg", np.zeros((n, 3)), "deg"),
        ("digit_torque_nm", np.zeros((n, 3)), "N·m"),
        ("digit_torque_desired_nm", np.zeros((n, 3)), "N·m"),
        ("motor_angle_deg", np.zeros((n, 3)), "deg"),
        ("motor_angle_cmd_deg", np.zeros((n, 3)), "deg"),
        ("gait_phase_pct", pct, "%"),
        ("stance_phase_pct", np.where(stance, pct / t.stance_frac, 100.0), "%"),
        ("display_x", pct, "%"),
        ("heel_strike", heel, "bool"),
        ("in_stance", stance, "bool"),
        ("ilc_on", np.zeros(n, dtype=bool), "bool"),
        ("haptics_on", np.full(n, t.haptics), "bool"),
        ("safe", safe, "bool"),
        ("late_s", np.zeros(n), "s"),
    ]:
        _ds(g, name, data, units, drop)
    sdt = h5py.string_dtype()
    ev_dtype = np.dtype([("t_s", "f8"), ("kind", sdt), ("detail", sdt)])
    events = [(0.0, "trial_start", "")]
    events += [(float(time_s[r]), "heel_strike", "") for r in strikes]
    events += [(1.0 + i, f"safety:{kind}", "synthetic") for i, kind in enumerate(t.safety_events)]
    events.append((float(time_s[-1]) if n else 0.0, "trial_end", t.status))
    g.create_dataset("events", data=np.array(events, dtype=ev_dtype), maxshape=(None,), chunks=True)
    g.attrs["n_rows"] = n
    g.attrs["n_events"] = len(events)
    if t.uncommitted_rows:
        _append_garbage(g, t.uncommitted_rows)
    return Truth(
        group, time_s, strikes, np.array(stance_stop, dtype=int), e_w, e_a, e_t, tuple(t.safe_cycles)
    )


def _append_garbage(g: h5py.Group, extra: int) -> None:
    """Rows past n_rows: heel strikes every 100 rows, huge errors, late times, bogus events."""
    for name, d in g.items():
        if not isinstance(d, h5py.Dataset):
            continue
        n0 = d.shape[0]
        d.resize(n0 + extra, axis=0)
        if name == "time_s":
            d[n0:] = d[n0 - 1] + (1 + np.arange(extra)) / RATE_HZ
        elif name == "heel_strike":
            d[n0:] = (np.arange(extra) % 100) == 0
        elif name == "events":
            d[n0:] = np.array([(0.0, "safety:estop", "uncommitted")] * extra, dtype=d.dtype)
        elif d.dtype == bool:
            d[n0:] = True
        else:
            d[n0:] = 1e6


def write_session(path: str, session: SynthSession) -> dict[str, Truth]:
    """Write the session file; returns the truth of each trial by its `block/trial` key."""
    truths: dict[str, Truth] = {}
    with h5py.File(path, "w") as f:
        a = f.attrs
        a["format"] = "teleop-session"
        a["format_version"] = 1
        a["participant"] = session.participant
        a["protocol_name"] = session.protocol_name
        a["protocol_path"] = "protocols/synthetic.yaml"
        a["protocol_yaml"] = "name: synthetic\n"
        a["software_version"] = "0.1.0-test"
        a["start_time"] = "2024-05-01T10:00:00+00:00"
        a["backend"] = "sim"
        a["seed"] = session.seed
        a["fit_toe_offset_deg"] = 0.0
        a["fit_height_m"] = 0.0
        a["wrist_side"] = "right"
        a["session_status"] = "completed"
        a["realtime_priority"] = "virtual"
        f.create_group("trials")
        for i, t in enumerate(session.trials):
            truths[f"{t.block}/{t.trial}"] = write_trial(f, i, t)
    return truths


def paper_like_session() -> SynthSession:
    """Day-2-and-day-1-like session: position without and with haptics, torque, a seated training
    trial, a benchtop trial, and one walking trial aborted early (still ≥ 30 s)."""
    return SynthSession(
        trials=[
            SynthTrial(
                "train_seated", "sine", posture="seated", kind="training", x_axis="time", duration_s=5.0
            ),
            SynthTrial("pos", "passive", seed=1),
            SynthTrial(
                "pos", "active", seed=2, duration_s=40.0, status="aborted", reason="participant discomfort"
            ),
            SynthTrial("posh", "passive", haptics=True, seed=3, late_ticks=2, safety_events=("saturation",)),
            SynthTrial("torque", "less_pf", mode="torque", x_axis="stance", seed=4, duration_s=50.0),
            SynthTrial(
                "bench",
                "sweep",
                mode="ankle_torque_response",
                posture="benchtop",
                kind="benchtop",
                x_axis="time",
                duration_s=2.0,
            ),
        ]
    )
