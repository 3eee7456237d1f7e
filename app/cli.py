"""`teleop`: the command line (also `python -m app`).

    teleop validate PROTOCOL...          check protocols before anyone straps in
    teleop run PROTOCOL --out DIR ...     headless run against the simulated rig (the GUI's twin)
    teleop run --resume FILE              continue a session from its first trial not completed
    teleop analyze SESSION.h5 ...         the paper's analysis: table, summary.json, figures, report
    teleop gui ...                        the session GUI (experimenter + participant windows)
    teleop rig check|serve ...            rig files, the target emulator (docs/hardware.md)
    teleop cohort PROTOCOL... --participants N --out DIR   a virtual cohort on Dask (docs/cohort.md)
    teleop cohort-analyze DIR             the cohort's group statistics, power and report

Exit codes: 0 success; 2 bad input (the message says what to fix); 3 a trial was aborted or
interrupted; 130 stopped by Ctrl+C.
"""

from __future__ import annotations

import argparse
import os
import sys

from app.compiled import use_fresh_build

use_fresh_build()  # before any hot-path module is imported: compiled when its build matches the sources

EXIT_OK, EXIT_BAD_INPUT, EXIT_TRIAL_FAILED, EXIT_SIGINT = 0, 2, 3, 130


def _add_fit_args(p: argparse.ArgumentParser) -> None:
    p.add_argument("--height-m", type=float, default=None, help="prosthetist's fit: overall height (m), default 0.08")
    p.add_argument("--toe-offset-deg", type=float, default=None, help="prosthetist's fit: toe offset (deg), default 0")
    p.add_argument("--wrist-side", choices=("left", "right"), default=None, help="wrist wearing the exoskeleton")


def build_parser() -> argparse.ArgumentParser:
    from app import __version__

    parser = argparse.ArgumentParser(prog="teleop", description="Wrist-exoskeleton teleoperation of an "
                                     "ankle-foot prosthesis: protocols, runs, recordings and analysis.")
    parser.add_argument("--version", action="version", version=f"teleop {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")

    v = sub.add_parser("validate", help="check protocol files; exit 2 with every problem listed")
    v.add_argument("protocols", nargs="+", metavar="PROTOCOL", help="protocol files (protocols/*.yaml)")

    r = sub.add_parser("run", help="run a protocol headless against the simulated rig")
    r.add_argument("protocol", nargs="?", metavar="PROTOCOL", help="the protocol file to run (not with --resume)")
    r.add_argument("--backend", default=None, help="sim (the default: the simulated rig), or a lab's own backend")
    r.add_argument("--rig", default=None, metavar="RIG.yaml",
                   help="the rig file (rigs/*.yaml; e.g. rigs/loopback.yaml for the target emulator)")
    r.add_argument("--out", default="sessions", metavar="DIR", help="folder for the session file (default: sessions)")
    r.add_argument("--participant", default=None, metavar="ID",
                   help="the participant's ID (required, e.g. P07; a dry run: --participant dry-run; "
                        "--resume takes it from the file)")
    r.add_argument("--seed", type=int, default=0, help="seed of the simulated rig: draws the participant "
                   "from the population and seeds the noise")
    r.add_argument("--participant-state", default=None, metavar="FILE",
                   help="the simulated participant's learning, read at the start (no file: naive) and "
                   "written at the end (day 1 -> day 2 of one participant: same --seed, same FILE)")
    r.add_argument("--speed", default="max", help="max (default), realtime, or a factor of real time")
    r.add_argument("--only", default=None, metavar="BLOCK[/TRIAL]", help="run only this block or trial")
    r.add_argument("--resume", default=None, metavar="FILE", help="continue this session file")
    r.add_argument("--quiet", action="store_true", help="no progress bars")
    r.add_argument("--no-compact", action="store_true",
                   help="keep the file in its 1-s chunks at the end (default: a paced run's file is rewritten "
                        "in 16-s chunks once closed, ~13 %% smaller, every value checked; docs/recording_format.md)")
    r.add_argument("--info", action="append", default=[], metavar="KEY=VALUE",
                   help="a session field the protocol declares under session_info: (repeatable, e.g. "
                        "--info experimenter=JW --info session_number=2)")
    r.add_argument("--lsl", action="store_true",
                   help="stream telemetry (1 kHz) and markers to the Lab Streaming Layer (docs/recording_format.md)")
    r.add_argument("--lsl-columns", default=None, metavar="A,B,...",
                   help="columns of the telemetry stream (default: time, wrist, ankle, gait phase, heel strike)")
    r.add_argument("--lsl-wait-s", type=float, default=0.0, metavar="S",
                   help="wait up to S s for LSL consumers (e.g. LabRecorder) at the start, and for them to leave at the end")
    _add_fit_args(r)

    a = sub.add_parser("analyze", help="the paper's analysis of a session file", add_help=False)
    a.add_argument("rest", nargs=argparse.REMAINDER, help="SESSION.h5 ... and options: teleop analyze --help")
    sub.add_parser("identify", help="the simulated rig's parameters from a rig's benchtop sessions (a rig file)",
                   add_help=False).add_argument("rest", nargs=argparse.REMAINDER,
                                                help="SESSION.h5 ... [--out RIG.yaml]: teleop identify --help")
    for name, what in (("cohort", "run protocols for a virtual cohort of simulated participants on Dask"),
                       ("cohort-analyze", "group statistics, power analysis and report of a cohort folder")):
        sub.add_parser(name, help=what, add_help=False).add_argument(
            "rest", nargs=argparse.REMAINDER, help=f"options: teleop {name} --help")

    g = sub.add_parser("gui", help="the session GUI on the simulated rig, or on a rig file's (--rig)")
    g.add_argument("--backend", default="sim", choices=("sim",), help="the rig: sim, the simulated rig")
    g.add_argument("--rig", default=None, metavar="RIG.yaml",
                   help="a rig file (rigs/*.yaml; `loopback` is rigs/loopback.yaml): its backend and device")
    g.add_argument("--protocol", default=None, metavar="FILE", help="protocol preselected in the start dialog")
    g.add_argument("--participant", default=None, metavar="ID", help="participant ID preset in the start dialog")
    g.add_argument("--out", default="sessions", metavar="DIR", help="folder for the session file (default: sessions)")
    g.add_argument("--speed", type=float, default=1.0, help="pace of the simulated rig (multiple of real time)")
    g.add_argument("--seed", type=int, default=0, help="seed of the simulated rig and participant")
    g.add_argument("--autostart", action="store_true", help="run the whole protocol without clicks, then exit")
    g.add_argument("--resume", default=None, metavar="FILE", help="continue this session file")
    g.add_argument("--screen", type=int, default=-1, metavar="N",
                   help="screen for the participant window (default: the last one)")
    g.add_argument("--lsl", action="store_true",
                   help="stream telemetry and markers to the Lab Streaming Layer, as teleop run --lsl does "
                        "(the start dialog's 'Stream to LSL')")
    g.add_argument("--lsl-wait-s", type=float, default=0.0, metavar="S",
                   help="with --lsl: wait up to S seconds for a consumer at the start and for it to leave at the end")
    g.add_argument("--info", action="append", default=[], metavar="KEY=VALUE",
                   help="a session field the protocol declares under session_info: (repeatable); the start "
                        "dialog asks for them when it opens")
    g.add_argument("--no-compact", action="store_true",
                   help="keep the session file in its 1-s chunks when the session ends (default: rewritten in "
                        "16-s chunks once closed, ~13 %% smaller, every value checked)")
    g.add_argument("--control", choices=("auto", "process", "inprocess"), default="auto",
                   help="where the 1 kHz loop runs: its own process (default) or a thread (debugging)")
    _add_fit_args(g)

    x = sub.add_parser("export", help="a session file's trials as CSV (one per trial) or one MATLAB .mat file")
    x.add_argument("session", metavar="SESSION.h5", help="a session file written by teleop run or the GUI")
    x.add_argument("--to", required=True, choices=("csv", "mat"), help="csv: one file per trial; mat: scipy.io.savemat")
    x.add_argument("--out", default=None, metavar="DIR",
                   help="folder for the exported files (default: <session>_csv or <session>_mat beside it)")

    rp = sub.add_parser("repack", help="a copy of a finished session file in long chunks (smaller; every value checked)")
    rp.add_argument("session", metavar="SESSION.h5", help="a session file written by teleop run or the GUI")
    rp.add_argument("--out", default=None, metavar="FILE", help="the copy (default: <session>.repacked.h5 beside it)")
    rp.add_argument("--chunk-rows", type=int, default=16000, metavar="N",
                    help="rows per chunk of the copy (default 16000; the recording's are 1000 in real time)")

    sc = sub.add_parser("schema", help="the protocol files' JSON Schema (draft 2020-12), for editors")
    sc.add_argument("--out", default=None, metavar="FILE", help="write it to FILE (default: print it)")

    from app.devices.rig_cli import add_rig_parser

    add_rig_parser(sub)

    d = sub.add_parser("demo", help="the 2-minute demo protocol on the simulated rig (GUI, or headless)")
    d.add_argument("--headless", action="store_true", help="no GUI even if there is a screen")
    d.add_argument("--out", default="sessions", metavar="DIR", help="folder for the session file (default: sessions)")
    d.add_argument("--seed", type=int, default=0, help="seed of the simulated rig and participant")
    return parser


def has_screen() -> bool:
    import os

    if os.environ.get("QT_QPA_PLATFORM", "") in ("offscreen", "minimal"):
        return False
    return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY")) or sys.platform in ("win32", "darwin")


def screen_problem(timeout_s: float = 30.0) -> str | None:
    """None when Qt can open the screen; else why not, in one line. Asked in a child process
    (`app.ui.display_check`): Qt aborts the process it runs in when, say, its xcb libraries are missing."""
    import subprocess

    if not has_screen():
        return "no screen (DISPLAY and WAYLAND_DISPLAY are unset, or Qt is set offscreen)"
    try:
        probe = subprocess.run([sys.executable, "-m", "app.ui.display_check"], capture_output=True, text=True,
                               timeout=timeout_s)
    except subprocess.TimeoutExpired:
        return f"Qt did not open the screen within {timeout_s:g} s"
    if probe.returncode == 0:
        return None
    lines = [ln for ln in probe.stderr.splitlines() if ln.strip()]
    why = lines[0] if lines else f"exit code {probe.returncode}"
    return (f"Qt cannot open the screen ({why}); on Debian/Ubuntu a lab PC needs libxcb-cursor0, "
            "libxkbcommon-x11-0, libegl1 and libgl1")


def cmd_demo(args: argparse.Namespace, parser: argparse.ArgumentParser) -> int:
    """The demo protocol: the GUI on a screen, else a headless run followed by its analysis."""

    from app.shipped import shipped_dir

    demo = str(shipped_dir("protocols") / "demo.yaml")
    problem = "--headless" if args.headless else screen_problem()
    if problem is None:
        return _main(["gui", "--backend", "sim", "--protocol", demo, "--out", args.out, "--seed", str(args.seed)])
    print(f"{problem}: running the demo headless (teleop run), then its analysis", file=sys.stderr)
    import contextlib
    import io

    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        rc = _main(["run", demo, "--backend", "sim", "--out", args.out, "--participant", "demo",
                    "--seed", str(args.seed)])
    path = buf.getvalue().strip().splitlines()[-1] if buf.getvalue().strip() else ""
    print(path)
    if rc != EXIT_OK or not path:
        return rc
    from app.analysis.command import analyze_main

    return analyze_main([path])


def cmd_validate(paths: list[str]) -> int:
    from app.protocol.loader import ProtocolError, describe_plan, load_plan

    bad = 0
    for path in paths:
        try:
            plan = load_plan(path)
        except ProtocolError as err:
            bad += 1
            for msg in err.messages:
                print(msg, file=sys.stderr)
            continue
        print(f"OK  {describe_plan(plan)}\n")
    if bad:
        print(f"{bad} of {len(paths)} protocol(s) invalid", file=sys.stderr)
        return EXIT_BAD_INPUT
    return EXIT_OK


def cmd_schema(out: str | None) -> int:
    from pathlib import Path

    from app.protocol.editor_schema import schema_text

    if out is None:
        sys.stdout.write(schema_text())
        return EXIT_OK
    target = Path(out)
    if not target.parent.is_dir():
        print(f"teleop schema: error: --out {out}: folder {target.parent} does not exist; create it first",
              file=sys.stderr)
        return EXIT_BAD_INPUT
    target.write_text(schema_text(), encoding="utf-8")
    print(f"wrote {target}")
    return EXIT_OK


def _path_problem(args: argparse.Namespace) -> str | None:
    """The first bad path among a command's arguments (see app/cli_paths.py), or None."""
    from app.cli_paths import input_file_problem, out_dir_problem

    checks: list[str | None] = []
    if args.command == "run":
        if args.protocol:
            checks.append(input_file_problem("", args.protocol, "a protocol file (protocols/*.yaml)"))
        if args.rig and ("/" in args.rig or os.path.exists(args.rig)):
            checks.append(input_file_problem("--rig ", args.rig, "a rig file (rigs/*.yaml)"))
        if args.resume:
            checks.append(input_file_problem("--resume ", args.resume, "a session file (.h5) of teleop run"))
    if args.command == "gui":
        if args.rig and ("/" in args.rig or os.path.exists(args.rig)):
            checks.append(input_file_problem("--rig ", args.rig, "a rig file (rigs/*.yaml)"))
        if args.protocol:
            checks.append(input_file_problem("--protocol ", args.protocol, "a protocol file (protocols/*.yaml)"))
        if args.resume:
            checks.append(input_file_problem("--resume ", args.resume, "a session file (.h5) of teleop run"))
    if args.command in ("run", "gui", "demo") and not getattr(args, "resume", None):
        checks.append(out_dir_problem("--out", args.out))
    return next((c for c in checks if c), None)


def main(argv: list[str] | None = None) -> int:
    import errno

    try:
        return _main(argv)
    except BrokenPipeError:  # `teleop validate ... | head`: the reader left, nothing to report
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return EXIT_OK
    except OSError as exc:  # a bad path no check caught: one line, not a traceback
        if exc.errno == errno.ENOSPC:  # a full disk is the recorder's to report (exit 3)
            raise
        where = f"{exc.filename}: " if exc.filename else ""
        print(f"teleop: error: {where}{exc.strerror or exc}", file=sys.stderr)
        return EXIT_BAD_INPUT


def _main(argv: list[str] | None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    parser = build_parser()
    if argv[:1] == ["analyze"]:
        from app.analysis.command import analyze_main

        return analyze_main(argv[1:])
    if argv[:1] == ["identify"]:
        from app.runtime.identify_command import identify_main

        return identify_main(argv[1:])
    if argv[:1] in (["cohort"], ["cohort-analyze"]):
        from app.cohort import command

        return (command.cohort_main if argv[0] == "cohort" else command.analyze_main)(argv[1:])
    args = parser.parse_args(argv)
    if args.command is None:
        parser.print_help()
        return EXIT_BAD_INPUT
    problem = _path_problem(args)
    if problem:
        print(f"teleop {args.command}: error: {problem}", file=sys.stderr)
        return EXIT_BAD_INPUT
    if args.command == "validate":
        return cmd_validate(args.protocols)
    if args.command == "run":
        from app.runtime.headless import run_command

        return run_command(args)
    if args.command == "demo":
        return cmd_demo(args, parser)
    if args.command == "export":
        from app.recording.export import export_command

        return export_command(args.session, args.to, args.out)
    if args.command == "repack":
        from app.recording.repack import repack_command

        return repack_command(args.session, args.out, args.chunk_rows)
    if args.command == "schema":
        return cmd_schema(args.out)
    if args.command == "rig":
        from app.devices.rig_cli import rig_command

        return rig_command(args)
    if args.command == "gui":
        from app.ui.main import gui_command

        return gui_command(args)
    parser.error(f"unknown command {args.command}")
    return EXIT_BAD_INPUT


if __name__ == "__main__":
    raise SystemExit(main())
