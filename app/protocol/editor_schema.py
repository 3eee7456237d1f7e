"""The protocol's JSON Schema (draft 2020-12) for editors, generated from the tables the loader checks.

    teleop schema [--out FILE]     # protocols/protocol.schema.json is this, kept current by a test

Keys of each level from `schema.TOP_KEYS`/`SETTINGS`/`BLOCK_KEYS`/`TRIAL_KEYS`; enums from the
vocabulary the loader reads (`KINDS`, `POSTURES`, `ALLOWED_MODES`, `X_AXES`); gain ranges from
`GAIN_RANGES` (the table `Gains` validates with); device limits from `DEVICE_LIMITS`, `DEVICE_BOUNDS`
and the built-in `DeviceParams` (a protocol may only lower a limit; `teleop validate` compares with the
built-in device); trajectory forms from `trajref`/`benchref`; `session_info:` from `session_fields`.

What a schema cannot say is left to `teleop validate`: checks across settings (x axis against the
trajectory, ILC only when walking in position mode, ...), CSV contents, a gain against the device.
So the schema never rejects a protocol the loader accepts, and rejects every wrong type, unknown
key, unknown enum value and out-of-range field the loader rejects on that field alone.
"""

from __future__ import annotations

import json
import math
from dataclasses import fields
from typing import Any

from app.core.benchtop import WRIST_DIRECTIONS
from app.core.params import GAIN_RANGES, DeviceParams, Gains
from app.protocol import benchref, schema, session_fields, trajref
from app.protocol.bounds import DEVICE_BOUNDS
from app.protocol.fielddocs import DEVICE_DOCS, GAIN_DOCS, GAIN_NOTES
from app.protocol.spec import KINDS, X_AXES

DRAFT = "https://json-schema.org/draft/2020-12/schema"
SCHEMA_FILE = "protocol.schema.json"
"""Its name beside the shipped protocols (`protocols/protocol.schema.json`)."""
SCHEMA_COMMENT = f"# yaml-language-server: $schema={SCHEMA_FILE}"
"""The first line of every shipped protocol."""

Schema = dict[str, Any]
_NAME_TEXT = {"type": "string", "pattern": r"^[^/]*[^/\s][^/]*$"}
"""Not empty once stripped, no `/` (the loader's `read_text(name=True)`)."""
_TEXT = {"type": "string"}


def _number(integer: bool = False, *, low: float | None = None, high: float | None = None,
            low_open: bool = False, high_open: bool = False, description: str = "") -> Schema:
    out: Schema = {"type": "integer" if integer else "number"}
    if description:
        out["description"] = description
    if low is not None and math.isfinite(low):
        out["exclusiveMinimum" if low_open else "minimum"] = low
    if high is not None and math.isfinite(high):
        out["exclusiveMaximum" if high_open else "maximum"] = high
    return out


def _positive(high: float, description: str = "") -> Schema:
    """`read_positive`: 0 < value ≤ high."""
    return _number(low=0.0, low_open=True, high=high, description=description)


def _object(properties: dict[str, Schema], required: tuple[str, ...] = (), *, nullable: bool = False,
            description: str = "") -> Schema:
    out: Schema = {"type": ["object", "null"] if nullable else "object"}
    if description:
        out["description"] = description
    out["properties"] = properties
    out["additionalProperties"] = False
    if required:
        out["required"] = list(required)
    return out


def _enum(values: tuple[str, ...], description: str) -> Schema:
    return {"description": description, "enum": list(values)}


def _gain(name: str) -> Schema:
    doc, allowed = GAIN_DOCS[name], GAIN_RANGES[name]
    integer = next(f for f in fields(Gains) if f.name == name).type == "int"
    note = f" {GAIN_NOTES[name]}" if name in GAIN_NOTES else ""
    text = (f"{doc.meaning} ({doc.equation}); {doc.unit}; built-in {getattr(Gains(), name)!r}; "
            f"{allowed.message}{note}")
    return _number(integer, low=allowed.low, high=allowed.high, low_open=allowed.low_open,
                   high_open=allowed.high_open, description=text)


def _device_limit(name: str) -> Schema:
    low, _, unit = DEVICE_BOUNDS[name]
    built_in = getattr(DeviceParams(), name)
    text = (f"{DEVICE_DOCS[name].meaning}; {unit}; a protocol may only lower it, to at least {low:g} and at "
            f"most the rig's value (built-in {built_in:g})")
    return _number(low=max(low, 0.0), low_open=low <= 0.0, high=built_in, description=text)


def _gains() -> Schema:
    return _object({f.name: _gain(f.name) for f in fields(Gains)}, nullable=True,
                   description="controller gains (Gains, paper Table I), merged key by key: "
                               "top level < defaults < block < trial")


def _device() -> Schema:
    return _object({name: _device_limit(name) for name in schema.DEVICE_LIMITS}, nullable=True,
                   description="lowers the rig's safety limits for this protocol; the physical constants "
                               "are the rig file's (rigs/*.yaml)")


def _trajectory() -> Schema:
    sine = _object({
        "amplitude_deg": _number(low=0.0, description="° of wrist angle"),
        "frequency_hz": _positive(trajref.SINE_MAX_FREQUENCY_HZ, "Hz"),
        "window_s": _positive(trajref.SINE_MAX_WINDOW_S, "s of fade-in"),
        "offset_deg": _number(description="°"),
    }, ("amplitude_deg", "frequency_hz"))
    frequency = _positive(benchref.SWEEP_MAX_FREQUENCY_HZ, "Hz")
    frequencies = {"oneOf": [
        {"type": "array", "items": frequency, "minItems": 1, "maxItems": benchref.MAX_SWEEP_STEPS,
         "description": "increasing frequencies, Hz"},
        _object({key: frequency for key in benchref.RANGE_KEYS}, benchref.RANGE_KEYS,
                description="start, start + step, ..., stop (Hz)"),
    ]}
    sweep = _object({
        "frequencies_hz": frequencies,
        "amplitude": _number(low=0.0, low_open=True, description="in the test's unit (deg or N·m)"),
        "seconds_each": _positive(benchref.SWEEP_MAX_SECONDS_EACH_S, "s per frequency (built-in 3)"),
        "offset": _number(description="in the test's unit"),
    }, ("frequencies_hz", "amplitude"))
    steps = _object({
        "values": {"type": "array", "items": _number(low=0.0), "minItems": 1,
                   "maxItems": benchref.MAX_STEP_VALUES, "description": "kg of hanging mass or N·m of digit torque"},
        "seconds_each": _positive(benchref.STEPS_MAX_SECONDS_S, "s per load"),
        "repeats": _number(True, low=1, high=benchref.MAX_REPEATS, description="built-in 3"),
        "directions": {"type": "array", "items": {"enum": list(WRIST_DIRECTIONS)}, "minItems": 1,
                       "maxItems": len(WRIST_DIRECTIONS), "uniqueItems": True},
        "average_last_s": _positive(benchref.STEPS_MAX_SECONDS_S, "s (at most seconds_each)"),
    }, ("values", "seconds_each"))
    forms = {"sine": sine, "sweep": sweep, "steps": steps}
    assert tuple(forms) == ("sine", *benchref.BENCHTOP_FORMS)
    inline = _object(forms)
    inline.update(minProperties=1, maxProperties=1)
    return {"description": "a trajectory CSV (beside the protocol or in trajectories/) or one inline form",
            "oneOf": [{"type": "string", "pattern": r"\.[cC][sS][vV]\s*$"}, inline]}


def _settings() -> dict[str, Schema]:
    ilc = {"description": "iterative learning (Eq. 1) in the last `last_s` seconds; null or false for none "
                          f"(built-in {'null' if schema.BUILTIN['ilc'] is None else schema.BUILTIN['ilc']})",
           "oneOf": [{"type": "null"}, {"const": False},
                     _object({"last_s": _positive(schema.MAX_DURATION_S, "s")}, schema.ILC_KEYS)]}
    out: dict[str, Schema] = {
        "kind": _enum(KINDS, "the block's kind"),
        "posture": _enum(schema.POSTURES, "the participant's posture"),
        "mode": _enum(schema.ALLOWED_MODES, "control mode or benchtop test"),
        "haptics": {"type": "boolean", "description": f"haptic feedback (built-in {str(schema.BUILTIN['haptics']).lower()})"},
        "ilc": ilc,
        "x_axis": _enum(X_AXES, "the trajectory's x axis (built-in: the trajectory's)"),
        "duration_s": _positive(schema.MAX_DURATION_S, f"s (built-in {schema.BUILTIN['duration_s']:g})"),
        "trajectory": {"$ref": "#/$defs/trajectory"},
        "gains": {"$ref": "#/$defs/gains"},
    }
    assert tuple(out) == schema.SETTINGS
    return out


def _session_info() -> Schema:
    spec = _object({
        "type": {"enum": [*session_fields.TYPES, None], "description": "built-in str"},
        "choices": {"type": "array", "minItems": 1, "items": {"type": ["string", "number", "boolean"]}},
        "required": {"type": ["boolean", "null"]},
        "default": {"type": ["string", "number", "boolean", "null"]},
        "help": {"type": ["string", "number", "boolean", "null"]},
    })
    assert tuple(spec["properties"]) == session_fields.FIELD_KEYS
    return {"type": ["object", "null"], "description": "session fields the experimenter gives at the start",
            "propertyNames": {"pattern": session_fields.NAME_PATTERN}, "additionalProperties": spec}


def protocol_schema() -> Schema:
    """The JSON Schema of a protocol file, as a dict."""
    settings = _settings()
    checklist = {"type": "array", "minItems": 1, "maxItems": schema.CHECKLIST_MAX_ITEMS,
                 "items": {"type": "string", "pattern": r"\S", "maxLength": schema.CHECKLIST_MAX_CHARS},
                 "description": "what the experimenter ticks before the block's first trial"}
    trial = _object({"name": _NAME_TEXT, **settings}, ("name",))
    block = _object({"name": _NAME_TEXT, **settings, "checklist": checklist,
                     "trials": {"type": "array", "minItems": 1, "items": {"$ref": "#/$defs/trial"}}},
                    ("name", "trials"))
    top = _object({
        "name": _NAME_TEXT,
        "description": _TEXT,
        "device": {"$ref": "#/$defs/device"},
        "gains": {"$ref": "#/$defs/gains"},
        "defaults": _object(settings, nullable=True, description="settings for every block and trial"),
        "session_info": _session_info(),
        "blocks": {"type": "array", "minItems": 1, "items": {"$ref": "#/$defs/block"}},
    }, ("name", "description", "blocks"))
    assert tuple(top["properties"]) == schema.TOP_KEYS
    assert tuple(block["properties"]) == schema.BLOCK_KEYS and tuple(trial["properties"]) == schema.TRIAL_KEYS
    return {"$schema": DRAFT, "title": "wrist-teleop protocol",
            "description": "a protocol file (docs/protocols.md); generated by `teleop schema`", **top,
            "$defs": {"block": block, "trial": trial, "gains": _gains(), "device": _device(),
                      "trajectory": _trajectory()}}


def schema_text() -> str:
    """The schema as the shipped file holds it (sorted keys are not used: the order reads like the doc)."""
    return json.dumps(protocol_schema(), indent=1, ensure_ascii=False) + "\n"
