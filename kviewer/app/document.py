"""The document behind the window: its file, whether it has unsaved edits, the question
before they are replaced, and the recovery file that survives a crash.

* **Modified.** The model's ``QUndoStack`` knows it: the document is modified when the
  stack is not at its clean index. ``cleanChanged`` drives ``setWindowModified``, and the
  title ``kviewer - name[*]`` shows the marker.
* **Save / Discard / Cancel.** :meth:`Document.maybe_save` asks before anything replaces
  a modified document (quit, open, new, preset) and is False when the user cancels.
* **New documents.** :meth:`Document.start` replaces the session without an undo step and
  clears the history: a preset, File > New and an opened file each begin a document of
  their own (a preset's is untitled, so Ctrl+S asks for a name instead of overwriting the
  file that was open before).
* **Opening** reads and parses the file in a job (:mod:`kviewer.app.jobs`), never on the
  GUI thread.
* **Recovery.** Every few seconds, when the session changed since the last write and the
  document is modified, the session goes to ``recovery/recovery-<id>.json`` beside the
  settings file (written by a job, atomically). A ``QLockFile`` beside it says that its
  window is alive; the file is removed on save, on a clean close and when undo returns to
  the saved state. At the next start a recovery file whose lock is stale (its process
  died) is offered: "Recover unsaved work from <time>?".

Every question goes through the window's :class:`~kviewer.app.prompter.Prompter`
(``window.prompter``).
"""

from __future__ import annotations

import contextlib
import glob
import json
import os
import threading
import time
import uuid
from collections.abc import Callable

import shiboken6
from PySide6.QtCore import QLockFile, QObject, QTimer, Signal
from PySide6.QtWidgets import QMessageBox, QWidget

from ..core.files import write_atomic
from ..core.session import Session
from . import jobs
from .model import SessionModel

__all__ = ["RECOVERY_FORMAT", "Document"]

RECOVERY_FORMAT = "kviewer-recovery"


def _orphan_lock(path: str) -> QLockFile | None:
    """The lock of recovery file ``path``, taken, if the process that wrote it is gone."""
    lock = QLockFile(path + ".lock")
    lock.setStaleLockTime(0)  # stale only when its process is dead, whatever its age
    return lock if lock.tryLock(0) else None


class Document(QObject):
    """The file, modified state and recovery of ``window``'s session (see the module
    docstring). ``opened(path, ok)`` fires when a :meth:`read` has ended."""

    opened = Signal(str, bool)
    RECOVERY_INTERVAL_MS = 5000

    def __init__(self, window: QWidget, model: SessionModel) -> None:
        super().__init__(window)
        self.window, self.model = window, model
        self.path: str | None = None
        self.recovery_dir = os.path.join(
            os.path.dirname(os.path.abspath(window.settings.fileName())), "recovery"
        )
        self.recovery_path = os.path.join(
            self.recovery_dir, f"recovery-{uuid.uuid4().hex[:12]}.json"
        )
        self._lock: QLockFile | None = None  # taken when the first recovery is written
        self._io = threading.Lock()  # orders the writer jobs and the removal
        self._written = 0  # the sequence number of the recovery on disk
        self._seq = 0
        self._dirty = False  # the session changed since the last recovery write
        self._closed = False
        self._read_job: jobs.Job | None = None
        self._jobs: set[jobs.Job] = set()

        model.undo_stack.cleanChanged.connect(self._on_clean_changed)
        model.changed.connect(self._on_changed)
        self.timer = QTimer(self)
        self.timer.setInterval(self.RECOVERY_INTERVAL_MS)
        self.timer.timeout.connect(self.write_recovery)
        self.timer.start()
        QTimer.singleShot(0, self, self.offer_recovery)

    # --- state -----------------------------------------------------------------------
    @property
    def modified(self) -> bool:
        return not self.model.undo_stack.isClean()

    @property
    def name(self) -> str:
        if self.path:
            return os.path.basename(self.path)
        preset = self.model.session.preset
        return f"untitled ({preset})" if preset else "untitled"

    def update_title(self) -> None:
        self.window.setWindowTitle(f"kviewer - {self.name}[*]")
        self.window.setWindowModified(self.modified)

    def _on_clean_changed(self, clean: bool) -> None:
        if self._closed or not shiboken6.isValid(self.window):
            return  # the stack is being torn down with the window
        self.window.setWindowModified(not clean)
        if clean:
            self.remove_recovery()

    def _on_changed(self, old, new) -> None:
        self._dirty = True

    # --- replacing the document -----------------------------------------------------
    def maybe_save(self) -> bool:
        """Ask Save / Discard / Cancel if the document is modified; True if its work is
        saved or may go."""
        if not self.modified or self._closed:
            return True
        reply = self.window.prompter.ask(
            "save-changes",
            f"{self.name} has unsaved changes. Save them first?",
        )
        if reply == QMessageBox.Save:
            return bool(self.window.save())
        return reply == QMessageBox.Discard

    def start(self, session: Session, path: str | None = None) -> None:
        """Begin a new document on ``session`` (from ``path``, None: untitled)."""
        self.path = path
        self.model.start(session)
        self.remove_recovery()
        self.update_title()

    def saved(self, path: str) -> None:
        """The session was written to ``path``: that is the document's file now."""
        self.path = path
        self.model.undo_stack.setClean()
        self.remove_recovery()
        self.update_title()

    # --- opening -----------------------------------------------------------------------
    def read(self, path: str, done: Callable[[str, Session | None, str], bool]) -> jobs.Job:
        """Read and parse ``path`` in a job, returned at once; when it ends, ``done(path,
        session or None, reason)`` runs on the GUI thread (a later read supersedes an
        earlier one) and :attr:`opened` tells its result."""
        job = jobs.start(lambda ctx, p: Session.load(p), path, name=f"open {path}")
        self._read_job = job
        self._jobs.add(job)

        def finished() -> None:
            self._jobs.discard(job)
            if job is not self._read_job:
                return  # superseded
            self._read_job = None
            reason = job.error or "cancelled"
            session = job.result if job.state == "done" else None
            ok = done(path, session, "" if session is not None else reason)
            self.opened.emit(path, bool(ok))

        job.finished.connect(finished)
        return job

    # --- recovery ------------------------------------------------------------------------
    def write_recovery(self) -> None:
        """Write the session to the recovery file if it changed since the last write and
        is not saved (the timer calls this every few seconds)."""
        if self._closed or not self._dirty or not self.modified:
            return
        try:
            data = json.dumps(
                {
                    "format": RECOVERY_FORMAT,
                    "saved": time.time(),
                    "path": self.path,
                    "session": self.model.session.to_dict(),
                }
            ).encode()
        except (TypeError, ValueError):  # a curve given by a Python function: not savable
            return
        if self._lock is None:
            os.makedirs(self.recovery_dir, exist_ok=True)
            lock = QLockFile(self.recovery_path + ".lock")
            if not lock.tryLock(0):
                return
            self._lock = lock
        self._dirty = False
        self._seq += 1
        job = jobs.start(self._write, self._seq, data, name="recovery file")
        self._jobs.add(job)
        job.failed.connect(lambda msg: self.window.show_error(f"Recovery file: {msg}"))
        job.finished.connect(lambda: self._jobs.discard(job))

    def _write(self, ctx, seq: int, data: bytes) -> None:
        with self._io:
            if seq > self._written:  # an older write arriving late never wins
                write_atomic(self.recovery_path, data)
                self._written = seq

    def remove_recovery(self) -> None:
        with self._io:
            self._written = self._seq = self._seq + 1  # writes still queued are now old
            with contextlib.suppress(FileNotFoundError):
                os.unlink(self.recovery_path)
        self._dirty = False

    def close(self) -> None:
        """A clean close: no recovery is left behind."""
        if self._closed:
            return
        self._closed = True
        self.timer.stop()
        self.model.undo_stack.cleanChanged.disconnect(self._on_clean_changed)
        self.remove_recovery()
        if self._lock is not None:
            self._lock.unlock()
            self._lock = None

    def orphans(self) -> list[str]:
        """Recovery files left by windows whose process died, newest first."""
        files = glob.glob(os.path.join(self.recovery_dir, "recovery-*.json"))
        files = [f for f in files if f != self.recovery_path]
        return sorted(files, key=os.path.getmtime, reverse=True)

    def offer_recovery(self) -> None:
        """Offer the newest recovery file of a crashed window (a box that does not block
        the window); Recover puts it back as an undoable, unsaved edit, Discard removes
        it, Not now (or closing the box, or an answer of None) leaves it for the next
        start."""
        for path in self.orphans():
            lock = _orphan_lock(path)
            if lock is None:
                continue  # its window is still open
            try:
                with open(path, encoding="utf-8") as fh:
                    data = json.load(fh)
                if data.get("format") != RECOVERY_FORMAT:
                    raise ValueError("not a kviewer recovery file")
                session = Session.from_dict(data["session"])
                when = time.strftime("%Y-%m-%d %H:%M:%S", time.localtime(data["saved"]))
                origin = data.get("path")
            except (OSError, ValueError, KeyError, TypeError) as exc:
                self.window.show_error(f"Unreadable recovery file {path} removed: {exc}")
                os.unlink(path)
                lock.unlock()
                continue
            where = f" ({os.path.basename(origin)})" if origin else ""
            text = f"Recover unsaved work from {when}{where}?"
            self._offer(path, lock, session, origin, text)
            return

    def _offer(self, path, lock, session, origin, text) -> None:
        def reply(value) -> None:
            if value == QMessageBox.Yes:
                self.path = origin
                self.model.reset(session, "Recover unsaved work")  # modified, undoable
                self.update_title()
                self._dirty = True
                self.write_recovery()  # now ours: a second crash keeps it
            if value in (QMessageBox.Yes, QMessageBox.No):
                with contextlib.suppress(FileNotFoundError):
                    os.unlink(path)
            lock.unlock()  # a box closed without an answer leaves the file for next time

        self.window.prompter.recover(text, reply)
