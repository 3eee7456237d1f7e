"""kill -9 of a writing process at seeded moments leaves a file that plain h5py opens, with every row
but at most the last second (1000 rows at 1 kHz), and `open_existing` then resumes the session."""

from __future__ import annotations

import os
import random
import signal
import struct
import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np
import pytest

from app.recording.reader import read_session, read_trial, resume_point
from app.recording.recorder import SessionRecorder
from app.recording.records import TrialAttrs
from app.recording.schema import COLUMN_OFFSETS, COLUMNS

ROOT = Path(__file__).resolve().parents[2]
N_FLOATS = 32  # the float scalars but time_s and late_s: 28 before the five bools, 4 after (benchtop, target clock)

# The writer: a 1 kHz recording whose wall clock advances 1 ms per row (so blocks of 1000 rows, as in
# real time) but runs as fast as it can, so most of its time is spent inside HDF5 writes and flushes.
# Scalar k of row i is i*0.001 + k; the bools encode i; an event every 100 rows. After each append
# returns, the writer stores how many rows it has appended in an 8-byte shared file mapping, which
# outlives the SIGKILL: the test reads the exact count of rows written, not a lower bound.
WRITER = """
import mmap, struct, sys
from app.recording.recorder import SessionRecorder
from app.recording.records import SessionMeta, TrialAttrs
out = sys.argv[1]
with open(sys.argv[2], "r+b") as f:
    counter = mmap.mmap(f.fileno(), 8)
now = [0.0]
rec = SessionRecorder.create(out, SessionMeta(participant="P01", protocol_name="crash", seed=7), clock=lambda: now[0])
tw = rec.begin_trial(TrialAttrs("walking", "passive", "testing", "position", True, "walking", "gait",
                                "passive_walking.csv", 300.0, 210.0, 0))
print(rec.path, flush=True)
i = 0
while True:
    t = i * 0.001
    now[0] = t
    tw.append((t,) + tuple(t + k for k in range(1, 29))
              + (i % 1000 == 0, i % 2 == 0, i % 3 == 0, i % 5 == 0, i % 7 == 0, i * 1e-6, t + 29, t + 30, t + 31, t + 32))
    if i % 100 == 0:
        tw.event(t, "heel_strike", str(i))
    i += 1
    struct.pack_into("q", counter, 0, i)
    if i % 250 == 0:
        print(i, flush=True)
"""


def _write_then_kill(out_dir: Path, kill_after_rows: int) -> tuple[Path, int]:
    """Start the writer, wait (blocking on its output, no sleep) until it reports `kill_after_rows`
    appended rows, SIGKILL it at once. Returns the file and the rows it had appended when it died
    (counted in the child; a row whose append was under way is not counted)."""
    out_dir.mkdir(parents=True, exist_ok=True)
    count_file = out_dir / "rows_appended.bin"
    count_file.write_bytes(bytes(8))
    proc = subprocess.Popen(
        [sys.executable, "-c", WRITER, str(out_dir), str(count_file)],
        cwd=ROOT,
        stdout=subprocess.PIPE,
        text=True,
        env={**os.environ, "PYTHONPATH": str(ROOT)},
    )
    try:
        path = Path(proc.stdout.readline().strip())
        seen = 0
        while seen < kill_after_rows:
            line = proc.stdout.readline()
            assert line, f"writer exited early with code {proc.wait()}"
            seen = int(line)
        os.kill(proc.pid, signal.SIGKILL)
    finally:
        proc.kill()
        proc.wait()
        proc.stdout.close()
    assert proc.returncode == -signal.SIGKILL
    (appended,) = struct.unpack("q", count_file.read_bytes())
    assert appended >= seen  # it went on after the line the test saw
    return path, appended


def _check_crashed_file(path: Path, appended: int) -> int:
    """Plain h5py opens the file; committed rows are contiguous and lose at most 1000 of the rows the
    writer had appended (the one under way when it died may be committed too, never more)."""
    with h5py.File(path, "r") as f:  # plain: no swmr, no h5clear, default locking
        assert f.attrs["session_status"] == "running"
        (name,) = f["trials"].keys()
        g = f["trials"][name]
        assert g.attrs["status"] == "running"
        n = int(g.attrs["n_rows"])
        assert appended - 1000 <= n <= appended + 1, (appended, n)  # at most the last second (1000 rows) lost
        assert n % 1000 == 0  # whole 1000-row blocks only
        i = np.arange(n)
        t = i * 0.001
        np.testing.assert_array_equal(g["time_s"][:n], t)
        assert np.all(np.diff(g["time_s"][:n]) > 0)
        k = 1
        for col in COLUMNS:
            if col.kind != "f8" or col.name in ("time_s", "late_s"):
                continue
            data = g[col.name][:n]
            assert data.shape[0] == n
            want = t + k if col.width == 1 else np.stack([t + (k + j) for j in range(col.width)], axis=1)
            np.testing.assert_array_equal(data, want, err_msg=col.name)
            k += col.width
        assert k - 1 == N_FLOATS
        for mod, col in zip((1000, 2, 3, 5, 7), ("heel_strike", "in_stance", "ilc_on", "haptics_on", "safe"), strict=True):
            np.testing.assert_array_equal(g[col][:n], i % mod == 0, err_msg=col)
        np.testing.assert_array_equal(g["late_s"][:n], i * 1e-6)
        n_events = int(g.attrs["n_events"])
        assert n_events == n // 100  # events are committed with their rows
        events = g["events"][:n_events]
        np.testing.assert_array_equal(events["t_s"], np.arange(0, n, 100) * 0.001)
        assert [int(d) for d in events["detail"]] == list(range(0, n, 100))
    info = read_session(path)
    assert info.session_status == "interrupted" and not info.writer_alive
    (trial,) = info.trials
    assert (trial.status, trial.recorded_status, trial.n_rows) == ("interrupted", "running", n)
    assert trial.duration_s == pytest.approx((n - 1) * 0.001)
    return n


def test_kill_9_at_seeded_moments_leaves_a_readable_file_losing_at_most_one_second(tmp_path: Path) -> None:
    rng = random.Random(20240613)
    for run in range(5):
        target = rng.randrange(1500, 9000)
        path, appended = _write_then_kill(tmp_path / f"run{run}", target)
        _check_crashed_file(path, appended)


def test_resume_after_kill_9_appends_a_new_group_and_cuts_the_crashed_one(tmp_path: Path) -> None:
    path, appended = _write_then_kill(tmp_path, random.Random(3).randrange(2000, 6000))
    n = _check_crashed_file(path, appended)
    plan = ["walking/passive", "walking/active"]
    assert resume_point(read_session(path), plan) == 0

    rec = SessionRecorder.open_existing(path, fsync=False)
    tw = rec.begin_trial(TrialAttrs("walking", "passive", "testing", "position", True, "walking", "gait",
                                    "passive_walking.csv", 300.0, 210.0, 0))
    for i in range(1200):
        tw.append((i * 0.001,) + (0.0,) * 28 + (False,) * 5 + (0.0,) * 5)
    tw.end("completed", "", 1.2, 0)
    rec.set_session_status("aborted")
    rec.close()

    info = read_session(path)
    assert [(t.number, t.status, t.n_rows) for t in info.trials] == [(0, "interrupted", n), (1, "completed", 1200)]
    assert info.trials[0].recorded_status == "interrupted"
    assert "crash" in info.trials[0].reason
    assert info.trials[1].group.startswith("/trials/001_walking__passive")
    assert resume_point(info, plan) == 1
    with h5py.File(path, "r") as f:
        crashed = f[info.trials[0].group]
        assert {crashed[c.name].shape[0] for c in COLUMNS} == {n}  # rows past the commit are gone
        assert crashed["events"].shape[0] == n // 100
    data, _ = read_trial(path, info.trials[0].group)
    assert data["digit_angle_deg"][-1, 2] == pytest.approx((n - 1) * 0.001 + COLUMN_OFFSETS["digit_angle_deg"] + 2)
