"""The compaction at close, seen: a small window while `teleop gui` rewrites its closed session file in
long chunks (app/runtime/compaction.py, app/recording/compact.py), so the experimenter knows why the
program has not exited yet and can keep the file as recorded instead.

The compaction runs in a worker thread (it touches only the closed file); this window, in the GUI
thread, shows how far it is ("trial 3 of 12 copied", then the check of every value against the
original), and **Keep as recorded [Esc]**
stops it at the next trial: the original stays exactly as the recorder closed it (a later
`teleop repack` makes the small copy); so do Ctrl+C and SIGTERM meanwhile. The window closes itself
when the compaction is done.
"""

from __future__ import annotations

import queue
import signal
import threading
from pathlib import Path

from PySide6.QtCore import QEventLoop, Qt, QTimer
from PySide6.QtWidgets import QProgressDialog

from app.recording.compact import Compaction
from app.runtime.compaction import compact_at_close, needs_compaction
from app.runtime.session_log import append_line

KEEP_LABEL = "Keep as recorded  [Esc]"
CANCELLED = "the experimenter chose to keep it as recorded"


class CompactProgress(QProgressDialog):
    """The window; `run()` compacts and returns what was done (None: nothing to do, or kept)."""

    def __init__(self, path: Path, stopped_by_signal=lambda: "") -> None:  # noqa: ANN001
        self.path = Path(path)
        self.total = needs_compaction(self.path)
        """Trials in short chunks (0: nothing to do)."""
        super().__init__(f"Compacting {self.path.name} (every value is checked)…", KEEP_LABEL, 0, 0)
        self.setWindowTitle("Teleoperation session — compacting the session file")
        self.setWindowModality(Qt.WindowModality.ApplicationModal)
        self.setMinimumDuration(0)
        self.setAutoClose(False)
        self.setAutoReset(False)
        self.setMinimumWidth(560)
        self._signal = stopped_by_signal
        self._got_signal = ""
        self._keep = threading.Event()
        self.canceled.connect(self._keep.set)  # Esc or the button
        self._lines: queue.SimpleQueue[str] = queue.SimpleQueue()
        self.result: Compaction | None = None
        self.shown_lines: list[str] = []
        """What the window said, in order (its label after each checked trial)."""

    def stopped(self) -> str:
        return self._signal() or self._got_signal or (CANCELLED if self._keep.is_set() else "")

    def _on_signal(self, signum: int, frame: object) -> None:  # noqa: ARG002
        self._got_signal = signal.Signals(signum).name  # Ctrl+C or SIGTERM now: keep the file as recorded

    def run(self) -> Compaction | None:
        if self.total == 0:
            return None
        done = threading.Event()

        def work() -> None:
            try:
                self.result = compact_at_close(self.path, "gui", stopped=self.stopped, on_progress=self._lines.put,
                                               log=lambda line: append_line(self.path, line))
            finally:
                done.set()

        loop = QEventLoop()
        timer = QTimer(self)
        timer.setInterval(50)
        timer.timeout.connect(lambda: self._drain(done, loop))
        worker = threading.Thread(target=work, name="compact-at-close", daemon=True)
        old = {sig: signal.signal(sig, self._on_signal) for sig in (signal.SIGINT, signal.SIGTERM)}
        try:
            self.show()
            worker.start()
            timer.start()
            loop.exec()
            timer.stop()
            worker.join()
        finally:
            for sig, handler in old.items():
                signal.signal(sig, handler)
        self._drain(done, None)
        self.close()
        return self.result

    def _drain(self, done: threading.Event, loop: QEventLoop | None) -> None:
        while True:
            try:
                line = self._lines.get_nowait()
            except queue.Empty:
                break
            count = line.split(" ", 1)[0]  # `k/n <trial group>` (repack's progress)
            k, _, n = count.partition("/")
            if not (k.isdigit() and n.isdigit()):
                continue
            self.setMaximum(int(n))
            self.setValue(int(k))
            text = (f"Compacting {self.path.name}: trial {k} of {n} copied…" if k != n else
                    f"Compacting {self.path.name}: all {n} trials copied; checking every value against the original…")
            self.setLabelText(text)
            self.shown_lines.append(text)
        if done.is_set() and loop is not None:
            loop.quit()
