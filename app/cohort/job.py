"""One participant's sessions, run on a Dask worker: every protocol (day) in order, in one task, so
days follow each other in one process.

Learning across days: every session of a participant names the same learning-state file,
`sessions/<id>/learned_state.json`, the way `teleop run --participant-state FILE` does (same seed,
same file: read when a session starts, no file = naive). The cohort writes it only when a session
completes, so a resumed or rerun session starts from what the participant knew at the end of its
last completed session. With a simulated participant that has no learning state, the file is never
written and every day starts alike.

Resume rule (per session, from the session file's own status through `app.recording.reader`, never
from a file merely existing): a file whose every planned trial is `completed` is skipped; a file with
trials left (an interrupted or aborted run) is continued with the `teleop run --resume` rule (the
first trial not completed is re-run from its start); no usable file → a new session. A failure (an
exception, or a trial that did not complete) ends the participant's run — later days are not run, as
they would start from a state the participant never reached — and is returned with the seed and a
traceback summary; it never raises out of the task.
"""

from __future__ import annotations

import argparse
import time
import traceback
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import app.compiled

COMPLETED = "completed"
FAILED = "failed"
NOT_RUN = "not_run"


@dataclass(frozen=True)
class SessionJob:
    """One protocol (day) of one participant: where its file lives and what protocol file it runs."""

    day: int
    protocol_name: str
    protocol_path: str
    """The protocol file the session runs (the participant's copy when gains are varied)."""
    session_dir: str


@dataclass(frozen=True)
class ParticipantJob:
    participant_id: str
    seed: int
    sessions: tuple[SessionJob, ...]
    backend: str = "sim"


def find_session(session_dir: str, participant: str, protocol_yaml: str,
                 keys: list[str]) -> tuple[str, str, int]:
    """(path, status, first trial to run) of this session's file in `session_dir`, or ("", "", 0).

    A file counts when its participant and protocol text are this session's. Status: `completed`
    (every trial of `keys` completed: skip), `resumable`, or `busy` (another live writer)."""
    from app.recording.reader import SessionFileError, read_session, resume_point

    best: tuple[str, str, int] = ("", "", 0)
    for path in sorted(Path(session_dir).glob("*.h5")):
        try:
            info = read_session(path)
        except SessionFileError:
            continue  # a file broken before its header: not this session's; a new one is made
        if str(info.attrs.get("participant", "")) != participant or str(info.attrs.get("protocol_yaml", "")) != protocol_yaml:
            continue
        if info.writer_alive:
            return str(path), "busy", 0
        start = resume_point(info, keys)
        if start >= len(keys):
            return str(path), COMPLETED, start
        if not best[0]:
            best = (str(path), "resumable", start)
    return best


STATE_FILE = "learned_state.json"


def state_path(s: SessionJob) -> str:
    """The participant's learning-state file: beside its day folders, shared by all its days."""
    return str(Path(s.session_dir).parent / STATE_FILE)


def _args(job: ParticipantJob, s: SessionJob, resume: str) -> argparse.Namespace:
    return argparse.Namespace(resume=resume or None, protocol=s.protocol_path, rig=None, backend=job.backend,
                              participant=job.participant_id, out=s.session_dir, toe_offset_deg=None,
                              height_m=None, wrist_side=None, seed=job.seed, speed="max", only=None,
                              participant_state=state_path(s), recorder_threads=0)
# recorder_threads=0: each worker compresses in its own thread. A cohort's parallelism is its workers,
# one per core; the recorder's pool thread of `teleop run` would make every worker use ~1.1 cores and
# cap two workers on two cores at ~1.8x (bench/cohort.py measured 1.38-1.76x with it).


def _save_learning(backend: object, args: argparse.Namespace, seed: int, protocol_name: str) -> str:
    """Write what the participant learned (the runner's own `save_learned_state`); '' when done or
    when the runner has no learning state to save, else why not."""
    try:
        from app.runtime.participant_model import save_learned_state
    except ImportError:  # a simulated participant without a learning state: nothing carries over
        return ""
    return save_learned_state(backend, args.participant_state, seed, list(getattr(args, "taught_by", [])),
                              protocol_name)


def run_one_session(job: ParticipantJob, s: SessionJob) -> dict[str, Any]:
    """Run (or continue, or skip) one session; the session's record for the manifest."""
    from app.protocol.loader import load_plan
    from app.recording.reader import read_session
    from app.recording.sink import RecorderSink, sensor_packings
    from app.runtime.clock import VirtualClock
    from app.runtime.headless import prepare
    from app.runtime.session import run_session
    from app.runtime.trial import StopRequest

    checked = load_plan(s.protocol_path)
    path, status, start = find_session(s.session_dir, job.participant_id, checked.yaml_text,
                                       [t.key for t in checked.trials])
    record: dict[str, Any] = {"day": s.day, "protocol": s.protocol_name, "protocol_path": s.protocol_path}
    if status == COMPLETED:
        return {**record, "path": path, "status": COMPLETED, "action": "skipped (already completed)", "wall_s": 0.0}
    if status == "busy":
        raise RuntimeError(f"{path} is being recorded by another live process; stop that run first")
    t0 = time.monotonic()
    args = _args(job, s, path if status else "")
    plan, indices, recorder, fit, seed, participant, backend = prepare(args)
    try:
        result = run_session(plan, indices, backend, fit, RecorderSink(recorder, packings=sensor_packings(backend)),
                             VirtualClock(), StopRequest(), participant, job.backend, seed)
    finally:
        recorder.close()
    info = read_session(recorder.path)
    if info.session_status == COMPLETED:
        not_saved = _save_learning(backend, args, seed, plan.name)
        if not_saved:
            raise RuntimeError(not_saved)
    action = f"resumed from trial {start + 1}" if status else "run"
    out = {**record, "path": str(recorder.path), "status": info.session_status, "action": action,
           "wall_s": round(time.monotonic() - t0, 3)}
    if result.status != COMPLETED:
        out["reason"] = result.reason
    return out


def _summary(exc: BaseException) -> str:
    """The last frames and the error, a few lines (the manifest is for reading)."""
    frames = traceback.extract_tb(exc.__traceback__)[-4:]
    lines = [f"{Path(f.filename).name}:{f.lineno} in {f.name}" for f in frames]
    return " <- ".join(reversed(lines)) + f": {type(exc).__name__}: {exc}"


def run_participant(job: ParticipantJob) -> dict[str, Any]:
    """Every session of one participant, in day order. Never raises: a failure is in the result."""
    app.compiled.use_fresh_build(warn=False)  # a fresh worker process: before any hot-path import
    t0, cpu0 = time.monotonic(), time.process_time()
    sessions: list[dict[str, Any]] = []
    error: dict[str, Any] | None = None
    for s in job.sessions:
        if error is not None:
            sessions.append({"day": s.day, "protocol": s.protocol_name, "status": NOT_RUN,
                             "action": f"not run: day {error['day']} failed"})
            continue
        try:
            rec = run_one_session(job, s)
        except BaseException as exc:  # noqa: BLE001 - reported with the seed, never lost
            if isinstance(exc, KeyboardInterrupt):
                raise
            error = {"day": s.day, "protocol": s.protocol_name, "seed": job.seed, "type": type(exc).__name__,
                     "message": str(exc), "traceback": _summary(exc)}
            sessions.append({"day": s.day, "protocol": s.protocol_name, "status": FAILED, "action": "failed"})
            continue
        sessions.append(rec)
        if rec["status"] != COMPLETED:
            error = {"day": s.day, "protocol": s.protocol_name, "seed": job.seed, "type": "TrialNotCompleted",
                     "message": f"session ended {rec['status']}: {rec.get('reason', '')}",
                     "traceback": f"{rec.get('path', '')}: see its trials' status and reason"}
    return {"id": job.participant_id, "seed": job.seed, "status": FAILED if error else COMPLETED,
            "sessions": sessions, "error": error, "wall_s": round(time.monotonic() - t0, 3),
            "cpu_s": round(time.process_time() - cpu0, 3), "hot_path": app.compiled.STATUS[1]}
