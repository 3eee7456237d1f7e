"""Colours, pens and fonts shared by both windows (one place to tune contrast and sizes)."""

from __future__ import annotations

import pyqtgraph as pg
from PySide6.QtGui import QColor, QFont

# The participant screen: a dark, calm background, high-contrast lines readable from 2–3 m.
PARTICIPANT_BG = "#0b0f14"
PARTICIPANT_FG = "#f2f5f8"
PARTICIPANT_QUIET = "#8a97a6"
TARGET_COLOR = "#4fc3f7"
ACTUAL_COLOR = "#ffc107"
PARTICIPANT_LINE_PX = 8
PARTICIPANT_FONT_PT = 32
PARTICIPANT_TICK_PT = 28
PARTICIPANT_COUNTDOWN_PT = 96

# The experimenter's plots: measured bright, desired dashed.
PLOT_BG = "#101418"
MEASURED_COLOR = "#ffd54f"
DESIRED_COLOR = "#4dd0e1"
COMMAND_COLOR = "#ef9a9a"
PLOT_LINE_PX = 1
"""1-px lines: Qt's raster engine draws them 6× faster than 2-px ones (3 ms vs 17 ms a frame, measured)."""

STATE_COLORS = {
    "pending": "#5f6b78",
    "running": "#1565c0",
    "completed": "#2e7d32",
    "aborted": "#e65100",
    "interrupted": "#c62828",
    "skipped": "#8d6e63",
}

ESTOP_STYLE = (
    "QPushButton { background: #d50000; color: white; font-size: 22pt; font-weight: bold;"
    " border: 3px solid #7f0000; border-radius: 10px; padding: 12px 24px; }"
    "QPushButton:pressed { background: #9b0000; }"
)
BANNER_STYLE = (
    "QLabel { background: #b71c1c; color: white; font-size: 15pt; font-weight: bold; padding: 10px; }"
)
COUNTDOWN_STYLE = (
    "QLabel { background: #0d47a1; color: white; font-size: 20pt; font-weight: bold; padding: 10px; }"
)
DONE_STYLE = (
    "QLabel { background: #1b5e20; color: white; font-size: 15pt; font-weight: bold; padding: 10px; }"
)
BUTTON_STYLE = "QPushButton { font-size: 13pt; padding: 8px 14px; }"


def pen(color: str, width: float, dashed: bool = False) -> object:
    from PySide6.QtCore import Qt

    p = pg.mkPen(QColor(color), width=width)
    if dashed:
        p.setStyle(Qt.PenStyle.DashLine)
    return p


def font(point_size: int, bold: bool = False) -> QFont:
    f = QFont()
    f.setPointSize(point_size)
    f.setBold(bold)
    return f

NOTICE_STYLE = "QLabel { background: #fff3cd; color: #5d4200; border: 1px solid #e0b100; padding: 6px; }"
