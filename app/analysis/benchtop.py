"""Dispatch of benchtop trials (paper Sec. IV): a literal table from test name to its analysis.

A benchtop trial's `mode` is the test's name (`app.core.vocabulary.Mode`, e.g. `ankle_torque_response`).
`ANALYSERS` maps each name to the function of `benchtop_tests.py` that analyses it and the datasets
that function reads. A trial whose test has no entry, or
that lacks one of those datasets, is listed as not analysed, never an error.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import NamedTuple

from app.analysis import benchtop_tests as tests
from app.analysis.benchtop_result import BenchtopResult
from app.core.vocabulary import WALKING_MODES, BlockKind, Mode, Posture
from app.recording.reader import TrialInfo

NOT_AVAILABLE = "not analysed (benchtop analysis not available)"

BenchtopAnalyser = Callable[[str, TrialInfo], BenchtopResult]
"""(session file path, trial) → result. May raise ValueError or SessionFileError naming what is missing."""


class Analyser(NamedTuple):
    """One entry of the table: the analysis and the datasets it reads."""

    run: BenchtopAnalyser
    reads: tuple[str, ...] = ()


ANALYSERS: dict[str, Analyser] = {
    Mode.ANKLE_POSITION_RESPONSE: Analyser(tests.ankle_position_response, tests.ANKLE_POSITION_READS),
    Mode.ANKLE_TORQUE_RESPONSE: Analyser(tests.ankle_torque_response, tests.ANKLE_TORQUE_READS),
    Mode.WRIST_TORQUE_RESPONSE: Analyser(tests.wrist_torque_response, tests.WRIST_TORQUE_READS),
    Mode.WRIST_STATIC_TORQUE: Analyser(tests.wrist_static_torque, tests.WRIST_STATIC_READS),
    Mode.ANKLE_TORQUE_ACCURACY: Analyser(tests.ankle_torque_accuracy, tests.ANKLE_ACCURACY_READS),
}
"""Benchtop test name → its analysis (the paper's five tests, Sec. IV, Fig. 5)."""


def analyser_for(info: TrialInfo) -> BenchtopAnalyser | None:
    """The analysis of the trial's test; None when there is none or the trial lacks a dataset it reads."""
    entry = ANALYSERS.get(info.mode)
    if entry is None:
        return None
    if not all(n in info.datasets for n in entry.reads):
        return None
    return entry.run


def is_benchtop(info: TrialInfo) -> bool:
    """A benchtop trial: its kind or posture says so, or its mode is neither position nor torque."""
    return info.kind == BlockKind.BENCHTOP or info.posture == Posture.BENCHTOP or info.mode not in WALKING_MODES
