"""An in-memory subscriber: keeps every row and record of a run (tests, benchmarks, quick looks)."""

from __future__ import annotations

import numpy as np

from app.recording.schema import BOOL_COLUMNS, COLUMNS
from app.runtime.stream import Record, RowWriter, TrialEnd, TrialStart


class MemorySink:
    def __init__(self) -> None:
        self.records: list[Record] = []
        self.trials: list[list[tuple]] = []
        self._rows: list[tuple] | None = None

    def record(self, rec: Record) -> None:
        self.records.append(rec)
        if isinstance(rec, TrialStart):
            self._rows = []
            self.trials.append(self._rows)
        elif isinstance(rec, TrialEnd):
            self._rows = None

    def rows_for(self, start: TrialStart) -> RowWriter:
        rows = self._rows
        assert rows is not None
        return rows.append

    def columns(self, trial: int = -1) -> dict[str, np.ndarray]:
        """The trial's rows as named columns; digit triples as (N, 3) arrays."""
        arr = np.asarray(self.trials[trial], dtype=float).reshape(-1, sum(c.width for c in COLUMNS))
        cols: dict[str, np.ndarray] = {}
        offset = 0
        for c in COLUMNS:
            cols[c.name] = arr[:, offset] if c.width == 1 else arr[:, offset:offset + c.width]
            offset += c.width
        for name in BOOL_COLUMNS:
            cols[name] = cols[name].astype(bool)
        return cols
