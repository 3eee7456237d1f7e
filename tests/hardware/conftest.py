"""The hardware tests' shared fixture: emulators (`teleop rig serve` on 127.0.0.1) closed after each test."""

from __future__ import annotations

import pytest

from .link_helpers import Emulator


@pytest.fixture
def emulator(tmp_path):
    """`emulator(*args, **kw)` starts one `teleop rig serve` (link_helpers.Emulator); all are closed after."""
    emus: list[Emulator] = []

    def start(*args, **kw) -> Emulator:
        e = Emulator(tmp_path, *args, **kw)
        emus.append(e)
        return e

    yield start
    for e in emus:
        e.close()
