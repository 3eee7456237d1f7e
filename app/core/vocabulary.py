"""The words of the protocol, the run and the recording, defined once: modes, postures, x axes, statuses.

Each is a `StrEnum`: a member *is* its string (`Mode.POSITION == "position"`), so YAML, HDF5
attributes and JSON carry the plain words and read back as members with `Mode(text)`.
"""

from __future__ import annotations

from enum import StrEnum


class Mode(StrEnum):
    """A trial's control mode: one of the paper's two control schemes, or a benchtop test (Sec. IV)."""

    POSITION = "position"
    """Position control with torque feedback (Sec. III-A, Eq. 1-2)."""
    TORQUE = "torque"
    """Torque control with a virtual spring (Sec. III-B, Eq. 3-5)."""
    ANKLE_TORQUE_RESPONSE = "ankle_torque_response"
    ANKLE_POSITION_RESPONSE = "ankle_position_response"
    WRIST_TORQUE_RESPONSE = "wrist_torque_response"
    WRIST_STATIC_TORQUE = "wrist_static_torque"
    ANKLE_TORQUE_ACCURACY = "ankle_torque_accuracy"


WALKING_MODES: tuple[Mode, ...] = (Mode.POSITION, Mode.TORQUE)
"""The modes a participant drives with the wrist (seated, standing and walking trials)."""
BENCHTOP_MODES: tuple[Mode, ...] = (Mode.ANKLE_TORQUE_RESPONSE, Mode.ANKLE_POSITION_RESPONSE,
                                    Mode.WRIST_TORQUE_RESPONSE, Mode.WRIST_STATIC_TORQUE,
                                    Mode.ANKLE_TORQUE_ACCURACY)
"""Every benchtop test, in the order of the paper's Sec. IV."""


class Posture(StrEnum):
    """What the participant (or the bench) is doing during a trial."""

    SEATED = "seated"
    STANDING = "standing"
    WALKING = "walking"
    BENCHTOP = "benchtop"


class XAxis(StrEnum):
    """The participant screen's horizontal axis."""

    GAIT = "gait"
    """Percent gait cycle, restarting at each heel strike."""
    STANCE = "stance"
    """Percent stance, restarting at each heel strike."""
    TIME = "time"
    """Seconds within a window (seated/standing sine training, benchtop tests)."""


class BlockKind(StrEnum):
    TRAINING = "training"
    TESTING = "testing"
    BENCHTOP = "benchtop"


class TrialStatus(StrEnum):
    """How a trial ended (`RUNNING` while it is being recorded)."""

    COMPLETED = "completed"
    ABORTED = "aborted"
    """Stopped before its end: the experimenter, a signal or a safety trip; the reason says which."""
    INTERRUPTED = "interrupted"
    """Could not finish: the control process or the writer died; re-run it."""
    RUNNING = "running"


FINAL_TRIAL_STATUSES: tuple[TrialStatus, ...] = (TrialStatus.COMPLETED, TrialStatus.ABORTED,
                                                 TrialStatus.INTERRUPTED)
SESSION_STATUSES: tuple[TrialStatus, ...] = (TrialStatus.RUNNING, *FINAL_TRIAL_STATUSES)
"""A session's status is its first unfinished trial's (or `completed`, or `running` while it runs)."""
