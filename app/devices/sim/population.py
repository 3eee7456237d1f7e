"""Participants differ: one simulated participant drawn from a population by its seed.

`draw_participant(seed)` gives the participant of `teleop run --seed N` (and of the GUI's seed): the
same seed always draws the same person, a different seed another one. The seed then also seeds the
rig's and the participant's noise (SimBackend), so `--seed N` names one participant *and* one run of
that participant; two sessions of one participant (day 1, day 2) use the same seed and carry the
learned state between them (`app/devices/sim/learning_state.py`).

Each drawn parameter has a distribution whose centre is the default of `WristSimParams` /
`GaitSimParams` (the parameter's own docstring says where that value comes from) and a spread with
its source below (`POPULATION`); docs/simulation.md, "The participant", lists them. The draw uses its
own `random.Random`, keyed by the seed, so it never shifts the rig's noise streams.
"""

from __future__ import annotations

import math
import random
from dataclasses import dataclass, replace

from app.devices.sim.params import GaitSimParams, SimParams, WristSimParams


@dataclass(frozen=True)
class Spread:
    """How one parameter varies between participants.

    `kind` "lognormal": value = default · exp(N(0, cv)) (a positive scale parameter whose spread is
    proportional to it); "normal": value = default + N(0, sd); "uniform": value uniform in [low, high]
    (the default is ignored). Every draw is clipped to [low, high]."""

    field: str
    group: str
    """'wrist' (WristSimParams) or 'gait' (GaitSimParams)."""
    kind: str
    spread: float
    """cv (lognormal) or sd in the field's unit (normal); unused for uniform."""
    low: float
    high: float
    source: str


POPULATION: tuple[Spread, ...] = (
    Spread("visual_delay_s", "wrist", "normal", 0.025, 0.15, 0.25,
           "visuomotor delay of manual tracking 150-250 ms between people (Miall et al. 1993; the issue's "
           "range); SD 25 ms so that the range is +-2 SD"),
    Spread("reaction_lag_s", "wrist", "lognormal", 0.3, 0.005, 0.020,
           "assumption: the residual lag left after anticipation (WristSimParams.reaction_lag_s, 10 ms) "
           "differs between people by about +-30 %, within 5-20 ms"),
    Spread("motor_noise_sd_deg", "wrist", "lognormal", 0.25, 0.4, 1.6,
           "assumption: motor variability differs by about +-25 % between healthy adults (CV of "
           "tracking error across people in visuomotor tracking studies is typically 20-30 %)"),
    Spread("human_stiffness_nm_per_rad", "wrist", "lognormal", 0.25, 8.0, 30.0,
           "assumed range 10-20 N*m/rad of a co-contracted wrist (WristSimParams.human_stiffness_nm_per_rad), "
           "as a spread of +-25 %"),
    Spread("ff_initial_skill_fraction", "wrist", "normal", 0.1, 0.3, 0.85,
           "assumption: how far ahead of the cursor a naive person reads the curve varies; +-0.1 around 0.6"),
    Spread("ff_learning_rate_per_s", "wrist", "lognormal", 0.5, 1.0 / 1200.0, 1.0 / 75.0,
           "people learn motor tasks at rates that differ several-fold (Wu et al. 2014, Nat. Neurosci. "
           "17:312: learning rate varies ~2-3x across participants); CV 0.5 around 1/300 per s"),
    Spread("haptic_use_max_fraction", "wrist", "uniform", 0.0, 0.3, 0.7,
           "assumption: how much of the felt haptic torque a trained person counters, 0.5 +- 0.2"),
    Spread("body_mass_kg", "gait", "normal", 12.0, 55.0, 110.0,
           "adult body mass SD ~12 kg around the assumed 80 kg (national health surveys: SD 12-15 kg)"),
    Spread("stride_time_mean_s", "gait", "normal", 0.07, 1.1, 1.4,
           "self-selected 0.8-1.0 m/s gives 1.1-1.4 s strides (paper Sec. V-A; GaitSimParams)"),
)
"""The population: every parameter that differs between participants. The rest are the defaults."""

HAND_INERTIA_SCALES_WITH_BODY_MASS = True
"""The hand's inertia scales with body mass (Winter's anthropometric tables: hand mass 0.6 % of body
mass, its dimensions ~ mass^(1/3), so inertia ~ mass^(5/3))."""


def _draw(rng: random.Random, s: Spread, default: float) -> float:
    if s.kind == "lognormal":
        v = default * math.exp(rng.gauss(0.0, s.spread))
    elif s.kind == "normal":
        v = default + rng.gauss(0.0, s.spread)
    elif s.kind == "uniform":
        v = rng.uniform(s.low, s.high)
    else:  # pragma: no cover - POPULATION is fixed above
        raise ValueError(f"Spread.kind: {s.kind!r}; allowed: lognormal, normal, uniform")
    return min(s.high, max(s.low, v))


def draw_participant(seed: int, base: SimParams | None = None) -> tuple[SimParams, dict[str, float]]:
    """The participant of `seed`: (the rig's parameters with this person's, {field: drawn value}).

    Deterministic: the draw's generator is keyed by the seed alone (`random.Random` seeded with a
    string is the same on every platform and Python 3 version)."""
    base = base or SimParams()
    rng = random.Random(f"teleop-participant:{int(seed)}")
    wrist: dict[str, float] = {}
    gait: dict[str, float] = {}
    drawn: dict[str, float] = {}
    for s in POPULATION:
        group = base.wrist if s.group == "wrist" else base.gait
        v = _draw(rng, s, float(getattr(group, s.field)))
        (wrist if s.group == "wrist" else gait)[s.field] = v
        drawn[s.field] = v
    if HAND_INERTIA_SCALES_WITH_BODY_MASS:
        ratio = gait["body_mass_kg"] / base.gait.body_mass_kg
        wrist["hand_inertia_kg_m2"] = base.wrist.hand_inertia_kg_m2 * ratio ** (5.0 / 3.0)
        drawn["hand_inertia_kg_m2"] = wrist["hand_inertia_kg_m2"]
    params = replace(base, wrist=replace(base.wrist, **wrist), gait=replace(base.gait, **gait))
    return params, drawn


def population_fields() -> dict[str, tuple[type, Spread]]:
    """{field: (its parameter class, its spread)} for the docs and the tests."""
    return {s.field: (WristSimParams if s.group == "wrist" else GaitSimParams, s) for s in POPULATION}
