"""`session_info:` in a protocol and `teleop run --info key=value`: checked, stored at the file's root."""

from __future__ import annotations

from pathlib import Path

import h5py
import pytest

from app.cli import main
from app.protocol.loader import ProtocolError, load_plan

PROTOCOL = """name: info_check
description: session fields
session_info:
  experimenter: {type: str, required: true, help: who runs the session}
  session_number: {type: int, required: true}
  amputation_side: {type: choice, choices: [left, right], required: true}
  notes: {type: str, default: none given}
blocks:
  - name: walk
    kind: testing
    posture: walking
    mode: position
    haptics: true
    ilc: {last_s: 1}
    trials:
      - {name: passive, trajectory: passive_walking.csv, x_axis: gait, duration_s: 2}
"""


def _protocol(tmp_path: Path, text: str = PROTOCOL) -> Path:
    p = tmp_path / "p.yaml"
    p.write_text(text)
    return p


def test_fields_are_read_in_order_with_their_types(tmp_path: Path) -> None:
    plan = load_plan(_protocol(tmp_path))
    assert [(f.name, f.type, f.required) for f in plan.session_fields] == [
        ("experimenter", "str", True), ("session_number", "int", True), ("amputation_side", "choice", True),
        ("notes", "str", False)]
    assert plan.session_fields[2].choices == ("left", "right")


@pytest.mark.parametrize("bad,line,words", [
    ("  experimenter: {type: text}", 4, "session_info.experimenter.type: 'text'; allowed: str, int, float, choice"),
    ("  amputation_side: {type: choice}", 4, "needs its choices"),
    ("  session_number: {type: int, default: two}", 4, "'two' is not a whole number"),
    ("  Experimenter: {type: str}", 4, "lowercase letters"),
    ("  experimenter: {type: str, requird: true}", 4, "did you mean 'required'"),
])
def test_a_bad_field_is_file_line_path_what(tmp_path: Path, bad: str, line: int, words: str) -> None:
    text = PROTOCOL.replace("  experimenter: {type: str, required: true, help: who runs the session}", bad)
    p = _protocol(tmp_path, text)
    with pytest.raises(ProtocolError) as err:
        load_plan(p)
    assert any(m.startswith(f"{p}:{line}: ") and words in m for m in err.value.messages), err.value.messages


def test_run_refuses_missing_or_bad_info_saying_what_to_pass(tmp_path: Path, capsys) -> None:
    p = _protocol(tmp_path)
    rc = main(["run", str(p), "--participant", "T", "--out", str(tmp_path / "o"), "--quiet",
               "--info", "experimenter=JW", "--info", "session_number=x", "--info", "colour=blue"])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1
    assert "--info session_number: 'x' is not a whole number" in err[0]
    assert "--info amputation_side=VALUE missing: amputation_side (one of left|right, required)" in err[0]
    assert "--info colour: not a session field of this protocol; allowed: experimenter" in err[0]
    assert not list((tmp_path / "o").glob("*.h5")) if (tmp_path / "o").exists() else True


def test_given_fields_are_stored_at_the_files_root(tmp_path: Path, capsys) -> None:
    p = _protocol(tmp_path)
    assert main(["run", str(p), "--participant", "T", "--out", str(tmp_path / "o"), "--quiet",
                 "--info", "experimenter=JW", "--info", "session_number=2", "--info", "amputation_side=left"]) == 0
    path = capsys.readouterr().out.strip().splitlines()[-1]
    with h5py.File(path, "r") as f:
        assert f.attrs["info_experimenter"] == "JW" and f.attrs["info_session_number"] == "2"
        assert f.attrs["info_amputation_side"] == "left" and f.attrs["info_notes"] == "none given"
        assert '"session_number": "2"' in f.attrs["session_info_json"]
