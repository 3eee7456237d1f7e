"""`--scheduler ADDRESS`: the same command on a cluster that is already running (here one on
127.0.0.1 started by the test, as `dask scheduler` / `dask worker` would be on other machines)."""

from __future__ import annotations

import contextlib
import io
import json
import logging
from pathlib import Path

from dask.distributed import LocalCluster

from app.cli import main

TINY = str(Path(__file__).resolve().parents[1] / "fixtures" / "cohort_tiny.yaml")


def test_a_cohort_runs_on_an_existing_cluster(tmp_path: Path) -> None:
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=True, host="127.0.0.1", dashboard_address=None,
                      silence_logs=logging.ERROR) as cluster:
        err = io.StringIO()
        with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
            rc = main(["cohort", TINY, "--participants", "2", "--scheduler", cluster.scheduler_address,
                       "--out", str(tmp_path)])
    assert rc == 0, err.getvalue()  # the sessions ran; a seated-only protocol has nothing for the group analysis
    assert "no group analysis" in err.getvalue() and "no participant has an analysable walking trial" in err.getvalue()
    assert f"Dask scheduler {cluster.scheduler_address}: 1 worker(s)" in err.getvalue()
    m = json.loads((tmp_path / "manifest.json").read_text())
    assert [p["status"] for p in m["participants"]] == ["completed", "completed"]
    assert len(list(tmp_path.rglob("*.h5"))) == 2


def test_an_unreachable_scheduler_is_bad_input(tmp_path: Path, capsys) -> None:
    import socket

    with socket.socket() as s:  # a loopback port nobody listens on
        s.bind(("127.0.0.1", 0))
        port = s.getsockname()[1]
    rc = main(["cohort", TINY, "--participants", "1", "--scheduler", f"tcp://127.0.0.1:{port}",
               "--scheduler-timeout-s", "1", "--out", str(tmp_path), "--no-analyze"])
    err = capsys.readouterr().err
    assert rc == 2 and "cannot reach the scheduler" in err and len(err.strip().splitlines()) == 1


def test_a_worker_killed_mid_session_is_replaced_and_the_session_resumed(tmp_path: Path) -> None:
    """SIGKILL the worker once the participant's first trial has rows on disk: Dask gives the task to
    the restarted worker, which finds the file interrupted (its writer is dead) and continues it."""
    import os
    import signal
    import threading
    import time

    day1 = str(Path(__file__).resolve().parents[1] / "fixtures" / "cohort_day1.yaml")
    killed: list[int] = []
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=True, host="127.0.0.1", dashboard_address=None,
                      silence_logs=logging.CRITICAL) as cluster:
        from dask.distributed import Client

        with Client(cluster) as client:
            (pid,) = client.run(os.getpid).values()

        def recording() -> bool:
            from app.recording.reader import SessionFileError, read_session

            for path in tmp_path.rglob("*.h5"):
                try:
                    info = read_session(path)
                except (SessionFileError, OSError):  # mid-write: look again
                    continue
                if info.trials and info.trials[0].n_rows > 0:
                    return True
            return False

        def kill_when_recording() -> None:
            deadline = time.monotonic() + 120.0
            while time.monotonic() < deadline and not killed:
                if recording():
                    os.kill(pid, signal.SIGKILL)
                    killed.append(pid)
                time.sleep(0.01)

        watcher = threading.Thread(target=kill_when_recording, daemon=True)
        watcher.start()
        err = io.StringIO()
        with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
            rc = main(["cohort", day1, "--participants", "1", "--scheduler", cluster.scheduler_address,
                       "--out", str(tmp_path), "--no-analyze"])
        watcher.join(5.0)
    assert killed == [pid]
    assert rc == 0, err.getvalue()
    (p,) = json.loads((tmp_path / "manifest.json").read_text())["participants"]
    assert p["status"] == "completed"
    assert p["sessions"][0]["action"] == "resumed from trial 1"
    (only,) = list(tmp_path.rglob("*.h5"))  # continued in its own file, no second one
    import h5py

    with h5py.File(only, "r") as f:
        statuses = [str(g.attrs["status"]) for g in f["trials"].values()]
        assert f.attrs["session_status"] == "completed"
    assert statuses[-2:] == ["completed", "completed"] and len(statuses) == 3  # the cut one, then both trials
