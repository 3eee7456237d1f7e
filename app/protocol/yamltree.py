"""YAML text -> a small tree that remembers the 1-based line of every key and value.

The protocol checker needs a line for every message (docs/protocols.md), which plain `yaml.safe_load`
throws away. We compose the node graph with PyYAML's SafeLoader (marks kept), then walk it:
mappings become `YMap`, sequences `YList`, scalars `YScalar` holding the safely constructed value
(str, int, float, bool, None, date). Merge keys (`<<: *anchor`) are flattened as PyYAML does;
duplicate keys and non-text keys are reported instead of silently dropped.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import yaml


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


def parse_tree(text: str) -> tuple[YNode | None, list[TreeProblem]]:
    """Parse one YAML document. Returns (None, []) for an empty document.

    Raises `yaml.YAMLError` (with `problem_mark`) on syntax errors; the caller turns it into a message.
    """
    loader = yaml.SafeLoader(text)
    problems: list[TreeProblem] = []
    try:
        node = loader.get_single_node()
        if node is None:
            return None, problems
        return _convert(loader, node, "", problems, frozenset()), problems
    finally:
        loader.dispose()


def _line(node: yaml.Node) -> int:
    return node.start_mark.line + 1


def _join(path: str, key: str) -> str:
    return f"{path}.{key}" if path else key


def _convert(loader: yaml.SafeLoader, node: yaml.Node, path: str, problems: list[TreeProblem],
             ancestors: frozenset[int]) -> YNode:
    if id(node) in ancestors:
        problems.append(TreeProblem(_line(node), path or "protocol", "an alias refers to itself; remove the loop"))
        return YScalar(None, _line(node))
    inner = ancestors | {id(node)}
    if isinstance(node, yaml.MappingNode):
        explicit = {id(k) for k, _ in node.value if k.tag != "tag:yaml.org,2002:merge"}
        loader.flatten_mapping(node)
        out = YMap({}, _line(node))
        from_merge: set[str] = set()
        for key_node, value_node in node.value:
            key = loader.construct_object(key_node, deep=True) if isinstance(key_node, yaml.ScalarNode) else None
            if not isinstance(key, str):
                shown = key_node.value if isinstance(key_node, yaml.ScalarNode) else "a collection"
                problems.append(TreeProblem(_line(key_node), path or "protocol",
                                            f"key {shown!r} must be plain text (a field name)"))
                continue
            if key in out.items and id(key_node) not in explicit:
                continue  # a merged key never overrides an earlier one
            if key in from_merge:
                from_merge.discard(key)  # an explicit key overrides a merged one (YAML merge semantics)
            elif key in out.items:
                problems.append(TreeProblem(_line(key_node), _join(path, key),
                                            f"duplicate key (first at line {out.key_lines[key]}); "
                                            "each field may appear once"))
                continue
            if id(key_node) not in explicit:
                from_merge.add(key)
            out.key_lines[key] = _line(key_node)
            out.items[key] = _convert(loader, value_node, _join(path, key), problems, inner)
        return out
    if isinstance(node, yaml.SequenceNode):
        return YList([_convert(loader, item, f"{path}[{i}]", problems, inner) for i, item in enumerate(node.value)],
                     _line(node))
    return YScalar(loader.construct_object(node, deep=True), _line(node))
