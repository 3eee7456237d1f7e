"""The session file written from a thread of the GUI process, so disk writes never stall a frame.

A block write of the recorder (resize, write, flush, fsync) takes milliseconds on an idle machine
but was measured at hundreds of ms on this loaded 2-core one; done in the GUI thread it stops the
frames — and with them the heartbeat the control process watches, which then E-STOPs the trial. Here the frame only queues what `poll()` returned; this thread feeds it, in the
same order, to the `RecorderSink` `teleop run` uses (h5py releases the GIL between calls, so the
GUI thread keeps drawing and beating).

A failed write (disk full, file gone) is kept in `error`; the runner shows it and aborts the trial.

`annotate(index, attrs)` sets attributes of trial `index`'s latest recording after the fact (the
abort reason asked once the ramp out has started, notes typed after the trial): through the open
trial's writer while it records, else on its finished group, in stream order with everything else.
`annotate_group(group, attrs)` does it on one named run (the run chosen to count, one marked bad);
`annotate_session(attrs)` on the root (skips, checklist ticks).

`check(index, key)` reads what the file holds of trial `key` once everything before it is written:
every run, which one counts (`SessionInfo.counting`, the rule `teleop analyze` uses) and each run's
numbers (`app.analysis.trial_check`, the analysis' own code); the answer (`Checked`) waits in
`checked` for the runner's next frame.
"""

from __future__ import annotations

import queue
import threading
from dataclasses import dataclass

import numpy as np

from app.analysis.trial_check import TrialCheck, check_trial
from app.recording.reader import SessionFileError, TrialInfo, read_session
from app.recording.sink import RecorderSink
from app.runtime.session_log import SessionLog
from app.runtime.stream import Record, RowWriter, Subscriber, TrialStart, drop_row

_STOP = object()


class _Annotation:
    def __init__(self, index: int, attrs: dict[str, str]) -> None:
        self.index, self.attrs = index, attrs


class _GroupAnnotation:
    def __init__(self, group: str, attrs: dict[str, object]) -> None:
        self.group, self.attrs = group, attrs


class _SessionAnnotation:
    def __init__(self, attrs: dict[str, object]) -> None:
        self.attrs = attrs


class _Check:
    def __init__(self, index: int, key: str) -> None:
        self.index, self.key = index, key


@dataclass(frozen=True)
class Checked:
    """Trial `index`'s runs in the file (recording order), their numbers, and the one that counts."""

    index: int
    runs: tuple[TrialInfo, ...]
    checks: tuple[TrialCheck, ...]
    counting: int
    """Index into `runs` of the run that counts (-1: none recorded)."""
    error: str = ""


class RecorderThread:
    def __init__(self, sink: RecorderSink, also: list[Subscriber] | None = None,
                 log: SessionLog | None = None) -> None:
        self.sink = sink
        self.also = list(also or [])
        """Further subscribers fed the same records and rows after the file (the LSL outlets)."""
        self.log = log
        """The session log beside the file (`<session>.log`, as `teleop run` writes it): fed every record
        after the file, and a line for each change of the skipped trials; it never stops the recording."""
        self.error: BaseException | None = None
        self.also_error: BaseException | None = None
        """What stopped a further subscriber (it is dropped; the file goes on)."""
        self._also_writers: list[RowWriter] = []
        self._queue: queue.SimpleQueue = queue.SimpleQueue()
        self._groups: dict[int, str] = {}  # trial index -> HDF5 path of its latest recording
        self.checked: queue.SimpleQueue[Checked] = queue.SimpleQueue()
        self._thread = threading.Thread(target=self._run, name="session-recorder", daemon=True)
        self._thread.start()

    @property
    def notes(self) -> dict[int, str]:
        """The sink's notes by trial index (set before the trial's TrialEnd is queued)."""
        return self.sink.notes

    @property
    def backlog(self) -> int:
        """Items queued and not yet written."""
        return self._queue.qsize()

    def record(self, rec: Record) -> None:
        self._queue.put(rec)

    def rows(self, block: np.ndarray) -> None:
        self._queue.put(block)

    def annotate(self, index: int, attrs: dict[str, str]) -> None:
        self._queue.put(_Annotation(index, dict(attrs)))

    def annotate_group(self, group: str, attrs: dict[str, object]) -> None:
        self._queue.put(_GroupAnnotation(group, dict(attrs)))

    def annotate_session(self, attrs: dict[str, object]) -> None:
        self._queue.put(_SessionAnnotation(dict(attrs)))

    def check(self, index: int, key: str) -> None:
        self._queue.put(_Check(index, key))

    def close(self, timeout_s: float = 60.0) -> None:
        """Write everything queued, then stop the thread."""
        if self._thread.is_alive():
            self._queue.put(_STOP)
            self._thread.join(timeout_s)

    def _run(self) -> None:
        sink = self.sink
        row = drop_row
        while True:
            item = self._queue.get()
            if item is _STOP:
                return
            if self.error is not None:
                continue
            try:
                if isinstance(item, np.ndarray):
                    for r in item.tolist():
                        row(r)
                    self._also_rows(item)
                elif isinstance(item, _Annotation):
                    self._annotate(item)
                elif isinstance(item, _GroupAnnotation):
                    if not sink.recorder.closed:
                        sink.recorder.annotate_trial(item.group, item.attrs)
                elif isinstance(item, _SessionAnnotation):
                    if not sink.recorder.closed:
                        sink.recorder.annotate_session(item.attrs)
                    if self.log is not None and "skipped_json" in item.attrs:
                        self.log.line(f"skipped trials (trial, reason): {item.attrs['skipped_json']}")
                elif isinstance(item, _Check):
                    self._check(item)
                else:
                    sink.record(item)
                    if self.log is not None:
                        self.log.record(item)
                    self._also_record(item)
                    if isinstance(item, TrialStart):
                        row = sink.rows_for(item) or drop_row
                        if sink.tw is not None:
                            self._groups[item.index] = sink.tw.group
            except Exception as exc:  # noqa: BLE001 — reported to the GUI, which aborts the trial
                self.error = exc

    def _also_record(self, item: Record) -> None:
        try:
            for s in self.also:
                s.record(item)
            if isinstance(item, TrialStart):
                self._also_writers = [w for s in self.also if (w := s.rows_for(item)) is not None]
        except Exception as exc:  # noqa: BLE001 — a stream that fails never stops the recording
            self._drop_also(exc)

    def _also_rows(self, block: np.ndarray) -> None:
        writers = self._also_writers
        if not writers:
            return
        try:
            rows = block.tolist()
            for w in writers:
                for r in rows:
                    w(r)
        except Exception as exc:  # noqa: BLE001
            self._drop_also(exc)

    def _drop_also(self, exc: BaseException) -> None:
        self.also_error, self.also, self._also_writers = exc, [], []

    def _annotate(self, item: _Annotation) -> None:
        group = self._groups.get(item.index)
        tw = self.sink.tw
        if tw is not None and tw.group == group:  # still recording: written with its next block
            tw.add_attrs(item.attrs)
            return
        rec = self.sink.recorder
        if group is None or rec.closed:
            return
        rec.annotate_trial(group, item.attrs)

    def _check(self, item: _Check) -> None:
        rec = self.sink.recorder
        if rec.closed:
            return
        path = str(rec.path)
        try:
            info = read_session(path)
            runs = info.runs(item.key)
            counting = info.counting().get(item.key)
            checks = tuple(check_trial(path, t) for t in runs)
        except (SessionFileError, OSError, ValueError) as exc:  # shown in the tree; the recording goes on
            self.checked.put(Checked(item.index, (), (), -1, f"could not read the trial back: {exc}"))
            return
        at = next((k for k, t in enumerate(runs) if t is counting), -1)
        self.checked.put(Checked(item.index, runs, checks, at))
