"""A JSON Schema (draft 2020-12) validator for exactly the keywords `teleop schema` emits.

Not a general validator: an unknown keyword raises `UnsupportedKeyword`, so the generator cannot start
emitting something these tests silently ignore. Instances are what a YAML 1.2 loader gives (dict,
list, str, int, float, bool, None); as in JSON, a bool is not a number and NaN/inf are not numbers.
`integer` means a whole number as YAML writes it (`20`, not `20.0`), as the protocol loader reads it.
"""

from __future__ import annotations

import math
import re
from typing import Any

ANNOTATIONS = frozenset({"$schema", "title", "description", "$defs"})


class UnsupportedKeyword(Exception):
    pass


def _is_type(value: Any, name: str) -> bool:
    if name == "null":
        return value is None
    if name == "boolean":
        return isinstance(value, bool)
    if name == "integer":
        return isinstance(value, int) and not isinstance(value, bool)
    if name == "number":
        return isinstance(value, (int, float)) and not isinstance(value, bool) and math.isfinite(value)
    if name == "string":
        return isinstance(value, str)
    if name == "array":
        return isinstance(value, list)
    if name == "object":
        return isinstance(value, dict)
    raise UnsupportedKeyword(f"type {name!r}")


def _same(a: Any, b: Any) -> bool:
    """JSON equality: false is not 0, 1 is 1.0."""
    if isinstance(a, bool) or isinstance(b, bool) or a is None or b is None:
        return type(a) is type(b) and a == b
    return a == b


class Validator:
    def __init__(self, root: dict[str, Any]) -> None:
        self.root = root

    def errors(self, instance: Any) -> list[str]:
        out: list[str] = []
        self._check(self.root, instance, "", out)
        return out

    def _resolve(self, ref: str) -> dict[str, Any]:
        if not ref.startswith("#/"):
            raise UnsupportedKeyword(f"$ref {ref!r} (only local #/ references)")
        node: Any = self.root
        for part in ref[2:].split("/"):
            node = node[part]
        return node

    def _check(self, schema: dict[str, Any] | bool, value: Any, path: str, out: list[str]) -> None:
        if schema is True:
            return
        if schema is False:
            out.append(f"{path or '<root>'}: not allowed here")
            return
        for key, rule in schema.items():
            if key in ANNOTATIONS:
                continue
            handler = getattr(self, "_k_" + key.replace("$", "dollar_"), None)
            if handler is None:
                raise UnsupportedKeyword(key)
            handler(rule, schema, value, path or "<root>", out)

    # --- keywords ----------------------------------------------------------------------------
    def _k_dollar_ref(self, rule, schema, value, path, out):
        self._check(self._resolve(rule), value, path, out)

    def _k_type(self, rule, schema, value, path, out):
        names = rule if isinstance(rule, list) else [rule]
        if not any(_is_type(value, n) for n in names):
            out.append(f"{path}: {value!r} is not of type {'/'.join(names)}")

    def _k_enum(self, rule, schema, value, path, out):
        if not any(_same(value, allowed) for allowed in rule):
            out.append(f"{path}: {value!r} is not one of {rule}")

    def _k_const(self, rule, schema, value, path, out):
        if not _same(value, rule):
            out.append(f"{path}: {value!r} is not {rule!r}")

    def _bound(self, value, ok, path, out, what):
        if _is_type(value, "number") and not ok(value):
            out.append(f"{path}: {value!r} {what}")

    def _k_minimum(self, rule, schema, value, path, out):
        self._bound(value, lambda v: v >= rule, path, out, f"is below {rule}")

    def _k_maximum(self, rule, schema, value, path, out):
        self._bound(value, lambda v: v <= rule, path, out, f"is above {rule}")

    def _k_exclusiveMinimum(self, rule, schema, value, path, out):
        self._bound(value, lambda v: v > rule, path, out, f"is not above {rule}")

    def _k_exclusiveMaximum(self, rule, schema, value, path, out):
        self._bound(value, lambda v: v < rule, path, out, f"is not below {rule}")

    def _k_pattern(self, rule, schema, value, path, out):
        if isinstance(value, str) and not re.search(rule, value):
            out.append(f"{path}: {value!r} does not match {rule}")

    def _k_maxLength(self, rule, schema, value, path, out):
        if isinstance(value, str) and len(value) > rule:
            out.append(f"{path}: longer than {rule}")

    def _k_minItems(self, rule, schema, value, path, out):
        if isinstance(value, list) and len(value) < rule:
            out.append(f"{path}: fewer than {rule} items")

    def _k_maxItems(self, rule, schema, value, path, out):
        if isinstance(value, list) and len(value) > rule:
            out.append(f"{path}: more than {rule} items")

    def _k_uniqueItems(self, rule, schema, value, path, out):
        if rule and isinstance(value, list) and any(
                _same(a, b) for i, a in enumerate(value) for b in value[i + 1:]):
            out.append(f"{path}: items repeat")

    def _k_items(self, rule, schema, value, path, out):
        if isinstance(value, list):
            for i, item in enumerate(value):
                self._check(rule, item, f"{path}[{i}]", out)

    def _k_minProperties(self, rule, schema, value, path, out):
        if isinstance(value, dict) and len(value) < rule:
            out.append(f"{path}: fewer than {rule} keys")

    def _k_maxProperties(self, rule, schema, value, path, out):
        if isinstance(value, dict) and len(value) > rule:
            out.append(f"{path}: more than {rule} keys")

    def _k_required(self, rule, schema, value, path, out):
        if isinstance(value, dict):
            out.extend(f"{path}: {key!r} is required" for key in rule if key not in value)

    def _k_properties(self, rule, schema, value, path, out):
        if isinstance(value, dict):
            for key, sub in rule.items():
                if key in value:
                    self._check(sub, value[key], f"{path}.{key}", out)

    def _k_additionalProperties(self, rule, schema, value, path, out):
        if isinstance(value, dict):
            known = schema.get("properties", {})
            for key, item in value.items():
                if key not in known:
                    self._check(rule, item, f"{path}.{key}", out)

    def _k_propertyNames(self, rule, schema, value, path, out):
        if isinstance(value, dict):
            for key in value:
                self._check(rule, key, f"{path}.{key} (name)", out)

    def _k_oneOf(self, rule, schema, value, path, out):
        passing = sum(1 for sub in rule if not self._sub_errors(sub, value, path))
        if passing != 1:
            out.append(f"{path}: matches {passing} of the {len(rule)} alternatives, not exactly one")

    def _sub_errors(self, sub, value, path):
        found: list[str] = []
        self._check(sub, value, path, found)
        return found
