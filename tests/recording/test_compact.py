"""Compaction at close: a file recorded in 1000-row chunks is rewritten in place in long chunks once
closed — every value the same bit for bit, the same path, resumable — and whatever stops it keeps the
file as recorded."""

from __future__ import annotations

import shutil
import subprocess
import sys
from pathlib import Path

import h5py
import numpy as np
import pytest

from app.recording import compact as compact_mod
from app.recording.catalog import sessions_of
from app.recording.compact import compact, temp_path
from app.recording.reader import read_events, read_session, read_trial
from app.recording.recorder import SessionRecorder
from app.recording.records import TrialAttrs
from app.recording.schema import COLUMNS
from tests.recording.test_packing import expected
from tests.recording.test_repack import _record

ROOT = Path(__file__).resolve().parents[2]
DEMO = ROOT / "protocols" / "demo.yaml"


def _values(path: Path) -> list[dict[str, np.ndarray]]:
    return [read_trial(path, t)[0] for t in read_session(path).trials]


def _same(a: list[dict[str, np.ndarray]], b: list[dict[str, np.ndarray]]) -> bool:
    return len(a) == len(b) and all(
        x.keys() == y.keys() and all(x[k].dtype == y[k].dtype and np.array_equal(
            x[k].view(np.int64) if x[k].dtype.kind == "f" else x[k],
            y[k].view(np.int64) if y[k].dtype.kind == "f" else y[k]) for k in x) for x, y in zip(a, b, strict=True))


def test_compaction_rewrites_in_place_with_every_value_and_the_file_stays_resumable(tmp_path: Path) -> None:
    path, written = _record(tmp_path)
    events_before = [list(read_events(path, t)) for t in read_session(path).trials]
    result = compact(path, by="test")
    assert not result.skipped, result.skipped
    assert path.exists() and not temp_path(path).exists()
    for trial, trial_rows in zip(read_session(path).trials, written, strict=True):
        got, _ = read_trial(path, trial)
        want = expected(trial_rows)  # the rows that were written, not the file before
        for c in COLUMNS:
            g, w = got[c.name], want[c.name]
            w = w != 0.0 if g.dtype == np.bool_ else w
            assert g.shape == w.shape and np.array_equal(g, w, equal_nan=True), c.name
    assert [list(read_events(path, t)) for t in read_session(path).trials] == events_before
    with h5py.File(path, "r") as f:
        assert f.attrs["compacted_by"] == "test" and f.attrs["writer"] == ""
        g = f["trials"][sorted(f["trials"])[0]]
        assert g["ankle_angle_deg"].chunks == (5300,) and int(g.attrs["chunk_rows"]) == 5300
    assert compact(path).skipped == "its trials are in long chunks already"

    rec = SessionRecorder.open_existing(path, fsync=False)  # a resume records into the compacted file
    tw = rec.begin_trial(TrialAttrs("walking", "again", "testing", "position", True, "walking", "gait",
                                    "passive_walking.csv", 300.0, 210.0, 2))
    for i in range(1200):
        tw.append((i * 0.001,) + (0.0,) * 28 + (False,) * 5 + (0.0,) * 5)
    tw.end("completed", "", 1.2, 0)
    rec.close()
    info = read_session(path)
    assert [t.n_rows for t in info.trials] == [5300, 2100, 1200]
    with h5py.File(path, "r") as f:
        assert f[info.trials[2].group]["time_s"].chunks == (1000,)  # new trials: the crash-safe chunks again
    np.testing.assert_array_equal(read_trial(path, info.trials[2])[0]["time_s"], np.arange(1200) * 0.001)


def test_ctrl_c_during_compaction_keeps_the_file_as_recorded(tmp_path: Path) -> None:
    path, _ = _record(tmp_path)
    before = _values(path)

    def interrupt(line: str) -> None:
        raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        compact(path, interrupt)
    assert not temp_path(path).exists()
    assert _same(_values(path), before)
    info = read_session(path)
    assert not info.writer_alive and info.attrs["writer"] == ""  # resumable, not "being recorded"
    with h5py.File(path, "r") as f:
        assert f[info.trials[0].group]["time_s"].chunks == (1000,)


def test_a_resume_during_compaction_is_refused(tmp_path: Path) -> None:
    """While the copy is written, the file names its compactor as a live writer: a resume started then
    is refused instead of recording into the file about to be replaced."""
    path, _ = _record(tmp_path)
    refusals = []

    def try_resume(line: str) -> None:
        try:
            SessionRecorder.open_existing(path, fsync=False).close()
        except Exception as exc:  # noqa: BLE001 - the refusal is what is checked
            refusals.append(str(exc))

    assert not compact(path, try_resume).skipped
    assert len(refusals) == 2 and all("compacting" in r and "running process" in r for r in refusals), refusals


def test_too_little_free_space_leaves_the_file_as_recorded(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    path, _ = _record(tmp_path)
    before = _values(path)
    monkeypatch.setattr(compact_mod.diskspace, "free_bytes", lambda p: path.stat().st_size // 2)
    result = compact(path)
    assert "free on its disk" in result.skipped and "teleop repack" in result.skipped
    assert result.after_bytes == result.before_bytes == path.stat().st_size
    assert _same(_values(path), before) and not temp_path(path).exists()


def test_a_copy_left_by_a_killed_compaction_is_no_session_and_is_replaced(tmp_path: Path) -> None:
    path, _ = _record(tmp_path)
    shutil.copy(path, temp_path(path))  # as a kill -9 in the middle of a compaction leaves it
    listed = sessions_of(tmp_path, "P01", "v3")
    assert [Path(e.path) for e in listed] == [path]
    assert not compact(path).skipped and not temp_path(path).exists()


def _teleop_run(out: Path, *extra: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "app", "run", str(DEMO), "--backend", "sim", "--participant", "K9",
                           "--only", "seated_sine", "--out", str(out), *extra],
                          cwd=ROOT, capture_output=True, text=True, timeout=300)


def test_a_paced_teleop_run_compacts_its_file_and_no_compact_keeps_the_second_chunks(tmp_path: Path) -> None:
    done = _teleop_run(tmp_path / "a", "--speed", "30")
    assert done.returncode == 0, done.stderr
    path = Path(done.stdout.strip().splitlines()[-1])
    assert "compacted" in done.stderr and "every value checked" in done.stderr
    kept = _teleop_run(tmp_path / "b", "--speed", "30", "--no-compact")
    assert kept.returncode == 0, kept.stderr
    raw = Path(kept.stdout.strip().splitlines()[-1])
    assert "compact" not in kept.stderr
    with h5py.File(path, "r") as f, h5py.File(raw, "r") as g:
        (a,), (b,) = f["trials"].values(), g["trials"].values()
        assert a["time_s"].chunks == (16000,) and b["time_s"].chunks == (1000,)
        assert int(a.attrs["n_rows"]) == int(b.attrs["n_rows"]) == 30000
        assert f.attrs["compacted_by"].startswith("teleop run") and "compacted_by" not in g.attrs
    paced, kept_paced = _values(path), _values(raw)
    for trial in (paced, kept_paced):
        del trial[0]["late_s"]  # the wall clock's lateness: the one column a paced run does not repeat
    assert _same(paced, kept_paced)  # the same seed, the same rows: compaction changed no value
    assert path.stat().st_size < raw.stat().st_size
    log = path.with_suffix(".log").read_text()
    assert "compacted" in log.splitlines()[-2]
