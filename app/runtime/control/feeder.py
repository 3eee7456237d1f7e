"""Hands what `ControlLink.poll()` returns to a `Subscriber`, batch after batch (the GUI's recorder)."""

from __future__ import annotations

import numpy as np

from app.runtime.stream import RowWriter, Subscriber, TrialStart, drop_row


class Feeder:
    """Hands `poll()`'s output to a `Subscriber`, batch after batch: records to `record`, each row to
    the writer the subscriber handed back for the trial (`rows_for`)."""

    def __init__(self, sink: Subscriber) -> None:
        self.sink = sink
        self._row: RowWriter = drop_row

    def __call__(self, items: list) -> None:
        sink, row = self.sink, self._row
        for item in items:
            if isinstance(item, np.ndarray):
                for r in item.tolist():
                    row(tuple(r))
            else:
                sink.record(item)
                if isinstance(item, TrialStart):
                    row = self._row = sink.rows_for(item) or drop_row
