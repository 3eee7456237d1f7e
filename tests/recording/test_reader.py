"""Reading side: clear errors for files that are not ours, statuses, where to resume."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import h5py
import pytest

from app.recording.reader import (
    SessionFileError,
    SessionInfo,
    TrialInfo,
    read_session,
    resume_point,
    writer_alive,
    writer_identity,
)
from app.recording.recorder import SessionRecorder
from app.recording.records import SessionMeta, TrialAttrs


def test_a_file_that_is_not_hdf5_gives_a_clear_error(tmp_path: Path) -> None:
    path = tmp_path / "notes.h5"
    path.write_text("participant P07, day 2\n")
    with pytest.raises(SessionFileError, match=r"notes\.h5: not an HDF5 file"):
        read_session(path)


def test_hdf5_not_in_our_format_gives_a_clear_error(tmp_path: Path) -> None:
    path = tmp_path / "other.h5"
    with h5py.File(path, "w") as f:
        f["x"] = [1, 2, 3]
    with pytest.raises(SessionFileError, match="not a session recording .has no root attribute 'format'"):
        read_session(path)
    with h5py.File(path, "a") as f:
        f.attrs["format"] = "teleop-session"
        f.attrs["format_version"] = 2
    with pytest.raises(SessionFileError, match="version 2 is not supported.*update the software"):
        read_session(path)


def test_missing_path_and_folder(tmp_path: Path) -> None:
    with pytest.raises(SessionFileError, match="no such file"):
        read_session(tmp_path / "missing.h5")
    with pytest.raises(SessionFileError, match="is a folder"):
        read_session(tmp_path)
    bad = tmp_path / "x.h5"
    bad.write_bytes(b"\x89HDF but not really")
    with pytest.raises(SessionFileError, match="not an HDF5 file"):
        SessionRecorder.open_existing(bad)


def _trial(number: int, key: str, status: str) -> TrialInfo:
    block, trial = key.split("/")
    return TrialInfo(f"/trials/{number:03d}_{block}__{trial}", number, block, trial, status, status)


def test_resume_point_is_the_first_trial_whose_latest_group_is_not_completed() -> None:
    plan = ["train/a", "train/b", "test/a", "test/b"]

    def point(*trials: TrialInfo) -> int:
        return resume_point(SessionInfo("s.h5", {}, "interrupted", False, trials), plan)

    assert point() == 0
    assert point(_trial(0, "train/a", "completed")) == 1
    assert point(_trial(0, "train/a", "completed"), _trial(1, "train/b", "interrupted")) == 1
    assert point(_trial(0, "train/a", "completed"), _trial(1, "train/b", "aborted"),
                 _trial(2, "train/b", "completed")) == 2
    # the latest group counts, even if an earlier one completed
    assert point(_trial(0, "train/a", "completed"), _trial(1, "train/a", "aborted")) == 0
    assert point(*(_trial(i, k, "completed") for i, k in enumerate(plan))) == 4


def test_running_trial_is_running_while_its_writer_lives(tmp_path: Path) -> None:
    rec = SessionRecorder.create(tmp_path, SessionMeta(participant="P1", protocol_name="demo"), fsync=False)
    tw = rec.begin_trial(TrialAttrs("b", "t", "training", "torque", False, "seated", "time", "sine 10 deg @ 0.5 Hz",
                                    60.0, None, 0))
    info = read_session(rec.path)  # in-process reading while recording works
    assert info.writer_alive and info.session_status == "running"
    assert info.trials[0].status == "running"
    tw.end("completed")
    rec.close()
    info = read_session(rec.path)
    assert not info.writer_alive and info.session_status == "interrupted"  # nobody set a final status


def test_writer_alive_only_for_a_live_process_on_this_host() -> None:
    assert writer_alive(writer_identity())
    proc = subprocess.Popen([sys.executable, "-c", "import os; print(os.getpid())"], stdout=subprocess.PIPE)
    proc.wait()
    proc.stdout.close()
    host = writer_identity().split()[0]
    assert not writer_alive(f"{host} {proc.pid} 1")
    assert not writer_alive(f"another-host {os.getpid()}")
    assert not writer_alive("")
