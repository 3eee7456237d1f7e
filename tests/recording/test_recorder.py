"""The recorder writes the documented format: rows, attributes, events, blocks of >= 1000 rows."""

from __future__ import annotations

import math
from pathlib import Path

import h5py
import numpy as np
import pytest

from app.recording.reader import read_session, read_trial
from app.recording.recorder import RecorderError, SessionRecorder, TrialWriter
from app.recording.records import FORMAT_NAME, SessionMeta, TrialAttrs
from app.recording.schema import COLUMN_OFFSETS, COLUMNS, ROW_FIELDS, ROW_LEN

META = SessionMeta(
    participant="P07",
    protocol_name="day 2 position",
    protocol_yaml="name: day 2 position\nblocks: []\n",
    protocol_path="protocols/day2.yaml",
    backend="sim",
    seed=42,
    fit_toe_offset_deg=2.5,
    fit_height_m=0.08,
    wrist_side="left",
    realtime_priority="virtual",
    start_time="2024-06-13T09:30:05+02:00",
)


def attrs(trial: str = "passive", index: int = 0, x_axis: str = "gait", ilc: float | None = 210.0) -> TrialAttrs:
    return TrialAttrs(
        block="testing haptics",
        trial=trial,
        kind="testing",
        mode="position",
        haptics=True,
        posture="walking",
        x_axis=x_axis,
        trajectory="passive_walking.csv",
        planned_duration_s=300.0,
        ilc_on_at_s=ilc,
        index=index,
        gains_json='{"alpha": 0.5}',
        device_json='{"ankle_range_deg": 19.0}',
    )


def row(i: int) -> tuple[float | bool, ...]:
    """Scalar k of row i is i + k/100 (floats), bools encode i, late_s = i·1e-6, then the two benchtop floats
    and the target's tick and time."""
    floats = tuple(i + k / 100 for k in range(29))
    return (i * 0.001,) + floats[1:] + (i % 10 == 0, i % 2 == 0, i > 500, True, False, i * 1e-6,
                                        i + 0.29, i + 0.30, i + 0.31, i + 0.32)


class Clock:
    """A wall clock the test moves: `step_s` per read."""

    def __init__(self, step_s: float = 0.0) -> None:
        self.t = 0.0
        self.step_s = step_s

    def __call__(self) -> float:
        self.t += self.step_s
        return self.t


def new(tmp_path: Path, **options: object) -> SessionRecorder:
    options.setdefault("fsync", False)
    return SessionRecorder.create(tmp_path, META, **options)


def fill(tw: TrialWriter, n: int, clock: Clock | None = None, dt_s: float = 0.001, start: int = 0) -> None:
    for i in range(start, start + n):
        if clock is not None:
            clock.t = i * dt_s
        tw.append(row(i))


def test_row_fields_follow_the_documented_order() -> None:
    assert ROW_LEN == len(ROW_FIELDS) == 39
    assert ROW_FIELDS[:4] == ("time_s", "wrist_angle_deg", "wrist_desired_deg", "wrist_torque_cmd_nm")
    assert ROW_FIELDS[8:11] == ("digit_angle_deg[0]", "digit_angle_deg[1]", "digit_angle_deg[2]")
    assert ROW_FIELDS[-11:-4] == ("display_x", "heel_strike", "in_stance", "ilc_on", "haptics_on", "safe", "late_s")
    assert ROW_FIELDS[-4:] == ("benchtop_reference", "benchtop_measured", "target_tick", "target_time_s")
    assert sum(c.width for c in COLUMNS) == ROW_LEN
    doc = (Path(__file__).resolve().parents[2] / "docs" / "recording_format.md").read_text()
    for col in COLUMNS:  # every dataset is documented, with its shape
        shape = "(N,)" if col.width == 1 else "(N,3)"
        assert f"| `{col.name}` | {shape} |" in doc, col.name


def test_round_trip_of_rows_attributes_and_events(tmp_path: Path) -> None:
    rec = new(tmp_path)
    assert rec.path == tmp_path / "P07_day-2-position_20240613-093005.h5"
    tw = rec.begin_trial(attrs())
    fill(tw, 2500)
    tw.event(0.0, "trial_start", "testing haptics/passive")
    tw.event(1.25, "safety:saturation", "wrist torque 1.2 N·m → 1.0 N·m")
    tw.set_note("participant asked for a break; Ünïcode ok")
    tw.end("aborted", "participant uncomfortable", 2.4995, 3)
    rec.set_session_status("aborted")
    rec.close()

    with h5py.File(rec.path, "r") as f:
        root = dict(f.attrs)
        assert root["format"] == FORMAT_NAME and root["format_version"] == 3
        for key, value in META.root_attrs().items():
            assert root[key] == value, key
        assert root["session_status"] == "aborted" and root["writer"] == ""
        (name,) = f["trials"].keys()
        assert name == "000_testing-haptics__passive"
        g = f["trials"][name]
        a = dict(g.attrs)
        assert (a["block"], a["trial"], a["kind"], a["mode"], a["posture"]) == (
            "testing haptics", "passive", "testing", "position", "walking")
        assert a["haptics"] and a["x_axis"] == "gait" and a["trajectory"] == "passive_walking.csv"
        assert (a["planned_duration_s"], a["ilc_on_at_s"], a["index"]) == (300.0, 210.0, 0)
        assert (a["status"], a["reason"], a["duration_s"], a["late_ticks"]) == (
            "aborted", "participant uncomfortable", 2.4995, 3)
        assert a["notes"] == "participant asked for a break; Ünïcode ok"
        assert (a["n_rows"], a["n_events"]) == (2500, 2)
        assert a["gains_json"] == '{"alpha": 0.5}' and a["device_json"] == '{"ankle_range_deg": 19.0}'

        i = np.arange(2500)
        for col in COLUMNS:
            d = g[col.name]
            assert d.shape == ((2500,) if col.width == 1 else (2500, 3)), col.name
            assert d.attrs["units"] == col.units, col.name
            assert d.maxshape[0] is None
        np.testing.assert_array_equal(g["time_s"][:], i * 0.001)
        np.testing.assert_array_equal(g["ankle_torque_nm"][:], i + COLUMN_OFFSETS["ankle_torque_nm"] / 100)
        off = COLUMN_OFFSETS["motor_angle_cmd_deg"]
        np.testing.assert_array_equal(g["motor_angle_cmd_deg"][:], i[:, None] + np.array([off, off + 1, off + 2]) / 100)
        assert g["heel_strike"].dtype == np.uint8  # format 2: flags as 0/1 (MATLAB, R: no HDF5 enum)
        np.testing.assert_array_equal(g["heel_strike"][:], i % 10 == 0)
        np.testing.assert_array_equal(g["ilc_on"][:], i > 500)
        assert g["haptics_on"][:].all() and not g["safe"][:].any()
        np.testing.assert_array_equal(g["late_s"][:], i * 1e-6)

        ev = g["events"]
        assert ev.dtype.names == ("t_s", "kind", "detail") and ev.maxshape == (None,)
        assert h5py.check_string_dtype(ev.dtype["kind"]).encoding == "utf-8"
        assert ev["detail"][1].decode() == "wrist torque 1.2 N·m → 1.0 N·m"

    _, events = read_trial(rec.path, "/trials/" + name)
    assert events == [(0.0, "trial_start", "testing haptics/passive"),
                      (1.25, "safety:saturation", "wrist torque 1.2 N·m → 1.0 N·m")]


def test_trial_without_ilc_and_time_axis(tmp_path: Path) -> None:
    with new(tmp_path) as rec:
        tw = rec.begin_trial(attrs(x_axis="time", ilc=None))
        fill(tw, 10)
        tw.end("completed", "", float("nan"), 0)  # NaN duration: the last time_s
    with h5py.File(rec.path, "r") as f:
        g = f["trials/000_testing-haptics__passive"]
        assert math.isnan(g.attrs["ilc_on_at_s"])
        assert g["display_x"].attrs["units"] == "s"
        assert g.attrs["duration_s"] == pytest.approx(0.009)


def test_no_block_below_1000_rows_and_blocks_at_most_max_rows(tmp_path: Path) -> None:
    clock = Clock()  # wall time stands still: only the row count triggers writes
    rec = new(tmp_path, clock=clock, max_block_rows=2000)
    tw = rec.begin_trial(attrs())
    fill(tw, 999)
    assert tw.block_rows == [] and tw.rows_committed == 0
    fill(tw, 5500 - 999, start=999)
    assert tw.block_rows == [2000, 2000] and tw.rows_committed == 4000
    assert read_session(rec.path).trials[0].n_rows == 4000
    tw.end("completed")
    assert tw.block_rows == [2000, 2000, 1500]
    rec.close()
    assert read_session(rec.path).trials[0].n_rows == 5500


def test_one_block_per_second_of_wall_time_at_1_khz(tmp_path: Path) -> None:
    clock = Clock()
    rec = new(tmp_path, clock=clock)
    tw = rec.begin_trial(attrs())
    flushes = rec.flushes
    fill(tw, 5500, clock, dt_s=0.001)  # real time: 1 ms of wall time per row
    assert tw.block_rows == [1000] * 5
    assert rec.flushes - flushes == 10  # per block: the data, then its commit
    tw.end("completed")
    assert tw.block_rows == [1000] * 5 + [500]


def test_a_slow_loop_still_writes_blocks_of_1000_rows(tmp_path: Path) -> None:
    clock = Clock()
    rec = new(tmp_path, clock=clock)
    tw = rec.begin_trial(attrs())
    fill(tw, 2100, clock, dt_s=10.0)  # 10 s of wall time per row
    assert tw.block_rows == [1000, 1000]
    rec.close()


def test_fast_loop_waits_for_the_write_interval(tmp_path: Path) -> None:
    clock = Clock()
    rec = new(tmp_path, clock=clock, max_block_rows=16384, write_interval_s=0.5)
    tw = rec.begin_trial(attrs())
    fill(tw, 3000, clock, dt_s=0.0001)  # 10 kHz: 0.5 s of wall time is 5000 rows
    assert tw.block_rows == []
    fill(tw, 6000, clock, dt_s=0.0001, start=3000)
    (first,) = tw.block_rows
    assert 5000 <= first <= 5250  # written once 0.5 s passed (the clock is read every 250 rows)
    rec.close()


def test_resume_appends_a_new_group_with_the_next_number(tmp_path: Path) -> None:
    rec = new(tmp_path)
    tw = rec.begin_trial(attrs("passive", 0))
    fill(tw, 1200)
    tw.end("completed")
    tw = rec.begin_trial(attrs("active", 1))
    fill(tw, 300)
    tw.end("aborted", "SIGINT: stopped by the operator")
    rec.set_session_status("aborted")
    rec.close()

    rec = SessionRecorder.open_existing(rec.path, fsync=False)
    assert read_session(rec.path).session_status == "running"
    tw = rec.begin_trial(attrs("active", 1))
    fill(tw, 1500)
    tw.end("completed")
    rec.set_session_status("completed")
    rec.close()

    info = read_session(rec.path)
    assert [(t.number, t.key, t.status, t.n_rows) for t in info.trials] == [
        (0, "testing haptics/passive", "completed", 1200),
        (1, "testing haptics/active", "aborted", 300),
        (2, "testing haptics/active", "completed", 1500),
    ]
    assert info.trials[1].reason == "SIGINT: stopped by the operator"
    assert info.latest("testing haptics/active").number == 2
    assert info.session_status == "completed"


def test_misuse_gives_errors_that_say_what_to_do(tmp_path: Path) -> None:
    rec = new(tmp_path)
    tw = rec.begin_trial(attrs())
    with pytest.raises(RecorderError, match="end it before beginning"):
        rec.begin_trial(attrs("active", 1))
    with pytest.raises(RecorderError, match="rows must hold 39 values"):
        tw.append((0.0,) * 38)  # refused as it comes, nothing of it kept
    with pytest.raises(RecorderError, match="rows must hold 39 values .* not a number"):
        tw.append(("zero",) * 39)
    tw.flush()  # what was refused left nothing behind
    with pytest.raises(RecorderError, match="use one of completed, aborted, interrupted"):
        tw.end("done")
    with pytest.raises(RecorderError, match="use one of running, completed"):
        rec.set_session_status("finished")
    with pytest.raises(RecorderError, match="is being recorded by a running process"):
        SessionRecorder.open_existing(rec.path)
    with pytest.raises(RecorderError, match="min_block_rows"):
        SessionRecorder.create(tmp_path, META, min_block_rows=0)
    rec.close()  # ends the open trial as interrupted
    assert read_session(rec.path).trials[0].status == "interrupted"
    with pytest.raises(RecorderError, match="has ended"):
        tw.append(row(0))
    with pytest.raises(RecorderError, match="recorder is closed"):
        rec.begin_trial(attrs())


def test_two_sessions_in_the_same_second_get_different_files(tmp_path: Path) -> None:
    a, b = new(tmp_path), new(tmp_path)
    assert a.path != b.path and b.path.name == "P07_day-2-position_20240613-093005-1.h5"
    a.close()
    b.close()


def test_the_documented_h5py_example_reads_a_recording(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    import re

    with new(tmp_path) as rec:
        tw = rec.begin_trial(attrs())
        fill(tw, 1500)
        tw.event(0.2, "heel_strike", "")
        tw.event(0.3, "ilc_on", "")
        tw.end("completed")
        rec.set_session_status("completed")
    doc = (Path(__file__).resolve().parents[2] / "docs" / "recording_format.md").read_text()
    code = re.search(r"## Reading with only h5py\n```python\n(.*?)```", doc, re.S).group(1)
    exec(code.replace('"P07_day2_20240613-093005.h5"', repr(str(rec.path))), {})
    assert capsys.readouterr().out.splitlines() == [
        "P07 day 2 position completed",
        "testing haptics/passive completed 1500 1.499 1",
    ]
