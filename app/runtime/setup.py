"""Session set-up, shared by `teleop run` and the GUI: what the user decided, checked, then the file.

`resolve` checks everything without touching any file: the protocol must be valid, the fit must suit
the device, and a resumed session continues from the first trial whose latest recording is not
`completed`, with the protocol text unchanged since the session started and no live writer. The
problems are `BadInput` errors that say what to fix (the command line prints them and exits 2; the
start dialog shows them). `open_recorder` then creates (or reopens) the session file.
"""

from __future__ import annotations

import argparse
from collections.abc import Mapping
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Protocol

from app import __version__
from app.core.params import DeviceParams, Fit, ParameterError
from app.protocol.spec import Plan
from app.recording.reader import SessionFileError, read_session, resume_point
from app.recording.recorder import RecorderError, SessionRecorder
from app.recording.records import SessionMeta, now_iso
from app.runtime.control.api import ControlStatus

EXIT_OK, EXIT_BAD_INPUT, EXIT_TRIAL_FAILED, EXIT_SIGINT = 0, 2, 3, 130
"""Exit codes of `teleop run` and `teleop gui`."""


class BadInput(Exception):
    """A problem the user fixes; printed as one message, exit 2."""


class _FitAnswers(Protocol):
    toe_offset_deg: float | None
    height_m: float | None
    wrist_side: str | None


def make_fit(answers: _FitAnswers, base: Fit | None = None) -> Fit:
    """The prosthetist's fit from the user's answers (None: keep `base`'s value, or the default)."""
    base = base or Fit()
    try:
        return Fit(toe_offset_deg=base.toe_offset_deg if answers.toe_offset_deg is None else answers.toe_offset_deg,
                   height_m=base.height_m if answers.height_m is None else answers.height_m,
                   wrist_side=base.wrist_side if answers.wrist_side is None else answers.wrist_side)
    except ParameterError as err:
        raise BadInput(f"fit: {err}") from None


def load_checked(path: str, device: DeviceParams | None = None) -> Plan:
    """The protocol's plan (on the rig's `device`, default the built-in one); every problem
    (`FILE:LINE: field: what; allowed`) as one BadInput."""
    from app.protocol.loader import ProtocolError, load_plan

    try:
        return load_plan(path, device)
    except ProtocolError as err:
        raise BadInput("\n".join(err.messages)) from None


@dataclass(frozen=True)
class SessionSetup:
    """The start dialog's answers (the command line's flags give the same)."""

    participant: str = ""
    protocol_path: str = ""
    out_dir: str = "sessions"
    toe_offset_deg: float | None = None
    """The prosthetist's fit; None: the default (or, resuming, the value in the file)."""
    height_m: float | None = None
    wrist_side: str | None = None
    resume_path: str = ""
    """A session file to continue; participant, protocol, fit and seed then come from it."""
    backend: str = "sim"
    seed: int = 0
    speed: float = 1.0
    """Pace of the simulated rig (multiple of real time)."""
    screen: int = -1
    """Index of the participant's screen in QGuiApplication.screens(); −1: the last one."""
    rig_device: DeviceParams | None = None
    """The rig file's device (physical constants and limits); None: the built-in one."""
    rig_path: str = ""
    """A rig file (`--rig`, the start dialog's Rig field): its backend and device replace `backend` and
    `rig_device` when the setup is resolved; empty: `backend` with the built-in device."""
    session_info: tuple[tuple[str, str], ...] = ()
    """The protocol's `session_info:` fields as given (start dialog, `teleop gui --info key=value`);
    completed with their defaults and checked by `session_info_values` when the file is created."""
    lsl: bool = False
    """Stream telemetry and markers to the Lab Streaming Layer (the start dialog's "Stream to LSL",
    `--lsl`): the same outlets as `teleop run --lsl` (app/runtime/lsl.py)."""
    lsl_wait_s: float = 0.0
    """How long the outlets wait for a consumer at the start and for it to leave at the end."""


@dataclass(frozen=True)
class ResolvedSession:
    """A checked setup: everything needed to start the control process and open the file."""

    setup: SessionSetup
    plan: Plan
    fit: Fit
    seed: int
    participant: str
    start_index: int
    """The trial to select first (0, or the resume point)."""
    recorded: dict[str, tuple[str, str]] = field(default_factory=dict)
    """Resuming: {block/trial: (status, reason)} of each trial's run that counts (`SessionInfo.counting`)."""
    checklist_json: str = ""
    """Resuming: the file's `checklist_json` (the blocks' checklists already ticked; not asked again)."""
    skipped_json: str = ""
    """Resuming: the file's `skipped_json` (skips of earlier sittings, kept until the trial runs)."""

    @property
    def resuming(self) -> bool:
        return bool(self.setup.resume_path)


def setup_from_args(args: argparse.Namespace) -> SessionSetup:
    """The `teleop gui` flags as a setup (missing ones empty); BadInput for a malformed `--info`."""
    from app.protocol.session_fields import parse_info_args

    given, bad = parse_info_args(list(getattr(args, "info", None) or []))
    if bad:
        raise BadInput("; ".join(bad))
    return SessionSetup(session_info=tuple(given.items()), lsl=bool(getattr(args, "lsl", False)),
                        lsl_wait_s=float(getattr(args, "lsl_wait_s", 0.0) or 0.0), participant=args.participant or "", protocol_path=args.protocol or "",
                        out_dir=args.out, toe_offset_deg=args.toe_offset_deg, height_m=args.height_m,
                        wrist_side=args.wrist_side, resume_path=args.resume or "", backend=args.backend,
                        seed=args.seed, speed=float(args.speed), screen=getattr(args, "screen", -1),
                        rig_path=getattr(args, "rig", None) or "")


def with_rig(setup: SessionSetup) -> SessionSetup:
    """The setup with its rig file's backend and device (BadInput with every problem of the rig file)."""
    from app.devices.rig_file import RIGS_DIR, RigError, load_rig, resolve_rig_path

    path = resolve_rig_path(setup.rig_path)
    if not path.exists() and path.parent.name == "rigs" and (RIGS_DIR / path.name).exists():
        path = RIGS_DIR / path.name  # `rigs/sim.yaml` from another working directory: the shipped one
    try:
        rig = load_rig(path)
    except RigError as err:
        raise BadInput("rig: " + "; ".join(err.messages)) from None
    return replace(setup, backend=rig.backend, rig_device=rig.device, rig_path=str(path))


def resolve(setup: SessionSetup) -> ResolvedSession:
    """Check the setup without opening any file for writing. Raises BadInput saying what to fix."""
    from app.devices.factory import available_backends

    if setup.rig_path:
        setup = with_rig(setup)
    if setup.backend not in available_backends():
        raise BadInput(f"backend {setup.backend!r}: use one of {', '.join(available_backends())}")
    if not setup.speed > 0:
        raise BadInput(f"speed must be a positive multiple of real time, got {setup.speed!r}")
    if setup.resume_path:
        return _resolve_resume(setup)
    if not setup.participant.strip():
        raise BadInput("participant ID: enter the participant's ID (e.g. P03)")
    if not setup.protocol_path:
        raise BadInput("protocol: choose a protocol file (.yaml)")
    plan = load_checked(setup.protocol_path, setup.rig_device)
    if not plan.trials:
        raise BadInput(f"{setup.protocol_path}: the protocol has no trials")
    fit = make_fit(setup)
    try:
        fit.validate_against(plan.trials[0].device)
    except ParameterError as err:
        raise BadInput(f"fit: {err}") from None
    return ResolvedSession(setup, plan, fit, setup.seed, setup.participant.strip(), 0)


def _resolve_resume(setup: SessionSetup) -> ResolvedSession:
    """The resume rule, without opening the file for writing."""
    try:
        info = read_session(setup.resume_path)
    except SessionFileError as err:
        raise BadInput(f"resume: {err}") from None
    attrs = info.attrs
    if info.writer_alive:
        raise BadInput(f"resume: {setup.resume_path} is being recorded by another process "
                       f"({attrs.get('writer', '')}); stop that run first")
    proto_path = setup.protocol_path or str(attrs["protocol_path"])
    plan = load_checked(proto_path, setup.rig_device)
    if plan.yaml_text != str(attrs["protocol_yaml"]):
        raise BadInput(f"resume: {proto_path} changed since the session started; restore it "
                       "(the original text is in the file's 'protocol_yaml' attribute) or start a new session")
    _check_same_rig(setup, attrs)
    keys = [s.key for s in plan.trials]
    start = resume_point(info, keys)
    if start >= len(plan.trials):
        raise BadInput(f"resume: every trial of {setup.resume_path} is already completed")
    fit = make_fit(setup, Fit(float(attrs["fit_toe_offset_deg"]), float(attrs["fit_height_m"]),
                              str(attrs["wrist_side"])))
    recorded: dict[str, tuple[str, str]] = {}
    for key, t in info.counting().items():  # the run that counts (the GUI tree and analyze use the same)
        recorded[key] = (t.status, t.reason)
    return ResolvedSession(setup, plan, fit, int(attrs["seed"]), str(attrs["participant"]), start,  # type: ignore[call-overload]
                           {k: v for k, v in recorded.items() if k in keys},
                           checklist_json=str(attrs.get("checklist_json", "") or ""),
                           skipped_json=str(attrs.get("skipped_json", "") or ""))


def _check_same_rig(setup: SessionSetup, attrs: Mapping[str, object]) -> None:
    """A resume records into the file on the rig the session started on: the same backend and, for a
    simulated rig, the same physics (its rig file's `sim:` values, `rig_sim_json`); otherwise BadInput."""
    recorded_backend = str(attrs.get("backend", "") or "")
    if recorded_backend and recorded_backend != setup.backend:
        raise BadInput(f"resume: {setup.resume_path} was recorded on backend {recorded_backend!r}, this resume "
                       f"runs {setup.backend!r}; resume with the rig file it started with"
                       + (f" (--rig {attrs['rig_path']})" if attrs.get("rig_path") else ""))
    recorded_sim = str(attrs.get("rig_sim_json", "") or "")
    current_sim = rig_attrs(setup.rig_path).get("rig_sim_json", "") if setup.rig_path else ""
    if recorded_sim != current_sim:
        was = f"--rig {attrs['rig_path']}" if attrs.get("rig_path") else "no rig file"
        raise BadInput(f"resume: {setup.resume_path} was recorded on a simulated rig with other physical "
                       f"parameters ({was}: sim {recorded_sim or 'none'}; now: sim {current_sim or 'none'}); "
                       "resume with the rig file it started with (its text is the file's rig_yaml attribute)")


RECORDER_OPTIONS = {"write_interval_s": 0.1, "max_block_rows": 4000}
"""Blocks of ≥ 1000 rows as `teleop run` writes, but at most 4000: a block is converted and written
holding the GIL, and shorter holds keep the GUI's frames (and heartbeat) flowing at `--speed 20`."""


def _participant_json(backend: str, seed: int) -> str:
    from app.runtime.participant_model import participant_model_json

    return participant_model_json(backend, seed)


def rig_attrs(rig_path: str) -> dict[str, str]:
    """The session file's `rig_path`, `rig_yaml` and `rig_sim_json` for the rig file `rig_path` (as
    `teleop run --rig` records them); none without a rig file."""
    if not rig_path:
        return {}
    from app.devices.rig_file import RigError, load_rig
    from app.devices.rig_sim import sim_overrides_json

    try:
        text = Path(rig_path).read_text(encoding="utf-8")
        rig = load_rig(rig_path)
    except (OSError, UnicodeDecodeError, RigError):  # `resolve` checked it; it changed since: the path alone
        return {"rig_path": rig_path}
    return {"rig_path": rig_path, "rig_yaml": text, "rig_sim_json": sim_overrides_json(rig)}


def session_info_values(session: ResolvedSession) -> dict[str, str]:
    """The protocol's session fields as the file stores them: given, else the default — the same
    `resolve_info` as `teleop run --info`. BadInput saying what is missing or wrong."""
    from app.protocol.session_fields import resolve_info

    values, problems = resolve_info(session.plan.session_fields, dict(session.setup.session_info))
    if problems:
        raise BadInput("; ".join(problems))
    return values


def open_recorder(session: ResolvedSession, status: ControlStatus) -> SessionRecorder:
    """Create the session file (or reopen the resumed one), with what the control process got
    (priority, pinned core, core keeper) among its attributes. Raises BadInput if that fails."""
    setup = session.setup
    try:
        if session.resuming:
            return SessionRecorder.open_existing(setup.resume_path, **RECORDER_OPTIONS)
        plan = session.plan
        info = session_info_values(session)
        meta = SessionMeta(session_info=info, participant=session.participant, protocol_name=plan.name,
                           protocol_path=setup.protocol_path, protocol_yaml=plan.yaml_text,
                           software_version=__version__, start_time=now_iso(), backend=setup.backend,
                           seed=session.seed, fit_toe_offset_deg=session.fit.toe_offset_deg,
                           fit_height_m=session.fit.height_m, wrist_side=session.fit.wrist_side,
                           realtime_priority=status.realtime_priority, loop_affinity=status.affinity,
                           core_keeper=status.core_keeper, hot_path=status.hot_path,
                           participant_model_json=_participant_json(setup.backend, session.seed),
                           **rig_attrs(setup.rig_path))
        return SessionRecorder.create(setup.out_dir, meta, **RECORDER_OPTIONS)
    except (RecorderError, SessionFileError) as err:
        raise BadInput(str(err)) from None
