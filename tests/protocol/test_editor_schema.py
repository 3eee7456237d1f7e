"""`teleop schema`: the shipped JSON Schema is the generated one, every shipped protocol points to it
and validates, and seeded mutants are judged by the schema as the protocol loader judges them.

The loader (`check_protocol`) is the oracle: a mutant the schema rejects must be one the loader rejects
(the schema never flags a good protocol in an editor), and a mutant the loader rejects for its type,
enum value, unknown key or range must be rejected by the schema too. The few checks a schema cannot
express (a value against another field) are listed in CROSS_FIELD, each with the words the loader's
message must contain, so the list cannot hide a real miss.
"""

from __future__ import annotations

import copy
import random
from pathlib import Path
from typing import Any

import pytest
import yaml

from app.cli import main
from app.core.params import GAIN_RANGES
from app.protocol import schema as levels
from app.protocol.editor_schema import SCHEMA_COMMENT, SCHEMA_FILE, protocol_schema, schema_text
from app.protocol.loader import check_protocol
from app.protocol.yamltree import _Loader
from tests.protocol.jsonschema_subset import UnsupportedKeyword, Validator

REPO = Path(__file__).resolve().parents[2]
PROTOCOLS = REPO / "protocols"
SHIPPED = sorted(PROTOCOLS.glob("*.yaml"))
VALIDATOR = Validator(protocol_schema())

CROSS_FIELD: dict[str, str] = {
    "gains.wrist_torque_limit_nm": "above the device's maximum",
}
"""Mutated path -> words in the loader's message when it rejects, at that very field, a value the
schema allows (a check against another field). Checks across fields reported at the other field
(alpha against the trajectory's ankle range, ILC's `last_s` against the duration) need no entry."""


def _load(text: str) -> Any:
    return yaml.load(text, Loader=_Loader)  # noqa: S506 - the project's SafeLoader (YAML 1.2 floats)


def test_the_shipped_schema_is_the_generated_one() -> None:
    assert (PROTOCOLS / SCHEMA_FILE).read_text(encoding="utf-8") == schema_text(), \
        "run: teleop schema --out protocols/protocol.schema.json"


def test_teleop_schema_writes_the_file(tmp_path: Path, capsys) -> None:
    out = tmp_path / "p.schema.json"
    assert main(["schema", "--out", str(out)]) == 0
    assert out.read_text(encoding="utf-8") == schema_text()
    assert main(["schema"]) == 0
    assert capsys.readouterr().out.endswith(schema_text())
    assert main(["schema", "--out", str(tmp_path / "missing" / "x.json")]) == 2
    assert "does not exist" in capsys.readouterr().err


@pytest.mark.parametrize("path", SHIPPED, ids=lambda p: p.name)
def test_each_shipped_protocol_points_to_the_schema_and_validates(path: Path) -> None:
    text = path.read_text(encoding="utf-8")
    assert text.splitlines()[0] == SCHEMA_COMMENT
    target = SCHEMA_COMMENT.split("$schema=", 1)[1]
    assert (path.parent / target).is_file()
    assert check_protocol(path) == []
    assert VALIDATOR.errors(_load(text)) == []


def test_the_validator_refuses_keywords_it_does_not_know() -> None:
    with pytest.raises(UnsupportedKeyword):
        Validator({"type": "object", "if": {}}).errors({})
    assert Validator({"type": "integer"}).errors(3.0) and not Validator({"type": "integer"}).errors(3)
    assert Validator({"type": "number"}).errors(True)
    assert Validator({"const": False}).errors(0)


# --- mutants ----------------------------------------------------------------------------------
DEMO = _load((PROTOCOLS / "demo.yaml").read_text(encoding="utf-8"))
WRONG_TYPES: list[Any] = ["fast", True, None, [1, 2], {"a": 1}]


def _numbers(rng: random.Random, low: float, high: float) -> list[Any]:
    span = (high - low) if high < 1e9 else 10.0 * max(abs(low), 1.0)
    out = [low - span * rng.uniform(0.001, 2.0), (high if high < 1e9 else low + span) + span * rng.uniform(0.001, 2),
           rng.uniform(low, low + span), low, -rng.uniform(0, 10 * span), rng.randint(-50, 3000)]
    return out


def _set(tree: dict, path: tuple, value: Any) -> dict:
    out = copy.deepcopy(tree)
    node = out
    for step in path[:-1]:
        node = node.setdefault(step, {}) if isinstance(step, str) else node[step]
    node[path[-1]] = value
    return out


def _shown(path: tuple) -> str:
    text = ""
    for step in path:
        text += f"[{step}]" if isinstance(step, int) else (f".{step}" if text else step)
    return text


def _mutants(seed: int) -> list[tuple[str, dict]]:
    rng = random.Random(seed)
    out: list[tuple[tuple, Any]] = []
    for name, allowed in GAIN_RANGES.items():
        for value in _numbers(rng, allowed.low, allowed.high) + [rng.choice(WRONG_TYPES), float(rng.randint(10, 20))]:
            out.append((("gains", name), value))
    for name in levels.DEVICE_LIMITS + levels.DEVICE_CONSTANTS[:3]:
        for value in [rng.uniform(-10, 3000), rng.uniform(0, 2), 0.001, rng.choice(WRONG_TYPES)]:
            out.append((("device", name), value))
    block, trial = ("blocks", 0), ("blocks", 0, "trials", 0)
    sine = (*trial, "trajectory", "sine")
    enum_like = {"kind": ("training", "train"), "posture": ("seated", "sitting"), "mode": ("position", "positon"),
                 "x_axis": ("time", "Time")}
    for key, (good, bad) in enum_like.items():
        out += [((*block, key), good), ((*block, key), bad), ((*block, key), rng.randint(0, 9))]
    out += [((*block, "haptics"), v) for v in ("yes", 1, None, True)]
    out += [((*trial, "duration_s"), v) for v in (0, -5, 3601, rng.uniform(1, 3600), "30", 1e9)]
    out += [(("blocks", 1, "trials", 0, "duration_s"), v) for v in (10, 25, 4000)]
    out += [(("blocks", 1, "ilc"), v) for v in ({"last_s": -1}, {"last_s": 5}, {"last": 5}, "on", False, None, 5)]
    out += [((*sine, "frequency_hz"), v) for v in (0, 20, 20.5, rng.uniform(0, 30), "1")]
    out += [((*sine, "window_s"), v) for v in (0, 600, 601, rng.uniform(0, 700))]
    out += [((*sine, "amplitude_deg"), v) for v in (-1, 0, rng.uniform(0, 100))]
    out += [((*sine, "offset_deg"), v) for v in (rng.uniform(-100, 100), "0")]
    out += [((*trial, "trajectory"), v) for v in ("passive_walking.txt", 5, {}, {"sine": {"amplitude_deg": 1}})]
    out += [(("name",), v) for v in ("a/b", "", "   ", 7, "ok")]
    out += [((key,), 1) for key in ("nmae", "device_x")] + [((*block, "trails"), [])] + [((*trial, "gain"), {})]
    out += [(("session_info",), v) for v in ({"Bad": {"type": "str"}}, {"side": {"type": "choise"}},
                                            {"side": {"type": "int", "required": "yes"}}, {"n": {"type": "int"}})]
    return [(_shown(path), _set(DEMO, path, value)) for path, value in out]


MUTANTS = _mutants(14)


def test_there_are_enough_mutants_that_the_loader_rejects(tmp_path: Path) -> None:
    rejected = sum(1 for i, (_, tree) in enumerate(MUTANTS) if _loader_messages(tree, tmp_path / f"{i}.yaml"))
    assert len(MUTANTS) > 150 and rejected > 100


def _loader_messages(tree: dict, path: Path) -> list[str]:
    path.write_text(yaml.safe_dump(tree, sort_keys=False), encoding="utf-8")
    return check_protocol(path)


@pytest.mark.parametrize("index", range(len(MUTANTS)), ids=lambda i: f"{i}:{MUTANTS[i][0]}")
def test_the_schema_judges_a_mutant_as_the_loader_does(index: int, tmp_path: Path) -> None:
    where, tree = MUTANTS[index]
    messages = _loader_messages(tree, tmp_path / "mutant.yaml")
    errors = VALIDATOR.errors(tree)
    if errors:
        assert messages, f"the schema rejects a protocol the loader accepts: {errors}"
        return
    at_field = [m for m in messages if _field(m) == where or _field(m).startswith((where + ".", where + "["))]
    if at_field:  # messages elsewhere are checks across fields, reported where the other value is
        assert where in CROSS_FIELD, f"the loader rejects {where} but the schema does not: {at_field}"
        assert all(CROSS_FIELD[where] in m for m in at_field), at_field


def _field(message: str) -> str:
    """`FILE:LINE: field.path: what` -> `field.path`."""
    return message.split(": ", 2)[1]
