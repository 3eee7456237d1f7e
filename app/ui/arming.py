"""The *Enable drives* step and the link panel of a hardware rig (`arming: required`, docs/hardware.md §6).

`attach_rig_controls(runner, window, status)` adds, for a rig (as the control process reports it,
`ControlStatus.rig*`) whose `arming` is `required`:

* an **Enable drives  [Ctrl+D]** button (and the Ctrl+D shortcut). The session opens *latched*: no
  trial starts until the experimenter enables the drives. Each trial then runs the pre-trial check
  with the drives disabled (app/devices/arming.py) and only a passing check enables them on the target;
* the latch again after **any** E-STOP — the key (the runner's own latch), the hardware E-stop bit, the
  target's watchdog, an amplifier fault, a lost link or a refused pre-trial check (a dialog says why):
  the drives stay disabled until the experimenter enables them again;
* a `LinkPanel` (link up/down, round trip, packets lost, drives, hardware E-stop) above the plots.

With `autostart` (pilot mode, no clicks) the drives are enabled once at the start without the step.
A rig without a link or arming (`rigs/sim.yaml`) gets nothing.
"""

from __future__ import annotations

import sys

from PySide6.QtCore import QObject, Qt
from PySide6.QtGui import QKeySequence, QShortcut
from PySide6.QtWidgets import QMessageBox, QPushButton

from app.runtime.control.api import ControlStatus
from app.runtime.control.rig_link import ArmingFailed, LinkStatus
from app.ui import theme
from app.ui.link_panel import LinkPanel

ENABLE_KEY = "Ctrl+D"
NOT_ENABLED = f"drives not enabled yet: check the rig, then Enable drives ({ENABLE_KEY})"
LATCHING = ("hardware E-STOP", "link lost", "watchdog", "amplifier fault", "drives not enabled")
"""A trial that ended for one of these reasons latches: the drives stay off until enabled again."""


class RigControls(QObject):
    def __init__(self, runner, window, rig_name: str, arming_required: bool, has_link: bool,  # noqa: ANN001
                 autostart: bool) -> None:
        super().__init__(window)
        self.runner = runner
        self.window = window
        self.required = arming_required
        self.autostart = autostart
        self.dialog: QMessageBox | None = None
        self.panel: LinkPanel | None = None
        self.button: QPushButton | None = None
        self.shortcut: QShortcut | None = None
        if has_link:
            self.panel = LinkPanel(rig_name)
            layout = window.centralWidget().layout()
            layout.insertWidget(max(0, layout.count() - 2), self.panel)  # above the plots and the buttons
        runner.rig_record.connect(self._rig_record)
        if not arming_required:
            return
        self.button = QPushButton(f"⚡ Enable drives  [{ENABLE_KEY}]")
        self.button.setToolTip("the rig is ready and clear: allow trials to enable the drives "
                               f"(each trial checks the sensors first) ({ENABLE_KEY})")
        self.button.setStyleSheet(theme.BUTTON_STYLE)
        self.button.setFocusPolicy(Qt.FocusPolicy.NoFocus)
        self.button.clicked.connect(self.enable)
        window.button_bar.insertWidget(0, self.button)
        self.shortcut = QShortcut(QKeySequence(ENABLE_KEY), window)
        self.shortcut.setContext(Qt.ShortcutContext.ApplicationShortcut)
        self.shortcut.activated.connect(self.enable)
        runner.trial_ended.connect(self._trial_ended)
        runner.changed.connect(self.refresh)
        if not autostart:
            self._latch(NOT_ENABLED)
        self.refresh()

    # ---- the latch -------------------------------------------------------------------------------
    @property
    def enabled(self) -> bool:
        return not self.runner.latched

    def _latch(self, reason: str) -> None:
        link = self.runner.link
        link.latched, link.estop_reason = True, reason
        self.window.estop_banner.setText(f"DRIVES DISABLED — {reason}. No trial starts until you enable the "
                                         f"drives ({ENABLE_KEY}).")
        self.runner.latch_changed.emit(True)
        self.runner.changed.emit()

    def enable(self) -> bool:
        """The explicit step: the experimenter allows the drives to be enabled (False if nothing to do)."""
        r = self.runner
        if r.closed or not r.latched or not r.link_ok:
            return False
        r.rearm()
        r.message.emit(f"drives enabled: Space starts {self._next()} (its sensors are checked first)")
        self.refresh()
        return True

    def _next(self) -> str:
        m = self.runner.model
        return m.trials[m.selected].spec.key if m.selected is not None else "the next trial"

    def _trial_ended(self, index: int, status: str, reason: str) -> None:  # noqa: ARG002
        if status != "completed" and any(k in reason for k in LATCHING):
            self._latch(reason)

    def _rig_record(self, rec: object) -> None:
        if isinstance(rec, LinkStatus) and self.panel is not None:
            self.panel.show_status(rec)
        elif isinstance(rec, ArmingFailed):
            key = self.runner.plan.trials[rec.index].key
            if self.autostart:
                print(f"teleop gui: {key}: {rec.reason}", file=sys.stderr)
                return
            self.dialog = QMessageBox(QMessageBox.Icon.Warning, "Drives not enabled",
                                      f"{key} did not start; nothing moved.\n\n{rec.reason}",
                                      QMessageBox.StandardButton.Ok, self.window)
            self.dialog.open()  # not modal to the loop: the runner keeps polling

    def refresh(self) -> None:
        if self.button is not None:
            r = self.runner
            self.button.setEnabled(r.latched and r.link_ok and not r.closed)


def attach_rig_controls(runner, window, status: ControlStatus, autostart: bool = False) -> RigControls | None:  # noqa: ANN001
    """The rig's controls on the experimenter's window (from what the control process built), or None
    for a rig that needs none."""
    required = status.rig_arming == "required"
    if not status.rig or not (required or status.rig_link):
        return None
    return RigControls(runner, window, status.rig, required, status.rig_link, autostart)
