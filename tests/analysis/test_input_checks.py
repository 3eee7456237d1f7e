"""`teleop analyze` on a damaged file: exit 2 and one line saying what is wrong (issue 12, item 9)."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import h5py
import numpy as np
import pytest

from app.analysis.command import analyze_main
from tests.analysis.fixtures import paper_like_session, write_session

WALKING = "001_pos__passive"


def _replace(g: h5py.Group, name: str, data: np.ndarray) -> None:
    del g[name]
    g.create_dataset(name, data=data)


def _string_time(g: h5py.Group) -> None:
    _replace(g, "time_s", np.array([b"t%d" % i for i in range(g["time_s"].shape[0])]))


def _two_d_time(g: h5py.Group) -> None:
    t = g["time_s"][:]
    _replace(g, "time_s", np.stack([t, t], axis=1))


def _nan_column(g: h5py.Group) -> None:
    _replace(g, "wrist_angle_deg", np.full(g["wrist_angle_deg"].shape, np.nan))


def _strike_every_tick(g: h5py.Group) -> None:
    _replace(g, "heel_strike", np.ones(g["heel_strike"].shape, dtype=bool))


@pytest.mark.parametrize("damage,words", [(_string_time, "time_s"), (_two_d_time, "time_s"),
                                          (_nan_column, "wrist_angle_deg"), (_strike_every_tick, "heel_strike")])
def test_damaged_session_is_exit_2_with_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                                 damage: Callable[[h5py.Group], None], words: str) -> None:
    path = tmp_path / "s.h5"
    write_session(str(path), paper_like_session())
    with h5py.File(path, "r+") as f:
        damage(f["trials"][WALKING])
    rc = analyze_main([str(path), "--out", str(tmp_path / "out")])
    err = capsys.readouterr().err
    assert "Traceback" not in err
    lines = [ln for ln in err.splitlines() if "error" in ln]
    assert rc == 2 and len(lines) == 1 and words in lines[0], err
