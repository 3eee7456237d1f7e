"""The participant-state file: what a simulated participant has learned, carried from one session to
the next (`teleop run … --seed N --participant-state FILE`).

A small JSON file written at the end of every session (completed, aborted or interrupted: what was
learned before the stop is kept) and read at the start of the next one of the same participant.
No file yet = a naive participant (day 1). The file names the seed that drew the participant; a
session with another seed refuses it (it would be someone else's learning):

    {"format": "teleop-participant-state", "version": 1, "seed": 7,
     "sessions": ["day1_torque_control"], "anticipation_skill": 0.93, "walking_practice_s": 600.0}
"""

from __future__ import annotations

import json
import math
import os
from pathlib import Path

FORMAT = "teleop-participant-state"
VERSION = 1
STATE_FIELDS = ("anticipation_skill", "walking_practice_s")


class StateFileError(ValueError):
    """A participant-state file that cannot be used; the message says what to fix."""


def read_state(path: str | os.PathLike[str], seed: int) -> tuple[dict[str, float], list[str]] | None:
    """(learned state, names of the sessions that taught it) from `path`; None if there is no file
    (a naive participant). Raises StateFileError naming the file and the field."""
    p = Path(path)
    if not p.exists():
        return None
    try:
        data = json.loads(p.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as err:
        raise StateFileError(f"{p}: not a participant-state file ({err}); delete it to start a naive "
                             "participant") from None
    if not isinstance(data, dict) or data.get("format") != FORMAT:
        raise StateFileError(f"{p}: format: expected {FORMAT!r}; this is not a participant-state file")
    if data.get("version") != VERSION:
        raise StateFileError(f"{p}: version: {data.get('version')!r}; allowed: {VERSION}")
    if data.get("seed") != seed:
        raise StateFileError(f"{p}: seed: the state was learned by the participant of seed {data.get('seed')!r}, "
                             f"this run has --seed {seed}; allowed: the same seed, or another state file")
    state: dict[str, float] = {}
    for name in STATE_FIELDS:
        v = data.get(name)
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
            raise StateFileError(f"{p}: {name}: {v!r}; allowed: a finite number")
        state[name] = float(v)
    if not 0.0 <= state["anticipation_skill"] <= 1.0:
        raise StateFileError(f"{p}: anticipation_skill: {state['anticipation_skill']!r}; allowed: 0-1")
    if state["walking_practice_s"] < 0.0:
        raise StateFileError(f"{p}: walking_practice_s: {state['walking_practice_s']!r}; allowed: >= 0")
    sessions = data.get("sessions", [])
    return state, [str(s) for s in sessions] if isinstance(sessions, list) else []


def write_state(path: str | os.PathLike[str], seed: int, state: dict[str, float], sessions: list[str]) -> None:
    """Write the state atomically (a temporary file renamed over the old one: a crash keeps the old)."""
    p = Path(path)
    data = {"format": FORMAT, "version": VERSION, "seed": int(seed), "sessions": list(sessions),
            **{name: float(state[name]) for name in STATE_FIELDS}}
    tmp = p.with_name(p.name + ".tmp")
    tmp.write_text(json.dumps(data, indent=1) + "\n", encoding="utf-8")
    os.replace(tmp, p)
