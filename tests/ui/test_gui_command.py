"""`teleop gui --autostart`: the whole protocol without clicks, the same file as `teleop run`."""

from __future__ import annotations

import contextlib
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import h5py
import numpy as np
import pytest

from app.recording.reader import SessionFileError, read_session
from app.runtime.headless import run_command
from app.ui.main import gui_command
from tests.recorded_limits import check_session_file
from tests.ui.conftest import gui_args, run_args

ROOT = Path(__file__).resolve().parents[2]
WAIT_MS = 30_000


def only_file(folder: Path) -> Path:
    """The one session file in `folder`, its every recorded command checked against the limits."""
    files = sorted(folder.glob("*.h5"))
    assert len(files) == 1, files
    check_session_file(files[0])
    return files[0]


def test_autostart_writes_the_same_session_file_as_teleop_run(tmp_path, qapp, capsys):
    gui_dir, run_dir = tmp_path / "gui", tmp_path / "run"
    assert gui_command(gui_args(out=str(gui_dir), speed=20.0)) == 0
    err = capsys.readouterr().err
    assert run_command(run_args(out=str(run_dir))) == 0
    capsys.readouterr()
    a, b = only_file(gui_dir), only_file(run_dir)
    assert f"teleop gui: {a.name}: compacted" in err
    log = a.with_suffix(".log").read_text().splitlines()  # the session log, as `teleop run` writes it
    assert "session end: completed" in log[-3] and "session file closed" in log[-2] and "compacted" in log[-1]
    with h5py.File(a, "r") as fa, h5py.File(b, "r") as fb:
        for name in ("format", "participant", "protocol_name", "protocol_yaml", "seed", "backend",
                     "fit_height_m", "wrist_side", "session_status"):
            assert fa.attrs[name] == fb.attrs[name], name
        assert sorted(fa["trials"]) == sorted(fb["trials"])
        for name in fa["trials"]:
            ga, gb = fa["trials"][name], fb["trials"][name]
            for attr in ("status", "reason", "n_rows", "mode", "x_axis", "trajectory"):
                assert ga.attrs[attr] == gb.attrs[attr], (name, attr)
            assert np.array_equal(ga.attrs["ilc_on_at_s"], gb.attrs["ilc_on_at_s"], equal_nan=True)
            for ds in gb:
                if ds in ("late_s", "events"):
                    continue
                x, y = ga[ds][()], gb[ds][()]
                assert x.shape == y.shape and np.array_equal(x, y, equal_nan=x.dtype.kind == "f"), (name, ds)
            assert list(ga["events"]["kind"]) == list(gb["events"]["kind"])
    assert read_session(a).session_status == "completed"
    with h5py.File(a, "r") as fa:  # recorded in 1-s chunks, compacted into 16-s chunks once closed
        assert str(fa.attrs["compacted_by"]).startswith("teleop gui")
        for g in fa["trials"].values():
            assert g["time_s"].chunks == (min(16000, int(g.attrs["n_rows"])),)


def test_a_failed_trial_ends_autostart_with_exit_3(tmp_path, qapp, monkeypatch, capsys):
    """A watchdog abort (a NaN sensor) ends the pilot run at that trial, as `teleop run` does."""
    from app.devices.sim.backend import SimBackend

    real_read = SimBackend.read

    def read(self):
        s = real_read(self)
        if self.posture == "walking" and s.t_s > 5.0:  # 2 s into the walk (rig time runs on)
            s.wrist_angle_deg = float("nan")
        return s

    monkeypatch.setattr(SimBackend, "read", read)
    code = gui_command(gui_args(out=str(tmp_path), speed=float("inf"), control="inprocess"))
    capsys.readouterr()
    assert code == 3
    info = read_session(only_file(tmp_path))
    assert [(t.key, t.status) for t in info.trials] == [("seated/sine", "completed"),
                                                        ("walking/passive", "aborted")]
    assert info.trials[1].reason.startswith("safety:")


@pytest.mark.skipif(not (ROOT / "protocols" / "demo.yaml").exists(), reason="protocols/demo.yaml not shipped")
def test_teleop_gui_autostart_runs_the_demo_to_the_end_offscreen(tmp_path):
    env = dict(os.environ, QT_QPA_PLATFORM="offscreen")
    out = subprocess.run([sys.executable, "-m", "app", "gui", "--backend", "sim", "--autostart", "--speed", "20",
                          "--protocol", "protocols/demo.yaml", "--participant", "P00", "--out", str(tmp_path)],
                         cwd=ROOT, env=env, capture_output=True, text=True, timeout=180)
    assert out.returncode == 0, out.stderr[-2000:]
    path = only_file(tmp_path)
    assert out.stdout.strip().endswith(str(path))
    info = read_session(path)
    assert info.session_status == "completed"
    assert [t.status for t in info.trials] == ["completed"] * 3
    with h5py.File(path, "r") as f:
        assert str(f.attrs["realtime_priority"]) != "virtual"
        assert str(f.attrs["core_keeper"]).startswith(("cpu ", "none: ")), "what the loop's core had"
        assert str(f.attrs["loop_affinity"]).startswith(("cpu ", "none: "))
        assert str(f.attrs["hot_path"]).startswith(("compiled", "pure Python"))
        for t in info.trials:
            g = f[t.group]
            n = int(g.attrs["n_rows"])
            assert n == round(1000 * float(g.attrs["planned_duration_s"]))
            assert np.all(np.diff(g["time_s"][:n]) > 0), "every tick recorded, in order"
            assert int(g.attrs["late_ticks"]) == int(np.count_nonzero(g["late_s"][:n] > 0.001))


@pytest.mark.parametrize("sig", ["SIGTERM", "SIGINT"])
def test_sigterm_or_ctrl_c_aborts_the_running_trial_and_closes_the_file(tmp_path, sig):
    """SIGTERM to the GUI process; Ctrl+C as a terminal sends it, SIGINT to the whole process group (the
    control process ignores it, the GUI decides): the trial is aborted, the file closed, exit 130."""
    env = dict(os.environ, QT_QPA_PLATFORM="offscreen")
    proc = subprocess.Popen([sys.executable, "-m", "app", "gui", "--autostart", "--speed", "1.5",
                             "--protocol", str(ROOT / "tests" / "ui" / "short.yaml"), "--participant", "P00",
                             "--out", str(tmp_path)], cwd=ROOT, env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, start_new_session=True)
    try:
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline:  # wait for the first trial's group to be written
            files = list(tmp_path.glob("*.h5"))
            with contextlib.suppress(SessionFileError):  # caught mid-write: look again
                if files and read_session(files[0]).trials:
                    break
            time.sleep(0.05)
        if sig == "SIGINT":
            os.killpg(proc.pid, signal.SIGINT)  # the terminal's Ctrl+C: every process of the group
        else:
            proc.send_signal(signal.SIGTERM)
        _, err = proc.communicate(timeout=60)
    finally:
        proc.kill()
    assert proc.returncode == 130, err[-2000:]
    info = read_session(only_file(tmp_path))
    assert info.session_status == "aborted" and not info.writer_alive
    last = info.trials[-1]  # the trial that was running when the signal came
    assert (last.status, last.reason) == ("aborted", f"{sig}: stopped by the operator"), (info.trials, err[-2000:])
    assert "Traceback" not in err, err[-2000:]  # the control process took no KeyboardInterrupt either


def test_without_participant_and_protocol_the_start_dialog_comes_first(tmp_path, qapp, monkeypatch, capsys):
    from PySide6.QtWidgets import QDialog

    from app.ui.start_dialog import StartDialog

    shown = []

    def fill_in(dialog: StartDialog) -> int:
        shown.append(dialog.windowTitle())
        dialog.participant.setText("P11")
        dialog.protocol.setText(str(ROOT / "tests" / "ui" / "short.yaml"))
        dialog.check_protocol()
        dialog.wrist_side.setCurrentText("right")  # the dialog has no silent default
        dialog.accept()
        return QDialog.DialogCode.Accepted if dialog.resolved else QDialog.DialogCode.Rejected

    monkeypatch.setattr(StartDialog, "exec", fill_in)
    assert gui_command(gui_args(out=str(tmp_path), protocol=None, participant=None, control="inprocess",
                                speed=float("inf"))) == 0
    capsys.readouterr()
    assert shown == ["New session"]
    info = read_session(only_file(tmp_path))
    assert info.participant == "P11" and info.session_status == "completed"
