"""The session at a glance, above the tree: who, which protocol, which rig and which file (`header_text`),
a clock since the session opened, whether the file is being written, and the free space on its disk
against what the trials left need.

Updated once a second (`tick`); free space is read every `DISK_EVERY_S` (a statvfs call).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path

from PySide6.QtCore import QTimer
from PySide6.QtWidgets import QHBoxLayout, QLabel, QWidget

from app.recording import diskspace

DISK_EVERY_S = 5.0


def header_text(participant: str, protocol: str, rig_path: str, backend: str, file: str, resumed: bool) -> str:
    """The header line: participant · protocol · the rig (its rig file's name, or the built-in one) · file."""
    rig = f"rig <b>{Path(rig_path).stem}</b>" if rig_path else f"rig <b>{backend}</b> (built-in)"
    return (f"<b>{participant}</b> · protocol <b>{protocol}</b> · {rig} · file {file}"
            + (" · resumed" if resumed else ""))
REC_STYLE = "QLabel { color: white; background: #c62828; border-radius: 4px; padding: 2px 8px; font-weight: bold; }"
IDLE_STYLE = "QLabel { color: #2e7d32; padding: 2px 8px; }"
BAD_STYLE = "QLabel { color: white; background: #6d0000; border-radius: 4px; padding: 2px 8px; font-weight: bold; }"
LOW_STYLE = "QLabel { color: #c62828; font-weight: bold; }"


def clock_text(elapsed_s: float) -> str:
    """`h:mm:ss`, rounded down."""
    s = max(0, int(elapsed_s))
    return f"{s // 3600}:{s // 60 % 60:02d}:{s % 60:02d}"


class SessionBar(QWidget):
    """`recording()` says whether rows are being written now; `need_bytes()` what the trials left need."""

    def __init__(self, path: str, recording: Callable[[], str], need_bytes: Callable[[], int],
                 clock: Callable[[], float] = time.monotonic, parent=None) -> None:
        super().__init__(parent)
        self.path = path
        self._recording = recording
        self._need = need_bytes
        self._clock = clock
        self._t0 = clock()
        self._disk_at = -1e9
        h = QHBoxLayout(self)
        h.setContentsMargins(0, 0, 0, 0)
        self.rec = QLabel("")
        self.clock = QLabel("")
        self.disk = QLabel("")
        for w in (self.rec, self.clock, self.disk):
            h.addWidget(w)
        h.addStretch(1)
        self.free_bytes = -1
        self._timer = QTimer(self)
        self._timer.setInterval(1000)
        self._timer.timeout.connect(self.tick)
        self._timer.start()
        self.tick()

    def stop(self) -> None:
        self._timer.stop()

    def tick(self) -> None:
        now = self._clock()
        self.clock.setText(f"session {clock_text(now - self._t0)}")
        state = self._recording()
        self.rec.setText({"recording": "● REC", "open": "○ file open", "closed": "file closed"}.get(state, state))
        self.rec.setStyleSheet(REC_STYLE if state == "recording" else IDLE_STYLE if state in ("open", "closed")
                               else BAD_STYLE)
        self.rec.setToolTip(self.path)
        if now - self._disk_at >= DISK_EVERY_S:
            self._disk_at = now
            self.free_bytes = diskspace.free_bytes(self.path)
        need = self._need() + diskspace.RESERVE_BYTES
        low = self.free_bytes < need
        free = f"{self.free_bytes / 1e9:.1f} GB" if self.free_bytes >= 10e9 else diskspace.mb(self.free_bytes)
        self.disk.setText(f"disk: {free} free" + (
            f" — LOW: the trials left need about {diskspace.mb(need)}" if low else ""))
        self.disk.setStyleSheet(LOW_STYLE if low else "")
