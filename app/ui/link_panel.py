"""The hardware link as the experimenter sees it: link up/down, round trip, packets lost, drives,
hardware E-stop (one line, updated from the control process's `LinkStatus` records every 100 ms)."""

from __future__ import annotations

import math

from PySide6.QtWidgets import QLabel

from app.runtime.control.rig_link import LinkStatus

GOOD, BAD, IDLE = "#2e7d32", "#c62828", "#555555"


class LinkPanel(QLabel):
    """`show_status(LinkStatus)`; `text()` is what the experimenter reads (tests read it too)."""

    def __init__(self, rig: str) -> None:
        super().__init__("")
        self.rig = rig
        self.setWordWrap(True)
        self.setStyleSheet(f"QLabel {{ color: {IDLE}; font-weight: bold; }}")
        self.setText(f"rig {rig}: link — not yet reported")
        self.last: LinkStatus | None = None

    def show_status(self, s: LinkStatus) -> None:
        self.last = s
        rtt = "—" if math.isnan(s.rtt_ms) else f"{s.rtt_ms:.2f} ms"
        parts = [f"rig {self.rig}: link {'UP' if s.up else 'DOWN'}", f"round trip {rtt}",
                 f"packets lost {s.packets_lost}", f"drives {'ENABLED' if s.drives_enabled else 'disabled'}",
                 f"hardware E-stop {'PRESSED' if s.hardware_estop else 'released'}"]
        if not s.up:
            parts.append(s.detail)
        self.setText(" · ".join(parts))
        color = BAD if (not s.up or s.hardware_estop) else GOOD if s.drives_enabled else IDLE
        self.setStyleSheet(f"QLabel {{ color: {color}; font-weight: bold; }}")
