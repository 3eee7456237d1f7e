"""Plain-data specs a validated protocol compiles to: plans, not callbacks (docs/architecture.md).

The runtime runs a `Plan` trial by trial; it never sees YAML. Every trajectory follows one protocol,
`Trajectory`: the wrist target at x (percent gait/stance, or seconds), a benchtop test's reference at
t (NaN by default: no reference), the participant display's window, and the samplers the compiled
trial loop calls once per tick — so the loop never asks which kind of trajectory it has.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Protocol

from app.core.params import DeviceParams, Gains
from app.core.vocabulary import WALKING_MODES, BlockKind, XAxis
from app.protocol.interp import FunctionSampler, PeriodicTable, Sampler, SineWave, periodic_interp

# plain strings, for messages and YAML (a StrEnum member's repr is not its word)
X_AXES: tuple[str, ...] = tuple(str(x) for x in XAxis)
MODES: tuple[str, ...] = tuple(str(m) for m in WALKING_MODES)
KINDS: tuple[str, ...] = tuple(str(k) for k in BlockKind)

DISPLAY_WINDOW_S = 10.0
"""Default width of the participant display's time axis (the trace restarts every window)."""


class Trajectory(Protocol):
    """What a trial's trajectory gives the trial loop, the recorder and the participant display."""

    @property
    def label(self) -> str:
        """Recorded as the trial's `trajectory` attribute."""
        ...

    @property
    def x_axis(self) -> str:
        """`gait`, `stance` or `time` (`app.core.vocabulary.XAxis`)."""
        ...

    @property
    def window_s(self) -> float:
        """Width of the display's time axis (used when `x_axis` is `time`)."""
        ...

    def wrist_target_deg(self, x: float) -> float:
        """The wrist target at x (percent, or seconds on the time axis); NaN: nothing to show."""
        ...

    def reference_at(self, t_s: float) -> float:
        """A benchtop test's reference at t (units by test); NaN in every other trial."""
        ...

    def target_sampler(self) -> Sampler:
        """`wrist_target_deg` as a native sampler (one C call per tick in the compiled loop)."""
        ...

    def reference_sampler(self) -> Sampler:
        """`reference_at` as a native sampler."""
        ...

    def as_record(self) -> dict[str, object] | None:
        """A benchtop test's segments for the recording (`benchtop_json`); None otherwise."""
        ...


class _NoReference:
    """The defaults of a trajectory that drives a participant: no benchtop reference, no record."""

    def reference_at(self, t_s: float) -> float:
        return math.nan

    def reference_sampler(self) -> Sampler:
        return Sampler()

    def as_record(self) -> dict[str, object] | None:
        return None


@dataclass(frozen=True)
class SineTrajectory(_NoReference):
    """Inline sine target against time: wrist = offset + A·sin(2π f t)."""

    amplitude_deg: float
    frequency_hz: float
    window_s: float = DISPLAY_WINDOW_S
    """Width of the participant display's time axis; the trace restarts every window."""
    offset_deg: float = 0.0

    @property
    def label(self) -> str:
        return f"sine {self.amplitude_deg:g} deg @ {self.frequency_hz:g} Hz"

    @property
    def x_axis(self) -> str:
        return XAxis.TIME

    def target_sampler(self) -> Sampler:
        return SineWave(self.amplitude_deg, self.frequency_hz, self.offset_deg)

    def wrist_target_deg(self, x: float) -> float:
        """x: seconds since trial start."""
        return self.target_sampler().at(x)


@dataclass(frozen=True)
class TableTrajectory(_NoReference):
    """Wrist target against percent gait or percent stance, from a trajectory CSV (0..100 %)."""

    name: str
    """The file's name (e.g. `passive_walking.csv`), recorded as the trial's `trajectory`."""
    x_axis: str
    pct: tuple[float, ...]
    wrist_deg: tuple[float, ...]
    source: str = ""
    """The file's comment header (provenance, attribution)."""

    @property
    def label(self) -> str:
        return self.name

    @property
    def window_s(self) -> float:
        return DISPLAY_WINDOW_S

    def target_sampler(self) -> Sampler:
        return PeriodicTable(self.pct, self.wrist_deg)

    def wrist_target_deg(self, x: float) -> float:
        """x: percent (gait or stance); periodic linear interpolation of the table."""
        return periodic_interp(x, self.pct, self.wrist_deg)


BENCHTOP_LEAD_S = 1.0
"""A benchtop trial holds its offset (no mass, no sine) this long before its first and after its last
segment: the controller's soft ramp in and out (`Gains.ramp_s`, ≤ 0.8 s for benchtop trials) happens
there, not during a measured segment."""


class _BenchtopTimeAxis:
    """Benchtop trajectories run against time, with a reference and no participant: the display
    (unused there) gets the default window and no target."""

    @property
    def x_axis(self) -> str:
        return XAxis.TIME

    @property
    def window_s(self) -> float:
        return DISPLAY_WINDOW_S

    def wrist_target_deg(self, x: float) -> float:
        """Nothing on the participant display (no participant in a benchtop test)."""
        return math.nan

    def target_sampler(self) -> Sampler:
        return Sampler()

    def reference_at(self, t_s: float) -> float:
        raise NotImplementedError

    def reference_sampler(self) -> Sampler:
        return FunctionSampler(self.reference_at)


def _segment(t_s: float, lead_in_s: float, seconds_each: float, n: int) -> int:
    """Index of the segment holding `t_s`, −1 before the first, n after the last."""
    if t_s < lead_in_s:
        return -1
    k = int((t_s - lead_in_s) // seconds_each)
    return k if k < n else n


@dataclass(frozen=True)
class SweepTrajectory(_BenchtopTimeAxis):
    """A benchtop frequency-response test (paper Sec. IV): stepped sines, each frequency held for
    `seconds_each` (3 s in the paper), reference = offset + amplitude·sin(φ(t)), the phase φ continuous
    across frequency steps (no jump in the reference). Units by test: deg (ankle position) or N·m."""

    frequencies_hz: tuple[float, ...]
    amplitude: float
    seconds_each: float = 3.0
    offset: float = 0.0
    units: str = ""
    """Units of amplitude and offset, set from the trial's mode (`app.core.benchtop.REFERENCE_UNITS`)."""
    lead_in_s: float = BENCHTOP_LEAD_S
    lead_out_s: float = BENCHTOP_LEAD_S
    _phase0: tuple[float, ...] = field(default=(), init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        phases, acc = [], 0.0
        for f in self.frequencies_hz:
            phases.append(acc)
            acc = (acc + 2.0 * math.pi * f * self.seconds_each) % (2.0 * math.pi)
        object.__setattr__(self, "_phase0", tuple(phases))

    @property
    def duration_s(self) -> float:
        """The trial's natural length: lead-in, every segment, lead-out."""
        return self.lead_in_s + len(self.frequencies_hz) * self.seconds_each + self.lead_out_s

    @property
    def label(self) -> str:
        f = self.frequencies_hz
        return (f"sweep {f[0]:g}–{f[-1]:g} Hz ({len(f)} × {self.seconds_each:g} s), amplitude "
                f"{self.amplitude:g} {self.units}, offset {self.offset:g} {self.units}").replace("  ", " ")

    def reference_at(self, t_s: float) -> float:
        """The test's input at `t_s` seconds since trial start: the offset before the first segment; after
        the last, its sine fades out over half the lead-out (raised cosine), then the offset."""
        n = len(self.frequencies_hz)
        k = _segment(t_s, self.lead_in_s, self.seconds_each, n)
        if k < 0:
            return self.offset
        fade = 1.0
        if k >= n:
            k = n - 1
            x = (t_s - self.lead_in_s - n * self.seconds_each) / (0.5 * self.lead_out_s)
            if x >= 1.0:
                return self.offset
            fade = 0.5 + 0.5 * math.cos(math.pi * x)
        t0 = self.lead_in_s + k * self.seconds_each
        return self.offset + fade * self.amplitude * math.sin(
            self._phase0[k] + 2.0 * math.pi * self.frequencies_hz[k] * (t_s - t0))

    def segments(self) -> tuple[tuple[float, float, float], ...]:
        """(start_s, end_s, frequency_hz) of each frequency step."""
        a, T = self.lead_in_s, self.seconds_each
        return tuple((a + k * T, a + (k + 1) * T, f) for k, f in enumerate(self.frequencies_hz))

    def as_record(self) -> dict[str, object] | None:
        """Plain data for the recording (trial attribute `benchtop_json`)."""
        return {"kind": "sweep", "units": self.units, "amplitude": self.amplitude, "offset": self.offset,
                "seconds_each": self.seconds_each, "frequencies_hz": list(self.frequencies_hz),
                "segments": [{"start_s": a, "end_s": b, "frequency_hz": f} for a, b, f in self.segments()]}


@dataclass(frozen=True)
class StepsTrajectory(_BenchtopTimeAxis):
    """A benchtop static-accuracy test (paper Sec. IV-A, IV-C): known loads held `seconds_each` each,
    in the order: for each direction, `repeats` times, every value. The reference is the value signed
    by the direction (`app.core.benchtop.DIRECTION_SIGN`), 0 outside the steps. Units by test: kg
    (hanging masses, wrist) or N·m (applied torques, ankle)."""

    values: tuple[float, ...]
    seconds_each: float
    repeats: int = 3
    directions: tuple[str, ...] = ("loading",)
    units: str = ""
    average_last_s: float | None = None
    """The steady-state average of each step is taken over its last this-many seconds (None: half)."""
    lead_in_s: float = BENCHTOP_LEAD_S
    lead_out_s: float = BENCHTOP_LEAD_S

    @property
    def n_steps(self) -> int:
        return len(self.values) * self.repeats * len(self.directions)

    @property
    def duration_s(self) -> float:
        return self.lead_in_s + self.n_steps * self.seconds_each + self.lead_out_s

    @property
    def average_s(self) -> float:
        return self.average_last_s if self.average_last_s is not None else 0.5 * self.seconds_each

    @property
    def label(self) -> str:
        vals = ", ".join(f"{v:g}" for v in self.values)
        return (f"steps [{vals}] {self.units} × {self.repeats}, {'/'.join(self.directions)}, "
                f"{self.seconds_each:g} s each").replace("  ", " ")

    def step(self, k: int) -> tuple[float, str, int]:
        """(value, direction, repeat) of step k."""
        n_v, per_dir = len(self.values), len(self.values) * self.repeats
        return self.values[k % n_v], self.directions[k // per_dir], (k % per_dir) // n_v

    def reference_at(self, t_s: float) -> float:
        k = _segment(t_s, self.lead_in_s, self.seconds_each, self.n_steps)
        if k < 0 or k >= self.n_steps:
            return 0.0
        value, direction, _ = self.step(k)
        return -value if direction == "flexion" else value

    def segments(self) -> tuple[tuple[float, float, float, str, int], ...]:
        """(start_s, end_s, value, direction, repeat) of each step."""
        a, T = self.lead_in_s, self.seconds_each
        return tuple((a + k * T, a + (k + 1) * T, *self.step(k)) for k in range(self.n_steps))

    def as_record(self) -> dict[str, object] | None:
        return {"kind": "steps", "units": self.units, "seconds_each": self.seconds_each,
                "average_last_s": self.average_s, "repeats": self.repeats, "values": list(self.values),
                "directions": list(self.directions),
                "segments": [{"start_s": a, "end_s": b, "value": v, "direction": d, "repeat": r}
                             for a, b, v, d, r in self.segments()]}


BenchtopTrajectory = SweepTrajectory | StepsTrajectory


@dataclass(frozen=True)
class TrialSpec:
    """One trial, as the runtime runs it."""

    block: str
    trial: str
    kind: str
    posture: str
    mode: str
    haptics: bool
    x_axis: str
    trajectory: Trajectory
    duration_s: float = 300.0
    ilc_last_s: float | None = None
    """Iterative learning runs for the last this-many seconds (None: never)."""
    gains: Gains = field(default_factory=Gains)
    device: DeviceParams = field(default_factory=DeviceParams)

    @property
    def ilc_on_at_s(self) -> float | None:
        if self.ilc_last_s is None:
            return None
        return max(0.0, self.duration_s - self.ilc_last_s)

    @property
    def key(self) -> str:
        return f"{self.block}/{self.trial}"


@dataclass(frozen=True)
class Plan:
    """A validated protocol: its name, its text, and its trials in order."""

    name: str
    description: str
    source_path: str
    yaml_text: str
    trials: tuple[TrialSpec, ...]
    checklists: tuple[tuple[str, tuple[str, ...]], ...] = ()
    """(block, its `checklist:` items) for the blocks that list any: ticked before the block's first trial."""
    session_fields: tuple = ()
    """The protocol's `session_info:` fields (`app.protocol.session_fields.SessionField`), in file order."""

    def checklist(self, block: str) -> tuple[str, ...]:
        return next((items for name, items in self.checklists if name == block), ())
