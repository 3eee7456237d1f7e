"""The Backend interface: the only way the runtime touches a rig, simulated or real."""

from __future__ import annotations

import math
from abc import ABC, abstractmethod

from app.core.samples import RigCommand, SensorSample
from app.core.vocabulary import Posture

POSTURES: tuple[str, ...] = tuple(str(p) for p in Posture)


class Backend(ABC):
    """A rig: open it, then per tick read one sensor sample and write one rig command, then close.

    The simulated backend advances its physics by one tick in `write`; a hardware backend's time
    advances by itself. `show_target` is what the participant's screen shows this tick: the simulated
    participant follows it, a hardware backend ignores it (the GUI draws it).
    """

    requires_arming: bool = False
    """True for a rig whose file says `arming: required`: before each trial the runner reads it with the
    drives disabled and checks the sensors (app/devices/arming.py) before any command enables them."""

    @abstractmethod
    def open(self) -> None: ...

    @abstractmethod
    def set_condition(self, posture: str, mode: str) -> None:
        """Set what the rig is doing for the next trial (posture: `app.core.vocabulary.Posture`, control mode)."""

    @abstractmethod
    def read(self) -> SensorSample: ...

    @abstractmethod
    def write(self, command: RigCommand) -> None: ...

    def show_target(self, wrist_target_deg: float) -> None:  # noqa: B027 - optional hook
        """The participant display's target this tick (only the simulated participant uses it)."""

    def set_benchtop_reference(self, value: float) -> None:  # noqa: B027 - optional hook
        """A benchtop test's reference this tick (app/core/benchtop.py; paper Sec. IV). The simulated
        rig applies what the test prescribes (a known torque, a hanging mass); on hardware the
        experimenter does, following the protocol, and the backend ignores it."""

    def benchtop_measured(self) -> float:
        """The benchtop rig's independent measurement now (the F/T sensor's torque, the known applied
        torque); NaN when the rig has none."""
        return math.nan

    @abstractmethod
    def close(self) -> None: ...
