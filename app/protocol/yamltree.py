"""YAML text -> a small tree that remembers the 1-based line of every key and value.

The protocol checker needs a line for every message (docs/protocols.md), which plain `yaml.safe_load`
throws away. We compose the node graph with a SafeLoader (marks kept), then walk it: mappings become
`YMap`, sequences `YList`, scalars `YScalar` holding the safely constructed value (str, int, float,
bool, None, date). Merge keys (`<<: *anchor`) are merged as PyYAML does; duplicate keys and non-text
keys are reported instead of silently dropped.

Hostile input is a message, never a hang or a crash: characters YAML forbids (a NUL byte) are
reported at their line; nesting deeper than `MAX_DEPTH` and documents that expand (through aliases
and merge keys) to more than `MAX_NODES` values are refused; any tag other than YAML's plain types
(`!!python/object`, `!custom`, `!!binary`, `!!set`...) is rejected at its line. Numbers with an
exponent are read as YAML 1.2 does (`3e1`, `1.0e9`; YAML 1.1 would make them text).
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field

import yaml

MAX_DEPTH = 32
"""Nesting levels (mappings and lists); a protocol needs about 7."""
MAX_NODES = 100_000
"""Values after expanding aliases; a protocol has a few hundred."""
_CORE = "tag:yaml.org,2002:"
ALLOWED_TAGS = frozenset(_CORE + t for t in ("str", "int", "float", "bool", "null", "timestamp", "map", "seq"))
_MERGE = _CORE + "merge"
_FORBIDDEN_CHAR = re.compile("[^\x09\x0a\x0d\x20-\x7e\x85\xa0-\ud7ff\ue000-\ufffd\U00010000-\U0010ffff]")


class _Loader(yaml.SafeLoader):
    """SafeLoader with YAML 1.2 exponent floats and a nesting limit while composing."""

    _depth = 0

    def compose_node(self, parent: yaml.Node | None, index: object) -> yaml.Node | None:
        self._depth += 1
        try:
            if self._depth > MAX_DEPTH:
                raise _Refused(self.peek_event().start_mark.line + 1, _too_deep())
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1


_Loader.add_implicit_resolver(_CORE + "float", re.compile(r"^[-+]?[0-9][0-9_]*(?:\.[0-9_]*)?[eE][-+]?[0-9]+$"),
                              list("-+0123456789"))


@dataclass
class YScalar:
    value: object
    line: int


@dataclass
class YList:
    items: list[YNode]
    line: int


@dataclass
class YMap:
    items: dict[str, YNode]
    line: int
    key_lines: dict[str, int] = field(default_factory=dict)


YNode = YScalar | YList | YMap


@dataclass(frozen=True)
class TreeProblem:
    """A structural problem found while building the tree (line, path, text)."""

    line: int
    path: str
    text: str


class _Refused(Exception):
    """The whole document is refused (too deep, too big, a forbidden character)."""

    def __init__(self, line: int, text: str) -> None:
        super().__init__(text)
        self.line, self.text = line, text


def _too_deep() -> str:
    return f"nested more than {MAX_DEPTH} levels deep; a protocol needs far fewer (check the brackets)"


def parse_tree(text: str) -> tuple[YNode | None, list[TreeProblem]]:
    """Parse one YAML document. Returns (None, []) for an empty document, (None, [problem]) for a
    document refused as a whole (see the module docstring).

    Raises `yaml.YAMLError` (with `problem_mark`) on syntax errors; the caller turns it into a message.
    """
    bad = _FORBIDDEN_CHAR.search(text)
    if bad:
        line = text.count("\n", 0, bad.start()) + 1
        code = ord(bad.group())
        name = " (NUL)" if code == 0 else ""
        return None, [TreeProblem(line, "syntax", f"character U+{code:04X}{name} is not allowed in YAML; "
                                                  "remove it (save the file as plain text)")]
    loader = _Loader(text)
    problems: list[TreeProblem] = []
    try:
        node = loader.get_single_node()
        if node is None:
            return None, problems
        return _Walk(loader, problems).convert(node, "", (), 0), problems
    except _Refused as exc:
        return None, [TreeProblem(exc.line, "syntax", exc.text)]
    finally:
        loader.dispose()


def _line(node: yaml.Node) -> int:
    return node.start_mark.line + 1


def _join(path: str, key: str) -> str:
    return f"{path}.{key}" if path else key


def _shown_tag(tag: str) -> str:
    return "!!" + tag[len(_CORE):] if tag.startswith(_CORE) else tag


class _Walk:
    def __init__(self, loader: _Loader, problems: list[TreeProblem]) -> None:
        self.loader = loader
        self.problems = problems
        self.count = 0

    def convert(self, node: yaml.Node, path: str, ancestors: tuple[int, ...], depth: int) -> YNode:
        self.count += 1
        if self.count > MAX_NODES:
            raise _Refused(_line(node), f"expands to more than {MAX_NODES} values through aliases (*name) "
                                        "or merge keys (<<); a protocol is far smaller — remove the repetition")
        if depth > MAX_DEPTH:
            raise _Refused(_line(node), _too_deep() + " (through aliases)")
        if id(node) in ancestors:
            self.problems.append(TreeProblem(_line(node), path or "protocol",
                                             "an alias refers to itself; remove the loop"))
            return YScalar(None, _line(node))
        if node.tag not in ALLOWED_TAGS:
            self.problems.append(TreeProblem(_line(node), path or "protocol",
                                             f"tag {_shown_tag(node.tag)!r} is not allowed; protocols and rig "
                                             "files hold plain text, numbers, true/false, lists and mappings "
                                             "(remove the tag)"))
            return YScalar(None, _line(node))
        inner = (*ancestors, id(node))
        if isinstance(node, yaml.MappingNode):
            return self._mapping(node, path, inner, depth)
        if isinstance(node, yaml.SequenceNode):
            return YList([self.convert(item, f"{path}[{i}]", inner, depth + 1) for i, item in enumerate(node.value)],
                         _line(node))
        return YScalar(self._scalar(node, path), _line(node))

    def _scalar(self, node: yaml.Node, path: str) -> object:
        try:
            return self.loader.construct_object(node, deep=True)
        except (yaml.YAMLError, ValueError, TypeError, OverflowError):
            self.problems.append(TreeProblem(_line(node), path or "protocol",
                                             f"{node.value!r} cannot be read as {_shown_tag(node.tag)}; "
                                             "remove the tag or fix the value"))
            return None

    def _mapping(self, node: yaml.MappingNode, path: str, inner: tuple[int, ...], depth: int) -> YMap:
        out = YMap({}, _line(node))
        merges: list[yaml.Node] = []
        for key_node, value_node in node.value:
            if key_node.tag == _MERGE:
                merges.append(value_node)
                continue
            key = self._scalar(key_node, path) if isinstance(key_node, yaml.ScalarNode) and \
                key_node.tag in ALLOWED_TAGS else None
            if not isinstance(key, str):
                shown = key_node.value if isinstance(key_node, yaml.ScalarNode) else "a collection"
                self.problems.append(TreeProblem(_line(key_node), path or "protocol",
                                                 f"key {shown!r} must be plain text (a field name)"))
                continue
            if key in out.items:
                self.problems.append(TreeProblem(_line(key_node), _join(path, key),
                                                 f"duplicate key (first at line {out.key_lines[key]}); "
                                                 "each field may appear once"))
                continue
            out.key_lines[key] = _line(key_node)
            out.items[key] = self.convert(value_node, _join(path, key), inner, depth + 1)
        for merge in merges:  # explicit keys win; among merged mappings the first wins (YAML merge)
            sources = merge.value if isinstance(merge, yaml.SequenceNode) else [merge]
            for source in sources:
                if not isinstance(source, yaml.MappingNode):
                    self.problems.append(TreeProblem(_line(source), path or "protocol",
                                                     "'<<' (a merge key) must refer to a mapping or a list of "
                                                     "mappings (e.g. <<: *defaults)"))
                    continue
                merged = self.convert(source, path, inner, depth + 1)
                if isinstance(merged, YMap):
                    for key, child in merged.items.items():
                        if key not in out.items:
                            out.items[key] = child
                            out.key_lines[key] = merged.key_lines[key]
        return out
