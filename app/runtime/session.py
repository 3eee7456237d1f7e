"""A session: the plan's trials in order, one record stream, checkpoints at trial boundaries.

A trial that does not complete ends the session (the experimenter decides what next: `--resume` re-runs
it from the start, never midway — docs/architecture.md).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from datetime import datetime

from app.core.params import Fit
from app.devices.backend import Backend
from app.protocol.spec import Plan, TrialSpec
from app.runtime.stream import SessionEnd, SessionStart, Subscriber
from app.runtime.trial import StopRequest, TrialResult, run_trial


@dataclass(frozen=True)
class SessionResult:
    status: str
    """completed | aborted | interrupted"""
    reason: str
    results: tuple[tuple[int, TrialResult], ...] = field(default_factory=tuple)


def select_trials(plan: Plan, only: str | None) -> list[int]:
    """Indices of the plan's trials matching `BLOCK` or `BLOCK/TRIAL` (all when `only` is None)."""
    if not only:
        return list(range(len(plan.trials)))
    block, _, trial = only.partition("/")
    picked = [i for i, s in enumerate(plan.trials) if s.block == block and (not trial or s.trial == trial)]
    if not picked:
        in_block = [s.key for s in plan.trials if s.block == block]
        if trial and in_block:  # the block exists: name its trials
            raise ValueError(f"--only: no trial {trial!r} in block {block!r} in protocol {plan.name!r}; "
                             f"its trials are: {', '.join(in_block)}")
        names = sorted({s.block for s in plan.trials})
        what = f"trial {trial!r} in block {block!r}" if trial else f"block {block!r}"
        raise ValueError(f"--only: no {what} in protocol {plan.name!r}; blocks are: {', '.join(names)}")
    return picked


def now_iso() -> str:
    return datetime.now().astimezone().isoformat(timespec="seconds")


def run_session(plan: Plan, indices: list[int], backend: Backend, fit: Fit, sink: Subscriber, clock,
                stop: StopRequest, participant: str, backend_name: str = "sim", seed: int = -1,
                start_time: str | None = None) -> SessionResult:
    """Run the plan's trials `indices` in order; stop at the first trial that does not complete."""
    sink.record(SessionStart(participant, plan.name, plan.source_path, len(indices), start_time or now_iso(),
                             backend_name, seed))
    results: list[tuple[int, TrialResult]] = []
    status, reason = "completed", ""
    backend.open()
    try:
        for i in indices:
            spec: TrialSpec = plan.trials[i]
            res = run_trial(i, spec, backend, fit, sink, clock, stop)
            results.append((i, res))
            if res.status != "completed":
                status, reason = res.status, res.reason
                break
    except BaseException as exc:  # a crash in the loop: the open trial is marked interrupted
        status, reason = "interrupted", f"{type(exc).__name__}: {exc}"
        raise
    finally:
        backend.close()
        sink.record(SessionEnd(status, reason, len(results)))
    return SessionResult(status, reason, tuple(results))
