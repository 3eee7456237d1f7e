"""`teleop cohort`: the plan checked (protocols, varied gains — exit 2 before anything runs), the
manifest written, one Dask task per participant, a progress line per finished participant, the
manifest updated as each one finishes, failures reported with their seeds."""

from __future__ import annotations

import hashlib
import os
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TextIO

from app import __version__
from app.cohort.job import COMPLETED, FAILED, ParticipantJob, SessionJob, run_participant
from app.cohort.manifest import FORMAT, VERSION, check_same_plan, read_manifest, write_manifest
from app.cohort.overrides import write_override
from app.cohort.plan import Participant, Vary, check_bounds, draw_participants
from app.protocol.spec import Plan
from app.recording.records import now_iso


class CohortInputError(ValueError):
    """Bad input found before anything runs (exit 2)."""


@dataclass(frozen=True)
class CohortRequest:
    protocols: tuple[str, ...]
    participants: int
    cohort_seed: int = 0
    varies: tuple[Vary, ...] = ()
    out_dir: str = "cohort"
    workers: int = 0
    scheduler: str = ""
    backend: str = "sim"
    connect_timeout_s: float = 15.0
    """How long to try reaching `scheduler`."""


def _load(path: str) -> Plan:
    from app.protocol.loader import ProtocolError, load_plan

    try:
        return load_plan(path)
    except ProtocolError as err:
        raise CohortInputError("\n".join(err.messages)) from None


def _check_backend(req: CohortRequest) -> None:
    """The runner's own check of the backend name (`app.runtime.setup.resolve`); a hardware rig is
    refused: a cohort runs simulated participants."""
    from app.runtime.setup import BadInput, SessionSetup, resolve

    if req.backend == "udp":
        raise CohortInputError("--backend udp: a cohort runs simulated participants, not the hardware rig; use sim")
    try:
        resolve(SessionSetup(participant="P001", protocol_path=req.protocols[0].split(",")[0].strip(),
                             backend=req.backend))
    except BadInput as err:
        raise CohortInputError(f"--backend: {err}") from None


def _session_dir(out: Path, pid: str, day: int, plan: Plan) -> str:
    return str(out / "sessions" / pid / f"day{day}_{plan.name}")


def build_jobs(req: CohortRequest) -> tuple[list[ParticipantJob], dict[str, Any], tuple[Participant, ...]]:
    """Every participant's job and the manifest's plan part; each protocol (and each participant's
    copy with its drawn gains) checked by the protocol loader. Raises CohortInputError."""
    from app.cohort.overrides import OverrideError
    from app.cohort.plan import PlanError

    try:
        check_bounds(req.varies)
        people = draw_participants(req.participants, req.cohort_seed, req.varies)
    except PlanError as err:
        raise CohortInputError(str(err)) from None
    days = [[v.strip() for v in arg.split(",") if v.strip()] for arg in req.protocols]
    plans = {src: _load(src) for variants in days for src in variants}
    _check_backend(req)
    out = Path(req.out_dir).resolve()  # workers on other machines see the same absolute path
    jobs: list[ParticipantJob] = []
    for person in people:
        sessions = []
        for day, variants in enumerate(days, 1):
            src = variants[person.index % len(variants)]  # variants alternate: counterbalanced orders
            plan = plans[src]
            path = str(Path(src).resolve())
            if person.gains:
                dest = out / "protocols" / person.participant_id / f"day{day}_{Path(src).name}"
                note = f"participant {person.participant_id} (seed {person.seed})"
                try:
                    write_override(Path(src), person.gains, dest, note)
                except OverrideError as err:
                    raise CohortInputError(str(err)) from None
                path = str(dest.resolve())
            sessions.append(SessionJob(day, plan.name, path, _session_dir(out, person.participant_id, day, plan)))
        jobs.append(ParticipantJob(person.participant_id, person.seed, tuple(sessions), req.backend))
    head = {"format": FORMAT, "version": VERSION, "software_version": __version__, "cohort_seed": req.cohort_seed,
            "vary": [v.as_text() for v in req.varies], "backend": req.backend,
            "protocols": [{"day": d, "variant": k + 1, "name": plans[s].name, "path": str(Path(s).resolve()),
                           "sha256": hashlib.sha256(plans[s].yaml_text.encode()).hexdigest()}
                          for d, variants in enumerate(days, 1) for k, s in enumerate(variants)]}
    return jobs, head, people


def _bar(done: int, total: int, elapsed_s: float, width: int = 24) -> str:
    """`[####----] 3/8` and, while some are left, the time they should take at the pace so far."""
    filled = round(width * done / total) if total else width
    eta = f" (~{elapsed_s / done * (total - done):.0f} s left)" if 0 < done < total else ""
    return "[" + "#" * filled + "-" * (width - filled) + f"] {done}/{total}{eta}"


def _line(result: dict[str, Any]) -> str:
    if result["status"] == COMPLETED:
        acts = ", ".join(f"day {s['day']} {s['action']}" for s in result["sessions"])
        return f"{result['id']} seed {result['seed']} completed ({acts}) in {result['wall_s']:.1f} s"
    err = result.get("error") or {}
    return f"{result['id']} seed {result['seed']} FAILED on day {err.get('day')}: {err.get('type')}: {err.get('message')}"


def _lost(job: ParticipantJob, exc: BaseException) -> dict[str, Any]:
    """A task Dask could not finish (e.g. its worker died): a failure with the seed."""
    return {"id": job.participant_id, "seed": job.seed, "status": FAILED, "wall_s": 0.0,
            "sessions": [{"day": s.day, "protocol": s.protocol_name, "status": "unknown", "action": "task lost"}
                         for s in job.sessions],
            "error": {"day": job.sessions[0].day if job.sessions else 0, "seed": job.seed, "type": type(exc).__name__,
                      "message": str(exc) or repr(exc), "traceback": "the Dask task did not return (worker lost?)"}}


def run_cohort(req: CohortRequest, log: TextIO | None = None, dashboard: str | None = None) -> dict[str, Any]:
    """Run the cohort; returns the final manifest. Raises CohortInputError before anything runs.
    Progress: one line per finished participant on `log` (default: stderr)."""
    log = log or sys.stderr
    from app.cohort.cluster import cohort_client, describe
    from app.cohort.manifest import ManifestError

    jobs, head, people = build_jobs(req)
    out = Path(req.out_dir)
    out.mkdir(parents=True, exist_ok=True)
    try:
        old = read_manifest(out)
        if old is not None:
            check_same_plan(old, head, out)
    except ManifestError as err:
        raise CohortInputError(str(err)) from None
    by_id: dict[str, dict[str, Any]] = {p["id"]: p for p in (old or {}).get("participants", [])}
    for person in people:
        entry = by_id.setdefault(person.participant_id, {"id": person.participant_id, "status": "pending"})
        entry.update(person.as_dict())
    manifest = {**head, "participants_requested": req.participants, "started": now_iso(),
                "participants": sorted(by_id.values(), key=lambda p: int(p.get("index", 0)))}
    write_manifest(out, manifest)
    t0 = time.monotonic()
    with cohort_client(req.workers, req.scheduler, dashboard, req.connect_timeout_s) as client:
        print(f"teleop cohort: {len(jobs)} participant(s) x {len(req.protocols)} protocol(s) on {describe(client)}",
              file=log, flush=True)
        from dask.distributed import as_completed

        t_submit = time.monotonic()
        manifest["cluster_start_s"] = round(t_submit - t0, 3)
        futures = {client.submit(run_participant, job, pure=False): job for job in jobs}
        for done, fut in enumerate(as_completed(list(futures)), 1):
            job = futures[fut]
            try:
                result = fut.result()
            except Exception as exc:  # noqa: BLE001 - a lost task is a failure with its seed
                result = _lost(job, exc)
            for rec in result.get("sessions", []):
                if rec.get("path"):  # relative too: the folder may be moved before it is analysed
                    rec["file"] = os.path.relpath(rec["path"], out.resolve())
            by_id[job.participant_id].update(result)
            write_manifest(out, manifest)
            print(f"{_bar(done, len(jobs), time.monotonic() - t_submit)} {_line(result)}", file=log, flush=True)
        manifest["run_s"] = round(time.monotonic() - t_submit, 3)
    manifest["finished"] = now_iso()
    manifest["wall_s"] = round(time.monotonic() - t0, 3)
    write_manifest(out, manifest)
    return manifest
