"""Benchtop trajectories of a protocol (paper Sec. IV): `sweep:` and `steps:` -> spec dataclasses.

    trajectory: {sweep: {frequencies_hz: [1, 2, 3] | {start: 1, stop: 10, step: 1},
                         amplitude: 5, seconds_each: 3, offset: 0}}
    trajectory: {steps: {values: [0.1, 0.2, 0.4], seconds_each: 6, repeats: 3,
                         directions: [extension, flexion], average_last_s: 2}}

Amplitude, offset and values are in the units of the trial's test (`app.core.benchtop.REFERENCE_UNITS`:
deg for ankle_position_response, N·m for the torque tests, kg of hanging mass for wrist_static_torque);
checks that need the test (ranges, rates, directions) are in `checks.py`, where the mode is known.
"""

from __future__ import annotations

import math
from typing import Any

from app.core.benchtop import WRIST_DIRECTIONS
from app.protocol.errors import Report, one_of
from app.protocol.schema import (
    INVALID,
    MAX_DURATION_S,
    check_keys,
    describe_type,
    join,
    read_number,
    read_positive,
)
from app.protocol.spec import BENCHTOP_LEAD_S, StepsTrajectory, SweepTrajectory
from app.protocol.yamltree import YList, YMap, YNode, YScalar

BENCHTOP_FORMS = ("sweep", "steps")
SWEEP_KEYS = ("frequencies_hz", "amplitude", "seconds_each", "offset")
RANGE_KEYS = ("start", "stop", "step")
STEPS_KEYS = ("values", "seconds_each", "repeats", "directions", "average_last_s")
SWEEP_MAX_FREQUENCY_HZ = 100.0
"""Ten samples per period at the 1 kHz loop; the paper's sweeps stop at 10 Hz."""
MAX_SWEEP_STEPS = 400
MAX_STEP_VALUES = 50
MAX_REPEATS = 20
SWEEP_MAX_SECONDS_EACH_S = 60.0
"""The longest a sweep holds one frequency."""
STEPS_MAX_SECONDS_S = 600.0
"""The longest a step (`seconds_each`, `average_last_s`) lasts."""
UNITS_HINT = "deg for ankle_position_response, N·m for ankle_torque_response and wrist_torque_response"


def _mapping(node: YNode, line: int, path: str, report: Report, what: str) -> YMap | None:
    if isinstance(node, YMap):
        return node
    report.add(line, path, f"must be a mapping with {what}; got {describe_type(node)}")
    return None


def _number_list(node: YNode, line: int, path: str, report: Report, what: str, limit: int) -> Any:
    if not isinstance(node, YList) or not node.items:
        got = "an empty list" if isinstance(node, YList) else describe_type(node)
        report.add(line, path, f"must be a non-empty list of {what}, got {got}")
        return INVALID
    if len(node.items) > limit:
        report.add(line, path, f"holds {len(node.items)} values; at most {limit}")
        return INVALID
    values = [read_number(item, item.line, f"{path}[{i}]", report) for i, item in enumerate(node.items)]
    return INVALID if any(v is INVALID for v in values) else values


def _frequency_range(node: YMap, path: str, report: Report) -> Any:
    """`{start, stop, step}` (Hz) -> the frequencies start, start + step, …, stop."""
    check_keys(node, RANGE_KEYS, path, report)
    got: dict[str, Any] = {}
    for key in RANGE_KEYS:
        if key not in node.items:
            report.add(node.line, join(path, key), "missing; a frequency range needs start, stop and step (Hz)")
            got[key] = INVALID
        else:
            got[key] = read_positive(node.items[key], node.key_lines[key], join(path, key), report, "Hz",
                                     SWEEP_MAX_FREQUENCY_HZ)
    if any(v is INVALID for v in got.values()):
        return INVALID
    start, stop, step = got["start"], got["stop"], got["step"]
    if stop < start:
        report.add(node.key_lines["stop"], join(path, "stop"), f"is {stop:g} Hz, below start {start:g} Hz")
        return INVALID
    n = round((stop - start) / step) + 1
    if n > MAX_SWEEP_STEPS:
        report.add(node.key_lines["step"], join(path, "step"), f"gives {n} frequencies; at most {MAX_SWEEP_STEPS}")
        return INVALID
    if abs(start + (n - 1) * step - stop) > 1e-9 * max(1.0, stop):
        report.add(node.key_lines["stop"], join(path, "stop"), f"{stop:g} Hz is not reached from {start:g} Hz in "
                                                              f"steps of {step:g} Hz; make stop − start a multiple "
                                                              "of step")
        return INVALID
    return [round(start + i * step, 9) for i in range(n)]


def _frequencies(node: YNode, line: int, path: str, report: Report) -> Any:
    if isinstance(node, YMap):
        return _frequency_range(node, path, report)
    values = _number_list(node, line, path, report, "frequencies in Hz (or {start, stop, step})", MAX_SWEEP_STEPS)
    if values is INVALID:
        return INVALID
    for i, f in enumerate(values):
        if not 0.0 < f <= SWEEP_MAX_FREQUENCY_HZ:
            report.add(node.items[i].line, f"{path}[{i}]", f"must be positive and at most "
                                                           f"{SWEEP_MAX_FREQUENCY_HZ:g} Hz, got {f:g}")
            return INVALID
    for i in range(1, len(values)):
        if values[i] <= values[i - 1]:
            report.add(node.items[i].line, f"{path}[{i}]", f"{values[i]:g} Hz does not exceed the previous "
                                                           f"{values[i - 1]:g} Hz; list the frequencies in increasing order")
            return INVALID
    return values


def _optional(node: YMap, key: str, path: str, report: Report, reader, *args) -> Any:
    if key not in node.items:
        return None
    return reader(node.items[key], node.key_lines[key], join(path, key), report, *args)


def read_sweep(node: YNode, line: int, path: str, report: Report) -> Any:
    """`sweep:` -> SweepTrajectory (units filled in later from the mode), or INVALID (reported)."""
    sweep = _mapping(node, line, path, report, "frequencies_hz and amplitude (optional seconds_each, offset)")
    if sweep is None:
        return INVALID
    check_keys(sweep, SWEEP_KEYS, path, report)
    ok = True
    for key in ("frequencies_hz", "amplitude"):
        if key not in sweep.items:
            hint = "the frequencies in Hz" if key == "frequencies_hz" else f"the sine's amplitude ({UNITS_HINT})"
            report.add(sweep.line, join(path, key), f"missing; give {hint}")
            ok = False
    freqs = _optional(sweep, "frequencies_hz", path, report, _frequencies)
    amplitude = _optional(sweep, "amplitude", path, report, read_number)
    if isinstance(amplitude, float) and amplitude <= 0.0:
        report.add(sweep.key_lines["amplitude"], join(path, "amplitude"),
                   f"must be positive ({UNITS_HINT}), got {amplitude:g}")
        amplitude = INVALID
    seconds = _optional(sweep, "seconds_each", path, report, read_positive, "s", SWEEP_MAX_SECONDS_EACH_S)
    offset = _optional(sweep, "offset", path, report, read_number)
    if not ok or INVALID in (freqs, amplitude, seconds, offset):
        return INVALID
    seconds = 3.0 if seconds is None else seconds
    if seconds * freqs[0] < 0.5:
        where = sweep.key_lines.get("seconds_each", sweep.key_lines["frequencies_hz"])
        report.add(where, join(path, "seconds_each"), f"{seconds:g} s holds {seconds * freqs[0]:.2f} periods of the "
                                                      f"lowest frequency {freqs[0]:g} Hz; a sine fit needs at least "
                                                      "half a period: raise seconds_each or the lowest frequency")
        return INVALID
    traj = SweepTrajectory(tuple(freqs), amplitude, seconds, 0.0 if offset is None else offset)
    return _within_max(traj, sweep, path, report)


def _directions(node: YNode, line: int, path: str, report: Report) -> Any:
    if not isinstance(node, YList) or not node.items:
        got = "an empty list" if isinstance(node, YList) else describe_type(node)
        report.add(line, path, f"must be a non-empty list of {', '.join(WRIST_DIRECTIONS)}, got {got}")
        return INVALID
    out: list[str] = []
    for i, item in enumerate(node.items):
        item_path = f"{path}[{i}]"
        if not (isinstance(item, YScalar) and isinstance(item.value, str)):
            report.add(item.line, item_path, f"must be one of {', '.join(WRIST_DIRECTIONS)}, got {describe_type(item)}")
            return INVALID
        if item.value not in WRIST_DIRECTIONS:
            report.add(item.line, item_path, one_of(item.value, WRIST_DIRECTIONS, "direction"))
            return INVALID
        if item.value in out:
            report.add(item.line, item_path, f"{item.value!r} is listed twice; give each direction once")
            return INVALID
        out.append(item.value)
    return out


def read_steps(node: YNode, line: int, path: str, report: Report) -> Any:
    """`steps:` -> StepsTrajectory, or INVALID (reported)."""
    steps = _mapping(node, line, path, report, "values and seconds_each (optional repeats, directions, "
                                               "average_last_s)")
    if steps is None:
        return INVALID
    check_keys(steps, STEPS_KEYS, path, report)
    ok = True
    for key, hint in (("values", "the known loads (kg of hanging mass for wrist_static_torque, N·m for "
                                 "ankle_torque_accuracy)"), ("seconds_each", "how long each load is held (s)")):
        if key not in steps.items:
            report.add(steps.line, join(path, key), f"missing; give {hint}")
            ok = False
    values = _optional(steps, "values", path, report, _number_list, "known loads", MAX_STEP_VALUES)
    seconds = _optional(steps, "seconds_each", path, report, read_positive, "s", STEPS_MAX_SECONDS_S)
    repeats = None
    if "repeats" in steps.items:
        repeats = read_number(steps.items["repeats"], steps.key_lines["repeats"], join(path, "repeats"), report,
                              integer=True)
        if repeats is not INVALID and not 1 <= repeats <= MAX_REPEATS:
            report.add(steps.key_lines["repeats"], join(path, "repeats"),
                       f"must be within 1–{MAX_REPEATS}, got {repeats}")
            repeats = INVALID
    directions = _optional(steps, "directions", path, report, _directions)
    average = _optional(steps, "average_last_s", path, report, read_positive, "s", STEPS_MAX_SECONDS_S)
    if not ok or INVALID in (values, seconds, repeats, directions, average):
        return INVALID
    for i, v in enumerate(values):
        if v < 0.0:
            report.add(steps.items["values"].items[i].line, join(path, f"values[{i}]"),
                       f"must not be negative, got {v:g} (a known mass or torque; the direction is set by "
                       "directions)")
            return INVALID
    if average is not None and average > seconds:
        report.add(steps.key_lines["average_last_s"], join(path, "average_last_s"),
                   f"is {average:g} s, longer than seconds_each {seconds:g} s")
        return INVALID
    traj = StepsTrajectory(tuple(values), seconds, 3 if repeats is None else repeats,
                           tuple(directions) if directions else ("loading",), average_last_s=average)
    return _within_max(traj, steps, path, report)


def _within_max(traj: SweepTrajectory | StepsTrajectory, node: YMap, path: str, report: Report) -> Any:
    if traj.duration_s > MAX_DURATION_S:
        report.add(node.line, path, f"takes {traj.duration_s:g} s with {BENCHTOP_LEAD_S:g} s before and after; "
                                    f"a trial may last at most {MAX_DURATION_S:g} s: split it into several trials")
        return INVALID
    if not math.isfinite(traj.duration_s):
        return INVALID
    return traj
