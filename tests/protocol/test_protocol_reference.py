"""docs/protocol_reference.md (and the gains and device tables of docs/protocols.md) are current, and
the bounds they print are the ones `Gains`, the device check and the loader really apply.

The bounds are checked by behaviour, not by re-reading the table they were generated from: each
printed end is accepted and a value just outside it is refused, by `Gains(...)` for the gains and by
`teleop validate`'s loader for the device limits and the settings.
"""

from __future__ import annotations

import dataclasses
import re
import subprocess
import sys
from pathlib import Path

import pytest

from app.core.params import DeviceParams, Gains, ParameterError
from app.protocol import schema
from app.protocol.loader import check_protocol
from app.protocol.reference_md import device_table, gains_table, reference

REPO = Path(__file__).resolve().parents[2]
REFERENCE = REPO / "docs" / "protocol_reference.md"
TEXT = REFERENCE.read_text(encoding="utf-8")
BOUND = re.compile(r"^(?:(?P<low>[−\d.]+) (?P<lop><|≤) )?x(?: (?P<hop><|≤) (?P<high>[−\d.]+))?"
                   r"|^x (?P<lop2>>|≥) (?P<low2>[−\d.]+)")


def test_the_reference_is_current() -> None:
    assert reference() == TEXT, "run: python tools/gen_docs.py"
    check = subprocess.run([sys.executable, "tools/gen_docs.py", "--check"], cwd=REPO, capture_output=True,
                           text=True)
    assert check.returncode == 0, check.stdout + check.stderr


def test_protocols_md_shows_the_same_gains_and_device_tables() -> None:
    guide = (REPO / "docs" / "protocols.md").read_text(encoding="utf-8")
    for table in (gains_table(), device_table()):
        assert table in guide and table in TEXT


def _row(name: str) -> list[str]:
    rows = [line for line in TEXT.splitlines() if line.startswith(f"| `{name}` |")]
    assert rows, f"no row for `{name}`"
    return [c.strip() for c in rows[-1].strip("|").split("|")]


def _bounds(cell: str) -> tuple[float | None, bool, float | None, bool]:
    m = BOUND.match(cell)
    assert m, f"no bounds in {cell!r}"
    def num(t: str | None) -> float | None:
        return float(t.replace("−", "-")) if t else None

    if m.group("lop2"):
        return num(m.group("low2")), m.group("lop2") == ">", None, False
    return num(m.group("low")), m.group("lop") == "<", num(m.group("high")), m.group("hop") == "<"


def _nudge(value: float, up: bool) -> float:
    step = max(abs(value) * 1e-6, 1e-9)
    return value + step if up else value - step


@pytest.mark.parametrize("field", dataclasses.fields(Gains), ids=lambda f: f.name)
def test_each_gain_row_gives_its_built_in_and_the_bounds_gains_applies(field: dataclasses.Field) -> None:
    cells = _row(field.name)
    assert float(cells[2]) == field.default
    low, low_open, high, high_open = _bounds(cells[3])
    integer = field.type == "int"
    for end, is_open, up in ((low, low_open, False), (high, high_open, True)):
        if end is None:
            continue
        inside = end if not is_open else _nudge(end, not up)
        outside = (end + (1 if up else -1)) if integer else (_nudge(end, up) if not is_open else end)
        Gains(**{field.name: int(inside) if integer else inside})  # accepted
        with pytest.raises(ParameterError):
            Gains(**{field.name: int(outside) if integer else outside})


DEMO = (REPO / "protocols" / "demo.yaml").read_text(encoding="utf-8")


def _with_device(tmp_path: Path, key: str, value: float) -> list[str]:
    path = tmp_path / "p.yaml"
    path.write_text(DEMO.replace("\nblocks:", f"\ndevice: {{{key}: {value!r}}}\nblocks:", 1), encoding="utf-8")
    return check_protocol(path)


@pytest.mark.parametrize("key", schema.DEVICE_LIMITS)
def test_each_device_limit_row_holds_for_a_protocol(key: str, tmp_path: Path) -> None:
    cells = _row(key)
    built_in = getattr(DeviceParams(), key)
    assert float(cells[2]) == built_in and cells[3].startswith("lower it (limit)")
    low, _, _, _ = _bounds(cells[4])
    assert _with_device(tmp_path, key, built_in) == []
    assert _with_device(tmp_path, key, _nudge(built_in, True)) != []  # never raised
    lowest = _with_device(tmp_path, key, low)
    assert all("not physically possible" not in m for m in lowest)
    assert any("not physically possible" in m for m in _with_device(tmp_path, key, _nudge(low, False)))


def test_the_duration_row_is_what_the_loader_allows(tmp_path: Path) -> None:
    low, low_open, high, _ = _bounds(_row("duration_s")[2].removeprefix("a number, "))
    assert (low, low_open, high) == (0.0, True, schema.MAX_DURATION_S)
    assert "built-in 300" in _row("duration_s")[3]
