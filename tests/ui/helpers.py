"""What the GUI tests share: keys and clicks on the user's path, and the session file read with h5py alone."""

from __future__ import annotations

import h5py
from PySide6.QtCore import Qt
from PySide6.QtTest import QTest

from tests.recorded_limits import check_session_file

WAIT_MS = 30_000


def press(window, key, modifier=Qt.KeyboardModifier.NoModifier) -> None:
    """A key press as the keyboard sends it: to the window, which hands it to its focus (or a shortcut)."""
    QTest.keyClick(window.windowHandle(), key, modifier)


def type_text(window, text: str) -> None:
    for ch in text:
        key = Qt.Key.Key_Space if ch == " " else getattr(Qt.Key, f"Key_{ch.upper()}")
        QTest.keyClick(window.windowHandle(), key, Qt.KeyboardModifier.NoModifier)


def click(qtbot, widget) -> None:
    qtbot.mouseClick(widget, Qt.MouseButton.LeftButton)


def _text(value) -> str:
    return value.decode() if isinstance(value, bytes) else str(value)


def groups(path) -> list[dict]:
    """Every trial group in recording order (read with h5py alone): attributes, committed rows, event kinds,
    event times. Every recorded command is checked against the limits on the way (tests/recorded_limits.py)."""
    check_session_file(path)
    out = []
    with h5py.File(path, "r") as f:
        for name in sorted(f["trials"]):
            g = f["trials"][name]
            n, n_ev = int(g.attrs["n_rows"]), int(g.attrs["n_events"])
            out.append(dict(key=f"{_text(g.attrs['block'])}/{_text(g.attrs['trial'])}",
                            status=_text(g.attrs["status"]), reason=_text(g.attrs["reason"]), n_rows=n,
                            notes=_text(g.attrs["notes"]), time_s=g["time_s"][:n],
                            ilc_on_at_s=float(g.attrs["ilc_on_at_s"]),
                            kinds=[_text(k) for k in g["events"]["kind"][:n_ev]],
                            event_t_s=[float(t) for t in g["events"]["t_s"][:n_ev]],
                            safe_last=bool(g["safe"][n - 1]) if n else False,
                            attrs={k: g.attrs[k] for k in g.attrs}))
    return out
