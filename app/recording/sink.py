"""Subscribes the HDF5 recorder to the record stream: one trial group per TrialStart … TrialEnd."""

from __future__ import annotations

import dataclasses
import json
from collections.abc import Callable

from app.protocol.spec import TrialSpec
from app.recording.packing import Packing
from app.recording.recorder import SessionRecorder, TrialAttrs, TrialWriter
from app.runtime.stream import HeelStrike, IlcOn, Record, RowWriter, Safety, SessionEnd, TrialEnd, TrialStart


def trajectory_json(traj: object) -> str:
    """A trajectory's contents as JSON (a table's samples and header, a sine's parameters)."""
    if dataclasses.is_dataclass(traj) and not isinstance(traj, type):
        record = {"type": type(traj).__name__, **dataclasses.asdict(traj)}
        return json.dumps(record, default=str)
    return ""


def trial_attrs(index: int, spec: TrialSpec) -> TrialAttrs:
    ilc_at = spec.ilc_on_at_s
    bench = spec.trajectory.as_record()  # benchtop tests: their segments
    return TrialAttrs(
        block=spec.block, trial=spec.trial, kind=spec.kind, mode=spec.mode, haptics=spec.haptics,
        posture=spec.posture, x_axis=spec.x_axis, trajectory=spec.trajectory.label,
        planned_duration_s=float(spec.duration_s), ilc_on_at_s=float("nan") if ilc_at is None else float(ilc_at),
        index=index, gains_json=json.dumps(dataclasses.asdict(spec.gains)),
        device_json=json.dumps(dataclasses.asdict(spec.device)),
        benchtop_json=json.dumps(bench) if bench is not None else "",
        trajectory_json=trajectory_json(spec.trajectory))


def derived_links(spec: TrialSpec) -> dict[str, str]:
    """Columns the trial loop makes equal to another (app/runtime/trial.py): the display's x is the
    percent gait of a gait trial and the percent stance of a stance trial, stored once."""
    source = {"gait": "gait_phase_pct", "stance": "stance_phase_pct"}.get(str(spec.x_axis))
    return {"display_x": source} if source else {}


def sensor_packings(backend: object) -> dict[str, Packing]:
    """The sensor columns the simulated rig makes from whole counts (app/devices/sim/sensors.py:
    encoders `q·n`, strain gauges `n / (1/q)`), to be stored as those counts; {} for other backends.

    The writer checks every chunk bit for bit, so a wrong entry here costs space, never data."""
    sensors = getattr(getattr(backend, "params", None), "sensors", None)
    device = getattr(backend, "device", None)
    try:
        return {"wrist_angle_deg": Packing(scale_factor=float(device.wrist_encoder_resolution_deg)),  # type: ignore[union-attr]
                "digit_angle_deg": Packing(scale_factor=float(sensors.digit_encoder_resolution_deg)),  # type: ignore[union-attr]
                "motor_angle_deg": Packing(scale_factor=float(sensors.motor_encoder_resolution_deg)),  # type: ignore[union-attr]
                "digit_torque_nm": Packing(counts_per_unit=1.0 / float(sensors.strain_gauge_resolution_nm))}  # type: ignore[union-attr]
    except (AttributeError, TypeError, ValueError, ZeroDivisionError):
        return {}


def sim_packings(device: object | None) -> dict[str, Packing]:
    """`sensor_packings` of the simulated rig `teleop run` and the GUI create (its default sensor
    parameters) for the protocol's first trial's device, without the rig itself (the GUI's runs in
    the control process)."""
    from types import SimpleNamespace

    from app.core.params import DeviceParams
    from app.devices.sim.params import SimParams

    return sensor_packings(SimpleNamespace(params=SimParams(), device=device or DeviceParams()))


class RecorderSink:
    """One trial group per TrialStart … TrialEnd; the rows go straight to the open `TrialWriter`.

    `trial_extras`: a callable giving more trial attributes at each trial's end (the UDP link's
    `link_stats`). `packings`: sensor columns stored as the rig's counts (`sensor_packings`)."""

    def __init__(self, recorder: SessionRecorder,
                 trial_extras: Callable[[], dict[str, float]] | None = None,
                 packings: dict[str, Packing] | None = None,
                 clock_stamp: Callable[[], float] | None = None) -> None:
        self.recorder = recorder
        self.packings = dict(packings or {})
        self.clock_stamp = clock_stamp
        """LSL's `local_clock` with `--lsl`: stamped at each trial start and with every block."""
        self.trial_extras = trial_extras
        self.tw: TrialWriter | None = None
        self.notes: dict[int, str] = {}
        self._ilc_on = False

    def rows_for(self, start: TrialStart) -> RowWriter | None:
        """The trial's writer's `append` (the trial group was opened by `record(start)`)."""
        return self.tw.append if self.tw is not None else None

    def record(self, rec: Record) -> None:
        if isinstance(rec, TrialStart):
            self.tw = self.recorder.begin_trial(trial_attrs(rec.index, rec.spec), derived_links(rec.spec),
                                                self.packings)
            self.tw.event(0.0, "trial_start", rec.spec.key)
            if self.clock_stamp is not None:
                self.tw.clock_stamp = self.clock_stamp
                self.tw.add_attrs({"lsl_clock_at_start_s": float(self.clock_stamp())})
            self._ilc_on = False
        elif self.tw is None:
            if isinstance(rec, SessionEnd):
                self.recorder.set_session_status(rec.status)
            return
        elif isinstance(rec, IlcOn):
            self.tw.event(rec.t_s, "ilc_on", "")
            self._ilc_on = True
        elif isinstance(rec, HeelStrike):
            self.tw.event(rec.t_s, "heel_strike", f"stride estimate {rec.stride_s:.3f} s")
        elif isinstance(rec, Safety):
            self.tw.event(rec.t_s, rec.kind if rec.kind.startswith("lifecycle:") else f"safety:{rec.kind}",
                          rec.detail)
        elif isinstance(rec, TrialEnd):
            note = self.notes.pop(rec.index, rec.notes)
            if note:
                self.tw.set_note(note)
            if not self._ilc_on:  # the format: NaN when learning never switched on (e.g. aborted before)
                self.tw.add_attrs({"ilc_on_at_s": float("nan")})
            if self.trial_extras is not None:
                self.tw.add_attrs(self.trial_extras())  # written with the trial's last block
            self.tw.event(rec.duration_s, "trial_end", f"{rec.status}: {rec.reason}" if rec.reason else rec.status)
            self.tw.end(rec.status, rec.reason, rec.duration_s, rec.late_ticks)
            self.tw = None
        elif isinstance(rec, SessionEnd):  # the loop died inside a trial: keep what it recorded
            self.tw.end("interrupted", rec.reason or "session ended inside the trial", float("nan"), 0)
            self.tw = None
            self.recorder.set_session_status(rec.status)
