"""Keyboard: Esc is E-STOP everywhere in the application; the other keys are window shortcuts.

Esc is not a QShortcut (a focused widget, a popup or a modal dialog would get it first): an
application-wide event filter sees every key press before any widget does, so Esc sends the E-STOP
whatever has the focus — the notes field, the participant's window, a dialog. A dialog that is open
registers itself (`EscapeFilter.during(dialog.reject)`) to be closed by the same key press.

The other keys (Space/Enter start, A abort, S skip, R repeat, Ctrl+Q quit, Ctrl+E re-arm after an E-STOP) are application
shortcuts of the experimenter window; a text field with the focus keeps its letters (Qt gives a
focused editor the keys it types), and a modal dialog blocks them. So the window keeps the focus on
a "keys home" widget that types nothing, and the notes field takes it only when clicked
(`NotesFocus`): Tab, Esc (which is also the E-STOP) or a click anywhere else gives it back.
"""

from __future__ import annotations

import contextlib
from collections.abc import Callable, Iterator

from PySide6.QtCore import QEvent, QObject, Qt
from PySide6.QtGui import QKeyEvent, QKeySequence, QShortcut
from PySide6.QtWidgets import QApplication, QWidget

SHORTCUTS: dict[str, tuple[str, ...]] = {
    "start": ("Space", "Return", "Enter"),
    "abort": ("A",),
    "skip": ("S",),
    "repeat": ("R",),
    "quit": ("Ctrl+Q",),
    "rearm": ("Ctrl+E",),
}
"""Action name → key sequences (Esc is E-STOP, handled by `EscapeFilter`)."""


class EscapeFilter(QObject):
    """Application event filter: Esc → `on_escape()` (then any dialog registered with `during`)."""

    active: EscapeFilter | None = None

    def __init__(self, on_escape: Callable[[], None], parent: QObject | None = None) -> None:
        super().__init__(parent)
        self.on_escape = on_escape
        self.extras: list[Callable[[], object]] = []
        self.presses = 0

    def install(self) -> None:
        app = QApplication.instance()
        if app is None:
            raise RuntimeError("create the QApplication before installing the E-STOP key filter")
        app.installEventFilter(self)
        EscapeFilter.active = self

    def remove(self) -> None:
        app = QApplication.instance()
        if app is not None:
            app.removeEventFilter(self)
        if EscapeFilter.active is self:
            EscapeFilter.active = None

    def eventFilter(self, obj: QObject, event: QEvent) -> bool:  # noqa: N802 (Qt's name)
        if event.type() == QEvent.Type.KeyPress:
            key_event: QKeyEvent = event  # type: ignore[assignment]
            if key_event.key() == Qt.Key.Key_Escape:
                if not key_event.isAutoRepeat():
                    self.presses += 1
                    self.on_escape()
                    for extra in list(self.extras):
                        extra()
                return True
        return False

    @classmethod
    @contextlib.contextmanager
    def during(cls, extra: Callable[[], object]) -> Iterator[None]:
        """While the block runs, Esc also calls `extra` (e.g. a modal dialog's reject)."""
        active = cls.active
        if active is None:
            yield
            return
        active.extras.append(extra)
        try:
            yield
        finally:
            with contextlib.suppress(ValueError):
                active.extras.remove(extra)


class NotesFocus(QObject):
    """The notes field has the keys only between a click into it and Tab, Esc or a click elsewhere.

    `notes` gets `Qt.ClickFocus` (never the focus when the window opens or on Tab), Tab leaves it
    (`setTabChangesFocus`), and this application event filter moves the focus back to `home` on a
    mouse press outside the field (the tree and the buttons never take the focus themselves)."""

    def __init__(self, notes, home: QWidget, parent: QObject | None = None) -> None:
        super().__init__(parent)
        self.notes = notes
        self.home = home
        notes.setFocusPolicy(Qt.FocusPolicy.ClickFocus)
        notes.setTabChangesFocus(True)
        home.setFocusPolicy(Qt.FocusPolicy.StrongFocus)

    def install(self) -> None:
        app = QApplication.instance()
        if app is not None:
            app.installEventFilter(self)

    def remove(self) -> None:
        app = QApplication.instance()
        if app is not None:
            app.removeEventFilter(self)

    @property
    def typing(self) -> bool:
        """True while the keys go into the notes field."""
        return self.notes.hasFocus()

    def give_back(self) -> None:
        """The session keys work again (the field keeps its text)."""
        if self.home.window().isActiveWindow() or self.notes.hasFocus():
            self.home.setFocus(Qt.FocusReason.OtherFocusReason)

    def eventFilter(self, obj: QObject, event: QEvent) -> bool:  # noqa: N802 (Qt's name)
        notes = self.notes
        if (event.type() == QEvent.Type.MouseButtonPress and notes.hasFocus() and isinstance(obj, QWidget)
                and obj is not notes and not notes.isAncestorOf(obj)):
            self.home.setFocus(Qt.FocusReason.MouseFocusReason)
        return False


def add_shortcuts(window: QWidget, actions: dict[str, Callable[[], object]]) -> list[QShortcut]:
    """QShortcuts (application context) for each action in SHORTCUTS; returns them."""
    made = []
    for name, keys in SHORTCUTS.items():
        if name not in actions:
            continue
        for key in keys:
            sc = QShortcut(QKeySequence(key), window)
            sc.setContext(Qt.ShortcutContext.ApplicationShortcut)
            sc.activated.connect(actions[name])
            made.append(sc)
    return made
