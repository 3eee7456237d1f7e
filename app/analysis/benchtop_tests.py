"""The paper's five benchtop analyses (Sec. IV, Fig. 5); `benchtop.py` maps each test name to one.

Each reads the trial's datasets and its `benchtop_json` attribute (the test's segments; see
docs/recording_format.md) through `app.recording.reader`, and returns a `BenchtopResult`:

- frequency responses (ankle_position_response, ankle_torque_response, wrist_torque_response): per
  3 s segment a sine fit of input and output at that frequency (`frequency.sweep_response`, over the
  whole segment as the paper did) → Bode points, bandwidth (lowest frequency below −3 dB or lagging
  more than 150°), the 6 Hz trace of Fig. 5A. Input: `benchtop_reference`. Output: the measured ankle
  angle (encoders), each digit's strain gauge (the digit that strays furthest is the one shown; all
  three are in `metrics`), the F/T sensor's torque (`benchtop_measured`).
- wrist_static_torque: per step, the commanded wrist torque and the known, angle-compensated torque
  of the hanging mass, each averaged over the step's steady-state window (the paper: "each mass was
  allowed to reach steady state, and the motor torque commanded was averaged") → RMS error and R².
- ankle_torque_accuracy: every strain-gauge sample of the steady-state windows against the known
  applied torque (all three digits) → RMS error in N·m and in % of the largest applied torque (the
  conservative choice: the gauges' noise counts; the error of the window averages is in `metrics`).
"""

from __future__ import annotations

import json

import numpy as np

from app.analysis.benchtop_result import BenchtopResult
from app.analysis.cable import estimate_k_c
from app.analysis.frequency import FrequencyPoint, bandwidth_hz, bode_arrays, sweep_response
from app.analysis.static import static_accuracy
from app.core.params import DeviceParams
from app.recording.reader import SessionFileError, TrialInfo, read_signals

TRACE_HZ = 6.0
"""Fig. 5A shows each test's response to a 6 Hz input (the walking content's upper end, paper Sec. IV)."""
TRACE_S = 0.5
"""Length of the sample trace (three periods at 6 Hz), taken from the middle of its segment."""
POSITION_BANDWIDTH_MIN_HZ = 6.0
TORQUE_MAGNITUDE_DB = 1.0
TORQUE_LAG_MAX_DEG = 50.0
WRIST_JND_NM = 0.04
"""Wrist torque just-noticeable difference at the benchtop magnitudes (paper Sec. IV, ref. [39])."""
WRIST_R2_MIN = 0.99
ANKLE_TORQUE_PCT = 12.0
"""Ankle torque perception: stiffness changes above 12 % are detected (paper Sec. IV, ref. [47])."""
DIGITS = ("heel", "toe_lateral", "toe_medial")


_REFERENCE = ("time_s", "benchtop_reference")
ANKLE_POSITION_READS = (*_REFERENCE, "ankle_angle_deg")
ANKLE_TORQUE_READS = (*_REFERENCE, "digit_torque_nm")
WRIST_TORQUE_READS = (*_REFERENCE, "benchtop_measured")
WRIST_STATIC_READS = (*_REFERENCE, "wrist_torque_cmd_nm", "benchtop_measured")
ANKLE_ACCURACY_READS = (*_REFERENCE, "digit_torque_nm", "benchtop_measured", "motor_angle_cmd_deg", "digit_angle_deg")
"""The datasets each analysis reads."""


def _read(path: str, info: TrialInfo, names: tuple[str, ...]) -> tuple[dict, dict[str, np.ndarray]]:
    """The trial's `benchtop_json` and the committed rows of the datasets `names`."""
    if not info.benchtop_json:
        raise SessionFileError(f"trial {info.key}: no benchtop_json attribute (the test's segments); "
                               "was it recorded by a version without benchtop support?")
    sig = read_signals(path, info, names)
    data = {"time_s": sig.time_s, **{k: np.asarray(v, dtype=float) for k, v in sig.signals.items()}}
    return json.loads(info.benchtop_json), data


def _window(t: np.ndarray, start_s: float, end_s: float) -> np.ndarray:
    return (t >= start_s) & (t < end_s)


def _sweep(test: dict, t: np.ndarray, u: np.ndarray, y: np.ndarray, info: TrialInfo) -> list[FrequencyPoint]:
    segs = test["segments"]
    if not segs or t.size == 0 or t[-1] < segs[-1]["end_s"] - 0.01:
        have = f"{t[-1]:.1f} s" if t.size else "no rows"
        raise ValueError(f"trial {info.key} holds {have} but its sweep runs to {segs[-1]['end_s']:g} s "
                         f"(status {info.status}); re-run the trial")
    freqs = [s["frequency_hz"] for s in segs]
    return sweep_response(t, u, y, freqs, segment_s=test["seconds_each"], start_s=segs[0]["start_s"])


def _trace(test: dict, t: np.ndarray, u: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, ...]:
    seg = min(test["segments"], key=lambda s: abs(s["frequency_hz"] - TRACE_HZ))
    mid = 0.5 * (seg["start_s"] + seg["end_s"])
    rows = _window(t, mid - 0.5 * TRACE_S, mid + 0.5 * TRACE_S)
    return (t[rows] - t[rows][0] if rows.any() else t[rows], u[rows], y[rows])


def _response_metrics(points: list[FrequencyPoint]) -> dict[str, float | None]:
    f, m, ph = bode_arrays(points)
    at = int(np.argmin(np.abs(f - TRACE_HZ)))
    return {"bandwidth_hz": bandwidth_hz(f, m, -ph), "max_tested_hz": float(f.max()),
            "magnitude_db_min": float(m.min()), "magnitude_db_max": float(m.max()),
            "phase_lag_deg_max": float((-ph).max()), "trace_frequency_hz": float(f[at]),
            "magnitude_db_at_trace": float(m[at]), "phase_deg_at_trace": float(ph[at])}


def _bandwidth_text(m: dict) -> str:
    bw = m["bandwidth_hz"]
    return f"> {m['max_tested_hz']:g} Hz (not reached)" if bw is None else f"{bw:g} Hz"


def ankle_position_response(path: str, info: TrialInfo) -> BenchtopResult:
    """Mid-air position response (Sec. IV-B): reference ankle angle → encoder ankle angle."""
    test, d = _read(path, info, ANKLE_POSITION_READS)
    t, u, y = d["time_s"], d["benchtop_reference"], d["ankle_angle_deg"]
    points = _sweep(test, t, u, y, info)
    m = _response_metrics(points)
    bw = m["bandwidth_hz"]
    met = bw is None or bw > POSITION_BANDWIDTH_MIN_HZ
    return BenchtopResult(info, tuple(points), trace=_trace(test, t, u, y), units="deg", metrics=m,
                          targets=((f"position bandwidth > {POSITION_BANDWIDTH_MIN_HZ:g} Hz: {_bandwidth_text(m)}",
                                    met),))


def ankle_torque_response(path: str, info: TrialInfo) -> BenchtopResult:
    """Rigid-frame torque response (Sec. IV-A): reference digit torque → each digit's strain gauge."""
    test, d = _read(path, info, ANKLE_TORQUE_READS)
    t, u, gauges = d["time_s"], d["benchtop_reference"], d["digit_torque_nm"]
    per_digit = [_sweep(test, t, u, gauges[:, i], info) for i in range(3)]
    metrics: dict[str, float | None] = {}
    worst, worst_dev = 0, -1.0
    for i, points in enumerate(per_digit):
        mi = _response_metrics(points)
        for k in ("magnitude_db_min", "magnitude_db_max", "phase_lag_deg_max", "bandwidth_hz"):
            metrics[f"{DIGITS[i]}_{k}"] = mi[k]
        dev = max(abs(mi["magnitude_db_min"]), abs(mi["magnitude_db_max"]))
        if dev > worst_dev:
            worst, worst_dev = i, dev
    shown = _response_metrics(per_digit[worst])
    metrics = {**shown, "digit_shown": float(worst), **metrics}
    lo = min(metrics[f"{n}_magnitude_db_min"] for n in DIGITS)  # type: ignore[type-var]
    hi = max(metrics[f"{n}_magnitude_db_max"] for n in DIGITS)  # type: ignore[type-var]
    lag = max(metrics[f"{n}_phase_lag_deg_max"] for n in DIGITS)  # type: ignore[type-var]
    f_max = shown["max_tested_hz"]
    targets = (
        (f"magnitude degrades by less than {TORQUE_MAGNITUDE_DB:g} dB up to {f_max:g} Hz (paper's wording): "
         f"lowest {lo:+.2f} dB", lo > -TORQUE_MAGNITUDE_DB),
        (f"magnitude within ±{TORQUE_MAGNITUDE_DB:g} dB up to {f_max:g} Hz: {lo:+.2f} … {hi:+.2f} dB",
         lo > -TORQUE_MAGNITUDE_DB and hi < TORQUE_MAGNITUDE_DB),
        (f"phase lag < {TORQUE_LAG_MAX_DEG:g}° up to {f_max:g} Hz: {lag:.1f}°", lag < TORQUE_LAG_MAX_DEG),
    )
    notes = (f"all three digits analysed; the {DIGITS[worst]} (furthest from 0 dB) is shown",)
    trace = _trace(test, t, u, gauges[:, worst])
    return BenchtopResult(info, tuple(per_digit[worst]), trace=trace, units="N·m", notes=notes,
                          metrics=metrics, targets=targets)


def wrist_torque_response(path: str, info: TrialInfo) -> BenchtopResult:
    """Open-loop wrist torque response on the F/T sensor (Sec. IV-C): reference → sensor torque."""
    test, d = _read(path, info, WRIST_TORQUE_READS)
    t, u, y = d["time_s"], d["benchtop_reference"], d["benchtop_measured"]
    points = _sweep(test, t, u, y, info)
    m = _response_metrics(points)
    f, mag, _ = bode_arrays(points)
    rising = bool(mag[-1] > mag[int(np.argmin(np.abs(f - 1.0)))])
    m["magnitude_db_rise_to_max_hz"] = float(mag[-1] - mag[int(np.argmin(np.abs(f - 1.0)))])
    targets = ((f"bandwidth above the tested range (the paper did not reach it): {_bandwidth_text(m)}",
                m["bandwidth_hz"] is None),)
    notes = (("magnitude rises toward the highest frequency (approaching the capstan drive's resonance, "
              "as the paper saw)") if rising else "magnitude does not rise toward the highest frequency",)
    return BenchtopResult(info, tuple(points), trace=_trace(test, t, u, y), units="N·m", metrics=m,
                          targets=targets, notes=notes)


def _steady_means(test: dict, t: np.ndarray, signals: list[np.ndarray], info: TrialInfo) -> list[np.ndarray]:
    """Per step, the mean of each signal over the step's last `average_last_s` seconds."""
    avg = float(test["average_last_s"])
    out: list[list[float]] = [[] for _ in signals]
    for seg in test["segments"]:
        rows = _window(t, seg["end_s"] - avg, seg["end_s"])
        if rows.sum() < 2:
            raise ValueError(f"trial {info.key}: the step ending at {seg['end_s']:g} s holds no rows "
                             f"(recorded to {t[-1] if t.size else 0:.1f} s, status {info.status})")
        for k, sig in enumerate(signals):
            out[k].append(float(np.mean(sig[rows], axis=0)) if sig.ndim == 1 else np.mean(sig[rows], axis=0))
    return [np.asarray(o) for o in out]


def wrist_static_torque(path: str, info: TrialInfo) -> BenchtopResult:
    """Static wrist torque accuracy (Sec. IV-C): commanded torque against the hanging masses' torque."""
    test, d = _read(path, info, WRIST_STATIC_READS)
    commanded, known = _steady_means(test, d["time_s"], [d["wrist_torque_cmd_nm"], d["benchtop_measured"]], info)
    acc = static_accuracy(known, commanded)
    dirs = np.array([s["direction"] for s in test["segments"]])
    metrics: dict[str, float | None] = {"rms_error_nm": acc.rms_error, "r_squared": acc.r_squared,
                                        "max_known_nm": float(np.max(np.abs(known))), "steps": float(acc.n)}
    for name in ("extension", "flexion"):
        sel = dirs == name
        if sel.sum() >= 2:
            metrics[f"{name}_rms_error_nm"] = float(np.sqrt(np.mean((commanded[sel] - known[sel]) ** 2)))
    targets = ((f"RMS error < {WRIST_JND_NM:g} N·m (wrist torque JND): {acc.rms_error:.4f} N·m",
                acc.rms_error < WRIST_JND_NM),
               (f"linear fit R² > {WRIST_R2_MIN:g}: {acc.r_squared:.4f}", acc.r_squared > WRIST_R2_MIN))
    return BenchtopResult(info, static=acc, units="N·m", metrics=metrics, targets=targets,
                          static_points=(known, commanded),
                          notes=(f"{acc.n} steps: {len(test['values'])} masses × {test['repeats']} × "
                                 f"{'/'.join(test['directions'])}; steady state = last {test['average_last_s']:g} s "
                                 "of each step",))


def ankle_torque_accuracy(path: str, info: TrialInfo) -> BenchtopResult:
    """Strain-gauge measurement error against known applied torques (Sec. IV-A)."""
    test, d = _read(path, info, ANKLE_ACCURACY_READS)
    t, gauges, known = d["time_s"], d["digit_torque_nm"], d["benchtop_measured"]
    avg = float(test["average_last_s"])
    rows = np.zeros(t.shape, dtype=bool)
    for seg in test["segments"]:
        rows |= _window(t, seg["end_s"] - avg, seg["end_s"])
    if rows.sum() < 2:
        raise ValueError(f"trial {info.key}: no steady-state rows (status {info.status})")
    acc = static_accuracy(np.repeat(known[rows], 3), gauges[rows].ravel())
    known_avg, gauge_avg = _steady_means(test, t, [known, gauges], info)
    avg_acc = static_accuracy(np.repeat(known_avg, 3), gauge_avg.ravel())
    max_known = float(np.max(np.abs(known)))
    metrics: dict[str, float | None] = {
        "rms_error_nm": acc.rms_error, "rms_error_pct_of_max": acc.rms_error_pct_of_max,
        "max_applied_nm": max_known, "r_squared": acc.r_squared,
        "steady_mean_rms_error_nm": avg_acc.rms_error, "steady_mean_rms_error_pct_of_max": avg_acc.rms_error_pct_of_max}
    for i, name in enumerate(DIGITS):
        err = gauges[rows, i] - known[rows]
        metrics[f"{name}_rms_error_nm"] = float(np.sqrt(np.mean(err * err)))
    cmd_avg, digit_avg = _steady_means(test, t, [d["motor_angle_cmd_deg"], d["digit_angle_deg"]], info)
    notes = [f"every gauge sample of the steady-state windows, all three digits (last {avg:g} s of each step)"]
    try:  # the loaded-cable identification of Eq. 1's k_c (cable.py)
        fit = estimate_k_c(cmd_avg, digit_avg, gauge_avg, DeviceParams().drum_per_digit)
    except ValueError as e:
        notes.append(f"k_c not estimated: {e}")
    else:
        metrics["k_c_estimate_deg_per_nm"] = fit.k_c_deg_per_nm
        for i, name in enumerate(DIGITS):
            metrics[f"{name}_k_c_estimate_deg_per_nm"] = fit.slope_deg_per_nm[i]
            metrics[f"{name}_k_c_fit_r_squared"] = fit.r_squared[i]
        notes.append(f"k_c estimate (Eq. 1, drum °/N·m of gauge torque, {fit.n_steps} steps): {fit.k_c_deg_per_nm:.4f} "
                     f"(heel {fit.slope_deg_per_nm[0]:.4f}, toes {fit.slope_deg_per_nm[1]:.4f}, "
                     f"{fit.slope_deg_per_nm[2]:.4f})")
    targets = ((f"RMS measurement error < {ANKLE_TORQUE_PCT:g} % of the largest applied torque "
                f"({max_known:g} N·m): {acc.rms_error:.2f} N·m = {acc.rms_error_pct_of_max:.1f} %",
                acc.rms_error_pct_of_max < ANKLE_TORQUE_PCT),)
    keep = np.flatnonzero(rows)[:: max(1, int(rows.sum()) // 2000)]  # a readable scatter
    return BenchtopResult(info, static=acc, units="N·m", metrics=metrics, targets=targets,
                          static_points=(np.repeat(known[keep], 3), gauges[keep].ravel()), notes=tuple(notes))
