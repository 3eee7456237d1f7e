"""Can Qt open the screen? Run as `python -m app.ui.display_check`: exit 0 and the number of screens,
or Qt's own failure (a missing xcb library makes Qt abort the whole process, which is why `teleop demo`
asks in a child process before it starts the GUI)."""

from __future__ import annotations

import sys


def main() -> int:
    from PySide6.QtGui import QGuiApplication

    app = QGuiApplication(sys.argv[:1])
    print(len(app.screens()))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
