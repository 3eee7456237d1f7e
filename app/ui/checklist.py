"""The block's checklist before its first trial (protocol `checklist:`, docs/protocols.md).

Every item must be ticked and the name of whoever ticked them given before *Start* is enabled; Esc
stays E-STOP (and closes the dialog). What was ticked, by whom and when goes into the session file
(`SessionRunner.record_checklist`, root attribute `checklist_json`).
"""

from __future__ import annotations

from PySide6.QtWidgets import (
    QCheckBox,
    QDialog,
    QDialogButtonBox,
    QLabel,
    QLineEdit,
    QVBoxLayout,
    QWidget,
)

from app.ui.keys import EscapeFilter


class ChecklistDialog(QDialog):
    def __init__(self, parent: QWidget | None, block: str, items: tuple[str, ...], who: str = "") -> None:
        super().__init__(parent)
        self.setWindowTitle(f"Before block {block}")
        v = QVBoxLayout(self)
        label = QLabel(f"Before the first trial of <b>{block}</b>, check and tick each item. "
                       "Saved in the session file with your name.")
        label.setWordWrap(True)
        v.addWidget(label)
        self.boxes = [QCheckBox(text) for text in items]
        for b in self.boxes:
            v.addWidget(b)
            b.toggled.connect(self._update)
        v.addWidget(QLabel("Ticked by:"))
        self.who = QLineEdit(who)
        self.who.setPlaceholderText("your name or initials (required)")
        self.who.textChanged.connect(self._update)
        v.addWidget(self.who)
        v.addWidget(QLabel("Esc = E-STOP."))
        self.buttons = QDialogButtonBox()
        self.ok = self.buttons.addButton("Start", QDialogButtonBox.ButtonRole.AcceptRole)
        self.cancel = self.buttons.addButton("Not yet", QDialogButtonBox.ButtonRole.RejectRole)
        self.buttons.accepted.connect(self.accept)
        self.buttons.rejected.connect(self.reject)
        v.addWidget(self.buttons)
        self._update()

    def complete(self) -> bool:
        return all(b.isChecked() for b in self.boxes) and bool(self.who.text().strip())

    def _update(self) -> None:
        self.ok.setEnabled(self.complete())

    def accept(self) -> None:
        if self.complete():
            super().accept()


def ask_checklist(parent: QWidget | None, block: str, items: tuple[str, ...], who: str) -> str | None:
    """The name of whoever ticked every item, or None if the dialog was left (or E-STOPped)."""
    dialog = ChecklistDialog(parent, block, items, who)
    with EscapeFilter.during(dialog.reject):
        ok = dialog.exec() == QDialog.DialogCode.Accepted
    if parent is not None:
        parent.window().activateWindow()
    return dialog.who.text().strip() if ok else None
