"""The contract between the GUI process and the control process (docs/architecture.md, "Processes").

The GUI sends plain-data commands; the control process owns the backend, the controller and the trial
timeline, and sends back the record stream (`app.runtime.stream` records: TrialStart, IlcOn,
HeelStrike, Safety, Progress, TrialEnd) plus one telemetry row per tick (`app.recording.schema.ROW_FIELDS`
order) through a shared-memory ring. `poll()` returns what arrived since the last call as one list in
stream order — records and blocks of rows interleaved exactly as the loop emitted them (each record is
stamped with the ring's row count when it was emitted) — so feeding it to a `Subscriber` (the
recorder) gives the same result as the headless run: every tick between its TrialStart and TrialEnd.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass

import numpy as np

from app.core.params import Fit
from app.protocol.spec import TrialSpec
from app.runtime.stream import Record


# ---------------------------------------------------------------- commands (GUI -> control process)
@dataclass(frozen=True)
class StartTrial:
    index: int
    spec: TrialSpec


@dataclass(frozen=True)
class Abort:
    reason: str


@dataclass(frozen=True)
class EStop:
    reason: str = "E-STOP pressed"


@dataclass(frozen=True)
class Rearm:
    """After an E-STOP: the experimenter confirmed the rig may move again (`latch.EStopLatch`)."""


@dataclass(frozen=True)
class Quit:
    pass


@dataclass(frozen=True)
class ControlConfig:
    """What the control process needs to build its rig."""

    backend: str = "sim"
    rig: str = ""
    """A rig file (`--rig`): its backend, connected when the control process starts; empty: `backend`."""
    seed: int = 0
    fit: Fit = Fit()
    speed: float = 1.0
    """Pace of a simulated rig as a multiple of real time (1.0 = real time)."""
    realtime_priority: bool = True
    """Ask for SCHED_FIFO and a pinned core (refusal is a warning, not an error)."""
    heartbeat_timeout_s: float = 2.0
    """If the GUI's heartbeat stops for this long (a hung GUI), the loop E-STOPs (wrist torque 0 in the
    same tick), marks the trial interrupted and exits. A dead GUI is caught sooner, by its pulse and /proc
    (`lifeline.GuiWatch`, every tick) or the kernel's parent-death signal. 2 s: a loaded GUI can stall
    for 0.5 s."""
    pin_cpu: int | None = -1
    """With real-time priority: the CPU the loop is pinned to (−1: the last allowed CPU; None: not
    pinned). Added by the control process helper."""
    keep_core_awake: bool = True
    """With real-time priority and a pinned core: run `realtime.CoreKeeper` on the loop's core during
    trials, so the virtual CPU never halts between ticks (the host then wakes it late)."""
    gui_off_loop_cpu: bool = True
    """When the loop got a pinned core: move every thread of the GUI process (Qt, the recorder) to the
    other cores, so no GUI system call runs on the loop's core (this kernel does not preempt one)."""


@dataclass(frozen=True)
class ControlStatus:
    """Extra, low-rate facts from the control process (sent as records too)."""

    realtime_priority: str
    """`SCHED_FIFO` or `none: <reason>`, recorded in the session file."""
    pid: int
    affinity: str = ""
    """`cpu N` (the loop's pinned core) or `none: <reason>` (added by the control process helper)."""
    clock: str = ""
    """The loop's clock: `realtime`, `realtime xF` (simulated rig at F × real time) or `virtual`."""
    core_keeper: str = ""
    """`cpu N at SCHED_IDLE` (the loop's core is kept busy during trials) or `none: <reason>`."""
    hot_path: str = ""
    """Which build of the 1 kHz path the loop runs (`app.compiled.STATUS`), recorded in the file."""
    rig: str = ""
    """The rig file's rig the control process built (its name); empty without a rig file."""
    rig_arming: str = ""
    """Its `arming` (`required`: the GUI's *Enable drives* step)."""
    rig_link: bool = False
    """Whether it has a hardware link (the GUI's link panel)."""
    rig_error: str = ""
    """Why the rig could not be built or connected (the GUI then refuses to open the session)."""


class ControlLink(ABC):
    """What the GUI holds: send commands, poll records and rows, know whether the other side lives."""

    @abstractmethod
    def start(self) -> ControlStatus: ...

    @abstractmethod
    def send(self, command: StartTrial | Abort | EStop | Quit) -> None: ...

    @abstractmethod
    def poll(self) -> list[Record | np.ndarray]:
        """Since the last call, in stream order: records, and row blocks as (n, len(ROW_FIELDS)) arrays."""

    @abstractmethod
    def alive(self) -> bool:
        """False within 1 s of the control process dying (then the running trial is `interrupted`)."""

    @abstractmethod
    def close(self) -> None: ...
