"""`checklist:` on a block: read into the plan, every mistake reported as FILE:LINE: path: what; allowed."""

from __future__ import annotations

from pathlib import Path

from app.protocol.loader import check_protocol, load_plan

BLOCK = """name: c
description: checklist test
blocks:
  - name: walk
    kind: testing
    posture: walking
    mode: position
{checklist}
    trials:
      - name: a
        duration_s: 5
        trajectory: passive_walking.csv
  - name: rest
    kind: testing
    posture: walking
    mode: position
    trials:
      - name: b
        duration_s: 5
        trajectory: passive_walking.csv
"""


def _write(tmp_path: Path, checklist: str) -> Path:
    p = tmp_path / "x.yaml"
    p.write_text(BLOCK.format(checklist=checklist))
    return p


def test_a_block_checklist_is_in_the_plan_and_other_blocks_have_none(tmp_path):
    plan = load_plan(_write(tmp_path, "    checklist: [tare the gauges, '  check the cuff  ']"))
    assert plan.checklist("walk") == ("tare the gauges", "check the cuff")
    assert plan.checklist("rest") == ()


def test_checklist_mistakes_name_the_line_and_what_is_allowed(tmp_path):
    def problems(text: str) -> list[str]:
        return [m.split(":", 1)[1] for m in check_protocol(_write(tmp_path, text))]

    assert problems("    checklist:\n      - tare\n      - 3") == [
        "10: blocks[0].checklist[1]: must be text, got the number 3 (put it in quotes to make it text)"]
    assert problems("    checklist: tare the gauges")[0].startswith(
        "8: blocks[0].checklist: must be a list of at most 20 short texts")
    assert problems("    checklist: []")[0].endswith("got a list of 0")
    assert problems("    checklist: [" + ", ".join(["x"] * 21) + "]")[0].endswith("got a list of 21")
    assert problems(f"    checklist: [{'y' * 201}]") == [
        "8: blocks[0].checklist[0]: must be 1 to 200 characters; got 201"]
    assert problems("    checklist: [ok, '']") == ["8: blocks[0].checklist[1]: must be 1 to 200 characters; got 0"]
