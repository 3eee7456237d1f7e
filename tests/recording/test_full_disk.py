"""A full disk never costs a readable file (issue 12, items 1 and 2), on a small tmpfs (needs root).

- during a run: the trial ramps to the safe state and ends `interrupted` with "disk full", every
  committed block reads back, `teleop run` exits 3 with one line (no traceback, no crash);
- a write that fails with ENOSPC (the disk filled between the check and the write) is redone into
  the freed reserve: the file stays readable;
- `--resume` on a full disk is refused before anything is written: the file is byte-identical;
- a start whose protocol does not fit is refused (exit 2) and creates no file.
"""

from __future__ import annotations

import contextlib
import hashlib
import os
import subprocess
import sys
import uuid
from collections.abc import Iterator
from pathlib import Path

import h5py
import numpy as np
import pytest

from app.recording import diskspace
from app.recording.reader import read_session, read_signals
from app.recording.recorder import RecorderError, SessionRecorder
from app.recording.records import SessionMeta, TrialAttrs
from app.recording.schema import ROW_LEN

ROOT = Path(__file__).resolve().parents[2]
DEMO = ROOT / "protocols" / "demo.yaml"
needs_root = pytest.mark.skipif(os.geteuid() != 0, reason="mounting a tmpfs needs root")

# `teleop run` with the start-time space check switched off, so that the disk fills during the run
NO_PRECHECK = ("import sys, app.recording.diskspace as d; d.check_room = lambda *a, **k: None; "
               "from app.cli import main; raise SystemExit(main(sys.argv[1:]))")


@contextlib.contextmanager
def tmpfs(tmp_path: Path, size_mb: int) -> Iterator[Path]:
    """A tmpfs of `size_mb` MB mounted under tmp_path; always unmounted."""
    mnt = tmp_path / f"tmpfs-{uuid.uuid4().hex[:8]}"
    mnt.mkdir()
    subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size_mb}m", "tmpfs", str(mnt)], check=True)
    try:
        yield mnt
    finally:
        subprocess.run(["umount", "-l", str(mnt)], check=True)


def fill_disk(folder: Path, leave_bytes: int) -> Path:
    filler = folder / "filler"
    with filler.open("wb") as fh:
        fh.write(b"\1" * max(0, diskspace.free_bytes(folder) - leave_bytes))
    return filler


def sha(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def teleop(*args: str, precheck: bool = True) -> subprocess.CompletedProcess[str]:
    cmd = [sys.executable, "-m", "app", *args] if precheck else [sys.executable, "-c", NO_PRECHECK, *args]
    return subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=600,
                          env={**os.environ, "PYTHONPATH": str(ROOT)})


def assert_readable_with_contiguous_rows(path: Path) -> None:
    with h5py.File(path, "r") as f:  # plain h5py, no h5clear
        for g in f["trials"].values():
            n = int(g.attrs["n_rows"])
            t = g["time_s"][:n]
            assert n == 0 or (t[0] == 0.0 and np.allclose(np.diff(t), 0.001)), g.name
            for name, d in g.items():
                assert d.shape[0] >= (int(g.attrs["n_events"]) if name == "events" else n), name
                d[: min(n, d.shape[0])]  # every committed chunk decompresses


@needs_root
def test_a_full_disk_during_a_run_ends_the_trial_in_the_safe_state_and_exits_3(tmp_path: Path) -> None:
    with tmpfs(tmp_path, 14) as disk:  # the demo needs ~10 MB of data and the 8 MB reserve
        run = teleop("run", str(DEMO), "--backend", "sim", "--out", str(disk), "--participant", "DF", "--quiet",
                     precheck=False)
        assert run.returncode == 3, run.stderr
        assert "Traceback" not in run.stderr and len(run.stderr.strip().splitlines()) == 1
        assert "disk full" in run.stderr and "--resume" in run.stderr
        path = Path(run.stdout.strip().splitlines()[-1])
        assert_readable_with_contiguous_rows(path)
        info = read_session(path)
        assert info.session_status == "interrupted" and not info.writer_alive
        *done, last = info.trials
        assert all(t.status == "completed" for t in done)
        assert last.status == "interrupted" and last.reason.startswith("disk full")
        assert 0 < last.n_rows < 60000  # the walking trial holds what was committed, then its ramp out
        safe = read_signals(path, last, ["safe"])["safe"]
        assert safe[-1]  # the rig reached its safe state and that reached the file
        assert not diskspace.reserve_path(path).exists()


@needs_root
def test_a_write_failing_with_enospc_is_redone_into_the_freed_reserve(tmp_path: Path) -> None:
    with tmpfs(tmp_path, 12) as disk:
        rec = SessionRecorder.create(disk, SessionMeta(participant="E", protocol_name="x"))
        rec.check_room = lambda n_bytes: True  # the disk fills between the check and the write
        tw = rec.begin_trial(TrialAttrs("b", "t", "testing", "position", True, "walking", "gait", "x.csv",
                                        300.0, None, 0))
        fill_disk(disk, 150_000)
        rng = np.random.default_rng(1)
        rows = [(i * 0.001, *rng.random(ROW_LEN - 11), *(i % 2 == 0,) * 5, 0.0, np.nan, np.nan, float(i), i * 0.001)
                for i in range(20000)]
        for row in rows:
            tw.append(row)
        assert rec.disk_full.startswith("disk full")
        tw.end("completed")
        rec.set_session_status("completed")
        rec.close()
        info = read_session(rec.path)
        (trial,) = info.trials
        assert (info.session_status, trial.status) == ("interrupted", "interrupted")
        assert trial.n_rows > 0 and trial.reason.startswith("disk full")
        sig = read_signals(rec.path, trial, ["wrist_angle_deg", "heel_strike"])
        want = np.array([r[1] for r in rows[: trial.n_rows]])
        np.testing.assert_array_equal(sig["wrist_angle_deg"], want)
        np.testing.assert_array_equal(sig["heel_strike"], np.arange(trial.n_rows) % 2 == 0)


@needs_root
def test_resume_on_a_full_disk_is_refused_and_leaves_the_file_byte_identical(tmp_path: Path) -> None:
    with tmpfs(tmp_path, 14) as disk:
        run = teleop("run", str(DEMO), "--backend", "sim", "--out", str(disk), "--participant", "DF", "--quiet",
                     precheck=False)
        assert run.returncode == 3, run.stderr
        path = Path(run.stdout.strip().splitlines()[-1])
        filler = fill_disk(disk, 0)
        before = sha(path)
        again = teleop("run", "--resume", str(path), "--quiet")
        assert again.returncode == 2 and "Traceback" not in again.stderr
        assert "free" in again.stderr and "nothing was written" in again.stderr
        with pytest.raises(RecorderError, match="nothing was written"):
            SessionRecorder.open_existing(path)  # the recorder refuses too, without the command's check
        assert sha(path) == before
        assert_readable_with_contiguous_rows(path)

        filler.unlink()  # space freed (and the disk grown): the same file resumes and completes
        subprocess.run(["mount", "-o", "remount,size=40m", str(disk)], check=True)
        done = teleop("run", "--resume", str(path), "--quiet")
        assert done.returncode == 0, done.stderr
        info = read_session(path)
        assert info.session_status == "completed"
        assert {t.key: t.status for t in info.trials}.keys() == {t.key for t in info.counted}
        assert all(t.status == "completed" for t in info.counted)


@needs_root
def test_a_start_that_does_not_fit_is_refused_before_any_file(tmp_path: Path) -> None:
    with tmpfs(tmp_path, 10) as disk:
        run = teleop("run", str(ROOT / "protocols" / "day2_position_control.yaml"), "--backend", "sim",
                     "--out", str(disk), "--participant", "DF", "--quiet")
        assert run.returncode == 2 and "Traceback" not in run.stderr
        assert "free on its disk" in run.stderr and "needs about" in run.stderr
        assert list(disk.iterdir()) == []


def test_the_estimate_bounds_what_a_walking_trial_takes(tmp_path: Path) -> None:
    """The start-time estimate is an upper bound of a compressed recording (simulated walking, 20 s)."""
    from app.recording.sink import RecorderSink
    from app.runtime.dryrun import simulate, walking_spec

    rec = SessionRecorder.create(tmp_path, SessionMeta(participant="E", protocol_name="x"), fsync=False)
    simulate(walking_spec(duration_s=20.0, ilc_last_s=10.0), seed=2, sink=RecorderSink(rec))
    rec.close()
    assert rec.path.stat().st_size < diskspace.session_bytes([20.0])
