"""Lab synchronisation with the Lab Streaming Layer (pylsl): `teleop run --lsl`.

A subscriber of the record stream (app/runtime/stream.py) with two outlets:
- `teleop-telemetry` (type `teleop`, 1000 Hz, float64): the chosen columns of every row, one channel
  per scalar, labels and units in the stream's XML description (`desc/channels/channel/{label,unit,type}`);
  rows are pushed as chunks of `CHUNK_ROWS`, so the loop pays one list append per tick;
- `teleop-markers` (type `Markers`, irregular, string): `session_start`, `trial_start <block/trial>`,
  `ilc_on`, `heel_strike`, `safety:<kind>` (`safety:estop` for E-STOP), `trial_end <status>`,
  `session_end <status>`. Rows and markers carry LSL's `local_clock()` when they are pushed.
LabRecorder's XDF then holds this rig next to mocap, EMG and force plates; the session file holds
`local_clock()` at each trial start (`lsl_clock_at_start_s`) and with every block (`lsl_clock` events)
to align the two. Network: liblsl's configuration (`LSLAPICFG`; tests use tests/lsl_local.cfg, which
keeps everything on 127.0.0.1).
"""

from __future__ import annotations

import os
import time
from collections.abc import Sequence

from app.recording.schema import BY_NAME, COLUMN_OFFSETS, column_units
from app.runtime.stream import (
    HeelStrike,
    IlcOn,
    Record,
    RowWriter,
    Safety,
    SessionEnd,
    SessionStart,
    TrialEnd,
    TrialStart,
)

DEFAULT_COLUMNS = ("time_s", "wrist_angle_deg", "wrist_desired_deg", "wrist_torque_cmd_nm", "ankle_angle_deg",
                   "ankle_desired_deg", "ankle_torque_nm", "ankle_torque_desired_nm", "gait_phase_pct",
                   "heel_strike")
CHUNK_ROWS = 100
"""Rows per pushed chunk (0.1 s at 1 kHz)."""
DIGITS = ("heel", "toe_lateral", "toe_medial")


def check_columns(names: Sequence[str]) -> list[str]:
    """The names that are not columns of the row schema."""
    return [n for n in names if n not in BY_NAME]


class _Rows:
    """A trial's row writer: keeps the chosen scalars, pushes them every CHUNK_ROWS rows."""

    def __init__(self, outlet: object, indices: list[int]) -> None:
        self.outlet, self.indices, self.buf = outlet, indices, []

    def __call__(self, row: tuple) -> None:
        buf = self.buf
        buf.append(row)
        if len(buf) >= CHUNK_ROWS:
            self.flush()

    def flush(self) -> None:
        if self.buf:
            idx = self.indices
            self.outlet.push_chunk([[float(r[i]) for i in idx] for r in self.buf])  # type: ignore[attr-defined]
            self.buf = []


class LslSink:
    """The two outlets, opened at `SessionStart`, closed at `SessionEnd` (after `wait_s` for the
    consumers to take everything: a consumer that disconnects ends the wait)."""

    def __init__(self, columns: Sequence[str] = DEFAULT_COLUMNS, wait_s: float = 0.0, name: str = "teleop") -> None:
        import pylsl

        self.pylsl = pylsl
        self.columns = list(columns)
        self.wait_s = wait_s
        self.name = name
        self.telemetry: object | None = None
        self.markers: object | None = None
        self._rows: _Rows | None = None
        self.source_id = f"teleop-{os.getpid()}"

    def local_clock(self) -> float:
        return float(self.pylsl.local_clock())

    def _open(self, x_axis: str = "gait", mode: str = "position") -> None:
        lsl = self.pylsl
        labels, units, self.indices = [], [], []
        for name in self.columns:
            col = BY_NAME[name]
            for j in range(col.width):
                labels.append(name if col.width == 1 else f"{name}_{DIGITS[j]}")
                units.append(column_units(col, x_axis, mode))
                self.indices.append(COLUMN_OFFSETS[name] + j)
        info = lsl.StreamInfo(f"{self.name}-telemetry", "teleop", len(labels), 1000.0, lsl.cf_double64,
                              f"{self.source_id}-telemetry")
        chans = info.desc().append_child("channels")
        for label, unit in zip(labels, units, strict=True):
            ch = chans.append_child("channel")
            ch.append_child_value("label", label)
            ch.append_child_value("unit", unit)
            ch.append_child_value("type", "teleop")
        self.telemetry = lsl.StreamOutlet(info, CHUNK_ROWS)
        minfo = lsl.StreamInfo(f"{self.name}-markers", "Markers", 1, lsl.IRREGULAR_RATE, lsl.cf_string,
                               f"{self.source_id}-markers")
        self.markers = lsl.StreamOutlet(minfo)
        self._wait(lambda: self.telemetry.have_consumers() and self.markers.have_consumers())  # type: ignore[union-attr]

    def _wait(self, done) -> None:
        deadline = time.monotonic() + self.wait_s
        while time.monotonic() < deadline and not done():
            time.sleep(0.01)  # polling the consumers with a deadline (liblsl has no event for it)

    def marker(self, text: str) -> None:
        if self.markers is not None:
            self.markers.push_sample([text])  # type: ignore[attr-defined]

    def rows_for(self, start: TrialStart) -> RowWriter | None:
        if self.telemetry is None:
            return None
        self._rows = _Rows(self.telemetry, self.indices)
        return self._rows

    def record(self, rec: Record) -> None:
        if isinstance(rec, SessionStart):
            self._open()
            self.marker(f"session_start {rec.participant} {rec.protocol_name}")
        elif isinstance(rec, TrialStart):
            self.marker(f"trial_start {rec.spec.key}")
        elif isinstance(rec, IlcOn):
            self.marker("ilc_on")
        elif isinstance(rec, HeelStrike):
            self.marker("heel_strike")
        elif isinstance(rec, Safety):
            self.marker(rec.kind if rec.kind.startswith("lifecycle:") else f"safety:{rec.kind}")
        elif isinstance(rec, TrialEnd):
            if self._rows is not None:
                self._rows.flush()
                self._rows = None
            self.marker(f"trial_end {rec.status}")
        elif isinstance(rec, SessionEnd):
            if self._rows is not None:
                self._rows.flush()
            self.marker(f"session_end {rec.status}")
            self.close()

    def close(self) -> None:
        """Wait (up to `wait_s`) until the consumers have gone, then close both outlets."""
        if self.telemetry is None:
            return
        self._wait(lambda: not self.telemetry.have_consumers() and not self.markers.have_consumers())  # type: ignore[union-attr]
        self.telemetry = self.markers = None
