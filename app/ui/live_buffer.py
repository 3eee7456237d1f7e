"""Preallocated numpy buffers the plots draw from (no Qt, no per-frame allocation of the history).

- `RollingColumns`: the last `capacity` rows of a few telemetry columns, decimated on the way in,
  as contiguous views (the experimenter's last-10-s plots).
- `CycleTrace`: the participant's wrist trace since the display's x axis last restarted (a heel strike
  sends `display_x` back to ~0 in percent gait/stance; the window period does it for time).
"""

from __future__ import annotations

import numpy as np

from app.recording.schema import FIELD_INDEX

COL = FIELD_INDEX
"""Index of each telemetry field in a row (`ROW_FIELDS` order)."""


class RollingColumns:
    """The latest rows of chosen columns, keeping every `step`-th row across blocks.

    Storage holds 2 × capacity rows; when it fills, the newest `capacity` rows move to the front, so
    `view()` is always one contiguous slice (cheap to hand to pyqtgraph every frame).
    """

    def __init__(self, fields: tuple[str, ...], capacity: int, step: int = 1) -> None:
        if capacity < 1 or step < 1:
            raise ValueError(f"capacity ({capacity}) and step ({step}) must be at least 1")
        self.fields = fields
        self.index = {name: k for k, name in enumerate(fields)}
        self._cols = np.array([COL[f] for f in fields])
        self.capacity = capacity
        self.step = step
        self._data = np.full((2 * capacity, len(fields)), np.nan)
        self._n = 0
        self._phase = 0
        """Rows to drop before the next kept row (keeps the decimation steady across blocks)."""

    def clear(self) -> None:
        self._n = 0
        self._phase = 0

    def __len__(self) -> int:
        return min(self._n, self.capacity)

    def extend(self, block: np.ndarray) -> None:
        """Append a (n, len(ROW_FIELDS)) block of rows."""
        if block.shape[0] == 0:
            return
        picked = block[self._phase::self.step, self._cols]
        self._phase = (self._phase - block.shape[0]) % self.step
        m = picked.shape[0]
        if m >= self.capacity:
            self._data[: self.capacity] = picked[-self.capacity:]
            self._n = self.capacity
            return
        if self._n + m > self._data.shape[0]:
            keep = self.capacity - m
            self._data[:keep] = self._data[self._n - keep: self._n]
            self._n = keep
        self._data[self._n: self._n + m] = picked
        self._n += m

    def view(self) -> np.ndarray:
        """(≤ capacity, len(fields)) newest rows, oldest first (a view: do not keep it across extends)."""
        return self._data[max(0, self._n - self.capacity): self._n]

    def column(self, name: str) -> np.ndarray:
        return self.view()[:, self.index[name]]

    def latest(self, name: str) -> float:
        return float(self._data[self._n - 1, self.index[name]]) if self._n else float("nan")


class CycleTrace:
    """(display_x, wrist angle) since the last restart of the display axis.

    A restart is a drop of `display_x` by more than half the axis span between consecutive rows. The
    trace keeps every `step`-th row; `restarts` counts restarts seen (the time-axis display redraws its
    target each window).
    """

    def __init__(self, span: float, capacity: int = 20000, step: int = 2) -> None:
        self.span = span
        self.step = step
        self.capacity = capacity
        self.x = np.empty(capacity)
        self.y = np.empty(capacity)
        self.n = 0
        self.restarts = 0
        self._last_x = float("nan")
        self._phase = 0

    def clear(self, span: float | None = None) -> None:
        if span is not None:
            self.span = span
        self.n = 0
        self.restarts = 0
        self._last_x = float("nan")
        self._phase = 0

    def extend(self, x: np.ndarray, y: np.ndarray) -> None:
        if x.shape[0] == 0:
            return
        prev = np.concatenate(([self._last_x], x[:-1]))
        with np.errstate(invalid="ignore"):
            cuts = np.flatnonzero(x < prev - 0.5 * self.span)
        start = 0
        for cut in cuts.tolist():
            self._append(x[start:cut], y[start:cut])
            self.n = 0
            self._phase = 0
            self.restarts += 1
            start = cut
        self._append(x[start:], y[start:])
        self._last_x = float(x[-1])

    def _append(self, x: np.ndarray, y: np.ndarray) -> None:
        xs, ys = x[self._phase::self.step], y[self._phase::self.step]
        self._phase = (self._phase - x.shape[0]) % self.step
        m = min(xs.shape[0], self.capacity - self.n)  # a cycle longer than the buffer stops growing
        self.x[self.n: self.n + m] = xs[:m]
        self.y[self.n: self.n + m] = ys[:m]
        self.n += m

    def view(self) -> tuple[np.ndarray, np.ndarray]:
        return self.x[: self.n], self.y[: self.n]
