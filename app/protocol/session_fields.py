"""`session_info:` — the session fields a protocol asks for (PsychoPy-style: experimenter, session
number, amputation side, ...), read from the protocol and checked against what `teleop run --info
key=value` (or the start dialog) gives. Stored in the session file (`session_info_json` and one
`info_<key>` root attribute each).

    session_info:
      experimenter: {type: str, required: true, help: who runs the session}
      session_number: {type: int, required: true}
      amputation_side: {type: choice, choices: [left, right], required: true}
      notes: {type: str, default: ""}
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from app.protocol.errors import Report
from app.protocol.schema import check_keys, require_map
from app.protocol.yamltree import YList, YMap, YScalar

FIELD_KEYS = ("type", "choices", "required", "default", "help")
TYPES = ("str", "int", "float", "choice")
NAME_PATTERN = r"^[a-z][a-z0-9_]{0,39}$"
_NAME = re.compile(NAME_PATTERN)


@dataclass(frozen=True)
class SessionField:
    name: str
    type: str
    """str | int | float | choice"""
    required: bool = False
    choices: tuple[str, ...] = ()
    default: str = ""
    help: str = ""

    def check(self, text: str) -> str:
        """'' if `text` is a valid value, else what is wrong."""
        if self.type == "int":
            try:
                int(text)
            except ValueError:
                return f"{text!r} is not a whole number"
        elif self.type == "float":
            try:
                float(text)
            except ValueError:
                return f"{text!r} is not a number"
        elif self.type == "choice" and text not in self.choices:
            return f"{text!r} is not one of {', '.join(self.choices)}"
        return ""

    def describe(self) -> str:
        kind = f"one of {'|'.join(self.choices)}" if self.type == "choice" else self.type
        return f"{self.name} ({kind}{', required' if self.required else ''}{': ' + self.help if self.help else ''})"


def read_session_fields(node: object, line: int, report: Report) -> tuple[SessionField, ...]:
    """The `session_info:` mapping of a protocol; problems go to `report` as FILE:LINE: path: what."""
    mapping = require_map(node, line, "session_info", report, "session fields (name: {type, required, ...})")
    if mapping is None:
        return ()
    fields = []
    for name, spec in mapping.items.items():
        path, key_line = f"session_info.{name}", mapping.key_lines.get(name, line)
        if not _NAME.match(name):
            report.add(key_line, path, "a field name is lowercase letters, digits and _ (e.g. experimenter)")
            continue
        m = require_map(spec, key_line, path, report, f"field settings ({', '.join(FIELD_KEYS)})")
        if m is None:
            continue
        check_keys(m, FIELD_KEYS, path, report)
        values = {k: v for k, v in m.items.items()}
        kind = _scalar(values.get("type"), "str")
        if kind not in TYPES:
            report.add(m.key_lines.get("type", key_line), f"{path}.type", f"{kind!r}; allowed: {', '.join(TYPES)}")
            continue
        choices: tuple[str, ...] = ()
        raw = values.get("choices")
        if isinstance(raw, YList):
            choices = tuple(str(_scalar(c, "")) for c in raw.items)
        if kind == "choice" and not choices:
            report.add(m.key_lines.get("choices", key_line), f"{path}.choices",
                       "a choice field needs its choices, e.g. choices: [left, right]")
            continue
        required = _scalar(values.get("required"), False)
        if not isinstance(required, bool):
            report.add(m.key_lines.get("required", key_line), f"{path}.required", "true or false")
            continue
        f = SessionField(name, str(kind), required, choices, str(_scalar(values.get("default"), "")),
                         str(_scalar(values.get("help"), "")))
        if f.default and f.check(f.default):
            report.add(m.key_lines.get("default", key_line), f"{path}.default", f.check(f.default))
            continue
        fields.append(f)
    return tuple(fields)


def _scalar(node: object, default: object) -> object:
    if node is None:
        return default
    if isinstance(node, YScalar):
        return default if node.value is None else node.value
    if isinstance(node, YMap | YList):
        return "<a mapping or list>"
    return node


def resolve_info(fields: tuple[SessionField, ...], given: dict[str, str]) -> tuple[dict[str, str], list[str]]:
    """(values for every field: given, else the default; problems, each saying what to pass)."""
    problems = []
    known = {f.name: f for f in fields}
    for key in given:
        if key not in known:
            allowed = ", ".join(known) or "none: the protocol declares no session_info"
            problems.append(f"--info {key}: not a session field of this protocol; allowed: {allowed}")
    values = {}
    for f in fields:
        if f.name in given:
            why = f.check(given[f.name])
            if why:
                problems.append(f"--info {f.name}: {why}")
            values[f.name] = given[f.name]
        elif f.required:
            problems.append(f"--info {f.name}=VALUE missing: {f.describe()}")
        else:
            values[f.name] = f.default
    return values, problems


def parse_info_args(items: list[str]) -> tuple[dict[str, str], list[str]]:
    """`--info key=value` arguments as a dict, and the malformed ones."""
    out, bad = {}, []
    for item in items:
        key, sep, value = item.partition("=")
        if not sep or not key:
            bad.append(f"--info {item!r}: write key=value (e.g. --info experimenter=JW)")
        else:
            out[key.strip()] = value.strip()
    return out, bad
