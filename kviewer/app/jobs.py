"""One mechanism for everything long: solves, smooth frames, mesh exports, convergence
studies (threads) and movies (a separate process).

``start(fn, *args)`` runs ``fn(ctx, *args)`` on a worker thread and returns a :class:`Job`
at once. Whatever happens, the job ends with exactly one of ``succeeded(result)``,
``failed(message)`` or ``cancelled()``, then ``finished()``: every exception is caught (a
user's mistake, ValueError, becomes its message; anything else a short "internal error"
with the traceback on stderr), so no flag is ever left pending. ``fn`` reports progress
with ``ctx.progress(fraction, text)`` and calls ``ctx.check()`` between its phases, which
raises :class:`Cancelled` once ``job.cancel()`` was asked (the numba kernels cannot be
interrupted, so a job stops at its next check). The same habits as superqt's
``WorkerBase`` (always ``finished``, ``quit`` to cancel), without the dependency.

:class:`LatestJob` keeps one job for one purpose with the latest request winning (the
controller's net and smooth solves, the teaching views' preparation).

``start_process(argv)`` runs a command (``python -m kviewer movie ...``) as a Job: its
progress is read from the lines it prints in the protocol of :mod:`kviewer.core.progress`,
``cancel()`` terminates it (the command removes its partial file on SIGTERM), a non-zero
exit is a failure with its last line.

Signals are emitted on the GUI thread: the worker thread only emits the Job's private
relay signals, which Qt queues to the Job (it lives on the GUI thread).
"""

from __future__ import annotations

import contextlib
import glob
import os
import re
import sys
import threading
import traceback
import uuid
from collections.abc import Callable
from typing import Any

from PySide6.QtCore import (
    QObject,
    QProcess,
    QProcessEnvironment,
    QRunnable,
    QThreadPool,
    QTimer,
    Signal,
    Slot,
)

from ..core.files import PART_PREFIX, PART_TAG_ENV
from ..core.progress import PROGRESS_ENV, read_progress

__all__ = ["Cancelled", "Job", "JobContext", "LatestJob", "start", "start_process"]


class Cancelled(Exception):
    """Raised by :meth:`JobContext.check` after the job was asked to stop."""


class Job(QObject):
    """A running piece of work; see the module docstring."""

    progressed = Signal(float, str)
    succeeded = Signal(object)
    failed = Signal(str)
    cancelled = Signal()
    finished = Signal()
    _relay_progress = Signal(float, str)
    _relay_end = Signal(str, object)

    def __init__(self, name: str, key: Any = None) -> None:
        super().__init__()
        self.name, self.key = name, key
        self.state = "running"  # then "done", "failed" or "cancelled"
        self.result: Any = None
        self.error = ""
        self._stop = threading.Event()
        self._relay_progress.connect(self._on_progress)
        self._relay_end.connect(self._on_end)

    @property
    def running(self) -> bool:
        return self.state == "running"

    @property
    def cancel_requested(self) -> bool:
        return self._stop.is_set()

    def cancel(self) -> None:
        """Ask the job to stop at its next check (it still ends with ``finished``)."""
        self._stop.set()

    @Slot(float, str)
    def _on_progress(self, fraction: float, text: str) -> None:
        if self.running:
            self.progressed.emit(fraction, text)

    @Slot(str, object)
    def _on_end(self, state: str, value: Any) -> None:
        if not self.running:
            return
        self.state = state
        if state == "done":
            self.result = value
            self.succeeded.emit(value)
        elif state == "failed":
            self.error = str(value)
            self.failed.emit(self.error)
        else:
            self.cancelled.emit()
        self.finished.emit()


class JobContext:
    """What a job function gets: progress reports and cancellation checks."""

    def __init__(self, job: Job) -> None:
        self._job = job

    def progress(self, fraction: float, text: str = "") -> None:
        self.check()
        self._job._relay_progress.emit(float(fraction), text)

    def check(self) -> None:
        if self._job.cancel_requested:
            raise Cancelled

    @property
    def cancelled(self) -> bool:
        return self._job.cancel_requested


def describe_error(exc: BaseException, name: str) -> str:
    """The one line a user reads for an exception of a job called ``name``."""
    if isinstance(exc, ValueError):
        return str(exc)
    if isinstance(exc, MemoryError):
        return f"{name}: not enough memory"
    if isinstance(exc, OSError):
        return f"{name}: {exc.strerror or exc}" + (f": {exc.filename}" if exc.filename else "")
    return f"internal error in {name}: {type(exc).__name__}: {exc} (details on the terminal)"


class _Runnable(QRunnable):
    def __init__(self, job: Job, fn: Callable, args: tuple, kwargs: dict) -> None:
        super().__init__()
        self.setAutoDelete(True)
        self.job, self.fn, self.args, self.kwargs = job, fn, args, kwargs

    def run(self) -> None:
        job = self.job
        try:
            if job.cancel_requested:
                raise Cancelled
            result = self.fn(JobContext(job), *self.args, **self.kwargs)
            end = ("done", result)
        except Cancelled:
            end = ("cancelled", None)
        except Exception as exc:  # noqa: BLE001 - the error boundary of every job
            if not isinstance(exc, (ValueError, MemoryError, OSError)):
                traceback.print_exc()
            end = ("failed", describe_error(exc, job.name))
        self.fn = self.args = self.kwargs = None  # free big arguments before the relay
        try:
            job._relay_end.emit(*end)
        except RuntimeError:  # pragma: no cover - the application is gone
            pass


_pool: QThreadPool | None = None


def pool() -> QThreadPool:
    """kviewer's thread pool: net, smooth, an export and a study can run side by side."""
    global _pool
    if _pool is None:
        _pool = QThreadPool()
        _pool.setMaxThreadCount(6)
        _pool.setExpiryTimeout(-1)
    return _pool


def start(fn: Callable, *args, name: str = "job", key: Any = None, **kwargs) -> Job:
    """Run ``fn(ctx, *args, **kwargs)`` on a worker thread; returns its Job at once."""
    job = Job(name, key)
    pool().start(_Runnable(job, fn, args, kwargs))
    return job


KILL_AFTER_MS = 30000


class LatestJob(QObject):
    """One job at a time for one purpose, the latest request winning.

    :meth:`want` starts a job for a key when none runs; while one runs for another key it
    is cancelled (its result is then dropped by whoever checks the key) and nothing new
    starts. When the job ends, ``on_finished`` is called, which asks again: so only the
    latest request is ever started after the one in flight, and requests in between are
    never computed (the net solves of the controller, the prepared views of the panel).
    Give it the object that owns it as ``parent``: once that is deleted, a job that ends
    later calls nothing (a lambda connected to the job would call into deleted widgets).
    """

    def __init__(self, on_finished: Callable[[], None], parent: QObject | None = None) -> None:
        super().__init__(parent)
        self.job: Job | None = None
        self._on_finished = on_finished

    def want(
        self, key: Any, start: Callable[[], Job], *, cancel: bool = True, failed: bool = False
    ) -> Job | None:
        """The job ``start()`` gives for ``key`` if none runs (None otherwise).

        A running job of another key is cancelled unless ``cancel`` is False (a drag
        keeps its frames coming); ``failed``: ``key`` failed before, so nothing new is
        started for it (it is tried again when the key changes).
        """
        running = self.job
        if running is not None:
            if cancel and running.key != key:
                running.cancel()  # its end calls on_finished, which asks again
            return None
        if failed:
            return None
        job = self.job = start()
        job.finished.connect(self._ended)  # a slot of self: dropped when self is deleted
        return job

    def _ended(self) -> None:
        if self.job is self.sender():
            self.job = None
        self._on_finished()


class _ProcessJob(Job):
    def __init__(self, argv: list[str], name: str, folder: str | None) -> None:
        super().__init__(name)
        self.folder, self.tag = folder, uuid.uuid4().hex
        self.proc = QProcess(self)
        env = QProcessEnvironment.systemEnvironment()
        env.insert(PART_TAG_ENV, self.tag)
        env.insert(PROGRESS_ENV, "1")
        self.proc.setProcessEnvironment(env)
        self.proc.setProcessChannelMode(QProcess.MergedChannels)
        self.proc.readyReadStandardOutput.connect(self._read)
        self.proc.finished.connect(self._exited)
        self.proc.errorOccurred.connect(self._error)
        self._last = ""
        self._buffer = ""
        self.proc.start(argv[0], argv[1:])

    def cancel(self) -> None:
        super().cancel()
        if self.proc.state() != QProcess.NotRunning:
            # SIGTERM: the command removes its partial file as soon as its main thread is
            # back from the frame it renders (a frame with the smooth surface can take
            # seconds); SIGKILL only if it is still there long after
            self.proc.terminate()
            QTimer.singleShot(KILL_AFTER_MS, self._kill)

    def _kill(self) -> None:
        if self.proc.state() != QProcess.NotRunning:
            self.proc.kill()

    def _read(self) -> None:
        self._buffer += bytes(self.proc.readAllStandardOutput()).decode(errors="replace")
        *lines, self._buffer = re.split(r"[\r\n]", self._buffer)
        for line in filter(None, (ln.strip() for ln in lines)):
            step = read_progress(line)
            if step is None:
                self._last = line  # what it said last: "wrote ..." or the error
            else:
                self._on_progress(*step)

    def _remove_partials(self) -> None:
        """Remove the temporary files this process left in ``folder`` (it removes them
        itself on SIGTERM, but not if it crashed or was killed)."""
        if self.folder:
            for p in glob.glob(os.path.join(self.folder, f"{PART_PREFIX}{self.tag}-*")):
                with contextlib.suppress(OSError):
                    os.unlink(p)

    def _exited(self, code: int, status) -> None:
        self._read()
        if not (status == QProcess.NormalExit and code == 0):
            self._remove_partials()
        if self._buffer.strip():
            self._last = self._buffer.strip()
        if self.cancel_requested:
            self._on_end("cancelled", None)
        elif status == QProcess.NormalExit and code == 0:
            self._on_end("done", self._last)
        else:
            self._on_end("failed", self._last or f"{self.name} stopped (exit status {code})")

    def _error(self, error) -> None:
        if error == QProcess.FailedToStart:
            self._on_end("failed", f"{self.name}: could not start {self.proc.program()}")


def start_process(args: list[str], name: str = "process", folder: str | None = None) -> Job:
    """Run ``python -m kviewer <args>`` as a Job (see the module docstring); ``folder``:
    where it writes, cleaned of its temporary files if it ends any other way than well."""
    return _ProcessJob([sys.executable, "-m", "kviewer", *args], name, folder)
