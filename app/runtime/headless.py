"""`teleop run`: a protocol headless against the simulated rig, into one crash-safe session file.

Ctrl+C / SIGTERM during a trial ramps to the safe state, marks the trial `aborted` with the reason and
closes the file cleanly (exit 130). `--resume FILE` continues the same file from the first trial whose
latest recording is not `completed`; an interrupted trial is re-run from its start. A rig whose
pre-trial check refuses a trial (`arming: required`, app/devices/arming.py) exits 2 with what to fix.
"""

from __future__ import annotations

import argparse
import signal
import sys
import time
from pathlib import Path

import app.compiled
from app import __version__
from app.core.params import Fit
from app.protocol.spec import Plan
from app.runtime.clock import VirtualClock, make_clock
from app.runtime.console import ConsoleProgress
from app.runtime.session import now_iso, run_session, select_trials
from app.runtime.setup import (
    EXIT_BAD_INPUT,
    EXIT_OK,
    EXIT_SIGINT,
    EXIT_TRIAL_FAILED,
    BadInput,
    SessionSetup,
    resolve,
)
from app.runtime.stream import Fanout
from app.runtime.trial import StopRequest


def _rig(args: argparse.Namespace):
    """The rig file named by --rig (None: the simulated rig of --backend)."""
    if not getattr(args, "rig", None):
        return None
    from app.devices.rig_file import RigError, load_rig, resolve_rig_path

    try:
        rig = load_rig(resolve_rig_path(args.rig))
    except RigError as err:
        raise BadInput("\n".join(err.messages)) from None
    if args.backend and args.backend != rig.backend:
        raise BadInput(f"--backend {args.backend} and --rig {args.rig} (backend {rig.backend}) disagree; give one")
    return rig


STOP_SIGNALS: tuple[signal.Signals, ...] = (signal.SIGINT, signal.SIGTERM, signal.SIGHUP, signal.SIGQUIT,
                                           signal.SIGUSR1, signal.SIGUSR2)
"""Each ramps the rig out and marks the trial `aborted` with the signal's name (a closed terminal or a
dropped ssh session sends SIGHUP), then the file is closed: exit 130."""


def _backend(name: str, seed: int, plan: Plan, fit: Fit, rig=None):  # noqa: ANN001
    """The rig's backend; a hardware one connected (handshake) now, before any file is written."""
    from app.devices.errors import HandshakeError
    from app.devices.factory import UnknownBackend, make_backend

    device = plan.trials[0].device if plan.trials else None
    try:
        backend = make_backend(name, seed=seed, device=device, fit=fit, rig=rig, draw_participant=True)
    except UnknownBackend as err:
        raise BadInput(f"--backend: {err}") from None
    connect = getattr(backend, "connect", None)
    if connect is not None:
        try:
            connect()
        except HandshakeError as err:
            raise BadInput(str(err)) from None
    return backend


def paced_by_rig(backend: object) -> bool:
    """A hardware target paces the loop at 1 kHz (its `read` blocks for the target's packet): such a
    run uses the virtual clock and is recorded as a real-time session, whatever `--speed` says."""
    return hasattr(backend, "link_stats")


def prepare(args: argparse.Namespace):
    """Plan, trial indices, recorder, fit and seed, from a protocol or from `--resume FILE` (the rules
    are the GUI's: `app.runtime.setup.resolve`)."""
    from app.recording.reader import SessionFileError
    from app.recording.recorder import RecorderError, SessionMeta, SessionRecorder

    if not args.resume and not args.protocol:
        raise BadInput("give a PROTOCOL file to run, or --resume FILE")
    if not args.resume and not args.participant:  # a dry run must never pass for a participant's session
        raise BadInput("--participant ID missing: give the participant's ID (e.g. --participant P07); "
                       "for a dry run name it so (e.g. --participant dry-run); `teleop demo` needs none")
    rig = _rig(args)
    args.backend = rig.backend if rig is not None else (args.backend or "sim")
    setup = SessionSetup(participant=args.participant or "", protocol_path=args.protocol or "", out_dir=args.out,
                         toe_offset_deg=args.toe_offset_deg, height_m=args.height_m, wrist_side=args.wrist_side,
                         resume_path=args.resume or "", backend=args.backend, seed=args.seed,
                         rig_device=rig.device if rig is not None else None,
                         rig_path=rig.path if rig is not None else "")
    try:
        session = resolve(setup)
    except BadInput as err:
        raise BadInput(f"--resume: {str(err).removeprefix('resume: ')}" if args.resume else str(err)) from None
    plan, fit = session.plan, session.fit
    info = _session_info(args, plan) if not session.resuming else {}
    backend = _backend(args.backend, session.seed, plan, fit, rig)
    from app.devices.rig_sim import sim_overrides_json
    from app.runtime.participant_model import (
        ParticipantStateError,
        load_learned_state,
        participant_model_json,
    )

    state_path = getattr(args, "participant_state", None) or ""
    try:
        learned, taught_by = load_learned_state(backend, state_path, session.seed)
    except ParticipantStateError as err:
        backend.close()
        raise BadInput(str(err)) from None
    args.taught_by = taught_by
    # a rig's target paces the loop at 1 kHz whatever --speed says (its default, max, means "as fast as
    # the simulated rig goes"): its session is recorded as a real-time one. fsync protects against power
    # loss; a kill -9 is survived either way (the page cache outlives the process), so the
    # as-fast-as-possible dry runs skip it
    flat_out = args.speed == "max" and not paced_by_rig(backend)
    fsync = not flat_out
    # as fast as possible (virtual clock): 16000-row chunks (fewer, better compressed; a crash loses at
    # most a block, as before) deflated by two pool threads at each block (the deflate releases the GIL).
    # Paced runs write 1000-row blocks (a crash loses at most a second of trial time). In real time (and
    # on a rig) a block is due as its last chunk fills, so a pool would only move the encoding (the loop
    # waits for it either way; measured at 1x, the same CPU within the noise: bench/recorder.py --speed 1):
    # encoded in the loop's thread, the configuration tests/recording/test_crash.py kills. Faster than
    # real time a block is due every 0.5 s of wall time, and one pool thread encodes each chunk as it
    # fills while the loop goes on. The file is compacted into 16000-row chunks once closed
    # (app/recording/compact.py).
    faster = not flat_out and not paced_by_rig(backend) and args.speed != "realtime" and float(args.speed) > 1
    options = {"fsync": fsync, "threads": 1 if faster else 0}
    if flat_out:
        options.update(min_block_rows=16000, max_block_rows=16000, threads=2)
    if getattr(args, "recorder_threads", None) is not None:  # a caller that parallelises itself (the cohort)
        options["threads"] = int(args.recorder_threads)
    try:
        if session.resuming:
            indices = list(range(session.start_index, len(plan.trials)))
            _check_room(Path(args.resume).parent, plan, indices, "resuming it",
                        "nothing was written to the file; free space, or copy the file to a disk with room")
            recorder = SessionRecorder.open_existing(args.resume, **options)
            return (plan, indices, recorder, fit, session.seed, session.participant, backend)
        try:
            indices = select_trials(plan, args.only)
        except ValueError as err:
            raise BadInput(str(err)) from None
        _check_room(Path(args.out), plan, indices, "this session")
        meta = SessionMeta(participant=session.participant, protocol_name=plan.name,
                           protocol_path=args.protocol, protocol_yaml=plan.yaml_text, software_version=__version__,
                           start_time=now_iso(), backend=args.backend, seed=args.seed,
                           fit_toe_offset_deg=fit.toe_offset_deg, fit_height_m=fit.height_m,
                           wrist_side=fit.wrist_side, realtime_priority="virtual",
                           hot_path=app.compiled.STATUS[1], rig_path=rig.path if rig is not None else "",
                           rig_yaml=_read_text(rig.path) if rig is not None else "", session_info=info,
                           rig_sim_json=sim_overrides_json(rig),
                           participant_model_json=participant_model_json(args.backend, args.seed, learned,
                                                                         state_path, taught_by))
        Path(args.out).mkdir(parents=True, exist_ok=True)
        recorder = SessionRecorder.create(args.out, meta, **options)
    except (RecorderError, SessionFileError, BadInput) as err:
        backend.close()
        raise BadInput(str(err)) from None
    return plan, indices, recorder, fit, args.seed, session.participant, backend


def _session_info(args: argparse.Namespace, plan: Plan) -> dict[str, str]:
    """The protocol's session fields from `--info key=value`; BadInput saying what to pass."""
    from app.protocol.session_fields import parse_info_args, resolve_info

    given, bad = parse_info_args(list(getattr(args, "info", None) or []))
    values, problems = resolve_info(plan.session_fields, given)
    if bad or problems:
        raise BadInput("; ".join([*bad, *problems]))
    return values


def _read_text(path: str) -> str:
    try:
        return Path(path).read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError):
        return ""


def _check_room(folder: Path, plan: Plan, indices: list[int], what: str,
                hint: str = "free space or choose another --out") -> None:
    """Refuse (exit 2) before anything is written when the disk cannot hold the trials to run."""
    from app.recording.diskspace import DiskFull, check_room, session_bytes

    try:
        check_room(folder, session_bytes([plan.trials[i].duration_s for i in indices]),
                   f"{what} ({len(indices)} trials, {sum(plan.trials[i].duration_s for i in indices):.0f} s)", hint)
    except DiskFull as err:
        raise BadInput(str(err)) from None


def speed_summary(simulated_s: float, wall_s: float, cpu_s: float) -> str:
    """One line: simulated time, wall and CPU time, the factors, and which hot path ran."""
    import app.compiled

    def factor(s: float) -> str:
        return f"{simulated_s / s:.0f}x" if s > 0 else "-"

    return (f"teleop run: {simulated_s:.0f} simulated s in {wall_s:.1f} s ({factor(wall_s)} real time; "
            f"CPU {cpu_s:.1f} s, {factor(cpu_s)}); hot path {app.compiled.STATUS[1]}")


def _check_lsl(args: argparse.Namespace) -> None:
    if not getattr(args, "lsl", False):
        return
    from app.runtime.lsl import check_columns

    args.lsl_columns = [c for c in (args.lsl_columns or "").split(",") if c] or None
    if args.lsl_columns is None:
        from app.runtime.lsl import DEFAULT_COLUMNS

        args.lsl_columns = list(DEFAULT_COLUMNS)
    bad = check_columns(args.lsl_columns)
    if bad:
        raise BadInput(f"--lsl-columns: {', '.join(bad)} not a column; allowed: the datasets of "
                       "docs/recording_format.md (e.g. wrist_angle_deg,ankle_torque_nm)")
    try:
        import pylsl  # noqa: F401
    except (ImportError, RuntimeError) as err:
        raise BadInput(f"--lsl: pylsl cannot load liblsl ({err}); pip install pylsl") from None


def _lsl_sink(args: argparse.Namespace):
    """The LSL outlets of `--lsl` (app/runtime/lsl.py), or None."""
    if not getattr(args, "lsl", False):
        return None
    from app.runtime.lsl import LslSink

    return LslSink(args.lsl_columns, wait_s=args.lsl_wait_s)


def run_command(args: argparse.Namespace) -> int:
    """`teleop run`. The stop signals are handled from the start, set-up included: one that arrives
    before the first trial closes the session file `aborted` (no trial in it) and exits 130, never a
    KeyboardInterrupt traceback and a file left `running`."""
    stop = StopRequest()
    got_signal: list[str] = []

    def on_signal(signum, frame):  # noqa: ARG001
        name = signal.Signals(signum).name
        got_signal.append(name)
        stop.abort(f"{name}: stopped by the operator")

    old = {s: signal.signal(s, on_signal) for s in STOP_SIGNALS}
    try:
        return _run(args, stop, got_signal)
    finally:
        for s, h in old.items():
            signal.signal(s, h)


def _run(args: argparse.Namespace, stop: StopRequest, got_signal: list[str]) -> int:
    try:
        clock = make_clock(args.speed)
        _check_lsl(args)
        plan, indices, recorder, fit, seed, participant, backend = prepare(args)
        if paced_by_rig(backend):
            clock = VirtualClock()
    except (BadInput, ValueError) as err:
        print(f"teleop run: {err}", file=sys.stderr)
        return EXIT_BAD_INPUT
    if got_signal:  # stopped during set-up: no trial was started
        if not getattr(args, "resume", None):  # a resumed file keeps the status its last run left
            recorder.set_session_status("aborted")
        recorder.close()
        backend.close()
        what = "no trial was added to it" if getattr(args, "resume", None) else "it holds no trial"
        print(f"teleop run: {got_signal[0]} during set-up: stopped before the first trial; "
              f"{recorder.path}: {what}", file=sys.stderr)
        print(recorder.path)
        return EXIT_SIGINT

    recorder.on_disk_full = stop.interrupt  # the trial ramps out at once and ends `interrupted`
    total_s = sum(plan.trials[i].duration_s for i in indices)
    subs = [] if args.quiet else [ConsoleProgress(total_s=total_s)]
    from app.recording.sink import RecorderSink, sensor_packings

    lsl = _lsl_sink(args)
    recorder_sink = RecorderSink(recorder, getattr(backend, "link_stats", None), sensor_packings(backend),
                                 clock_stamp=lsl.local_clock if lsl is not None else None)
    from app.runtime.session_log import SessionLog

    log = SessionLog(recorder.path)
    sink = Fanout([recorder_sink, log, *([lsl] if lsl is not None else []), *subs])
    from app.devices.arming import ArmingRefused
    from app.recording.recorder import RecorderError

    wall0, cpu0 = time.monotonic(), time.process_time()
    failed = refused = ""
    closed_cleanly = False
    try:
        try:
            result = run_session(plan, indices, backend, fit, sink, clock, stop, participant, args.backend, seed)
        except RecorderError as err:  # the file could not take a write, even into the freed reserve
            failed = str(err)
        except ArmingRefused as err:  # the pre-trial check failed: the drives were never enabled
            refused = str(err)
        try:
            recorder.close()
            closed_cleanly = True
        except RecorderError as err:
            failed = failed or str(err)
    finally:
        recorder.close()  # a no-op once closed
        if closed_cleanly and not (failed or recorder.disk_full or getattr(args, "no_compact", False)):
            from app.runtime.compaction import compact_at_close

            compact_at_close(recorder.path, "run", quiet=bool(args.quiet), log=log.line,
                             stopped=lambda: got_signal[0] if got_signal else "")
        from app.runtime.participant_model import save_learned_state

        not_saved = save_learned_state(backend, getattr(args, "participant_state", None) or "", seed,
                                       getattr(args, "taught_by", []), plan.name)
        if not_saved:
            print(f"teleop run: {not_saved}", file=sys.stderr)
        log.close(f"teleop run ended: {refused or failed or recorder.disk_full or 'file closed'}"
                  + (f" (signal {got_signal[0]})" if got_signal else ""))
    if refused:
        print(f"teleop run: {refused}", file=sys.stderr)
        print(recorder.path)
        return EXIT_BAD_INPUT
    if failed or recorder.disk_full:
        why = failed or f"{recorder.disk_full}; the trial was stopped (safe state) and marked interrupted"
        print(f"teleop run: {why}; {recorder.path} keeps every committed block; free space, then "
              f"`teleop run --resume {recorder.path}`", file=sys.stderr)
        print(recorder.path)
        return EXIT_TRIAL_FAILED
    if not args.quiet:
        print(speed_summary(sum(r.duration_s for _, r in result.results), time.monotonic() - wall0,
                            time.process_time() - cpu0), file=sys.stderr)
    print(recorder.path)
    if got_signal:
        return EXIT_SIGINT
    return EXIT_OK if result.status == "completed" else EXIT_TRIAL_FAILED
