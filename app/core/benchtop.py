"""Benchtop test modes (paper Sec. IV, Fig. 5): a reference signal replaces the wrist as the input.

Each benchtop test is a controller mode (`vocabulary.Mode`), with its control law in
app/core/laws/benchtop.py. The trial loop calls `Controller.set_reference(value)` every
tick before `step`; what the value means depends on the test (units in `REFERENCE_UNITS`):

| mode | rig (simulated: app/devices/sim/benchtop.py) | reference | control law |
|---|---|---|---|
| `ankle_position_response` | prosthesis held in mid-air | desired ankle angle, deg | position chain, Eq. 1 without learning |
| `ankle_torque_response` | each digit's tip clamped in a rigid frame | desired torque of every digit, N·m | Eq. 4 per digit |
| `ankle_torque_accuracy` | known torques applied at the digits | the known applied torque, N·m (the rig's input) | Eq. 1 holds the neutral pose |
| `wrist_torque_response` | exoskeleton grounded on a 6-axis F/T sensor | wrist torque, N·m | open loop at the wrist |
| `wrist_static_torque` | known masses hanging from the wrist base | the mass, kg, signed by direction (the rig's input) | Eq. 5, the wrist's virtual spring |

The paper ran every benchtop test without iterative learning ("to provide the most conservative
estimate of performance") and without haptics; so do these modes. In the ankle torque test all three
digits get the same reference at once: clamped in the frame the digits do not interact, which is the
same as the paper's one-digit-at-a-time tests. The prosthesis holds its neutral pose (ankle 0°)
during the wrist tests and the wrist gets no torque during the ankle tests. The safety layer limits
every command exactly as in the walking modes.
"""

from __future__ import annotations

from app.core import vocabulary
from app.core.vocabulary import Mode

ANKLE_POSITION_RESPONSE = Mode.ANKLE_POSITION_RESPONSE
ANKLE_TORQUE_RESPONSE = Mode.ANKLE_TORQUE_RESPONSE
ANKLE_TORQUE_ACCURACY = Mode.ANKLE_TORQUE_ACCURACY
WRIST_TORQUE_RESPONSE = Mode.WRIST_TORQUE_RESPONSE
WRIST_STATIC_TORQUE = Mode.WRIST_STATIC_TORQUE

BENCHTOP_MODES: tuple[Mode, ...] = vocabulary.BENCHTOP_MODES
"""Every benchtop test, in the order of the paper's Sec. IV."""
SWEEP_MODES: tuple[Mode, ...] = (ANKLE_TORQUE_RESPONSE, ANKLE_POSITION_RESPONSE, WRIST_TORQUE_RESPONSE)
"""Frequency-response tests: a stepped-sine sweep (`sweep:` trajectory)."""
STEPS_MODES: tuple[Mode, ...] = (WRIST_STATIC_TORQUE, ANKLE_TORQUE_ACCURACY)
"""Static accuracy tests: known loads in steps (`steps:` trajectory)."""

REFERENCE_UNITS: dict[str, str] = {
    ANKLE_POSITION_RESPONSE: "deg",
    ANKLE_TORQUE_RESPONSE: "N·m",
    ANKLE_TORQUE_ACCURACY: "N·m",
    WRIST_TORQUE_RESPONSE: "N·m",
    WRIST_STATIC_TORQUE: "kg",
}
"""Units of each test's reference (amplitudes and offsets of sweeps, values of steps)."""

REFERENCE_MEANING: dict[str, str] = {
    ANKLE_POSITION_RESPONSE: "ankle angle (deg, dorsiflexion +)",
    ANKLE_TORQUE_RESPONSE: "digit torque (N·m, loading +; the cable can only pull)",
    ANKLE_TORQUE_ACCURACY: "known torque applied at each digit (N·m, loading +)",
    WRIST_TORQUE_RESPONSE: "wrist torque (N·m, extension +)",
    WRIST_STATIC_TORQUE: "hanging mass (kg)",
}

WRIST_DIRECTIONS: tuple[str, ...] = ("extension", "flexion")
"""Directions of the static wrist test: the torque the exoskeleton supplies against the mass
(extension: the device upright, the mass pulls the wrist base into flexion; flexion: upside down)."""
DIRECTION_SIGN: dict[str, float] = {"extension": 1.0, "flexion": -1.0, "loading": 1.0}
"""Sign of the reference for each direction (`loading`: the only direction of the ankle digits)."""


def wrist_open_loop_nm(reference_nm: float) -> float:
    """Open-loop wrist torque of the F/T test (the paper's Eq. 2 is open loop at the wrist too):
    the command is the reference itself."""
    return reference_nm
