"""SessionModel: the one editable state of the window, with Qt signals and undo.

The session itself is an immutable :class:`kviewer.core.session.Session`; an edit replaces
it by a validated copy. Undo commands store the two sessions (they are small), so undo and
redo restore every field exactly. A drag previews without touching the undo stack and
pushes one command, from the state before the drag, when it ends.
"""

from __future__ import annotations

from PySide6.QtCore import QObject, Signal
from PySide6.QtGui import QUndoCommand, QUndoStack

from ..core.session import Session

__all__ = ["SessionModel"]

_MERGE_IDS: dict[str, int] = {}


def _merge_id(key: str | None) -> int:
    if key is None:
        return -1
    return _MERGE_IDS.setdefault(key, len(_MERGE_IDS) + 1)


class _SetSession(QUndoCommand):
    def __init__(
        self, model: SessionModel, old: Session, new: Session, text: str, merge: str | None
    ):
        super().__init__(text)
        self.model, self.old, self.new = model, old, new
        self._id = _merge_id(merge)

    def id(self) -> int:  # noqa: A003 - Qt's name
        return self._id

    def mergeWith(self, other: QUndoCommand) -> bool:  # consecutive slider steps: one command
        if other.id() != self._id or self._id < 0:
            return False
        self.new = other.new
        return True

    def redo(self) -> None:
        self.model._set(self.new)

    def undo(self) -> None:
        self.model._set(self.old)


class SessionModel(QObject):
    """Holds the session. ``changed(old, new)`` fires after every replacement;
    ``error(message)`` when an edit is refused (and nothing changed)."""

    changed = Signal(object, object)
    error = Signal(str)

    def __init__(self, session: Session, parent: QObject | None = None) -> None:
        super().__init__(parent)
        self._session = session
        self.undo_stack = QUndoStack(self)
        self._drag_base: Session | None = None

    @property
    def session(self) -> Session:
        return self._session

    def _set(self, new: Session) -> None:
        old, self._session = self._session, new
        if old != new:
            self.changed.emit(old, new)

    def _replace(self, changes: dict) -> Session | None:
        try:
            return self._session.replace(**changes)
        except ValueError as exc:
            self.error.emit(str(exc))
            return None

    def apply(self, text: str, merge: str | None = None, **changes) -> bool:
        """Validate and apply ``changes`` as one undoable step; False if refused."""
        new = self._replace(changes)
        if new is None:
            return False
        if new != self._session:
            self.undo_stack.push(_SetSession(self, self._session, new, text, merge))
        return True

    def reset(self, session: Session, text: str = "Load") -> None:
        """Replace the whole session (preset, file) as one undoable step."""
        session.validate()
        self.undo_stack.push(_SetSession(self, self._session, session, text, None))

    def start(self, session: Session) -> None:
        """Replace the whole session as the start of a new document (a preset, File > New,
        an opened file): no undo step, the history cleared, the stack clean."""
        session.validate()
        self._drag_base = None
        self.undo_stack.clear()
        self._set(session)

    # --- drags ------------------------------------------------------------------
    def begin_drag(self) -> None:
        self._drag_base = self._session

    def preview(self, **changes) -> bool:
        """Change the session live during a drag (no undo step yet)."""
        new = self._replace(changes)
        if new is None:
            return False
        self._set(new)
        return True

    @property
    def dragging(self) -> bool:
        return self._drag_base is not None

    def end_drag(self, text: str) -> None:
        base, self._drag_base = self._drag_base, None
        if base is not None and base != self._session:
            new = self._session
            self._session = base  # the command's redo sets it again and emits
            self.undo_stack.push(_SetSession(self, base, new, text, None))
            if self._session is not new:  # pragma: no cover - defensive
                self._set(new)
        elif base is not None:
            self.changed.emit(base, self._session)  # ends the preview: re-solve fully
