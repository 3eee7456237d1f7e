"""`EStopLatch`: an E-STOP holds until the experimenter re-arms, whatever link carries the commands.

Wraps any `ControlLink`: after an `EStop` is sent, `StartTrial` raises `EStopLatched` (nothing is
sent, nothing moves) until a `Rearm` is sent; `Rearm` itself never reaches the control process
(whose rig holds its safe state between trials). Everything else (poll, alive, the links' own extras
such as `pid`, `speed`, `kill`) goes straight to the wrapped link.
"""

from __future__ import annotations

import numpy as np

from app.runtime.control.api import Abort, ControlLink, ControlStatus, EStop, Quit, Rearm, StartTrial
from app.runtime.stream import Record


class EStopLatched(RuntimeError):
    """A trial was started while the E-STOP latch is set."""


class EStopLatch(ControlLink):
    def __init__(self, link: ControlLink) -> None:
        self.inner = link
        self.latched = False
        self.estop_reason = ""

    def start(self) -> ControlStatus:
        return self.inner.start()

    def send(self, command: StartTrial | Abort | EStop | Quit | Rearm) -> None:
        if isinstance(command, Rearm):
            self.latched = False
            return
        if isinstance(command, StartTrial) and self.latched:
            raise EStopLatched(f"E-STOP latched ({self.estop_reason}); re-arm before starting a trial")
        if isinstance(command, EStop):
            self.latched, self.estop_reason = True, command.reason
        self.inner.send(command)

    def poll(self) -> list[Record | np.ndarray]:
        return self.inner.poll()

    def alive(self) -> bool:
        return self.inner.alive()

    def close(self) -> None:
        self.inner.close()

    def __getattr__(self, name: str):
        return getattr(self.inner, name)

    def __setattr__(self, name: str, value) -> None:
        if name in ("inner", "latched", "estop_reason"):
            object.__setattr__(self, name, value)
        else:
            setattr(self.inner, name, value)
