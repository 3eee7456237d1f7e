"""The GUI's window while its closed session file is compacted: it says how far the copy is, and
Keep as recorded leaves the file exactly as the recorder closed it."""

from __future__ import annotations

import threading
from pathlib import Path

import h5py
import numpy as np
from PySide6.QtCore import Qt, QTimer
from PySide6.QtWidgets import QPushButton

import app.runtime.compaction as compaction
from app.recording.compact import temp_path
from app.recording.reader import read_session, read_trial
from app.ui.compact_progress import KEEP_LABEL, CompactProgress
from tests.recording.test_repack import _record


def _chunk_rows(path: Path) -> list[int]:
    with h5py.File(path, "r") as f:
        return [g["time_s"].chunks[0] for g in f["trials"].values()]


def test_the_window_shows_each_checked_trial_and_closes_when_done(qapp, tmp_path: Path) -> None:
    path, _ = _record(tmp_path)
    before = [read_trial(path, t)[0] for t in read_session(path).trials]
    dlg = CompactProgress(path)
    assert dlg.total == 2
    result = dlg.run()
    assert result is not None and not result.skipped
    assert dlg.shown_lines == [f"Compacting {path.name}: trial 1 of 2 copied…",
                               f"Compacting {path.name}: all 2 trials copied; checking every value against the original…"]
    assert not dlg.isVisible()
    assert _chunk_rows(path) == [5300, 2100]  # one chunk per trial now (each shorter than 16000 rows)
    after = [read_trial(path, t)[0] for t in read_session(path).trials]
    for a, b in zip(before, after, strict=True):
        assert all(np.array_equal(a[k], b[k], equal_nan=True) for k in a)
    assert "compacted" in path.with_suffix(".log").read_text()


def test_keep_as_recorded_stops_it_and_leaves_the_file_as_it_was(qapp, qtbot, tmp_path: Path, monkeypatch) -> None:
    """The compaction is held after its first trial until the test has clicked the real button."""
    path, _ = _record(tmp_path)
    before = [read_trial(path, t)[0] for t in read_session(path).trials]
    first_done, clicked = threading.Event(), threading.Event()
    real = compaction.compact

    def held(p, progress, by):  # noqa: ANN001
        def hold_then(line: str) -> None:
            first_done.set()
            assert clicked.wait(30), "the test never clicked"
            progress(line)
        return real(p, hold_then, by)

    monkeypatch.setattr(compaction, "compact", held)
    dlg = CompactProgress(path)

    def click_keep() -> None:
        if not first_done.is_set():
            QTimer.singleShot(10, click_keep)
            return
        (button,) = [b for b in dlg.findChildren(QPushButton) if b.text() == KEEP_LABEL]
        qtbot.mouseClick(button, Qt.MouseButton.LeftButton)
        clicked.set()

    QTimer.singleShot(10, click_keep)
    assert dlg.run() is None
    assert clicked.is_set()
    assert _chunk_rows(path) == [1000, 1000] and not temp_path(path).exists()
    after = [read_trial(path, t)[0] for t in read_session(path).trials]
    for a, b in zip(before, after, strict=True):
        assert all(np.array_equal(a[k], b[k], equal_nan=True) for k in a)
    info = read_session(path)
    assert info.attrs["writer"] == "" and not info.writer_alive  # resumable as before
    assert "chose to keep it as recorded" in path.with_suffix(".log").read_text()
