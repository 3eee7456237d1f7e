"""One trial at 1 kHz: the same code headless (virtual clock) and in the GUI's control process.

Per tick, in order (docs/architecture.md, "One tick"): wait for the tick → the trajectory's benchtop
reference (NaN outside benchtop tests) to the controller and, when there is one, to the rig (the
simulated rig applies the known loads) → read sensors → controller step (mode, haptics and ILC
switched by the trial's timeline) → the participant display's target → write the rig command → one
telemetry row (`app/runtime/row.py`, in the order of `app/recording/schema.py`) and any records.
The soft ramp out starts `ramp_s` before the planned end, so a completed trial holds exactly
`duration_s · 1000` ticks. Before the first tick a rig that needs arming (`Backend.requires_arming`)
is read with its drives disabled and checked (app/devices/arming.py): `ArmingRefused` then stops the
trial before its TrialStart, with nothing moved and nothing recorded.
"""

from __future__ import annotations

from contextlib import nullcontext
from dataclasses import dataclass

from app.core.controller import Controller
from app.core.params import Fit
from app.core.vocabulary import TrialStatus, XAxis
from app.devices.arming import pre_trial_check
from app.devices.backend import Backend
from app.devices.errors import RigFault
from app.protocol.spec import TrialSpec
from app.recording.schema import ROW_FIELDS
from app.runtime.gc_pause import collector_paused
from app.runtime.row import build_row
from app.runtime.stream import (
    HeelStrike,
    IlcOn,
    Progress,
    Safety,
    Subscriber,
    TrialEnd,
    drop_row,
    trial_start,
)

__all__ = ["ROW_FIELDS", "StopRequest", "TrialResult", "run_trial"]


class StopRequest:
    """Set from outside the loop (signal handler, GUI command); polled once per tick."""

    def __init__(self) -> None:
        self.reason: str | None = None
        self.estop = False
        self.interrupted = False

    def abort(self, reason: str) -> None:
        if self.reason is None:
            self.reason = reason

    def emergency_stop(self, reason: str = "E-STOP pressed") -> None:
        self.estop = True
        self.abort(reason)

    def interrupt(self, reason: str) -> None:
        """The trial cannot finish (e.g. the other process died): ends as `interrupted`."""
        self.interrupted = True
        self.abort(reason)

    @property
    def requested(self) -> bool:
        return self.reason is not None


@dataclass(frozen=True)
class TrialResult:
    status: str
    """`app.core.vocabulary.TrialStatus`: completed, aborted or interrupted."""
    reason: str
    duration_s: float
    late_ticks: int
    n_ticks: int


def run_trial(index: int, spec: TrialSpec, backend: Backend, fit: Fit, sink: Subscriber, clock,
              stop: StopRequest, late_trips_watchdog: bool = False, late_tick_s: float = 0.001,
              pause_gc: bool = True) -> TrialResult:
    """Run `spec` on `backend` until it completes, is aborted (stop request, watchdog) or E-STOPped.

    `pause_gc`: hold the cyclic garbage collector off for the trial (`gc_pause.py`); off when the
    loop shares its process with a GUI thread that makes cycles of its own."""
    with collector_paused() if pause_gc else nullcontext():
        return _run_trial(index, spec, backend, fit, sink, clock, stop, late_trips_watchdog, late_tick_s)


def _run_trial(index: int, spec: TrialSpec, backend: Backend, fit: Fit, sink: Subscriber, clock,
               stop: StopRequest, late_trips_watchdog: bool, late_tick_s: float) -> TrialResult:
    device, gains = spec.device, spec.gains
    ctrl = Controller(device, gains, fit, mode=spec.mode)
    ctrl.set_haptics(spec.haptics)
    backend.set_condition(spec.posture, spec.mode)
    if getattr(backend, "requires_arming", False):  # drives still disabled: ArmingRefused before anything moves
        pre_trial_check(backend, device, spec.posture, getattr(getattr(backend, "rig", None), "name", ""))
    dt = device.dt_s
    n_planned = int(round(spec.duration_s / dt))
    ramp_out_at = max(0, n_planned - int(round(gains.ramp_s / dt)) - 1)
    ilc_at = spec.ilc_on_at_s
    ilc_tick = int(round(ilc_at / dt)) if ilc_at is not None else -1
    traj = spec.trajectory
    target = traj.target_sampler()  # native samplers (app/protocol/interp.py): a C call per tick
    reference = traj.reference_sampler()
    window_s = traj.window_s
    on_time, on_gait = spec.x_axis == XAxis.TIME, spec.x_axis == XAxis.GAIT
    record = sink.record
    read, write, show = backend.read, backend.write, backend.show_target
    set_rig_reference, rig_measured = backend.set_benchtop_reference, backend.benchtop_measured
    nan = float("nan")

    start = trial_start(index, spec)
    record(start)
    row = sink.rows_for(start) or drop_row
    clock.start()
    ctrl.start(0.0)
    status: str = TrialStatus.COMPLETED
    reason = ""
    late_ticks = 0
    stopping = False
    estopped = False
    k = 0
    t = 0.0
    while True:
        t = k * dt
        late = clock.wait_until(t)
        if late > late_tick_s:
            late_ticks += 1
            if late_trips_watchdog:
                ctrl.report_lateness(late)
        if stop.reason is not None and not stopping:
            stopping = True
            status = TrialStatus.INTERRUPTED if stop.interrupted else TrialStatus.ABORTED
            reason = stop.reason
            if stop.estop:
                ctrl.estop(t, stop.reason)
            else:
                ctrl.stop(t, stop.reason)
        elif k == ramp_out_at and not stopping:
            stopping = True
            ctrl.stop(t, "end of trial")
        elif stop.estop and not estopped:  # E-STOP during a ramp out (after an abort): safe state now
            ctrl.estop(t, "E-STOP pressed during the ramp out")
        estopped = stop.estop
        if k == ilc_tick:
            ctrl.set_ilc(True)
            record(IlcOn(index, t))
        ref = reference.at(t)
        ctrl.set_reference(ref)
        has_reference = ref == ref  # NaN: no benchtop reference this tick
        if has_reference:
            set_rig_reference(ref)
        try:
            s = read()
        except RigFault as fault:  # the rig stops the trial (hardware E-STOP, link lost...): safe state now
            s = fault.sample
            ctrl.estop(t, fault.reason)
            if not stopping:
                stopping = True
                status, reason = fault.status, fault.reason
        meas = rig_measured() if has_reference else nan
        out = ctrl.step(t, s)  # a native call when compiled (a bound method in a local is not)
        if on_time:  # the target is a function of time; the display wraps it every window
            x = t % window_s
            wrist_target = target.at(t)
        else:
            x = out.gait_phase_pct if on_gait else out.stance_phase_pct
            wrist_target = target.at(x)
        show(wrist_target)
        command = out.command
        write(command)
        row(build_row(t, s, out, command, wrist_target, x, late, ref, meas))
        if out.heel_strike:
            record(HeelStrike(index, t, ctrl.gait.stride_s))
        if ctrl.safety.events:
            for ev in ctrl.drain_events():
                record(Safety(index, ev.t_s, ev.kind, ev.detail))
                if ev.kind.startswith("watchdog") and not stopping:
                    stopping = True
                    status, reason = TrialStatus.ABORTED, f"safety: {ev.detail}"
        k += 1
        if k % 1000 == 0:
            record(Progress(index, k * dt, spec.duration_s))
        if stopping and ctrl.finished:
            break
        if k >= n_planned and not stopping:  # ramp shorter than a tick: end exactly on time
            break
    duration = k * dt
    record(TrialEnd(index, spec, status, reason, duration, late_ticks, k))
    return TrialResult(status, reason, duration, late_ticks, k)
