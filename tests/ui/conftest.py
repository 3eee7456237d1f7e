"""Fixtures for the GUI tests: a session on the short test protocol, driven through the real windows."""

from __future__ import annotations

import argparse
from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parent
SHORT = HERE / "short.yaml"
"""Three trials: seated sine 3 s (x: time), position walk 8 s with ILC from 5 s (x: gait), torque walk
3 s (x: stance)."""


def gui_args(**over) -> argparse.Namespace:
    """The Namespace `teleop gui` hands to gui_command (app/cli.py), with overrides."""
    base = dict(backend="sim", protocol=str(SHORT), participant="T01", out="sessions", speed=20.0, seed=0,
                autostart=True, resume=None, height_m=None, toe_offset_deg=None, wrist_side=None)
    base.update(over)
    return argparse.Namespace(**base)


def run_args(**over) -> argparse.Namespace:
    """The Namespace `teleop run` hands to run_command (app/cli.py), with overrides."""
    base = dict(protocol=str(SHORT), backend="sim", out="sessions", participant="T01", seed=0, speed="max",
                only=None, resume=None, quiet=True, height_m=None, toe_offset_deg=None, wrist_side=None)
    base.update(over)
    return argparse.Namespace(**base)


@pytest.fixture(autouse=True)
def gui_settings(tmp_path_factory):
    """The GUI's remembered settings (QSettings: the data folder) in a fresh folder for each test, never
    the user's own."""
    from PySide6.QtCore import QSettings

    QSettings.setPath(QSettings.Format.IniFormat, QSettings.Scope.UserScope, str(tmp_path_factory.mktemp("qsettings")))


@pytest.fixture
def open_gui(qtbot, tmp_path):
    """`open_gui(speed=..., autostart=..., resume=..., link=...)` → a running `Gui` (in-process rig by
    default). Every session opened is finished (file closed) and its windows closed at teardown."""
    from app.runtime.control.api import ControlConfig
    from app.runtime.control.inprocess import InProcessControl
    from app.runtime.setup import SessionSetup, resolve
    from app.ui.main import build_gui

    made = []

    def _open(speed: float = 8.0, autostart: bool = False, resume: str = "", link=None, seed: int = 0,
              protocol: Path = SHORT, countdown_s: float | None = None, rig: str = ""):
        session = resolve(SessionSetup(participant="T01", protocol_path=str(protocol), out_dir=str(tmp_path),
                                       speed=speed, seed=seed, resume_path=resume, rig_path=rig))
        if link is None:
            link = InProcessControl(ControlConfig(seed=session.seed, fit=session.fit, speed=speed,
                                                  rig=session.setup.rig_path))
        gui = build_gui(session, link, autostart=autostart, autostart_gap_ms=10, countdown_s=countdown_s)
        made.append(gui)
        gui.runner.begin()
        gui.experimenter.activateWindow()
        return gui

    yield _open
    for gui in made:  # finished first: closing a window while a trial runs would ask (a modal dialog)
        gui.runner.finish()
        gui.experimenter.close()
        gui.participant.allow_close = True
        gui.participant.close()
        gui.experimenter.deleteLater()
        gui.participant.deleteLater()
