"""docs/protocol_reference.md, and the gains and device tables of docs/protocols.md, as Markdown.

Everything comes from the code the loader checks with: the levels, settings and trajectory forms from
`editor_schema.protocol_schema()` (itself built from the loader's tables), gains from `Gains` and
`GAIN_RANGES`, device fields from `DeviceParams`, `DEVICE_LIMITS` and `DEVICE_BOUNDS`, the units and
meanings from `fielddocs`. `tools/gen_docs.py` writes the files; a test checks they are current.
"""

from __future__ import annotations

import math
from dataclasses import fields
from typing import Any

from app.core.params import GAIN_RANGES, DeviceParams, Gains, Range
from app.protocol import schema as levels
from app.protocol.bounds import DEVICE_BOUNDS
from app.protocol.editor_schema import protocol_schema
from app.protocol.fielddocs import DEVICE_DOCS, GAIN_DOCS, GAIN_NOTES

Node = dict[str, Any]


def _g(value: float) -> str:
    return f"{value:g}".replace("-", "−") if isinstance(value, float) else str(value)


def range_text(low: float | None, high: float | None, low_open: bool = False, high_open: bool = False) -> str:
    """`0 < x ≤ 3600`, `x ≥ 0`, `any number`."""
    has_low = low is not None and math.isfinite(low)
    has_high = high is not None and math.isfinite(high)
    left = f"{_g(low)} {'<' if low_open else '≤'} " if has_low else ""
    right = f" {'<' if high_open else '≤'} {_g(high)}" if has_high else ""
    if has_low and not has_high:
        return f"x {'>' if low_open else '≥'} {_g(low)}"
    return f"{left}x{right}" if (has_low or has_high) else "any number"


def _gain_range(allowed: Range) -> str:
    return range_text(allowed.low, allowed.high, allowed.low_open, allowed.high_open)


def gains_table() -> str:
    """One row per `Gains` field: unit, built-in, allowed, equation, meaning."""
    rows = ["| gain | unit | built-in | allowed | equation | meaning |", "|---|---|---|---|---|---|"]
    built = Gains()
    for f in fields(Gains):
        doc = GAIN_DOCS[f.name]
        allowed = _gain_range(GAIN_RANGES[f.name]) + (f" {GAIN_NOTES[f.name]}" if f.name in GAIN_NOTES else "")
        if f.type == "int":
            allowed += ", a whole number"
        rows.append(f"| `{f.name}` | {doc.unit} | {getattr(built, f.name)!r} | {allowed} | {doc.equation} | "
                    f"{doc.meaning} |")
    return "\n".join(rows) + "\n"


def device_table() -> str:
    """One row per `DeviceParams` field: unit, built-in, what a protocol may do, the rig file's range."""
    rows = ["| field | unit | built-in | a protocol may | rig file: physically possible |", "|---|---|---|---|---|"]
    built = DeviceParams()
    for f in fields(DeviceParams):
        doc, (low, high, _) = DEVICE_DOCS[f.name], DEVICE_BOUNDS[f.name]
        may = ("lower it (limit)" if f.name in levels.DEVICE_LIMITS else
               "not set it: physical constant (rig file)")
        rows.append(f"| `{f.name}` | {doc.unit} | {getattr(built, f.name)!r} | {may}: {doc.meaning} | "
                    f"{range_text(low, high)} |")
    return "\n".join(rows) + "\n"


def _resolve(root: Node, node: Node) -> Node:
    ref = node.get("$ref")
    if ref is None:
        return node
    target: Any = root
    for part in ref[2:].split("/"):
        target = target[part]
    return target


_LINKS = {"#/$defs/gains": "a mapping, see [gains](#gains)",
          "#/$defs/trajectory": "a `.csv` file name or an inline form, see [trajectory](#trajectory)",
          "#/$defs/device": "a mapping, see [device limits](#device-limits-device)",
          "#/$defs/block": "a mapping, see [blocks](#blocks)", "#/$defs/trial": "a mapping, see [trials](#trials)"}


def allowed_text(root: Node, node: Node) -> str:
    """What a schema node allows, in words."""
    if "$ref" in node:
        return _LINKS[node["$ref"]]
    if "enum" in node:
        return ", ".join(f"`{v}`" for v in node["enum"] if v is not None)
    if "oneOf" in node:
        return "; or ".join(allowed_text(root, sub) for sub in node["oneOf"])
    if "const" in node:
        return f"`{str(node['const']).lower()}`"
    kinds = node.get("type", "")
    kinds = kinds if isinstance(kinds, list) else [kinds]
    if len(kinds) > 1 and kinds != ["object", "null"]:
        words = [allowed_text(root, {**node, "type": kind}) for kind in kinds]
        return ", ".join(words[:-1]) + " or " + words[-1]
    if "integer" in kinds or "number" in kinds:
        words = "a whole number" if "integer" in kinds else "a number"
        shown = range_text(node.get("minimum", node.get("exclusiveMinimum")),
                           node.get("maximum", node.get("exclusiveMaximum")),
                           "exclusiveMinimum" in node, "exclusiveMaximum" in node)
        return words if shown == "any number" else f"{words}, {shown}"
    if "array" in kinds:
        sizes = f"{node.get('minItems', 0)}–{node['maxItems']}" if "maxItems" in node else \
            f"at least {node.get('minItems', 0)}"
        return f"a list of {sizes}: {allowed_text(root, node.get('items', {}))}"
    if "object" in kinds:
        keys = ", ".join(f"`{k}`" for k in node.get("properties", {}))
        shown = f"a mapping of {keys}" if keys and len(node["properties"]) <= 4 else "a mapping"
        return f"{shown} (`null`: empty)" if "null" in kinds else shown
    if "boolean" in kinds:
        return "`true` or `false`"
    if "null" in kinds and len(kinds) == 1:
        return "`null`"
    if "string" in kinds:
        if node.get("pattern") == r"^[^/]*[^/\s][^/]*$":
            return "text, not empty, no `/`"
        if "[cC][sS][vV]" in node.get("pattern", ""):
            return "a `.csv` file name"
        return "text" + (f" of at most {node['maxLength']} characters" if "maxLength" in node else "")
    return "anything"


def keys_table(root: Node, node: Node, required_where: str = "") -> str:
    """key | required | allowed | notes, for one mapping of the schema; `required_where`: how the
    settings of `schema.REQUIRED_SETTINGS` are required (they may come from a block or `defaults`)."""
    node = _resolve(root, node)
    required = set(node.get("required", ()))
    rows = ["| key | required | allowed | notes |", "|---|---|---|---|"]
    for key, sub in node["properties"].items():
        sub_r = _resolve(root, sub) if "$ref" not in sub or sub["$ref"] not in _LINKS else sub
        note = sub_r.get("description", "") if "$ref" not in sub else ""
        needed = "yes" if key in required else (required_where if required_where and key in
                                                 levels.REQUIRED_SETTINGS else "no")
        rows.append(f"| `{key}` | {needed} | {allowed_text(root, sub_r)} | {note} |")
    return "\n".join(rows) + "\n"


def reference() -> str:
    """The whole of docs/protocol_reference.md."""
    root = protocol_schema()
    defs = root["$defs"]
    traj = defs["trajectory"]["oneOf"][1]["properties"]
    sweep_range = traj["sweep"]["properties"]["frequencies_hz"]["oneOf"][1]
    session = root["properties"]["session_info"]["additionalProperties"]
    parts = [
        "# Protocol reference",
        "",
        "<!-- generated by tools/gen_docs.py from the code that validates protocols; do not edit -->",
        "Every field a protocol file may hold, with its unit, built-in value and bounds, generated from the "
        "tables `teleop validate` checks with (the same ones `teleop schema` writes as JSON Schema, "
        "`protocols/protocol.schema.json`). What the fields mean, how a trial takes its settings from its "
        "block and `defaults`, and the checks across fields: [protocols.md](protocols.md). Bounds include "
        "their ends unless written with `<`.",
        "",
        "## Top level", "", keys_table(root, root),
        "## Settings", "",
        "`defaults`, a block and a trial may each hold these; a trial takes each from itself, else its block, "
        "else `defaults`, else the built-in value.", "",
        keys_table(root, {"properties": {k: defs["trial"]["properties"][k] for k in levels.SETTINGS}},
                   "yes: on the trial, its block or `defaults`"),
        "## Blocks", "", keys_table(root, defs["block"]),
        "## Trials", "", keys_table(root, defs["trial"]),
        "## Trajectory", "",
        f"{allowed_text(root, defs['trajectory']['oneOf'][0])}, or a mapping with exactly one of "
        + ", ".join(f"`{k}`" for k in traj) + ".", "",
        *[x for form in traj for x in (f"### `{form}`", "", keys_table(root, traj[form]))],
        "### `frequencies_hz` as a range", "", keys_table(root, sweep_range),
        "## Session fields (`session_info:`)", "",
        "A mapping of field names (lowercase letters, digits and `_`) to their settings:", "",
        keys_table(root, session),
        "## Gains", "", gains_table(),
        "## Device limits (`device:`)", "",
        "A protocol may lower a limit, down to the physically possible lowest, never above the rig's value "
        "(`teleop validate` compares with the built-in one); the physical constants are the rig file's "
        "(`rigs/*.yaml`), within the range in the last column.", "",
        device_table(),
    ]
    return "\n".join(parts)
