"""One way to treat every rejected input: the field is marked, the reason is shown in the
window, and the caller puts back the last good value.

``mark_invalid(target, reason)`` marks a widget (the dynamic property ``invalid``, which the
style sheet below paints with a red border, and the reason as its tooltip) or a table cell
(a red background and the reason as its tooltip), and shows the reason in the window
(:func:`tell`). ``clear_invalid(target)`` removes the mark; the next good edit calls it, and
the window clears its message on every accepted change of the session.

``submit(target, emit)`` hands an input to the model (``emit`` emits the widget's signal)
and returns the reason if the model refused it during that call: the window passes every
refusal to :func:`refused` (from ``show_error``), and a refusal that arrives while an input
is being submitted belongs to that input. So a widget learns that its value was refused,
and why, without knowing the model.

``tell(widget, text, error)`` gives a message to the window a widget is in, without
knowing it: a :class:`Notice` event goes up the widget's parents until one accepts it
(the main window shows an error as a refusal, a note in its status bar for a while), as
Qt's own status tips do.

:class:`BusyClock` says that something is being computed, and for how long, repainting
once a second (an animated progress bar repainted the window some 40 times a second, and
with software OpenGL every repaint composes the whole window: it took the CPU the
computation needed).
"""

from __future__ import annotations

import time
from collections.abc import Callable

from PySide6.QtCore import QCoreApplication, QEvent, Qt, QTimer
from PySide6.QtGui import QBrush, QColor
from PySide6.QtWidgets import QLabel, QTableWidgetItem, QWidget

__all__ = [
    "INVALID_STYLE",
    "BusyClock",
    "Notice",
    "clear_invalid",
    "is_invalid",
    "mark_invalid",
    "refused",
    "submit",
    "tell",
]

INVALID_STYLE = '*[invalid="true"] { border: 2px solid #c62828; background: #fdecea; }'
INVALID_BACKGROUND = QColor("#f8c9c4")
_REASON_ROLE = Qt.UserRole + 17  # where a table cell keeps the reason it was refused for

Target = QWidget | QTableWidgetItem
_pending: list[list] = []  # [target, reason or None] for each input being submitted


class Notice(QEvent):
    """A message for the window: ``text``, an ``error`` (a refusal) or a note."""

    TYPE = QEvent.Type(QEvent.registerEventType())

    def __init__(self, text: str, error: bool) -> None:
        super().__init__(Notice.TYPE)
        self.text, self.error = text, error


def tell(target: Target, text: str, error: bool = False) -> bool:
    """Give ``text`` to the first of ``target``'s parents that accepts a :class:`Notice`
    (the main window); False if none did."""
    w = target.tableWidget() if isinstance(target, QTableWidgetItem) else target
    notice = Notice(text, error)
    while w is not None:
        notice.ignore()
        QCoreApplication.sendEvent(w, notice)
        if notice.isAccepted():
            return True
        w = w.parentWidget()
    return False


def mark_invalid(target: Target, reason: str) -> None:
    """Mark ``target`` as holding a refused value and show ``reason`` in the window."""
    if isinstance(target, QTableWidgetItem):
        table = target.tableWidget()
        blocked = table.blockSignals(True) if table is not None else False
        try:
            target.setBackground(QBrush(INVALID_BACKGROUND))
            target.setToolTip(reason)
            target.setData(_REASON_ROLE, reason)
        finally:
            if table is not None:
                table.blockSignals(blocked)
    else:
        if INVALID_STYLE not in target.styleSheet():
            target.setStyleSheet(target.styleSheet() + INVALID_STYLE)
        target.setProperty("invalid", True)
        target.setToolTip(reason)
        target.style().unpolish(target)
        target.style().polish(target)
    tell(target, reason, error=True)


def clear_invalid(target: Target) -> None:
    """Remove the mark of :func:`mark_invalid` (nothing if there is none)."""
    if not is_invalid(target):
        return
    if isinstance(target, QTableWidgetItem):
        table = target.tableWidget()
        blocked = table.blockSignals(True) if table is not None else False
        try:
            target.setBackground(QBrush())
            target.setToolTip("")
            target.setData(_REASON_ROLE, None)
        finally:
            if table is not None:
                table.blockSignals(blocked)
    else:
        target.setProperty("invalid", False)
        target.setToolTip("")
        target.style().unpolish(target)
        target.style().polish(target)


def is_invalid(target: Target) -> bool:
    if isinstance(target, QTableWidgetItem):
        return target.data(_REASON_ROLE) is not None
    return bool(target.property("invalid"))


def invalid_reason(target: Target) -> str:
    return target.toolTip() if is_invalid(target) else ""


def submit(target: Target, emit: Callable[[], object]) -> str | None:
    """Run ``emit()``, which hands the input of ``target`` to the model; return the reason
    the model refused it with, or None if it was accepted."""
    entry = [target, None]
    _pending.append(entry)
    try:
        emit()
    finally:
        # by identity: a submit nested in this one (a field handing its value over again
        # while a question about it is open) has an equal entry
        del _pending[next(i for i, e in enumerate(_pending) if e is entry)]
    return entry[1]


def refused(reason: str) -> bool:
    """Called by the window for every refusal it shows; True if an input being submitted
    was the one refused (the first refusal counts)."""
    if not _pending:
        return False
    if _pending[-1][1] is None:
        _pending[-1][1] = reason
    return True


class BusyClock(QLabel):
    """The seconds since the window began what it is doing ("0 s", "1 s", ...), shown
    while it is busy (:meth:`set_busy`), updated once a second; a new stage (solving the
    net, then computing the smooth surface) counts from 0 again."""

    def __init__(self, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self.setToolTip("Seconds this computation has taken so far")
        self.setVisible(False)
        self._since = 0.0
        self._doing = ""
        self._timer = QTimer(self, interval=1000)
        self._timer.timeout.connect(self._tick)

    def set_busy(self, doing: str) -> None:
        """What is being done ("" when idle)."""
        if doing == self._doing:
            return
        self._doing = doing
        if doing:
            self._since = time.monotonic()
            self._timer.start()
            self._tick()
        else:
            self._timer.stop()
        self.setVisible(bool(doing))

    def _tick(self) -> None:
        self.setText(f"{time.monotonic() - self._since:.0f} s")
