"""What a benchtop analysis (paper Sec. IV) returns: `BenchtopResult`, drawn on by the summary,
the figures and the report. The analyses are in `benchtop_tests.py`, their dispatch in `benchtop.py`."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from app.analysis.frequency import FrequencyPoint, bandwidth_hz, bode_arrays
from app.analysis.static import StaticAccuracy
from app.analysis.stats import finite_or_none
from app.recording.reader import TrialInfo


@dataclass(frozen=True)
class BenchtopResult:
    """What a benchtop analyser found; the summary, figures and report draw from it."""

    info: TrialInfo
    frequency_response: tuple[FrequencyPoint, ...] = ()
    """Bode points in increasing frequency (empty for static tests)."""
    static: StaticAccuracy | None = None
    trace: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None
    """(time_s, input, output) of one sample segment, e.g. the 6 Hz one of Fig. 5A."""
    units: str = ""
    """Units of input and output (for axis labels)."""
    notes: tuple[str, ...] = field(default_factory=tuple)
    metrics: dict[str, float | None] = field(default_factory=dict)
    """Headline numbers of the test (JSON-ready; None = not reached / not applicable)."""
    static_points: tuple[np.ndarray, np.ndarray] | None = None
    """(known, measured) of a static test, for its scatter figure."""
    targets: tuple[tuple[str, bool], ...] = ()
    """The paper's targets for this test, each (description with the measured value, met)."""

    @property
    def bandwidth_hz(self) -> float | None:
        if not self.frequency_response:
            return None
        f, m, ph = bode_arrays(self.frequency_response)
        return bandwidth_hz(f, m, -ph)

    def summary(self) -> dict[str, object]:
        """JSON-ready: the Bode data, the bandwidth (null = above the highest tested frequency), static accuracy."""
        out: dict[str, object] = {}
        if self.frequency_response:
            f, m, ph = bode_arrays(self.frequency_response)
            out["frequency_response"] = {
                "frequency_hz": [float(x) for x in f],
                "magnitude_db": [finite_or_none(float(x)) for x in m],
                "phase_deg": [finite_or_none(float(x)) for x in ph],
                "bandwidth_hz": self.bandwidth_hz,
                "max_tested_hz": float(f.max()),
            }
        if self.static is not None:
            out["static_accuracy"] = self.static.as_dict()
        if self.metrics:
            out["metrics"] = {k: (finite_or_none(float(v)) if v is not None else None) for k, v in self.metrics.items()}
        if self.targets:
            out["targets"] = [{"target": text, "met": bool(ok)} for text, ok in self.targets]
        if self.notes:
            out["notes"] = list(self.notes)
        return out
