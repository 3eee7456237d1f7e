"""What each level of a protocol may hold, and readers that check one field each.

Levels (docs/protocols.md): top level, `defaults`, a block, a trial. `defaults`, blocks and trials share
the *settings* below; a trial takes each setting from itself, else its block, else `defaults`, else
the built-in value (trial > block > defaults > built-in). `gains` merge key by key in the same order,
on top of the protocol's top-level `gains`.

Every reader reports into a `Report` and returns `INVALID` on a bad value, so one pass finds every
problem and no later check trips over a value already reported.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from typing import Any

from app.core.benchtop import BENCHTOP_MODES
from app.core.params import DeviceParams, Fit, Gains, ParameterError
from app.core.vocabulary import Posture
from app.protocol.bounds import out_of_bounds
from app.protocol.errors import Report, did_you_mean, one_of
from app.protocol.spec import MODES
from app.protocol.yamltree import YList, YMap, YNode, YScalar

POSTURES: tuple[str, ...] = tuple(str(p) for p in Posture)
# Extension point: the benchtop tests (paper Sec. IV, app/core/benchtop.py) are modes next to the
# walking control modes; the loader accepts any name in this tuple.
ALLOWED_MODES: tuple[str, ...] = MODES + BENCHTOP_MODES

TOP_KEYS = ("name", "description", "device", "gains", "defaults", "session_info", "blocks")
SETTINGS = ("kind", "posture", "mode", "haptics", "ilc", "x_axis", "duration_s", "trajectory", "gains")
BLOCK_KEYS = ("name", *SETTINGS, "checklist", "trials")
CHECKLIST_MAX_ITEMS = 20
CHECKLIST_MAX_CHARS = 200
TRIAL_KEYS = ("name", *SETTINGS)
ILC_KEYS = ("last_s",)
REQUIRED_SETTINGS = ("kind", "posture", "mode", "trajectory")
BUILTIN: dict[str, object] = {"haptics": False, "ilc": None, "duration_s": 300.0}
MAX_DURATION_S = 3600.0

DEVICE_LIMITS = ("wrist_torque_max_nm", "wrist_range_deg", "ankle_range_deg", "toe_torque_max_nm",
                 "heel_torque_max_nm", "motor_velocity_max_deg_s")
"""Device fields that are safety limits: a protocol may lower them, never raise them."""
DEVICE_CONSTANTS = tuple(f.name for f in fields(DeviceParams) if f.name not in DEVICE_LIMITS)
"""The device's physical constants: the rig file's (`rigs/*.yaml`, `device:`), never a protocol's."""


class _Invalid:
    def __repr__(self) -> str:
        return "INVALID"


INVALID: Any = _Invalid()


@dataclass(frozen=True)
class Setting:
    """One value from the protocol with where it was written."""

    value: Any
    line: int
    path: str


def describe_type(node: YNode) -> str:
    if isinstance(node, YMap):
        return "a mapping"
    if isinstance(node, YList):
        return "a list"
    v = node.value
    if v is None:
        return "nothing (null)"
    if isinstance(v, bool):
        return f"{str(v).lower()} (true/false)"
    if isinstance(v, (int, float)):
        return f"the number {v!r}"
    if isinstance(v, str):
        return f"the text {v!r}"
    return f"a {type(v).__name__} ({v})"


def join(path: str, key: str) -> str:
    return f"{path}.{key}" if path else key


def check_keys(node: YMap, allowed: tuple[str, ...], path: str, report: Report) -> None:
    """Report every key not in `allowed`, with a suggestion when one is close."""
    for key, line in node.key_lines.items():
        if key in allowed:
            continue
        guess = did_you_mean(key, allowed)
        hint = f"did you mean {guess!r}?" if guess else f"allowed here: {', '.join(allowed)}"
        report.add(line, join(path, key), f"unknown field {key!r}; {hint}")


def require_map(node: YNode, line: int, path: str, report: Report, what: str) -> YMap | None:
    """A mapping, or None (reported). Null counts as an empty mapping."""
    if isinstance(node, YMap):
        return node
    if isinstance(node, YScalar) and node.value is None:
        return YMap({}, line)
    report.add(line, path, f"must be a mapping of {what}, got {describe_type(node)}")
    return None


def read_text(node: YNode, line: int, path: str, report: Report, *, name: bool = False) -> Any:
    if not (isinstance(node, YScalar) and isinstance(node.value, str)):
        hint = " (put it in quotes to make it text)" if isinstance(node, YScalar) and node.value is not None else ""
        report.add(line, path, f"must be text, got {describe_type(node)}{hint}")
        return INVALID
    value = node.value.strip()
    if name:
        if not value:
            report.add(line, path, "must not be empty")
            return INVALID
        if "/" in value:
            report.add(line, path, f"{value!r} contains '/'; names may not ('--only BLOCK/TRIAL' splits on it)")
            return INVALID
    return value


def read_number(node: YNode, line: int, path: str, report: Report, *, integer: bool = False) -> Any:
    v = node.value if isinstance(node, YScalar) else None
    ok = isinstance(v, int) if integer else isinstance(v, (int, float))
    if isinstance(v, bool) or not ok:
        what = "a whole number" if integer else "a number"
        report.add(line, path, f"must be {what}, got {describe_type(node)}")
        return INVALID
    if not math.isfinite(v):
        report.add(line, path, f"must be a finite number, got {v!r}")
        return INVALID
    return v if integer else float(v)


def read_positive(node: YNode, line: int, path: str, report: Report, unit: str,
                  maximum: float | None = None) -> Any:
    value = read_number(node, line, path, report)
    if value is INVALID:
        return INVALID
    if value <= 0 or (maximum is not None and value > maximum):
        upper = f" and at most {maximum:g} {unit}" if maximum is not None else ""
        report.add(line, path, f"must be positive{upper}, got {value:g}")
        return INVALID
    return value


def read_bool(node: YNode, line: int, path: str, report: Report) -> Any:
    if isinstance(node, YScalar) and isinstance(node.value, bool):
        return node.value
    report.add(line, path, f"must be true or false, got {describe_type(node)}")
    return INVALID


def read_enum(node: YNode, line: int, path: str, report: Report, allowed: tuple[str, ...], what: str) -> Any:
    if isinstance(node, YScalar) and isinstance(node.value, str):
        if node.value in allowed:
            return node.value
        report.add(line, path, one_of(node.value, allowed, what))
        return INVALID
    report.add(line, path, f"must be one of {', '.join(allowed)}, got {describe_type(node)}")
    return INVALID


def read_ilc(node: YNode, line: int, path: str, report: Report) -> Any:
    """`{last_s: S}` -> S seconds; null or false -> None (no iterative learning)."""
    if isinstance(node, YScalar) and (node.value is None or node.value is False):
        return None
    if not isinstance(node, YMap):
        report.add(line, path, f"must be a mapping like {{last_s: 90}}, or null for no iterative learning; "
                               f"got {describe_type(node)}")
        return INVALID
    check_keys(node, ILC_KEYS, path, report)
    if "last_s" not in node.items:
        report.add(node.line, join(path, "last_s"), "missing; how many seconds at the end of the trial "
                                                    "iterative learning runs (e.g. last_s: 90)")
        return INVALID
    return read_positive(node.items["last_s"], node.key_lines["last_s"], join(path, "last_s"), report, "s",
                         MAX_DURATION_S)


def read_overrides(node: YNode, line: int, path: str, report: Report,
                   cls: type[Gains] | type[DeviceParams]) -> dict[str, Setting] | None:
    """A `gains:` or `device:` mapping: field names of `cls`, each checked by `cls`'s own validation.

    Returns the settings that passed, or None if the mapping itself is unusable.
    """
    mapping = require_map(node, line, path, report, f"{cls.__name__} fields")
    if mapping is None:
        return None
    types = {f.name: str(f.type) for f in fields(cls)}
    check_keys(mapping, tuple(types), path, report)
    out: dict[str, Setting] = {}
    for key, child in mapping.items.items():
        if key not in types:
            continue
        key_line, key_path = mapping.key_lines[key], join(path, key)
        value = read_number(child, key_line, key_path, report, integer=types[key] == "int")
        if value is not INVALID:
            out[key] = Setting(value, key_line, key_path)
    bad = check_params(cls, out, report)
    if cls is DeviceParams:
        for key, s in out.items():
            problem = None if key in bad else out_of_bounds(key, s.value)
            if problem:
                report.add(s.line, s.path, problem)
                bad.add(key)
        if not bad:
            bad = _check_fit(out, report)
    return {k: s for k, s in out.items() if k not in bad}


def _check_fit(settings: dict[str, Setting], report: Report) -> set[str]:
    """The digits must leave room for the default fit (`Fit()`: 0.08 m overall height) — else every
    run with this device would fail at its start. Reported at the shorter digit's line."""
    lengths = {k: settings[k] for k in ("heel_length_m", "toe_length_m") if k in settings}
    if not lengths:
        return set()
    try:
        Fit().validate_against(DeviceParams(**{k: s.value for k, s in lengths.items()}))
        return set()
    except ParameterError as exc:
        key = min(lengths, key=lambda k: lengths[k].value)
        report.add(lengths[key].line, lengths[key].path, f"{lengths[key].value:g} m leaves no room for the "
                                                         f"default fit ({strip_field(str(exc))})")
        return {key}


def check_params(cls: type[Gains] | type[DeviceParams], settings: dict[str, Setting], report: Report,
                 fallback: Setting | None = None) -> set[str]:
    """Construct `cls` from the settings; report each field its validation rejects (at that field).

    Tries all fields together first, then one by one to find every bad one. Returns the bad fields.
    A cross-field error not tied to any setting is reported at `fallback` (or the first setting).
    """
    values = {k: s.value for k, s in settings.items()}
    try:
        cls(**values)
        return set()
    except ParameterError as whole:
        bad: set[str] = set()
        for key, setting in settings.items():
            try:
                cls(**{key: setting.value})
            except ParameterError as exc:
                report.add(setting.line, setting.path, strip_field(str(exc)))
                bad.add(key)
        if not bad:
            field_name = str(whole).split(":", 1)[0].split(".")[-1]
            where = settings.get(field_name) or fallback or next(iter(settings.values()))
            report.add(where.line, where.path, strip_field(str(whole)))
            bad.add(field_name)
        return bad


def strip_field(message: str) -> str:
    """`Gains.alpha: must be within ...` -> `must be within ...` (our path replaces the class name)."""
    head, sep, rest = message.partition(": ")
    return rest if sep and "." in head and " " not in head else message
