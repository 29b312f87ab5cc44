"""Every question the window asks the user goes through one :class:`Prompter`, given to
the window when it is built (``MainWindow(session, prompter=...)``): the tests and the
benchmark give one that answers without a modal dialog (``tests/app/conftest.py``'s
``Answers``), the application the default, which asks with Qt's dialogs.

A prompter has three methods:

* ``ask(kind, text, start="")`` -- a question, modal: ``"save-changes"`` (reply a
  ``QMessageBox.StandardButton``: Save, Discard or Cancel), ``"confirm"`` (True to go
  ahead), ``"open-path"`` or ``"save-path"`` (a path, "" for none; ``start``: where the
  file dialog starts).
* ``recover(text, reply)`` -- the offer of a crashed window's unsaved work, which must
  not block the window: ``reply`` is called later with ``QMessageBox.Yes`` (recover),
  ``No`` (discard it) or None (not now: offered again at the next start).
* ``fill(dialog)`` -- an export dialog (:mod:`kviewer.app.export_dialogs`), modal: its
  values if accepted, None if cancelled.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from PySide6.QtWidgets import QDialog, QFileDialog, QMessageBox, QWidget

__all__ = ["FILTER", "Prompter"]

FILTER = "kviewer sessions (*.json)"


class Prompter:
    """Asks with Qt's dialogs, parented to ``parent`` (see the module docstring)."""

    def __init__(self, parent: QWidget) -> None:
        self.parent = parent
        self.recovery_box: QMessageBox | None = None

    def ask(self, kind: str, text: str, start: str = "") -> Any:
        p = self.parent
        if kind == "save-changes":
            return QMessageBox.question(
                p,
                "kviewer",
                text,
                QMessageBox.Save | QMessageBox.Discard | QMessageBox.Cancel,
                QMessageBox.Save,
            )
        if kind == "confirm":
            reply = QMessageBox.question(p, "kviewer", text, QMessageBox.Yes | QMessageBox.No)
            return reply == QMessageBox.Yes
        if kind == "open-path":
            return QFileDialog.getOpenFileName(p, text, start, FILTER)[0]
        if kind == "save-path":
            return QFileDialog.getSaveFileName(p, text, start, FILTER)[0]
        raise ValueError(f"unknown question {kind!r}")

    def recover(self, text: str, reply: Callable[[Any], None]) -> None:
        box = QMessageBox(QMessageBox.Question, "kviewer", text, parent=self.parent)
        recover = box.addButton("Recover", QMessageBox.AcceptRole)
        discard = box.addButton("Discard", QMessageBox.DestructiveRole)
        # Escape, the close button and a quit of the application close it without an
        # answer (a box without one would refuse to close and so block app.quit())
        later = box.addButton("Not now", QMessageBox.RejectRole)
        box.setEscapeButton(later)
        box.setDefaultButton(recover)
        answered = []

        def clicked(button) -> None:
            answered.append(button)
            reply({recover: QMessageBox.Yes, discard: QMessageBox.No}.get(button))

        box.buttonClicked.connect(clicked)
        box.finished.connect(lambda _: answered or reply(None))
        box.open()
        self.recovery_box = box

    def fill(self, dialog: QDialog) -> dict | None:
        return dialog.values() if dialog.exec() else None
