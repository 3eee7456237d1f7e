"""A `kill -9` in the middle of a real-time run loses at most the last second, and `--resume`
completes the session in the same file (issue 3)."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import h5py
import numpy as np
import pytest

from app.recording.reader import read_session

ROOT = Path(__file__).resolve().parents[2]
DEMO = ROOT / "protocols" / "demo.yaml"


def start_run(out: Path, *extra: str) -> subprocess.Popen:
    return subprocess.Popen([sys.executable, "-m", "app", "run", str(DEMO), "--backend", "sim", "--out", str(out),
                             "--participant", "K9", "--quiet", *extra], cwd=ROOT,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)


def wait_for_file(out: Path, proc: subprocess.Popen, timeout_s: float = 60.0) -> tuple[Path, float]:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        files = list(out.glob("*.h5"))
        if files:
            return files[0], time.monotonic()
        assert proc.poll() is None, proc.stderr.read()
        time.sleep(0.01)  # polling for the subprocess, not pacing the test
    raise AssertionError("the run never created its session file")


def test_kill_9_loses_at_most_a_second_and_resume_completes(tmp_path):
    proc = start_run(tmp_path, "--speed", "realtime")
    path, created = wait_for_file(tmp_path, proc)
    while time.monotonic() - created < 4.0:  # let a few seconds of the first trial run
        assert proc.poll() is None, proc.stderr.read()
        time.sleep(0.05)
    killed_after_s = time.monotonic() - created
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait(timeout=10)

    with h5py.File(path, "r") as f:  # a plain open, no h5clear
        g = f["trials"][sorted(f["trials"])[0]]
        n = int(g.attrs["n_rows"])
        t = g["time_s"][:n]
        assert g.attrs["status"] == "running"
    assert n >= (killed_after_s - 1.0 - 0.5) * 1000  # all but the last second (0.5 s for start-up)
    assert np.allclose(np.diff(t), 0.001) and t[0] == 0.0
    info = read_session(path)
    assert info.trials[0].status == "interrupted"

    done = subprocess.run([sys.executable, "-m", "app", "run", "--resume", str(path), "--quiet"], cwd=ROOT,
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip().splitlines()[-1] == str(path)
    info = read_session(path)
    latest = {tr.key: tr.status for tr in info.trials}  # the re-run group replaces the interrupted one
    assert set(latest.values()) == {"completed"} and len(latest) == 3
    with h5py.File(path, "r") as f:
        assert f.attrs["session_status"] == "completed"
        assert len(f["trials"]) == 4  # the interrupted group is kept, the trial re-run in a new one


@pytest.mark.parametrize("sig", ["SIGINT", "SIGHUP", "SIGQUIT", "SIGUSR1"])
def test_ctrl_c_a_closed_terminal_or_a_stray_signal_aborts_the_trial_and_closes_the_file(tmp_path, sig):
    """Ctrl+C, a closed terminal or dropped ssh session (SIGHUP), SIGQUIT, SIGUSR1: each ramps out,
    marks the trial aborted with the signal's name and closes the file (before, SIGHUP/SIGQUIT/SIGUSR1
    killed the run with no ramp out and no abort mark)."""
    proc = start_run(tmp_path, "--speed", "5")
    path, created = wait_for_file(tmp_path, proc)
    while time.monotonic() - created < 2.0:
        time.sleep(0.05)
    proc.send_signal(getattr(signal, sig))
    stdout, stderr = proc.communicate(timeout=60)
    assert proc.returncode == 130
    assert stdout.strip().splitlines()[-1] == str(path)
    info = read_session(path)
    assert info.trials[0].status == "aborted"
    assert sig in info.trials[0].reason
    with h5py.File(path, "r") as f:
        g = f["trials"][sorted(f["trials"])[0]]
        safe = g["safe"][: int(g.attrs["n_rows"])]
        assert safe[-1]  # ended in the safe hold after the soft ramp out
        assert f.attrs["session_status"] == "aborted"
