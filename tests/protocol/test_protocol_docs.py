"""docs/protocols.md keeps up with the code.

- every key of each protocol level, every setting, every trajectory form's keys, every field of `Gains`
  and of `DeviceParams`, every mode, posture, x axis and kind is named in the doc as `name` (backticks);
- the gains table gives each gain's built-in value; the device table says which fields a protocol
  may lower (`schema.DEVICE_LIMITS`) and which are the rig file's constants;
- every `$ teleop validate FILE` example in the doc is exactly what the checker prints for FILE
  today (the loader's messages, and the CLI's whole output);
- every complete protocol in a ```yaml block of the doc loads.
"""

from __future__ import annotations

import dataclasses
import re
from pathlib import Path

import pytest
import yaml

from app.cli import cmd_validate
from app.core.benchtop import WRIST_DIRECTIONS
from app.core.params import DeviceParams, Gains
from app.core.vocabulary import BlockKind, Mode, Posture, XAxis
from app.protocol import schema
from app.protocol.benchref import RANGE_KEYS, STEPS_KEYS, SWEEP_KEYS
from app.protocol.csvtable import HEADER
from app.protocol.loader import check_protocol, describe_plan, load_plan
from app.protocol.trajref import SINE_KEYS

REPO = Path(__file__).resolve().parents[2]
DOC = REPO / "docs" / "protocols.md"
TEXT = DOC.read_text(encoding="utf-8")
NAMED = set(re.findall(r"`([^`\n]+)`", TEXT))

COMMAND = "$ teleop validate "
FENCE = re.compile(r"^```(\w*)\n(.*?)^```", re.MULTILINE | re.DOTALL)

GROUPS: dict[str, tuple[str, ...]] = {
    "TOP_KEYS": schema.TOP_KEYS,
    "BLOCK_KEYS": schema.BLOCK_KEYS,
    "TRIAL_KEYS": schema.TRIAL_KEYS,
    "ILC_KEYS": schema.ILC_KEYS,
    "Gains": tuple(f.name for f in dataclasses.fields(Gains)),
    "DeviceParams": tuple(f.name for f in dataclasses.fields(DeviceParams)),
    "Mode": tuple(str(m) for m in Mode),
    "Posture": tuple(str(p) for p in Posture),
    "XAxis": tuple(str(x) for x in XAxis),
    "BlockKind": tuple(str(k) for k in BlockKind),
    "trajectory forms": ("sine", "sweep", "steps"),
    "SINE_KEYS": SINE_KEYS,
    "SWEEP_KEYS": SWEEP_KEYS,
    "RANGE_KEYS": RANGE_KEYS,
    "STEPS_KEYS": STEPS_KEYS,
    "WRIST_DIRECTIONS": WRIST_DIRECTIONS,
    "CSV header": (HEADER,),
}


@pytest.mark.parametrize("group", list(GROUPS))
def test_every_name_is_in_the_doc(group: str) -> None:
    missing = [name for name in GROUPS[group] if name not in NAMED]
    assert missing == [], f"docs/protocols.md does not name these {group} as `name`: {missing}"


def _numbers(row: str) -> list[float]:
    out = []
    for cell in row.split("|"):
        try:
            out.append(float(cell.strip()))
        except ValueError:
            continue
    return out


def _table_row(name: str) -> str:
    rows = [line for line in TEXT.splitlines() if line.startswith(f"| `{name}` |")]
    assert rows, f"docs/protocols.md has no table row for `{name}`"
    return rows[0]


@pytest.mark.parametrize("field", dataclasses.fields(Gains), ids=lambda f: f.name)
def test_the_gains_table_gives_each_built_in_value(field: dataclasses.Field) -> None:
    assert field.default in _numbers(_table_row(field.name)), f"`{field.name}`: built-in {field.default} not in its row"


@pytest.mark.parametrize("field", dataclasses.fields(DeviceParams), ids=lambda f: f.name)
def test_the_device_table_says_limit_or_constant(field: dataclasses.Field) -> None:
    row = _table_row(field.name)
    assert field.default in _numbers(row), f"`{field.name}`: built-in {field.default} not in its row"
    if field.name in schema.DEVICE_LIMITS:
        assert "lower it (limit)" in row
    else:
        assert field.name in schema.DEVICE_CONSTANTS
        assert "not set it: physical constant (rig file)" in row


def test_the_built_in_duration_and_its_maximum_are_in_the_doc() -> None:
    row = _table_row("duration_s")
    assert f"{schema.BUILTIN['duration_s']:g} s" in row
    assert f"{schema.MAX_DURATION_S:g}" in row


def _examples() -> list[tuple[str, list[str]]]:
    """(protocol path, printed lines) of each ```console block that starts with `$ teleop validate`."""
    out = []
    for _, body in FENCE.findall(TEXT):
        lines = body.rstrip("\n").splitlines()
        if lines and lines[0].startswith(COMMAND):
            out.append((lines[0][len(COMMAND):].strip(), lines[1:]))
    return out


EXAMPLES = _examples()


def test_the_doc_shows_two_broken_protocols() -> None:
    broken = [path for path, _ in EXAMPLES if path.startswith("tests/protocol/broken/")]
    assert len(broken) >= 2


@pytest.mark.parametrize(("path", "shown"), EXAMPLES, ids=[p for p, _ in EXAMPLES])
def test_each_validate_example_is_what_the_checker_prints(path: str, shown: list[str], monkeypatch,
                                                          capsys) -> None:
    monkeypatch.chdir(REPO)  # the doc's paths are relative to the repository, as a user types them
    messages = check_protocol(path)
    if messages:
        assert shown[:-1] == messages, "the loader's messages changed; update docs/protocols.md"
    else:
        assert shown[0].startswith("OK  ")
        assert "\n".join(shown)[len("OK  "):] == describe_plan(load_plan(path))
    cmd_validate([path])
    printed = capsys.readouterr()
    assert (printed.out + printed.err).rstrip("\n").splitlines() == shown


def _complete_protocols() -> list[str]:
    out = []
    for lang, body in FENCE.findall(TEXT):
        if lang != "yaml":
            continue
        try:
            tree = yaml.safe_load(body)
        except yaml.YAMLError:
            continue
        if isinstance(tree, dict) and {"name", "description", "blocks"} <= tree.keys() and \
                all(isinstance(b, dict) and "trials" in b for b in tree["blocks"]):
            out.append(body)
    return out


PROTOCOLS = _complete_protocols()


def test_the_doc_has_complete_protocol_examples() -> None:
    assert len(PROTOCOLS) >= 2  # the precedence example and the demo


@pytest.mark.parametrize("body", PROTOCOLS, ids=[f"example{i}" for i in range(len(PROTOCOLS))])
def test_each_complete_protocol_in_the_doc_loads(body: str, tmp_path: Path) -> None:
    path = tmp_path / "example.yaml"
    path.write_text(body, encoding="utf-8")
    assert load_plan(path).trials


def test_the_demo_in_the_doc_is_the_shipped_one() -> None:
    shipped = (REPO / "protocols" / "demo.yaml").read_text(encoding="utf-8")
    body = shipped[shipped.index("name: demo"):]
    assert body.strip() in [p.strip() for p in PROTOCOLS]
