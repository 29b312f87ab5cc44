"""Solving off the GUI thread.

Two worker threads, each with its own :class:`Pipeline` (its caches are not shared): one
for the net (fast: previews while dragging, full solves, new lambdas) and one for the
smooth reference (slow). Every request carries a job number; a worker skips a request
that a newer one has overtaken before it started, and the service drops any result that
is stale when it arrives, so only the latest edit is ever shown. The numba kernels
release the GIL, so the GUI stays responsive while they run.
"""

from __future__ import annotations

from PySide6.QtCore import QObject, QThread, Signal, Slot

from ..core.pipeline import Pipeline
from ..core.session import Session

__all__ = ["SolveService"]


class _Worker(QObject):
    done = Signal(int, object)
    failed = Signal(int, str)

    def __init__(self, kind: str) -> None:
        super().__init__()
        self.kind = kind
        self.pipeline = Pipeline()
        self.latest = 0  # written by the GUI thread; an int store is atomic

    @Slot(int, object, object)
    def run(self, job: int, session: Session, options: dict) -> None:
        if job < self.latest:
            return  # overtaken before it started
        try:
            if self.kind == "net":
                result = self.pipeline.net_frame(session, **options)
            else:
                result = self.pipeline.smooth_frame(session, **options)
        except (ValueError, RuntimeError, FloatingPointError) as exc:
            self.failed.emit(job, str(exc))
            return
        self.done.emit(job, result)


class SolveService(QObject):
    """``request_net`` / ``request_smooth`` return at once; results come as signals."""

    netReady = Signal(object)
    smoothReady = Signal(object)
    failed = Signal(str)
    _run_net = Signal(int, object, object)
    _run_smooth = Signal(int, object, object)

    def __init__(self, parent: QObject | None = None) -> None:
        super().__init__(parent)
        self._jobs = {"net": 0, "smooth": 0}
        self._threads: list[QThread] = []
        self._workers: dict[str, _Worker] = {}
        # results arrive through slots of this object, so they run on the GUI thread
        for kind, signal, done, failed in (
            ("net", self._run_net, self._net_done, self._net_failed),
            ("smooth", self._run_smooth, self._smooth_done, self._smooth_failed),
        ):
            thread = QThread(self)
            thread.setObjectName(f"kviewer-{kind}")
            worker = _Worker(kind)
            worker.moveToThread(thread)
            signal.connect(worker.run)
            worker.done.connect(done)
            worker.failed.connect(failed)
            thread.start()
            self._threads.append(thread)
            self._workers[kind] = worker
        self.pending = {"net": False, "smooth": False}

    def _submit(self, kind: str, signal, session: Session, options: dict) -> None:
        self._jobs[kind] += 1
        job = self._jobs[kind]
        self._workers[kind].latest = job
        self.pending[kind] = True
        signal.emit(job, session, options)

    def request_net(
        self, session: Session, n: int | None = None, morph: float | None = None
    ) -> None:
        """The net frame of ``session`` (at n cells, blended at ``morph``), see Pipeline."""
        self._submit("net", self._run_net, session, {"n": n, "morph": morph})

    def request_smooth(self, session: Session, morph: float | None = None) -> None:
        self._submit("smooth", self._run_smooth, session, {"morph": morph})

    def kept_smooth(self, session: Session, morph: float | None = None):
        """A smooth frame the smooth worker computed before, or None (no work queued)."""
        return self._workers["smooth"].pipeline.kept_smooth_frame(session, morph=morph)

    @Slot(int, object)
    def _net_done(self, job: int, result) -> None:
        self._done("net", job, result, self.netReady)

    @Slot(int, object)
    def _smooth_done(self, job: int, result) -> None:
        self._done("smooth", job, result, self.smoothReady)

    @Slot(int, str)
    def _net_failed(self, job: int, message: str) -> None:
        self._failed("net", job, message)

    @Slot(int, str)
    def _smooth_failed(self, job: int, message: str) -> None:
        self._failed("smooth", job, message)

    def _done(self, kind: str, job: int, result, signal) -> None:
        if job == self._jobs[kind]:  # a stale result is dropped
            self.pending[kind] = False
            signal.emit(result)

    def _failed(self, kind: str, job: int, message: str) -> None:
        if job == self._jobs[kind]:
            self.pending[kind] = False
            self.failed.emit(message)

    def shutdown(self) -> None:
        for t in self._threads:
            t.quit()
        for t in self._threads:
            t.wait(10000)
