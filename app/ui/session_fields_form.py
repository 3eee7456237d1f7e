"""The start dialog's "Session information": one widget per `session_info:` field of the chosen
protocol (app/protocol/session_fields.py) — a text box for str, int and float, a list for a choice.

Required fields are marked `*`; Start stays refused until each is filled and every value fits its
type (`problem()` says which). The values are handed on as `teleop run --info key=value` gives them,
and the session file stores them the same way (defaults for the fields left empty).
"""

from __future__ import annotations

from PySide6.QtWidgets import QComboBox, QFormLayout, QGroupBox, QLineEdit, QWidget

from app.protocol.session_fields import SessionField

CHOOSE = "— choose —"


class SessionFieldsForm(QGroupBox):
    def __init__(self, parent: QWidget | None = None) -> None:
        super().__init__("Session information (the protocol's session_info)", parent)
        self.layout_ = QFormLayout(self)
        self.fields: tuple[SessionField, ...] = ()
        self.widgets: dict[str, QLineEdit | QComboBox] = {}
        self.setVisible(False)

    def set_fields(self, fields: tuple[SessionField, ...]) -> None:
        """Rebuild the widgets for these fields, keeping what was typed into a field of the same name."""
        if fields == self.fields:
            return
        kept = self.values()
        while self.layout_.rowCount():
            self.layout_.removeRow(0)
        self.fields, self.widgets = fields, {}
        for f in fields:
            widget = self._widget(f, kept.get(f.name, f.default))
            widget.setObjectName(f"session_info_{f.name}")
            widget.setToolTip(f.describe())
            self.widgets[f.name] = widget
            self.layout_.addRow(f"{f.name}{' *' if f.required else ''}", widget)
        self.setVisible(bool(fields))

    @staticmethod
    def _widget(f: SessionField, value: str) -> QLineEdit | QComboBox:
        if f.type == "choice":
            combo = QComboBox()
            combo.addItems([CHOOSE, *f.choices])
            combo.setCurrentText(value if value in f.choices else CHOOSE)
            return combo
        edit = QLineEdit(value)
        edit.setPlaceholderText(f.help or {"int": "a whole number", "float": "a number"}.get(f.type, "text"))
        return edit

    def values(self) -> dict[str, str]:
        """The fields filled in (an empty one, or a choice not made, is left out: its default applies)."""
        out = {}
        for name, widget in self.widgets.items():
            text = widget.currentText() if isinstance(widget, QComboBox) else widget.text().strip()
            if text and text != CHOOSE:
                out[name] = text
        return out

    def problem(self) -> str:
        """'' when Start may go ahead; else which required fields are empty and which values are wrong."""
        given = self.values()
        missing = [f.name for f in self.fields if f.required and f.name not in given]
        wrong = [f"{f.name}: {f.check(given[f.name])}" for f in self.fields
                 if f.name in given and f.check(given[f.name])]
        parts = []
        if missing:
            parts.append(f"fill in the session information the protocol requires: {', '.join(missing)}")
        parts.extend(wrong)
        return "; ".join(parts)
