"""The reader of session files: clear errors for files that are not ours, statuses, where to resume,
and a file the recorder wrote (whole, or killed mid-write) read back with the values written."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np
import pytest

from app.recording.reader import (
    SessionFileError,
    SessionInfo,
    TrialInfo,
    read_events,
    read_session,
    read_signals,
    read_trial,
    resume_point,
    writer_alive,
    writer_identity,
)
from app.recording.recorder import SessionRecorder
from app.recording.records import FORMAT_VERSION, SessionMeta, TrialAttrs
from app.recording.schema import COLUMN_OFFSETS, COLUMNS, ROW_LEN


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
        f.attrs["format_version"] = 4
    with pytest.raises(SessionFileError, match="version 4 is not supported.*update the software"):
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


def test_resume_point_is_the_first_trial_whose_counting_run_is_not_completed() -> None:
    plan = ["train/a", "train/b", "test/a", "test/b"]

    def point(*trials: TrialInfo) -> int:
        return resume_point(SessionInfo("s.h5", {}, "interrupted", False, trials), plan)

    assert point() == 0
    assert point(_trial(0, "train/a", "completed")) == 1
    assert point(_trial(0, "train/a", "completed"), _trial(1, "train/b", "interrupted")) == 1
    assert point(_trial(0, "train/a", "completed"), _trial(1, "train/b", "aborted"),
                 _trial(2, "train/b", "completed")) == 2
    # a repeat that was aborted does not undo the completed run before it (the last completed counts)
    assert point(_trial(0, "train/a", "completed"), _trial(1, "train/a", "aborted")) == 1
    assert point(_trial(0, "train/a", "aborted"), _trial(1, "train/a", "interrupted")) == 0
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


# ---- a file the recorder wrote, read back ------------------------------------------------------

RATE_HZ = 1000


def _row(i: int) -> tuple[float | bool, ...]:
    """Row i: time i/1000 s; float scalar k is i + k/100; bool scalar k is (i + k) % 3 == 0."""
    values: list[float | bool] = []
    for col in COLUMNS:
        for _ in range(col.width):
            k = len(values)
            if col.name == "time_s":
                values.append(i / RATE_HZ)
            elif col.kind == "bool":
                values.append((i + k) % 3 == 0)
            else:
                values.append(i + k / 100)
    assert len(values) == ROW_LEN
    return tuple(values)


def _expected(col_name: str, rows: np.ndarray) -> np.ndarray:
    """What `_row` put in the dataset `col_name` for the row numbers `rows`."""
    col = next(c for c in COLUMNS if c.name == col_name)
    k = COLUMN_OFFSETS[col_name] + np.arange(col.width)
    if col.name == "time_s":
        return rows / RATE_HZ
    out = (rows[:, None] + k[None, :]) % 3 == 0 if col.kind == "bool" else rows[:, None] + k[None, :] / 100
    return out[:, 0] if col.width == 1 else out


def _attrs(trial: str, index: int, mode: str = "position") -> TrialAttrs:
    return TrialAttrs("testing", trial, "testing", mode, True, "walking", "stance", "passive_walking.csv",
                      300.0, 12.5, index)


def _record(tmp_path: Path, trials: list[tuple[str, int, str]]) -> Path:
    """A session with one trial per (trial name, rows, status), three safety events in each."""
    meta = SessionMeta(participant="P07", protocol_name="day 2", protocol_yaml="name: day 2\n", seed=11,
                       start_time="2024-06-13T09:30:05+02:00")
    rec = SessionRecorder.create(tmp_path, meta, fsync=False)
    for index, (name, n, status) in enumerate(trials):
        tw = rec.begin_trial(_attrs(name, index))
        for i in range(n):
            tw.append(_row(i))
            if i in (100, 200, 300):
                tw.event(i / RATE_HZ, "safety:saturation", f"row {i}")
        tw.event(n / RATE_HZ, "heel_strike")
        tw.end(status, "" if status == "completed" else "estop", late_ticks=index)
    rec.set_session_status("completed")
    rec.close()
    return Path(rec.path)


def test_a_recorded_session_reads_back_with_the_values_written(tmp_path: Path) -> None:
    path = _record(tmp_path, [("passive", 2500, "completed"), ("active", 1200, "aborted")])
    info = read_session(path)
    assert (info.participant, info.protocol_name, info.protocol_yaml, info.seed, info.format_version) == (
        "P07", "day 2", "name: day 2\n", 11, FORMAT_VERSION)
    assert info.session_status == "completed" and not info.writer_alive
    passive, active = info.trials
    assert (passive.name, passive.number, passive.key) == ("000_testing__passive", 0, "testing/passive")
    assert passive.group == "/trials/000_testing__passive"
    assert (passive.status, passive.n_rows, active.status, active.reason, active.n_rows) == (
        "completed", 2500, "aborted", "estop", 1200)
    assert (passive.mode, passive.posture, passive.x_axis, passive.haptics, passive.index) == (
        "position", "walking", "stance", True, 0)
    assert passive.ilc_on_at_s == 12.5 and passive.duration_s == pytest.approx(2.499)
    assert active.late_ticks == 1 and info.late_ticks == 1
    assert set(passive.datasets) == {c.name for c in COLUMNS} | {"events"}
    assert passive.event_counts["safety:saturation"] == 3 and passive.event_counts["heel_strike"] == 1
    assert passive.n_events == sum(passive.event_counts.values()) and passive.safety_event_count == 3
    assert info.safety_events == {"safety:saturation": 6}

    data, events = read_trial(path, passive)
    assert list(data) == [c.name for c in COLUMNS]
    rows = np.arange(2500)
    for col in COLUMNS:
        np.testing.assert_array_equal(data[col.name], _expected(col.name, rows), err_msg=col.name)
        assert data[col.name].dtype == (np.bool_ if col.kind == "bool" else np.float64)
    assert [e for e in events if e.kind.startswith("safety:")] == [
        (0.1, "safety:saturation", "row 100"), (0.2, "safety:saturation", "row 200"),
        (0.3, "safety:saturation", "row 300")]
    assert events == read_events(path, passive.name)  # a group name works as well as a TrialInfo


def test_reading_only_the_last_seconds_of_chosen_signals(tmp_path: Path) -> None:
    path = _record(tmp_path, [("passive", 5000, "completed")])
    (trial,) = read_session(path).trials
    sig = read_signals(path, trial, ("wrist_angle_deg", "digit_torque_nm", "heel_strike"),
                       optional=("safe", "not_recorded"), last_s=1.5)
    assert sig.start_row == 3499 and (sig.first_time_s, sig.last_time_s) == (0.0, 4.999)
    assert sig.recorded_s == pytest.approx(4.999)
    assert set(sig.signals) == {"wrist_angle_deg", "digit_torque_nm", "heel_strike", "safe"}
    rows = np.arange(3499, 5000)
    np.testing.assert_array_equal(sig.time_s, rows / RATE_HZ)
    for name in sig.signals:
        np.testing.assert_array_equal(sig[name], _expected(name, rows), err_msg=name)
    assert sig["digit_torque_nm"].shape == (1501, 3)
    with pytest.raises(SessionFileError, match=r"trial testing/passive \(000_testing__passive\): missing "
                                               r"dataset\(s\) no_such_signal"):
        read_signals(path, trial, ("wrist_angle_deg", "no_such_signal"))
    with pytest.raises(SessionFileError, match="no trial group '/trials/999_x'"):
        read_events(path, "999_x")


def test_resume_point_and_the_trials_that_count_in_a_recorded_file(tmp_path: Path) -> None:
    path = _record(tmp_path, [("a", 1000, "completed"), ("b", 1000, "aborted"), ("b", 1100, "completed"),
                              ("c", 1000, "interrupted")])
    info = read_session(path)
    plan = ["testing/a", "testing/b", "testing/c", "testing/d"]
    assert resume_point(info, plan) == 2
    assert [t.name for t in info.counted] == ["000_testing__a", "002_testing__b", "003_testing__c"]
    assert info.superseded_groups == ("001_testing__b",)
    assert info.latest("testing/b").n_rows == 1100  # type: ignore[union-attr]
    assert info.latest("testing/d") is None


def _kill_mid_write(path: Path, extra: int) -> None:
    """What a kill -9 inside a block write leaves: rows and events past the committed counts, the
    trial and the session still `running`, and a `writer` that no longer runs."""
    proc = subprocess.Popen([sys.executable, "-c", "pass"])
    proc.wait()
    with h5py.File(path, "r+") as f:
        f.attrs["session_status"] = "running"
        f.attrs["writer"] = f"{writer_identity().split()[0]} {proc.pid} 1"
        g = f["/trials/000_testing__passive"]
        g.attrs["status"] = "running"
        for name, d in g.items():
            n0 = d.shape[0]
            d.resize(n0 + extra, axis=0)
            if name == "events":
                d[n0:] = np.array([(9.0, "safety:estop", "uncommitted")] * extra, dtype=d.dtype)
            else:
                d[n0:] = 1 if d.dtype in (np.bool_, np.uint8) else 1e6


def test_a_killed_file_reads_as_interrupted_with_only_its_committed_rows(tmp_path: Path) -> None:
    path = _record(tmp_path, [("passive", 2000, "completed")])
    _kill_mid_write(path, 700)
    info = read_session(path)
    (trial,) = info.trials
    assert (info.session_status, info.writer_alive) == ("interrupted", False)
    assert (trial.status, trial.recorded_status, trial.n_rows) == ("interrupted", "running", 2000)
    assert "crash, kill or power loss" in trial.reason
    assert "safety:estop" not in trial.event_counts and trial.n_events == 4
    data, events = read_trial(path, trial)
    assert {a.shape[0] for a in data.values()} == {2000}
    np.testing.assert_array_equal(data["wrist_angle_deg"], _expected("wrist_angle_deg", np.arange(2000)))
    assert len(events) == 4 and all(e.detail != "uncommitted" for e in events)
    last = read_signals(path, trial, ("ankle_angle_deg",), last_s=0.5)
    assert last.last_time_s == 1.999 and float(last["ankle_angle_deg"].max()) < 1e6
    assert resume_point(info, ["testing/passive"]) == 0

    rec = SessionRecorder.open_existing(path, fsync=False)  # resume cuts the crashed trial to its commit
    rec.close()
    (trial,) = read_session(path).trials
    assert (trial.recorded_status, trial.n_rows) == ("interrupted", 2000)
    with h5py.File(path, "r") as f:
        assert f[trial.group]["time_s"].shape[0] == 2000


def test_a_truncated_file_gives_a_clear_error(tmp_path: Path) -> None:
    path = _record(tmp_path, [("passive", 1000, "completed")])
    data = path.read_bytes()
    cut = tmp_path / "cut.h5"
    cut.write_bytes(data[: len(data) // 2])
    with pytest.raises(SessionFileError, match=r"cut\.h5: "):
        read_session(cut)
