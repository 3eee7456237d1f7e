"""The control process: the 1 kHz loop in its own spawned interpreter (docs/architecture.md, "Processes").

Started by `control_client.ProcessControl` with the `spawn` start method; `control_main` is its entry
point. It owns the backend and runs `app.runtime.trial.run_trial` — the same trial code as headless
runs — on a `RealTimeClock`, at SCHED_FIFO (on the pinned core `ControlConfig.pin_cpu`) when the OS
allows it, at speed 1 only (a SCHED_FIFO loop paced faster than real time would take a whole core
and trip the kernel's RT throttling); faster runs sleep without spinning.
On a pinned core a `realtime.CoreKeeper` (SCHED_IDLE) keeps the vCPU awake during trials and the
GUI moves its threads off the core (`realtime.keep_off_cpu`; README "Benchmarks" has the figures).

Channels (all created by the client):
- commands in: a pipe of `StartTrial | Abort | EStop | Quit`; the client bumps `LINK[CMD_SENT]` after
  each send, so the loop notices a command with one shared-memory read per tick and acts on it in the
  same tick (an E-STOP reaches the safe state within one tick of arriving);
- telemetry out: one row per tick into the shared-memory `TelemetryRing`;
- records out: a pipe of `(stamp, record)` where `stamp` is the ring's row count when the record was
  emitted (the client interleaves rows and records with it). Each message is one non-blocking write
  under PIPE_BUF (atomic: a killed process never leaves half a message); a full pipe parks the
  message in a backlog instead of blocking the loop. `LINK[REC_SENT]` counts messages emitted;
  TrialStart/TrialEnd travel without their spec (the client has it);
- the GUI's death: every tick the loop checks the GUI's pulse (`lifeline.GuiWatch`: a GUI thread
  stamps `LINK[PULSE]` every 2 ms; a stale one makes the loop ask /proc whether the GUI is exiting)
  and E-STOPs the trial in that tick; the kernel's `GUI_DEATH_SIGNAL` (PR_SET_PDEATHSIG) is the
  backstop (it comes only once the dead GUI's memory is freed); bench/gui_death.py measures both;
- heartbeats: every 10 ticks the loop stamps `LINK[CTRL_BEAT]` (time.monotonic) and E-STOPs the same
  way if its parent pid changed or `LINK[GUI_BEAT]` is older than `heartbeat_timeout_s` (a hung GUI).

SIGINT is ignored (Ctrl+C reaches the whole process group; the GUI decides); SIGTERM, SIGHUP, SIGQUIT
and SIGUSR1/2 E-STOP the running trial and exit.
"""

from __future__ import annotations

from app.compiled import use_fresh_build

use_fresh_build()  # an entry point (the spawned process imports this module first): before the hot path

import dataclasses
import math
import os
import signal
import sys
import time
import traceback

import app.compiled
from app.core.params import DeviceParams
from app.core.vocabulary import TrialStatus
from app.devices.arming import ArmingRefused
from app.runtime.clock import VirtualClock
from app.runtime.control import records_out
from app.runtime.control.api import Abort, ControlConfig, ControlStatus, EStop, Quit, StartTrial
from app.runtime.control.lifeline import GUI_DEATH_SIGNAL, GuiWatch, arm_parent_death_signal, save_trace
from app.runtime.control.realtime import (
    CoreKeeper,
    PriorityResult,
    RealTimeClock,
    TickTrace,
    apply_realtime_priority,
)
from app.runtime.control.records_out import MAX_MESSAGE_BYTES, RecordOut, encode  # noqa: F401 - re-exported
from app.runtime.control.rig_link import ArmingFailed, LinkStats, build_backend, link_status
from app.runtime.control.ring import TelemetryRing
from app.runtime.stream import Record, RowWriter, Safety, TrialEnd, TrialStart, trial_start
from app.runtime.trial import StopRequest, run_trial

# slots of the shared float64 link block (multiprocessing RawArray)
GUI_BEAT, CTRL_BEAT, CMD_SENT, REC_SENT, STATE, TRIAL_WALL0 = range(6)  # 6: lifeline.PULSE
assert REC_SENT == records_out.REC_SENT
LINK_SLOTS = 8
IDLE, RUNNING, EXITING = 1.0, 2.0, 3.0
CHECK_EVERY_TICKS = 10
"""Heartbeats are stamped and checked every this many ticks (10 ms at real time)."""
EXIT_OK, EXIT_ERROR, EXIT_GUI_LOST = 0, 1, 3


class LinkSink:
    """The loop's `Subscriber`: rows into the ring, records (stamped with the row count) into the pipe."""

    def __init__(self, ring: TelemetryRing, out: RecordOut) -> None:
        self.ring = ring
        self.out = out
        self.trial_started = False
        self.link_stats = None
        """A hardware backend's `link_stats` (its figures go out just before each TrialEnd)."""

    def rows_for(self, start: TrialStart) -> RowWriter:
        return self.ring.push

    def record(self, rec: Record) -> None:
        if isinstance(rec, TrialStart):
            self.trial_started = True
        if isinstance(rec, TrialEnd) and self.link_stats is not None:
            self.out.send(self.ring.pushed, LinkStats(rec.index, self.link_stats()))
        if isinstance(rec, TrialStart | TrialEnd):
            rec = dataclasses.replace(rec, spec=None)
        self.out.send(self.ring.pushed, rec)


class ControlProcess:
    """The state of one control process: idle between trials, running `run_trial` during one."""

    def __init__(self, config: ControlConfig, device: DeviceParams | None, commands, records_fd: int,
                 ring_name: str, link, gui_pid: int) -> None:
        self.config = config
        self.device = device
        self.commands = commands
        self.link = link
        self.gui_pid = gui_pid
        self.ring = TelemetryRing.attach(ring_name)
        self.watch = GuiWatch(link, gui_pid)
        self.out = RecordOut(records_fd, self.ring, link)
        self.sink = LinkSink(self.ring, self.out)
        self.backend = None
        self.stop: StopRequest | None = None
        self.n_cmd = 0
        self.quit = False
        self.exit_code = EXIT_OK
        self.gui_lost: str | None = None
        self.keeper: CoreKeeper | None = None
        self._index = -1
        self._dt = 0.001
        self._checks = 0
        speed = config.speed
        if math.isinf(speed):
            self.rt = VirtualClock()
        else:  # spin the last 0.3 ms at real time; faster runs sleep only (no core burnt spinning)
            self.rt = RealTimeClock(speed, spin_s=0.0003 if speed == 1.0 else 0.0)
        self.clock = _LoopClock(self)

    # ------------------------------------------------------------------ lifetime
    def run(self) -> int:
        cfg = self.config
        if cfg.realtime_priority and cfg.speed == 1.0:
            pr = apply_realtime_priority(cpu=cfg.pin_cpu)
        elif cfg.realtime_priority:  # a simulated rig faster than real time: not a real-time loop
            why = f"not real time (speed x{cfg.speed:g}); SCHED_FIFO is asked for at speed 1 only"
            pr = PriorityResult(f"none: {why}", f"none: {why}")
        else:
            pr = PriorityResult("none: not asked (realtime_priority=False)", "none: not asked")
        if not pr.granted:
            print(f"teleop control: warning: running without real-time priority ({pr.scheduler})", file=sys.stderr)
        keeper = "none: not asked (keep_core_awake=False)"
        if cfg.keep_core_awake:
            if pr.granted and pr.affinity.startswith("cpu "):
                self.keeper = CoreKeeper(int(pr.affinity.split()[1]))
                keeper = self.keeper.start()
                if keeper.startswith("none"):
                    self.keeper = None
            else:
                keeper = "none: the loop has no real-time priority and pinned core"
        self.link[CTRL_BEAT] = time.monotonic()
        rig, rig_error = ("", "", False), ""
        if cfg.rig:  # a rig file: its backend built and connected (handshake) before any trial
            try:
                self.backend, *rig = build_backend(cfg, self.device)
            except Exception as exc:  # noqa: BLE001 - reported to the GUI, which refuses to start
                rig_error = str(exc)
            self._hardware_paced()
        self.out.send(0, ControlStatus(pr.scheduler, os.getpid(), affinity=pr.affinity, clock=self.rt.name,
                                       core_keeper=keeper, hot_path=app.compiled.STATUS[1], rig=rig[0],
                                       rig_arming=rig[1], rig_link=rig[2], rig_error=rig_error))
        self._link_status()
        self.link[STATE] = IDLE
        try:
            while not self.quit:
                self._idle_tick()
        finally:
            self._shutdown()
        return self.exit_code

    def _idle_tick(self) -> None:
        self.link[CTRL_BEAT] = time.monotonic()
        self.out.flush()
        if os.getppid() != self.gui_pid:
            self._gui_gone("the GUI process died (parent pid changed)")
            return
        if self.commands.poll(0.01):
            try:
                cmd = self.commands.recv()
            except (EOFError, OSError):
                self._gui_gone("the GUI closed the command pipe")
                return
            self.n_cmd += 1
            self._handle_idle(cmd)

    def _handle_idle(self, cmd) -> None:
        if isinstance(cmd, StartTrial):
            self._run(cmd)
        elif isinstance(cmd, Quit):
            self.quit = True
        # Abort / E-STOP with no trial running: nothing moves, nothing to do

    def _gui_gone(self, why: str) -> None:
        self.gui_lost, self.quit, self.exit_code = why, True, EXIT_GUI_LOST
        print(f"teleop control: {why}; holding the safe state and exiting", file=sys.stderr)

    def lose_gui(self, why: str) -> None:
        """The GUI died or hangs: E-STOP the running trial (safe from this tick), then exit."""
        if self.gui_lost is None:
            if self.stop is not None:
                self.stop.interrupt(why)
                self.stop.emergency_stop(why)
            self._gui_gone(why)

    def on_gui_death(self, signum, frame) -> None:  # noqa: ARG002
        """The kernel's parent-death signal (`arm_parent_death_signal`): the GUI process died, E-STOP now.
        Also sent when only the GUI thread that spawned us exits: `getppid` unchanged, nothing happens."""
        if os.getppid() != self.gui_pid:
            self.lose_gui("the GUI process died (kernel parent-death signal)")

    def on_sigterm(self, signum, frame) -> None:  # noqa: ARG002
        why = f"the control process was terminated ({signal.Signals(signum).name})"
        if self.stop is not None:
            self.stop.interrupt(why)
            self.stop.emergency_stop(why)
        self.quit = True

    def _shutdown(self) -> None:
        self.link[STATE] = EXITING
        if self.keeper is not None:
            self.keeper.close()
        if self.backend is not None:
            self.backend.close()  # the rig's passive hold
        self.watch.close()
        if os.getppid() == self.gui_pid:  # someone may read: deliver the last records (bounded wait)
            deadline = time.monotonic() + 2.0
            while not self.out.flush() and time.monotonic() < deadline:
                time.sleep(0.005)
        self.ring.close()

    # ------------------------------------------------------------------ one trial
    def _run(self, cmd: StartTrial) -> None:
        dt = cmd.spec.device.dt_s
        self.stop = StopRequest()
        self._index = cmd.index
        self._dt = dt
        self.sink.trial_started = False
        trace_dir = os.environ.get("TELEOP_TICK_TRACE")
        if trace_dir and isinstance(self.rt, RealTimeClock):
            self.rt.trace = TickTrace(int(round(cmd.spec.duration_s / dt)) + 10_000)
        try:
            if self.backend is None:
                self.backend = build_backend(self.config, self.device or cmd.spec.device)[0]
                self._hardware_paced()
            self.link[STATE] = RUNNING
            if self.keeper is not None:
                self.keeper.resume()
            run_trial(cmd.index, cmd.spec, self.backend, self.config.fit, self.sink, self.clock, self.stop,
                      late_trips_watchdog=self.config.backend != "sim")
        except ArmingRefused as exc:  # the pre-trial check failed: nothing moved, no trial; the GUI says why
            self.sink.record(ArmingFailed(cmd.index, str(exc)))
        except Exception as exc:  # the loop crashed: report, hold, exit (a broken loop drives no rig)
            traceback.print_exc()
            detail = f"control process error: {type(exc).__name__}: {exc}"
            ticks = getattr(self.rt, "ticks", 0) if self.sink.trial_started else 0
            if not self.sink.trial_started:
                self.sink.record(trial_start(cmd.index, cmd.spec))
            self.sink.record(Safety(cmd.index, ticks * dt, "control_error", detail))
            late = getattr(self.rt, "late_ticks", 0) if ticks else 0
            self.sink.record(TrialEnd(cmd.index, cmd.spec, TrialStatus.INTERRUPTED, detail, ticks * dt, late, ticks))
            self.exit_code = EXIT_ERROR
            self.quit = True
        finally:
            if self.keeper is not None:
                self.keeper.pause()
            self.stop = None
            self.link[STATE] = IDLE
            self._link_status()
            if trace_dir and getattr(self.rt, "trace", None) is not None:
                save_trace(self.rt.trace, os.path.join(trace_dir, f"tick_trace_{cmd.index}.npz"))
                self.rt.trace = None

    def take_commands(self) -> None:
        """Commands that arrived during a trial (called from the loop's clock, same tick)."""
        stop = self.stop
        while self.commands.poll(0):
            try:
                cmd = self.commands.recv()
            except (EOFError, OSError):
                break
            self.n_cmd += 1
            if isinstance(cmd, Abort):
                stop.abort(cmd.reason)
            elif isinstance(cmd, EStop):
                stop.emergency_stop(cmd.reason)
            elif isinstance(cmd, Quit):
                stop.abort("the GUI closed the control link during the trial")
                self.quit = True
            elif isinstance(cmd, StartTrial):
                t_s = getattr(self.rt, "ticks", 0) * self._dt
                self.sink.record(Safety(self._index, t_s, "command_ignored",
                                        f"StartTrial {cmd.index} ignored: trial {self._index} is running"))

    def _hardware_paced(self) -> None:
        """A hardware target paces the loop (`read` blocks for its packet): no second clock on top."""
        stats = getattr(self.backend, "link_stats", None)
        self.sink.link_stats = stats
        if stats is not None and not isinstance(self.rt, VirtualClock):
            self.rt = VirtualClock()
            self.clock = _LoopClock(self)

    def _link_status(self) -> None:
        """The hardware link's state (up, round trip, losses, drives, E-stop) to the GUI, if there is one."""
        status = link_status(self.backend, self._index)
        if status is not None:
            self.sink.record(status)

    def check_gui(self) -> None:
        """Every CHECK_EVERY_TICKS ticks: stamp our heartbeat, look for a dead or hung GUI; every 100 ms
        the link's state."""
        now = time.monotonic()
        link = self.link
        link[CTRL_BEAT] = now
        self._checks += 1
        if self._checks >= 10:
            self._checks = 0
            self._link_status()
        if self.out.backlog:
            self.out.flush()
        why = None
        if os.getppid() != self.gui_pid:
            why = "the GUI process died (parent pid changed)"
        elif now - link[GUI_BEAT] > self.config.heartbeat_timeout_s:
            why = f"the GUI heartbeat stopped ({now - link[GUI_BEAT]:.2f} s without a beat)"
        if why is not None:
            self.lose_gui(why)


class _LoopClock:
    """The real-time clock plus the control process's per-tick duties (commands, heartbeats)."""

    def __init__(self, proc: ControlProcess) -> None:
        self._proc = proc
        self._rt = proc.rt
        self._link = proc.link
        self.name = proc.rt.name
        self._k = 0

    def start(self) -> None:
        self._rt.start()
        self._k = 0
        # trial time 0 on time.perf_counter (CLOCK_MONOTONIC): lets a benchmark line up late ticks
        # with what else happened on the machine (bench/gui_loop.py --trace)
        self._link[TRIAL_WALL0] = getattr(self._rt, "_wall0", 0.0)

    def wait_until(self, t_s: float) -> float:
        late = self._rt.wait_until(t_s)
        proc = self._proc
        if self._link[CMD_SENT] != proc.n_cmd:
            proc.take_commands()
        why = proc.watch.check(time.monotonic())
        if why is not None:
            proc.lose_gui(why)
        self._k += 1
        if self._k >= CHECK_EVERY_TICKS:
            self._k = 0
            proc.check_gui()
        return late


def control_main(config: ControlConfig, device: DeviceParams | None, commands, records, ring_name: str,
                 link, gui_pid: int) -> None:
    """Entry point of the spawned control process (arguments from `ProcessControl.start`)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    import app.devices.sim.backend  # noqa: F401 - import before the first trial, not during it

    records_fd = records.fileno()
    proc = ControlProcess(config, device, commands, records_fd, ring_name, link, gui_pid)
    for sig in (signal.SIGTERM, signal.SIGHUP, signal.SIGQUIT, signal.SIGUSR1, signal.SIGUSR2):
        signal.signal(sig, proc.on_sigterm)  # never killed mid-trial without the safe state
    signal.signal(GUI_DEATH_SIGNAL, proc.on_gui_death)
    arm_parent_death_signal()  # then check: the GUI may have died before the signal was armed
    if os.getppid() != gui_pid:
        proc._gui_gone("the GUI process died before the control process started")  # noqa: SLF001
    code = proc.run()
    records.close()
    sys.exit(code)
