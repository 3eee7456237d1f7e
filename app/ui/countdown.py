"""The 3-2-1 countdown before a trial moves (issue 12: the participant is told before the ramp in)."""

from __future__ import annotations

from PySide6.QtCore import QObject, QTimer, Signal

STEPS = 3


class Countdown(QObject):
    """`begin(index)` emits `step(index, 3)`, `step(index, 2)`, `step(index, 1)` one `total_s / 3` apart,
    then `step(index, 0)` and `go(index)`; `cancel()` emits `step(index, -1)` instead."""

    step = Signal(int, int)
    go = Signal(int)

    def __init__(self, total_s: float, parent: QObject | None = None) -> None:
        super().__init__(parent)
        self.total_s = total_s
        self.index: int | None = None
        """The trial counted down to (None: no countdown runs)."""
        self.left = 0
        self._timer = QTimer(self)
        self._timer.setInterval(max(1, int(round(1000.0 * total_s / STEPS))))
        self._timer.timeout.connect(self._next)

    def begin(self, index: int) -> None:
        self.index, self.left = index, STEPS
        self._timer.start()
        self.step.emit(index, STEPS)

    def cancel(self) -> int | None:
        """Stop; the index of the trial it counted down to, or None if none ran."""
        i = self.index
        self._timer.stop()
        self.index = None
        if i is not None:
            self.step.emit(i, -1)
        return i

    def _next(self) -> None:
        i = self.index
        if i is None:
            self._timer.stop()
            return
        self.left -= 1
        if self.left > 0:
            self.step.emit(i, self.left)
            return
        self._timer.stop()
        self.index = None
        self.step.emit(i, 0)
        self.go.emit(i)
