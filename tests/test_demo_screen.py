"""`teleop demo` asks a child process whether Qt can open the screen before it starts the GUI: with a
DISPLAY that no X server answers (or Qt's xcb libraries missing) Qt aborts its process (exit 134),
which used to be the demo itself."""

from __future__ import annotations

import os

from app import cli


def test_an_unreachable_display_is_a_reason_to_run_headless(monkeypatch) -> None:
    monkeypatch.delenv("QT_QPA_PLATFORM", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    monkeypatch.setenv("DISPLAY", f":{40000 + os.getpid() % 20000}")  # no X server listens there
    why = cli.screen_problem()
    assert why is not None and "Qt cannot open the screen" in why


def test_offscreen_or_no_display_needs_no_probe(monkeypatch) -> None:
    monkeypatch.setenv("QT_QPA_PLATFORM", "offscreen")
    assert cli.screen_problem().startswith("no screen")
