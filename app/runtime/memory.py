"""An in-memory subscriber: keeps every row and record of a run (tests, benchmarks, quick looks).

It needs no module constants: each trial's row layout comes with its `TrialStart` (`columns`)."""

from __future__ import annotations

import numpy as np

from app.recording.schema import ColumnDescriptor
from app.runtime.stream import Record, RowWriter, TrialEnd, TrialStart, drop_row


class MemorySink:
    def __init__(self) -> None:
        self.records: list[Record] = []
        self.trials: list[list[tuple]] = []
        self.layouts: list[tuple[ColumnDescriptor, ...]] = []
        self._rows: list[tuple] | None = None

    def record(self, rec: Record) -> None:
        self.records.append(rec)
        if isinstance(rec, TrialStart):
            self._rows = []
            self.trials.append(self._rows)
            self.layouts.append(rec.columns)
        elif isinstance(rec, TrialEnd):
            self._rows = None

    def rows_for(self, start: TrialStart) -> RowWriter:
        rows = self._rows
        assert rows is not None
        return rows.append

    def columns(self, trial: int = -1) -> dict[str, np.ndarray]:
        """The trial's rows as named columns; digit triples as (N, 3) arrays."""
        layout = self.layouts[trial]
        arr = np.asarray(self.trials[trial], dtype=float).reshape(-1, sum(c.width for c in layout))
        cols: dict[str, np.ndarray] = {}
        for c in layout:
            block = arr[:, c.offset] if c.width == 1 else arr[:, c.offset:c.offset + c.width]
            cols[c.name] = block.astype(bool) if c.kind == "bool" else block
        return cols


class NullSink:
    """A subscriber that keeps nothing (benchmarks time the loop without a consumer)."""

    def record(self, rec: Record) -> None:
        pass

    def rows_for(self, start: TrialStart) -> RowWriter:
        return drop_row
