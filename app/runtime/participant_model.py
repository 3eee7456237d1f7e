"""The simulated participant of a `teleop run`: who the seed drew, and what they learned before.

`--seed N` draws the participant from the population (app/devices/sim/population.py) and seeds the
noise; `--participant-state FILE` carries what that participant learned from one session to the
next (app/devices/sim/learning_state.py): read when the session starts (no file: naive), written
when it ends. The session file's root attribute `participant_model_json` records both.
"""

from __future__ import annotations

import json


class ParticipantStateError(ValueError):
    """`--participant-state` cannot be used; the message says what to fix (the run exits 2)."""


def participant_model_json(backend_name: str, seed: int, learned_at_start: dict[str, float] | None = None,
                           state_path: str = "", taught_by: list[str] | None = None) -> str:
    """The root attribute: {"seed", "drawn": {field: value}, "learned_at_start", "state_file",
    "taught_by"} for the simulated rig; "" for any other backend (a real person is not drawn)."""
    if backend_name != "sim":
        return ""
    from app.devices.sim.population import draw_participant

    _, drawn = draw_participant(seed)
    return json.dumps({"seed": int(seed), "drawn": drawn,
                       "learned_at_start": learned_at_start if learned_at_start is not None else "naive",
                       "state_file": state_path, "taught_by": taught_by or []}, sort_keys=True)


def load_learned_state(backend: object, path: str, seed: int) -> tuple[dict[str, float] | None, list[str]]:
    """Restore the participant from `path` (if the file exists) into a simulated backend.
    Raises ParticipantStateError for a bad file or a backend without a simulated participant."""
    if not path:
        return None, []
    restore = getattr(backend, "restore_participant_learned_state", None)
    if restore is None:
        raise ParticipantStateError("--participant-state: only the simulated rig (--backend sim) has a simulated participant")
    from app.devices.sim.learning_state import StateFileError, read_state

    try:
        got = read_state(path, seed)
    except StateFileError as err:
        raise ParticipantStateError(f"--participant-state: {err}") from None
    if got is None:
        return None, []
    state, sessions = got
    restore(state)
    return state, sessions


def save_learned_state(backend: object, path: str, seed: int, sessions: list[str], protocol_name: str) -> str:
    """Write what the participant knows now; '' when done, else why not (one line, for stderr)."""
    learned = getattr(backend, "participant_learned_state", None)
    if not path or learned is None:
        return ""
    from app.devices.sim.learning_state import write_state

    taught = list(sessions) if sessions[-1:] == [protocol_name] else [*sessions, protocol_name]
    try:
        write_state(path, seed, learned(), taught)
    except OSError as err:
        return f"--participant-state: could not write {path}: {err}"
    return ""
