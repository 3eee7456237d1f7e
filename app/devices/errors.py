"""What a hardware backend raises: at connect (`HandshakeError`) and from `read()` when the rig itself
stops the trial (`RigFault`: the trial loop puts the controller in the safe state in the same tick and
ends the trial with the fault's status and reason; app/runtime/trial.py)."""

from __future__ import annotations

from app.core.samples import SensorSample
from app.core.vocabulary import TrialStatus


class HandshakeError(Exception):
    """The target did not answer, or answered with another protocol version or rig identity: nothing
    moved. The message says what to fix."""


class RigFault(Exception):
    """The rig stopped the trial this tick. `sample` is the sample the controller steps with (its
    command is the safe state's); `status` is the trial's end status."""

    status: str = TrialStatus.ABORTED

    def __init__(self, reason: str, sample: SensorSample) -> None:
        super().__init__(reason)
        self.reason = reason
        self.sample = sample


class HardwareEstop(RigFault):
    """The hardware E-stop is pressed (the target's status bit)."""


class AmplifierFault(RigFault):
    """A drive or the wrist amplifier reports a fault."""


class TargetWatchdog(RigFault):
    """The target's own watchdog disabled the drives (it got no command for its period)."""


class LinkLost(RigFault):
    """No sensor packet for `link_timeout_ms`: the trial cannot finish; it ends `interrupted`."""

    status: str = TrialStatus.INTERRUPTED
