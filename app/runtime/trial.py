"""One trial at 1 kHz: the same code headless (virtual clock) and in the GUI's control process.

Per tick, in order (DESIGN.md §3): wait for the tick → read sensors → controller step (mode, haptics
and ILC switched by the trial's timeline) → the participant display's target → write commands → one
telemetry row and any records. A benchtop test (paper Sec. IV) has no participant: its trajectory's
reference goes to the controller (`set_reference`) and to the rig (`set_benchtop_reference`: the
simulated rig applies known loads) before the step, and the row ends with the reference and the rig's
independent measurement (`benchtop_measured`); both are NaN in every other trial. The soft ramp out
starts `ramp_s` before the planned end, so a completed trial holds exactly `duration_s · 1000` ticks.
"""

from __future__ import annotations

from collections.abc import Callable
from contextlib import nullcontext
from dataclasses import dataclass

from app.core.controller import Controller
from app.core.params import Fit
from app.devices.backend import Backend
from app.devices.errors import RigFault
from app.protocol.interp import periodic_interp
from app.protocol.spec import TableTrajectory, TrialSpec
from app.recording.records import ROW_FIELDS  # noqa: F401 - the row's column order, re-exported
from app.runtime.gc_pause import collector_paused
from app.runtime.stream import HeelStrike, IlcOn, Progress, Safety, Subscriber, TrialEnd, TrialStart

_NAN = float("nan")


def _no_reference(t_s: float) -> float:
    return _NAN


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
    dt = device.dt_s
    n_planned = int(round(spec.duration_s / dt))
    ramp_out_at = max(0, n_planned - int(round(gains.ramp_s / dt)) - 1)
    ilc_at = spec.ilc_on_at_s
    ilc_tick = int(round(ilc_at / dt)) if ilc_at is not None else -1
    traj = spec.trajectory
    target_fn = traj.wrist_target_deg
    # a table trajectory is interpolated here directly (compiled: a C call, not a Python method call)
    table = isinstance(traj, TableTrajectory)
    table_pct: tuple[float, ...] = traj.pct if isinstance(traj, TableTrajectory) else (0.0,)
    table_deg: tuple[float, ...] = traj.wrist_deg if isinstance(traj, TableTrajectory) else (0.0,)
    window_s = getattr(traj, "window_s", 10.0)
    on_time, on_gait = spec.x_axis == "time", spec.x_axis == "gait"
    record = sink.record
    read, write, show = backend.read, backend.write, backend.show_target
    bench_reference = getattr(traj, "reference_at", None)  # benchtop tests only
    bench = bench_reference is not None
    reference_at: Callable[[float], float] = bench_reference if bench_reference is not None else _no_reference
    ref = meas = _NAN
    if bench:
        set_reference, set_rig_reference, measured = (ctrl.set_reference, backend.set_benchtop_reference,
                                                      backend.benchtop_measured)

    record(TrialStart(index, spec))
    row = sink.row  # after TrialStart: a sink may bind its trial's writer there (RecorderSink)
    clock.start()
    ctrl.start(0.0)
    status, reason = "completed", ""
    late_ticks = 0
    stopping = False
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
            status, reason = ("interrupted" if stop.interrupted else "aborted"), stop.reason
            if stop.estop:
                ctrl.estop(t, stop.reason)
            else:
                ctrl.stop(t, stop.reason)
        elif k == ramp_out_at and not stopping:
            stopping = True
            ctrl.stop(t, "end of trial")
        if k == ilc_tick:
            ctrl.set_ilc(True)
            record(IlcOn(index, t))
        if bench:
            ref = reference_at(t)
            set_reference(ref)
            set_rig_reference(ref)
        try:
            s = read()
        except RigFault as fault:  # the rig stops the trial (hardware E-STOP, link lost...): safe state now
            s = fault.sample
            ctrl.estop(t, fault.reason)
            if not stopping:
                stopping = True
                status, reason = fault.status, fault.reason
        if bench:
            meas = measured()
        cmd = ctrl.step(t, s)  # a native call when compiled (a bound method in a local is not)
        if bench:
            x = t % window_s
            target = _NAN
        elif on_time:
            x = t % window_s
            target = target_fn(t)
        else:
            x = cmd.gait_phase_pct if on_gait else cmd.stance_phase_pct
            target = periodic_interp(x, table_pct, table_deg) if table else target_fn(x)
        show(target)
        rig = cmd.command
        write(rig)
        # one flat tuple of floats (compiled, the triples are C structs: no intermediate tuples; the flags
        # as 1.0/0.0, which the recorder turns into numbers a third faster than bools)
        da, dd, dq, dqd, ma, mc = (s.digit_angle_deg, cmd.digit_desired_deg, s.digit_torque_nm,
                                   cmd.digit_torque_desired_nm, s.motor_angle_deg, rig.motor_angle_cmd_deg)
        row((t, s.wrist_angle_deg, target, rig.wrist_torque_cmd_nm, cmd.ankle_angle_deg, cmd.ankle_desired_deg,
             cmd.ankle_torque_nm, cmd.ankle_torque_desired_nm, da[0], da[1], da[2], dd[0], dd[1], dd[2],
             dq[0], dq[1], dq[2], dqd[0], dqd[1], dqd[2], ma[0], ma[1], ma[2], mc[0], mc[1], mc[2],
             cmd.gait_phase_pct, cmd.stance_phase_pct, x, 1.0 if cmd.heel_strike else 0.0,
             1.0 if cmd.in_stance else 0.0, 1.0 if cmd.ilc_on else 0.0, 1.0 if cmd.haptics_on else 0.0,
             1.0 if cmd.safe else 0.0, late, ref, meas))
        if cmd.heel_strike:
            record(HeelStrike(index, t, ctrl.gait.stride_s))
        events = ctrl.safety.events
        if events:
            for ev in ctrl.drain_events():
                record(Safety(index, ev.t_s, ev.kind, ev.detail))
                if ev.kind.startswith("watchdog") and not stopping:
                    stopping = True
                    status, reason = "aborted", f"safety: {ev.detail}"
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
