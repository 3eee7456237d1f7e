"""The status of the running trial: time, ILC, haptics, gait, late ticks, and the safety events."""

from __future__ import annotations

from PySide6.QtCore import Qt, QTimer
from PySide6.QtGui import QBrush, QColor
from PySide6.QtWidgets import (
    QFormLayout,
    QGroupBox,
    QLabel,
    QListWidget,
    QListWidgetItem,
    QProgressBar,
    QVBoxLayout,
    QWidget,
)

from app.ui.live_status import LiveTrial, SafetyLine, plural

MAX_LISTED = 500


class StatusPanel(QWidget):
    def __init__(self, parent=None) -> None:
        super().__init__(parent)
        v = QVBoxLayout(self)
        v.setContentsMargins(0, 0, 0, 0)
        box = QGroupBox("Trial")
        form = QFormLayout(box)
        form.setLabelAlignment(Qt.AlignmentFlag.AlignRight)
        self.labels: dict[str, QLabel] = {}
        for key, title in (("trial", "trial"), ("time", "time"), ("ilc", "learning (ILC)"),
                           ("haptics", "haptics"), ("gait", "gait"), ("late", "late ticks"),
                           ("state", "rig")):
            label = QLabel("—")
            label.setTextInteractionFlags(Qt.TextInteractionFlag.TextSelectableByMouse)
            label.setWordWrap(True)
            form.addRow(f"{title}:", label)
            self.labels[key] = label
            if key == "time":
                self.progress = QProgressBar()
                self.progress.setRange(0, 1000)
                self.progress.setTextVisible(False)
                self.progress.setMaximumHeight(10)
                form.addRow("", self.progress)
        f = self.labels["trial"].font()
        f.setBold(True)
        f.setPointSize(f.pointSize() + 2)
        self.labels["trial"].setFont(f)
        v.addWidget(box)
        events = QGroupBox("Safety events")
        ev = QVBoxLayout(events)
        self.events = QListWidget()
        self.events.setFocusPolicy(Qt.FocusPolicy.NoFocus)
        self.events.setWordWrap(True)
        self.events.setHorizontalScrollBarPolicy(Qt.ScrollBarPolicy.ScrollBarAlwaysOff)
        ev.addWidget(self.events)
        self.events_count = QLabel("none")
        ev.addWidget(self.events_count)
        v.addWidget(events, 1)
        self._n_events = 0
        self._scroll_pending = False

    def update_from(self, live: LiveTrial) -> None:
        spec = live.spec
        if spec is None:
            self.labels["trial"].setText("no trial yet")
        else:
            state = "running" if live.running else live.status + (f": {live.reason}" if live.reason else "")
            self.labels["trial"].setText(f"{spec.key} — {state}")
        self.labels["time"].setText(live.time_text())
        self.progress.setValue(int(1000 * live.t_s / live.duration_s) if live.duration_s else 0)
        self.labels["ilc"].setText(live.ilc_text())
        self.labels["haptics"].setText(live.haptics_text())
        self.labels["gait"].setText(live.gait_text())
        self.labels["late"].setText(live.late_text())
        self.labels["state"].setText(("SAFE STATE (holding)" if live.safe else "active") if live.running else "idle")

    def add_trial_header(self, key: str) -> None:
        """A separator line: the events below it belong to trial `key`."""
        item = QListWidgetItem(f"── {key} ──")
        f = item.font()
        f.setBold(True)
        item.setFont(f)
        self.events.addItem(item)
        self._scroll_soon()

    def add_event(self, line: SafetyLine) -> None:
        """A safety event (counted) or a lifecycle line (ramp in/out: grey, not counted); the newest shown."""
        item = QListWidgetItem(line.text())
        if line.lifecycle:
            item.setForeground(QBrush(QColor("#8a97a6")))
        else:
            self._n_events += 1
            self.events_count.setText(f"{plural(self._n_events, 'safety event')} in this session")
        self.events.addItem(item)
        while self.events.count() > MAX_LISTED:
            self.events.takeItem(0)
        self._scroll_soon()

    def _scroll_soon(self) -> None:
        """To the newest line once the list has laid it out (wrapped lines change the height later)."""
        if not self._scroll_pending:
            self._scroll_pending = True
            QTimer.singleShot(0, self._scroll)

    def _scroll(self) -> None:
        self._scroll_pending = False
        self.events.scrollToBottom()

    @property
    def n_events(self) -> int:
        return self._n_events
