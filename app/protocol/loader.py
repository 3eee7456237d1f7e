"""Protocol YAML -> validated `Plan` (docs/protocols.md), reporting every problem with its file and line.

    plan = load_plan("protocols/day2_position_control.yaml")   # raises ProtocolError
    messages = validate_paths(["a.yaml", "b.yaml"])             # [] when all are valid

Every message reads `FILE:LINE: field.path: what is wrong and what is allowed`; lines are 1-based,
list indices in field paths 0-based (`blocks[2].trials[0].duration_s`). Nothing here raises anything
but `ProtocolError` for bad input, however broken the file.

Resolution: each trial setting comes from the trial, else its block, else `defaults`, else the
built-in value (`schema.BUILTIN`) — a benchtop trial's duration comes from its sweep or steps;
`gains` merge key by key: top-level `gains` < `defaults.gains` <
block `gains` < trial `gains` < nothing else; `device` is protocol-wide and may only lower limits.
"""

from __future__ import annotations

import contextlib
from collections.abc import Iterable
from dataclasses import replace
from pathlib import Path
from typing import Any

import yaml

from app.core.params import DeviceParams, Gains, ParameterError
from app.protocol import benchchecks, checks
from app.protocol.describe import describe_plan
from app.protocol.errors import ProtocolError, Report
from app.protocol.schema import (
    ALLOWED_MODES,
    BLOCK_KEYS,
    BUILTIN,
    CHECKLIST_MAX_CHARS,
    CHECKLIST_MAX_ITEMS,
    DEVICE_CONSTANTS,
    DEVICE_LIMITS,
    INVALID,
    MAX_DURATION_S,
    POSTURES,
    SETTINGS,
    TOP_KEYS,
    TRIAL_KEYS,
    Setting,
    check_keys,
    describe_type,
    join,
    read_bool,
    read_enum,
    read_ilc,
    read_overrides,
    read_positive,
    read_text,
    require_map,
)
from app.protocol.session_fields import read_session_fields
from app.protocol.spec import KINDS, X_AXES, Plan, TrialSpec
from app.protocol.textfile import PROTOCOL_MAX_BYTES, InputFileError, read_text_file
from app.protocol.trajref import TrajectoryReader
from app.protocol.yamltree import YList, YMap, YNode, parse_tree

__all__ = ["ProtocolError", "describe_plan", "load_plan", "validate_paths", "check_protocol"]

Layer = dict[str, Setting]


def load_plan(path: str | Path, device: DeviceParams | None = None) -> Plan:
    """Load and validate one protocol; raise `ProtocolError` with every message if it is invalid.

    `device`: the rig's (its rig file's `device:`; default the built-in one). The protocol's `device:`
    may only lower its limits."""
    plan, messages = _compile(path, device)
    if plan is None:
        raise ProtocolError(messages)
    return plan


def check_protocol(path: str | Path) -> list[str]:
    """All messages for one protocol file (empty when valid)."""
    return _compile(path)[1]


def validate_paths(paths: Iterable[str | Path]) -> list[str]:
    """All messages for many protocol files, in file order (empty when all are valid)."""
    if isinstance(paths, (str, Path)):
        paths = [paths]
    messages: list[str] = []
    for path in paths:
        messages.extend(check_protocol(path))
    return messages


def _compile(path: str | Path, device: DeviceParams | None = None) -> tuple[Plan | None, list[str]]:
    shown = str(path)
    report = Report(shown)
    file = Path(path)
    try:
        text = read_text_file(file, PROTOCOL_MAX_BYTES, "a protocol file (protocols/*.yaml)")
    except InputFileError as exc:
        report.add(exc.line, "protocol", str(exc))
        return None, report.messages
    try:
        plan = _compile_text(text, file, shown, report, device or DeviceParams())
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        context = f" ({exc.context}, line {exc.context_mark.line + 1})" if exc.context and exc.context_mark else ""
        report.add(mark.line + 1 if mark else 1, "syntax", f"YAML syntax error: {exc.problem}{context}; check the "
                                                         "indentation (spaces, not tabs) and the ': ' after each key")
        return None, report.messages
    except yaml.YAMLError as exc:
        report.add(1, "syntax", f"YAML error: {exc}")
        return None, report.messages
    except Exception as exc:  # a bug in the checker must still not show the user a traceback
        report.add(1, "protocol", f"internal error while checking ({type(exc).__name__}: {exc}); "
                                  "please report it with this file")
        return None, report.messages
    if report or plan is None:
        return None, report.messages
    return plan, []


def _compile_text(text: str, file: Path, shown: str, report: Report, device: DeviceParams) -> Plan | None:
    tree, problems = parse_tree(text)
    for problem in problems:
        report.add(problem.line, problem.path, problem.text)
    if tree is None:
        if problems:
            return None
        report.add(1, "protocol", "the file is empty; a protocol needs name, description and blocks")
        return None
    if not isinstance(tree, YMap):
        report.add(tree.line, "protocol", "must be a mapping with name, description and blocks at the top level")
        return None
    compiler = _Compiler(report, TrajectoryReader(file.parent, report), device)
    trials = compiler.run(tree)
    if trials is None or report:
        return None
    return Plan(name=compiler.name, description=compiler.description, source_path=shown, yaml_text=text,
                trials=tuple(trials), checklists=tuple(compiler.checklists.items()),
                session_fields=compiler.session_fields)


class _Compiler:
    def __init__(self, report: Report, trajectories: TrajectoryReader, device: DeviceParams) -> None:
        self.r = report
        self.trajectories = trajectories
        self.name = ""
        self.description = ""
        self.rig_device = device
        self.device = device
        self.device_settings: Layer = {}
        self.top_gains: Layer = {}
        self.checklists: dict[str, tuple[str, ...]] = {}
        self.session_fields: tuple = ()

    # --- top level ---------------------------------------------------------------------------
    def run(self, top: YMap) -> list[TrialSpec] | None:
        check_keys(top, TOP_KEYS, "", self.r)
        self.name = self._required_text(top, "name", "", "give the protocol a short name", name=True)
        self.description = self._required_text(top, "description", "", "describe the protocol in a sentence")
        if "device" in top.items:
            self._read_device(top.items["device"], top.key_lines["device"])
        if "session_info" in top.items:
            self.session_fields = read_session_fields(top.items["session_info"], top.key_lines["session_info"], self.r)
        if "gains" in top.items:
            self.top_gains = read_overrides(top.items["gains"], top.key_lines["gains"], "gains", self.r, Gains) or {}
        defaults: Layer = {}
        if "defaults" in top.items:
            node = require_map(top.items["defaults"], top.key_lines["defaults"], "defaults", self.r,
                               "block and trial settings")
            if node is not None:
                check_keys(node, SETTINGS, "defaults", self.r)
                defaults = self._layer(node, "defaults")
        blocks = self._required_list(top, "blocks", "", "a protocol needs at least one block with trials")
        trials: list[TrialSpec] = []
        seen: dict[str, int] = {}
        for i, block in enumerate(blocks or []):
            trials.extend(self._block(block, f"blocks[{i}]", defaults, seen))
        return trials

    def _read_device(self, node: YNode, line: int) -> None:
        """`device:` may lower the rig's limits (DEVICE_LIMITS); its physical constants are the rig file's."""
        mapping = require_map(node, line, "device", self.r, "device limits")
        if mapping is None:
            return
        for key, key_line in mapping.key_lines.items():
            if key in DEVICE_CONSTANTS:
                self.r.add(key_line, f"device.{key}", f"a physical constant of the device, set in the rig file "
                                                      f"(rigs/*.yaml, device:); a protocol may only lower a limit: "
                                                      f"{', '.join(DEVICE_LIMITS)}")
        limits = YMap({k: v for k, v in mapping.items.items() if k not in DEVICE_CONSTANTS}, mapping.line,
                      {k: v for k, v in mapping.key_lines.items() if k not in DEVICE_CONSTANTS})
        settings = read_overrides(limits, line, "device", self.r, DeviceParams) or {}
        rig = self.rig_device
        shown = "built-in" if rig == DeviceParams() else "rig's"
        for key in DEVICE_LIMITS:
            s = settings.get(key)
            if s is not None and s.value > getattr(rig, key):
                self.r.add(s.line, s.path, f"{s.value:g} is above the device's {shown} {getattr(rig, key):g}; "
                                           "a protocol may lower a device limit, never raise it")
                del settings[key]
        self.device_settings = settings
        with contextlib.suppress(ParameterError):  # already reported by read_overrides
            self.device = replace(rig, **{k: s.value for k, s in settings.items()})

    # --- blocks and trials -------------------------------------------------------------------
    def _block(self, node: YNode, path: str, defaults: Layer, seen: dict[str, int]) -> list[TrialSpec]:
        block = require_map(node, node.line, path, self.r, "block fields (name, kind, posture, mode, trials...)")
        if block is None:
            return []
        check_keys(block, BLOCK_KEYS, path, self.r)
        name = self._required_text(block, "name", path, "give the block a name", name=True)
        self._unique(name, block, path, seen, "block names must be unique in a protocol")
        layer = self._layer(block, path)
        if "checklist" in block.items and name is not INVALID:
            items = self._checklist(block.items["checklist"], block.key_lines["checklist"], join(path, "checklist"))
            if items:
                self.checklists[name] = items
        trial_nodes = self._required_list(block, "trials", path, "a block needs at least one trial")
        for key in ("kind", "posture", "mode"):
            if key not in layer and key not in defaults and (not trial_nodes or any(
                    not (isinstance(t, YMap) and key in t.items) for t in trial_nodes)):
                allowed = {"kind": KINDS, "posture": POSTURES, "mode": ALLOWED_MODES}[key]
                self.r.add(block.line, join(path, key), f"missing; set it on the block, in defaults or on every "
                                                         f"trial (allowed: {', '.join(allowed)})")
        specs: list[TrialSpec] = []
        seen_trials: dict[str, int] = {}
        for j, trial_node in enumerate(trial_nodes or []):
            spec = self._trial(trial_node, f"{path}.trials[{j}]", name, (layer, defaults), seen_trials)
            if spec is not None:
                specs.append(spec)
        return specs

    def _trial(self, node: YNode, path: str, block_name: Any, parents: tuple[Layer, Layer],
               seen: dict[str, int]) -> TrialSpec | None:
        trial = require_map(node, node.line, path, self.r, "trial fields (name, trajectory, duration_s...)")
        if trial is None:
            return None
        check_keys(trial, TRIAL_KEYS, path, self.r)
        name = self._required_text(trial, "name", path, "give the trial a name", name=True)
        self._unique(name, trial, path, seen, "trial names must be unique within a block")
        layers = (self._layer(trial, path), *parents)
        chosen: dict[str, Setting | None] = {
            key: next((layer[key] for layer in layers if key in layer), None) for key in SETTINGS if key != "gains"}
        if chosen["trajectory"] is None:
            self.r.add(trial.line, join(path, "trajectory"), "missing; give a CSV file name (e.g. "
                                                              "passive_walking.csv) or an inline {sine: {...}}")
        gains: Layer = dict(self.top_gains)
        for layer in reversed(layers):
            g = layer.get("gains")
            if g is not None and g.value is not INVALID:
                gains.update(g.value)
        if name is INVALID or block_name is INVALID or any(
                s is not None and s.value is INVALID for s in chosen.values()) or any(
                chosen[k] is None for k in ("kind", "posture", "mode", "trajectory")):
            return None
        values = {k: (s.value if s is not None else BUILTIN.get(k)) for k, s in chosen.items()}
        values["trajectory"] = benchchecks.finish_trajectory(values["trajectory"], values["mode"])
        if chosen["duration_s"] is None and hasattr(values["trajectory"], "duration_s"):
            values["duration_s"] = values["trajectory"].duration_s  # a benchtop test sets its own length
        ctx = checks.TrialContext(key=f"{block_name}/{name}", path=path, line=trial.line, chosen=chosen,
                                  values=values, gains=gains, device=self.device,
                                  device_settings=self.device_settings)
        built = checks.check_trial(ctx, self.r)
        if built is None:
            return None
        x_axis, gains_obj = built
        trajectory = values["trajectory"]
        return TrialSpec(block=block_name, trial=name, kind=values["kind"], posture=values["posture"],
                         mode=values["mode"], haptics=values["haptics"], x_axis=x_axis,
                         trajectory=getattr(trajectory, "table", trajectory),
                         duration_s=values["duration_s"], ilc_last_s=values["ilc"], gains=gains_obj,
                         device=self.device)

    # --- settings ----------------------------------------------------------------------------
    def _layer(self, node: YMap, path: str) -> Layer:
        out: Layer = {}
        for key in SETTINGS:
            if key not in node.items:
                continue
            child, line, key_path = node.items[key], node.key_lines[key], join(path, key)
            if key == "ilc" and isinstance(child, YMap) and "last_s" in child.key_lines:
                line = child.key_lines["last_s"]
            out[key] = Setting(self._read_setting(key, child, line, key_path), line, key_path)
        return out

    def _read_setting(self, key: str, node: YNode, line: int, path: str) -> Any:
        if key == "kind":
            return read_enum(node, line, path, self.r, KINDS, "kind")
        if key == "posture":
            return read_enum(node, line, path, self.r, POSTURES, "posture")
        if key == "mode":
            return read_enum(node, line, path, self.r, ALLOWED_MODES, "mode")
        if key == "x_axis":
            return read_enum(node, line, path, self.r, X_AXES, "x_axis")
        if key == "haptics":
            return read_bool(node, line, path, self.r)
        if key == "ilc":
            return read_ilc(node, line, path, self.r)
        if key == "duration_s":
            return read_positive(node, line, path, self.r, "s", MAX_DURATION_S)
        if key == "trajectory":
            return self.trajectories.read(node, line, path)
        gains = read_overrides(node, line, path, self.r, Gains)
        return INVALID if gains is None else gains

    # --- helpers -----------------------------------------------------------------------------
    def _checklist(self, node: YNode, line: int, path: str) -> tuple[str, ...]:
        """`checklist:` a list of short texts the experimenter ticks before the block's first trial."""
        hint = f"a list of at most {CHECKLIST_MAX_ITEMS} short texts, e.g. [tare the gauges, check the cuff]"
        if not isinstance(node, YList) or not node.items or len(node.items) > CHECKLIST_MAX_ITEMS:
            got = f"a list of {len(node.items)}" if isinstance(node, YList) else describe_type(node)
            self.r.add(line, path, f"must be {hint}; got {got}")
            return ()
        items = []
        for k, item in enumerate(node.items):
            text = read_text(item, item.line, f"{path}[{k}]", self.r, name=False)
            if text is INVALID:
                continue
            if not text or len(text) > CHECKLIST_MAX_CHARS:
                self.r.add(item.line, f"{path}[{k}]", f"must be 1 to {CHECKLIST_MAX_CHARS} characters; got {len(text)}")
                continue
            items.append(text)
        return tuple(items)

    def _required_text(self, node: YMap, key: str, path: str, hint: str, *, name: bool = False) -> Any:
        if key not in node.items:
            self.r.add(node.line, join(path, key), f"missing; {hint}")
            return INVALID
        return read_text(node.items[key], node.key_lines[key], join(path, key), self.r, name=name)

    def _required_list(self, node: YMap, key: str, path: str, hint: str) -> list[YNode] | None:
        if key not in node.items:
            self.r.add(node.line, join(path, key), f"missing; {hint}")
            return None
        value = node.items[key]
        if not isinstance(value, YList) or not value.items:
            got = "an empty list" if isinstance(value, YList) else describe_type(value)
            self.r.add(node.key_lines[key], join(path, key), f"must be a non-empty list, got {got}; {hint}")
            return None
        return value.items

    def _unique(self, name: Any, node: YMap, path: str, seen: dict[str, int], rule: str) -> None:
        if name is INVALID:
            return
        line = node.key_lines["name"]
        if name in seen:
            self.r.add(line, join(path, "name"), f"duplicate name {name!r} (first at line {seen[name]}); {rule}")
        else:
            seen[name] = line

