"""`teleop gui`: the start dialog, then the experimenter's and the participant's windows.

    teleop gui                                             # start dialog
    teleop gui --protocol protocols/demo.yaml --participant P03
    teleop gui --backend sim --autostart --speed 20 --protocol protocols/demo.yaml --participant P00
    teleop gui --resume sessions/P03_demo_20250101-101500.h5
    teleop gui --rig rigs/loopback.yaml --protocol protocols/demo.yaml --participant P03   # a hardware rig

The control loop runs in its own process (`app.runtime.control.client.ProcessControl`, docs/architecture.md);
the GUI records its stream into the same session file `teleop run` writes. `--autostart` runs every
trial without clicks and exits 0 when all completed, 3 at the first trial that did not. Ctrl+C or
SIGTERM aborts a running trial (its end is recorded), closes the file and exits 130.
"""

from __future__ import annotations

import argparse
import signal
import sys
from dataclasses import dataclass
from typing import TYPE_CHECKING

from app.runtime.control.api import ControlConfig, ControlLink, Quit
from app.runtime.setup import (
    EXIT_BAD_INPUT,
    EXIT_OK,
    EXIT_SIGINT,
    BadInput,
    ResolvedSession,
    open_recorder,
    resolve,
    session_info_values,
    setup_from_args,
)

if TYPE_CHECKING:  # Qt is imported only when a window is built
    from app.ui.experimenter import ExperimenterWindow
    from app.ui.participant import ParticipantWindow
    from app.ui.runner import SessionRunner


def make_link(session: ResolvedSession, kind: str = "auto") -> ControlLink:
    """The control process link (`process`), the in-process stand-in (`inprocess`), or `auto`: the
    process when `app.runtime.control.client` is available, else the stand-in (with a warning)."""
    config = ControlConfig(backend=session.setup.backend, rig=session.setup.rig_path, seed=session.seed,
                           fit=session.fit, speed=session.setup.speed)
    if kind in ("auto", "process"):
        try:
            from app.runtime.control.client import ProcessControl
        except ImportError as err:
            if kind == "process":
                raise BadInput(f"the control process is not available ({err})") from None
            print("teleop gui: warning: no control process module; running the simulated loop in-process "
                  "(not real time)", file=sys.stderr)
        else:
            return ProcessControl(config, device=session.plan.trials[0].device)
    if kind not in ("auto", "process", "inprocess"):
        raise BadInput(f"control link {kind!r}: use process, inprocess or auto")
    from app.runtime.control.inprocess import InProcessControl

    return InProcessControl(config, device=session.plan.trials[0].device)


@dataclass
class Gui:
    """The running windows of one session (tests and benchmarks drive these directly)."""

    runner: SessionRunner
    experimenter: ExperimenterWindow
    participant: ParticipantWindow


def place_participant(window, screen_index: int) -> None:
    """Fullscreen on the participant's screen; a plain window offscreen or with a single screen."""
    from PySide6.QtGui import QGuiApplication

    screens = QGuiApplication.screens()
    if QGuiApplication.platformName() in ("offscreen", "minimal") or len(screens) < 2:
        window.resize(1600, 900)
        window.show()
        return
    screen = screens[screen_index if 0 <= screen_index < len(screens) else -1]
    window.setScreen(screen)
    window.setGeometry(screen.geometry())
    window.showFullScreen()


COUNTDOWN_S = 3.0
"""The 3-2-1 before each trial moves (a simulated rig faster than real time counts faster too)."""


def _lsl_sink(session: ResolvedSession):
    """The LSL outlets of the start dialog's "Stream to LSL" (`--lsl`), or None; BadInput when pylsl
    cannot load liblsl (said before anything starts)."""
    if not session.setup.lsl:
        return None
    try:
        from app.runtime.lsl import LslSink

        return LslSink(wait_s=session.setup.lsl_wait_s)
    except (ImportError, RuntimeError, OSError) as err:
        raise BadInput(f"Stream to LSL: pylsl cannot load liblsl ({err}); pip install pylsl, or untick it") from None


def build_gui(session: ResolvedSession, link: ControlLink, *, autostart: bool = False,
              autostart_gap_ms: int = 300, show: bool = True, countdown_s: float | None = None) -> Gui:
    """Start the link, open the session file, build both windows and wire them (not yet running)."""
    from app.ui.experimenter import ExperimenterWindow
    from app.ui.participant import ParticipantWindow
    from app.ui.runner import SessionRunner

    lsl = _lsl_sink(session)
    try:
        status = link.start()
    except (RuntimeError, OSError, ValueError) as err:  # ControlProcessError is a RuntimeError
        raise BadInput(f"the control process did not start: {err}") from None
    if status.rig_error:  # the rig file's target did not answer (or answered wrongly): nothing opened
        link.send(Quit())
        link.close()
        raise BadInput(status.rig_error)
    try:
        recorder = open_recorder(session, status)
    except BadInput:
        link.send(Quit())
        link.close()
        raise
    if countdown_s is None:
        speed = session.setup.speed
        countdown_s = COUNTDOWN_S / speed if session.setup.backend == "sim" and speed > 1.0 else COUNTDOWN_S
    runner = SessionRunner(session, link, recorder, autostart=autostart, autostart_gap_ms=autostart_gap_ms,
                           countdown_s=countdown_s, lsl=lsl)
    exp = ExperimenterWindow(runner)
    from app.ui.arming import attach_rig_controls

    exp.rig_controls = attach_rig_controls(runner, exp, status, autostart=autostart)
    part = ParticipantWindow()
    runner.trial_started.connect(lambda i: part.show_trial(session.plan.trials[i]))
    runner.trial_ended.connect(lambda i, status, reason: part.show_waiting())  # noqa: ARG005
    runner.countdown.connect(lambda i, left: part.show_countdown(left))  # noqa: ARG005
    runner.rows.connect(part.add_rows)
    runner.participant_frame.connect(part.refresh)

    def closed(code: int) -> None:  # noqa: ARG001
        part.allow_close = True
        part.close()
        exp.close()

    runner.finished.connect(closed)
    if not session.resuming:  # the same participant and protocol already recorded here: a resume may be meant
        from app.recording.catalog import duplicate_warning, sessions_of

        earlier = sessions_of(recorder.path.parent, session.participant, session.plan.name, exclude=recorder.path)
        exp.show_notice(duplicate_warning(earlier, session.participant, session.plan.name))
    if status.realtime_priority != "SCHED_FIFO":
        exp.statusBar().showMessage(f"warning: real-time priority {status.realtime_priority} "
                                    "(recorded in the file)", 60000)
    if show:
        from PySide6.QtGui import QGuiApplication

        if QGuiApplication.platformName() in ("offscreen", "minimal"):
            exp.show()
        else:  # the experimenter's monitor is the experimenter's: the whole of it
            exp.showMaximized()
        place_participant(part, session.setup.screen)
        exp.raise_()
        exp.activateWindow()  # the keys go to the experimenter's window, not the participant's
    return Gui(runner, exp, part)


def gui_command(args: argparse.Namespace) -> int:
    """`teleop gui` (app/cli.py): exit 0 when the session completed, 2 on bad input, 3 otherwise."""
    from PySide6.QtCore import QEventLoop, QTimer
    from PySide6.QtWidgets import QApplication, QDialog

    app = QApplication.instance() or QApplication([sys.argv[0] if sys.argv else "teleop"])
    try:
        setup = setup_from_args(args)
        if setup.resume_path or (setup.participant and setup.protocol_path):
            session = resolve(setup)
            if not session.resuming:
                session_info_values(session)  # a missing --info field: said before the rig starts
        else:
            from app.ui.start_dialog import StartDialog

            dialog = StartDialog(setup)
            if dialog.exec() != QDialog.DialogCode.Accepted or dialog.resolved is None:
                print("teleop gui: cancelled", file=sys.stderr)
                return EXIT_OK
            session = dialog.resolved
        gui = build_gui(session, make_link(session, getattr(args, "control", "auto")), autostart=args.autostart)
    except BadInput as err:
        print(f"teleop gui: {err}", file=sys.stderr)
        return EXIT_BAD_INPUT
    runner = gui.runner
    # a local event loop, not app.exec(): once QApplication.exec() has returned, timers never fire
    # again in this process (tests run several sessions in one process)
    loop = QEventLoop()
    runner.finished.connect(lambda code: loop.quit())  # noqa: ARG005
    app.setQuitOnLastWindowClosed(False)  # the session decides when the windows close
    got_signal: list[str] = []

    def on_signal(signum, frame) -> None:  # noqa: ARG001
        name = signal.Signals(signum).name
        got_signal.append(name)  # act from the event loop, not in the middle of a frame
        QTimer.singleShot(0, lambda: runner.request_quit(f"{name}: stopped by the operator"))

    old = {s: signal.signal(s, on_signal) for s in (signal.SIGINT, signal.SIGTERM)}
    runner.begin()
    try:
        if not runner.closed:
            loop.exec()
    finally:
        runner.finish()  # whatever ended the event loop, the file is closed cleanly
        for s, handler in old.items():
            signal.signal(s, handler)
    if runner.removed_empty:  # nothing on stdout: no session file to hand on
        print(f"teleop gui: no trial was started; the empty session file {runner.recorder.path} was removed",
              file=sys.stderr)
    else:
        if not (getattr(args, "no_compact", False) or runner.recorder.disk_full or runner.recorder.broken):
            from app.ui.compact_progress import CompactProgress  # its window while the file is compacted

            CompactProgress(runner.recorder.path, lambda: got_signal[0] if got_signal else "").run()
        print(runner.recorder.path)
    if got_signal:
        return EXIT_SIGINT
    return int(runner.exit_code if runner.exit_code is not None else 3)
