"""The cohort's plan: who the participants are (a participant IS a seed of the simulated population,
plus an id) and the gains each one is given, all drawn from the cohort seed `S`.

Participant i (0-based) is drawn from its own stream, `random.Random(f"cohort:{S}:{i}")`, so a rerun
with a larger `--participants` keeps the first participants and adds new ones. A varied gain
(`--vary k_t=0.004:0.008`) is drawn uniformly from [LO, HI] from the stream `cohort:{S}:{i}:{gain}`.
"""

from __future__ import annotations

import random
from dataclasses import dataclass, field
from typing import Any

from app.core.params import Gains

SEED_MAX = 2**31 - 1
"""Participant seeds are drawn from 1 … SEED_MAX."""
GAIN_NAMES: tuple[str, ...] = tuple(f for f in Gains.__dataclass_fields__)


class PlanError(ValueError):
    """A bad cohort argument; the message says what to fix (exit 2)."""


@dataclass(frozen=True)
class Vary:
    """One `--vary GAIN=LO:HI`: the gain drawn uniformly in [lo, hi] for each participant."""

    gain: str
    lo: float
    hi: float

    def as_text(self) -> str:
        return f"{self.gain}={self.lo:g}:{self.hi:g}"


def parse_vary(text: str) -> Vary:
    """`GAIN=LO:HI` → Vary; raises PlanError naming the allowed form and gains."""
    name, eq, span = text.partition("=")
    lo_text, colon, hi_text = span.partition(":")
    form = f"--vary {text}: write GAIN=LO:HI, e.g. k_t=0.004:0.008"
    if not eq or not colon:
        raise PlanError(form)
    name = name.strip()
    if name not in GAIN_NAMES:
        raise PlanError(f"--vary {text}: {name!r} is not a gain; allowed: {', '.join(GAIN_NAMES)}")
    if name in ("ilc_bins", "stale_ticks"):
        raise PlanError(f"--vary {text}: {name} is a whole number, not drawn uniformly; set it in the protocol")
    try:
        lo, hi = float(lo_text), float(hi_text)
    except ValueError:
        raise PlanError(form) from None
    if not (lo == lo and hi == hi) or lo > hi:
        raise PlanError(f"--vary {text}: LO must be a number not above HI")
    return Vary(name, lo, hi)


@dataclass(frozen=True)
class Participant:
    """One simulated participant: its id, its population seed, and the gains drawn for it."""

    index: int
    participant_id: str
    seed: int
    gains: dict[str, float] = field(default_factory=dict)

    def as_dict(self) -> dict[str, Any]:
        return {"index": self.index, "id": self.participant_id, "seed": self.seed, "gains": dict(self.gains)}


def participant_id(index: int) -> str:
    """P001, P002, … (three digits at least; P1000 follows P999, so ids never change as N grows)."""
    return f"P{index + 1:03d}"


def draw_participants(n: int, cohort_seed: int, varies: tuple[Vary, ...] = ()) -> tuple[Participant, ...]:
    """The first `n` participants of the cohort `cohort_seed`: distinct seeds, varied gains drawn."""
    if n < 1:
        raise PlanError(f"--participants {n}: give at least 1 participant")
    out: list[Participant] = []
    used: set[int] = set()
    for i in range(n):
        stream = random.Random(f"cohort:{cohort_seed}:{i}")
        seed = stream.randint(1, SEED_MAX)
        while seed in used:  # astronomically rare; keeps every participant distinct
            seed = stream.randint(1, SEED_MAX)
        used.add(seed)
        gains = {v.gain: random.Random(f"cohort:{cohort_seed}:{i}:{v.gain}").uniform(v.lo, v.hi) for v in varies}
        out.append(Participant(i, participant_id(i), seed, gains))
    return tuple(out)


def check_bounds(varies: tuple[Vary, ...]) -> None:
    """Both ends of every range within the gain's own bounds (`Gains` validation), else PlanError."""
    from app.core.params import ParameterError

    for v in varies:
        for end in (v.lo, v.hi):
            try:
                Gains(**{v.gain: end})
            except ParameterError as err:
                raise PlanError(f"--vary {v.as_text()}: {err}; choose LO:HI inside the bounds") from None
