"""Hostile inputs to `teleop validate` and the rig file reader (issue 12, item 9): no hang, no
traceback, no "internal error"; every message `FILE:LINE: ...` with the real line of the problem."""

from __future__ import annotations

import os
import re
import threading
import time
from pathlib import Path

import pytest

from app.devices.rig_file import check_rig
from app.protocol.csvtable import parse_table
from app.protocol.loader import check_protocol, load_plan

REPO = Path(__file__).resolve().parents[2]
DEMO = (REPO / "protocols" / "demo.yaml").read_text(encoding="utf-8")
SIM_RIG = (REPO / "rigs" / "sim.yaml").read_text(encoding="utf-8")
LOCATED = re.compile(r"^(?P<file>.+?):(?P<line>\d+): \S")


def _check(tmp_path: Path, text: str | bytes, name: str = "p.yaml", budget_s: float = 5.0) -> list[str]:
    path = tmp_path / name
    if isinstance(text, bytes):
        path.write_bytes(text)
    else:
        path.write_text(text, encoding="utf-8")
    t0 = time.perf_counter()
    messages = check_protocol(path)
    assert time.perf_counter() - t0 < budget_s
    for m in messages:
        assert LOCATED.match(m), m
        assert "internal error" not in m, m
    return messages


def _lines(messages: list[str]) -> set[int]:
    return {int(LOCATED.match(m)["line"]) for m in messages}


def test_alias_bomb_is_refused_quickly(tmp_path: Path) -> None:
    rows = ['a: &a ["lol","lol","lol","lol","lol","lol","lol","lol","lol"]']
    for prev, name in zip("abcdefgh", "bcdefghi", strict=True):
        rows.append(f"{name}: &{name} [{','.join(['*' + prev] * 9)}]")
    messages = _check(tmp_path, "\n".join(rows) + "\n", budget_s=3.0)
    assert any("alias" in m for m in messages), messages


def test_merge_key_bomb_is_refused_quickly(tmp_path: Path) -> None:
    rows = ["a0: &a0 {x: 1, y: 2}"]
    for i in range(1, 30):
        rows.append(f"a{i}: &a{i} {{<<: [*a{i - 1}, *a{i - 1}, *a{i - 1}]}}")
    messages = _check(tmp_path, "\n".join(rows) + "\n", budget_s=3.0)
    assert messages


def test_deep_nesting_is_a_message_with_its_line(tmp_path: Path) -> None:
    messages = _check(tmp_path, "name: x\ndescription: y\nblocks: " + "[" * 3000 + "]" * 3000 + "\n")
    assert messages and all(":3: " in m for m in messages), messages
    assert any("nest" in m for m in messages), messages


def test_nul_byte_reports_its_real_line(tmp_path: Path) -> None:
    messages = _check(tmp_path, b"name: x\ndescription: y\nblocks: \x00\n")
    assert _lines(messages) == {3}, messages


def test_bad_float_tag_is_a_message_not_an_internal_error(tmp_path: Path) -> None:
    messages = _check(tmp_path, "name: x\ndescription: !!float abc\nblocks: []\n")
    assert any(":2: " in m and "abc" in m for m in messages), messages


@pytest.mark.parametrize("tagged", ["!!python/object:os.system {}", "!!python/object/apply:os.system [ls]",
                                    "!!python/name:os.system ''", "!custom 3", "!!binary aGVsbG8=",
                                    "!!set {a, b}"])
def test_tags_are_rejected_with_their_line(tmp_path: Path, tagged: str) -> None:
    text = DEMO.replace("haptics: false", f"haptics: {tagged}", 1)
    line = next(i for i, row in enumerate(text.splitlines(), 1) if tagged in row)
    messages = _check(tmp_path, text)
    assert any(f":{line}: " in m and "tag" in m for m in messages), messages


def test_tag_on_a_mapping_is_not_ignored(tmp_path: Path) -> None:
    text = DEMO.replace("trajectory: {sine:", "trajectory: !!python/object:x.Y {sine:", 1)
    messages = _check(tmp_path, text)
    assert any("tag" in m for m in messages), messages


@pytest.mark.parametrize("written,value", [("3e1", 30.0), ("3.0e1", 30.0), ("0.3E+2", 30.0), ("30e0", 30.0)])
def test_exponent_numbers_are_numbers(tmp_path: Path, written: str, value: float) -> None:
    text = DEMO.replace("duration_s: 30\n", f"duration_s: {written}\n", 1)
    path = tmp_path / "p.yaml"
    path.write_text(text, encoding="utf-8")
    plan = load_plan(path)
    assert plan.trials[0].duration_s == value


def test_huge_file_is_refused_at_once(tmp_path: Path) -> None:
    junk = "".join(f"k{i}: [x, {{y: z}}]\n" for i in range(400_000))  # ~7 MB of junk
    messages = _check(tmp_path, junk, budget_s=2.0)
    assert len(messages) == 1 and "larger than" in messages[0], messages


def test_many_problems_are_capped_at_50_plus_a_count(tmp_path: Path) -> None:
    text = "name: x\ndescription: y\n" + "".join(f"junk{i}: 1\n" for i in range(300)) + "blocks: []\n"
    messages = _check(tmp_path, text)
    assert len(messages) == 51, len(messages)
    assert "more" in messages[-1] and "251" in messages[-1], messages[-1]


def test_fifo_is_refused_without_blocking(tmp_path: Path) -> None:
    fifo = tmp_path / "p.yaml"
    os.mkfifo(fifo)
    result: list[list[str]] = []
    worker = threading.Thread(target=lambda: result.append(check_protocol(fifo)), daemon=True)
    worker.start()
    worker.join(5.0)
    if worker.is_alive():  # unblock the reader so the test process can end
        with open(fifo, "w"):
            pass
        pytest.fail("check_protocol blocked on a FIFO")
    assert len(result[0]) == 1 and "not a regular file" in result[0][0], result


@pytest.mark.parametrize("device", ["/dev/zero", "/dev/null"])
def test_character_device_is_refused(device: str) -> None:
    if not Path(device).exists():
        pytest.skip(f"{device} missing")
    messages = check_protocol(device)
    assert len(messages) == 1 and "not a regular file" in messages[0], messages


def test_directory_is_refused(tmp_path: Path) -> None:
    messages = check_protocol(tmp_path)
    assert len(messages) == 1 and LOCATED.match(messages[0]), messages


def test_rig_file_fifo_and_size(tmp_path: Path) -> None:
    fifo = tmp_path / "r.yaml"
    os.mkfifo(fifo)
    assert "not a regular file" in check_rig(fifo)[0]
    big = tmp_path / "big.yaml"
    big.write_text("x: 1\n" * 300_000)
    assert "larger than" in check_rig(big)[0]


@pytest.mark.parametrize("field,value", [("heel_length_m", "1e-9"), ("toe_length_m", "0.000001"),
                                         ("digit_radius_m", "1e6"), ("capstan_ratio", "1e-12"),
                                         ("sample_rate_hz", "1e9"), ("sample_rate_hz", "1"),
                                         ("digit_angle_max_deg", "1e300"), ("motor_drum_radius_m", "100"),
                                         ("heel_length_m", "0.05")])
def test_rig_file_refuses_physically_impossible_constants(tmp_path: Path, field: str, value: str) -> None:
    text = re.sub(rf"^(  {field}:) .*$", rf"\1 {value}", SIM_RIG, flags=re.M)
    line = next(i for i, row in enumerate(text.splitlines(), 1) if row.startswith(f"  {field}:"))
    path = tmp_path / "r.yaml"
    path.write_text(text, encoding="utf-8")
    messages = check_rig(path)
    assert any(m.startswith(f"{path}:{line}: device.{field}: ") for m in messages), messages


def test_rig_file_tags_and_nesting(tmp_path: Path) -> None:
    path = tmp_path / "r.yaml"
    path.write_text(SIM_RIG.replace("description: the", "description: !!python/object:os.system the"))
    assert any("tag" in m for m in check_rig(path))
    path.write_text("rig: " + "{a: " * 2000 + "1" + "}" * 2000 + "\n")
    messages = check_rig(path)
    assert messages and all(":1: " in m for m in messages), messages


@pytest.mark.parametrize("cell", ["1_0", "١٠", "0x10", "1e", "+-1", " 1 0"])
def test_csv_cells_must_be_plain_decimal_numbers(cell: str) -> None:
    text = f"# x_axis: gait\npct,wrist_deg\n0,0\n50,{cell}\n100,0\n"
    table, problems = parse_table(text, "t.csv", "t.csv")
    assert table is None and problems and "line 4" in problems[0], problems


def test_csv_exponents_still_read() -> None:
    table, problems = parse_table("# x_axis: gait\npct,wrist_deg\n0,0\n5e1,1.5E+1\n1e2,-2.\n", "t.csv", "t.csv")
    assert problems == [] and table is not None and table.table.wrist_deg == (0.0, 15.0, -2.0)


def test_csv_fifo_and_huge_file_are_refused(tmp_path: Path) -> None:
    os.mkfifo(tmp_path / "fifo.csv")
    (tmp_path / "big.csv").write_text("# x_axis: gait\npct,wrist_deg\n" + "0,0\n" * 1_000_000)
    for name in ("fifo.csv", "big.csv"):
        text = DEMO.replace("passive_walking.csv", name)
        (tmp_path / "p.yaml").write_text(text)
        t0 = time.perf_counter()
        messages = check_protocol(tmp_path / "p.yaml")
        assert time.perf_counter() - t0 < 5
        assert any("regular file" in m or "larger than" in m for m in messages), messages
