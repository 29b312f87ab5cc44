"""FrameController: between the session model and the window. It owns the jobs that
compute frames, decides what to compute next, and says when a new picture is ready.
No widgets: the window shows what it is told, the animator and the tests talk to it.

What is wanted is one :class:`~kviewer.core.pipeline.FrameKey`: the session's, at the
preview resolution while a knot is dragged, with an animation's lambda, n or Baecklund
blend while one runs or is paused (an *override*: it is never written into the session;
:meth:`keep_override` does that, as an undoable edit).

Rules, all in :meth:`update`:

* one net job and one smooth job at a time (each kind has its own Pipeline, used by one
  job at a time); a new edit waits for the job in flight and then the latest edit is
  solved (edits never queue up). Outside a drag an overtaken job is also cancelled, so
  going from n = 4096 back to n = 128 does not wait for the big solve.
* the smooth frame is computed for a net frame of the same key only (it measures the
  distance to that net at every vertex); while the smooth surface is needed and a knot is
  dragged, the net job computes the smooth preview of its net right after it (one job,
  no second one to wait for), and the two always appear together (a net solved without
  it, when the overlay was turned on mid-drag, is held back until a smooth job's preview
  arrives); outside drags the net of another surface (a preset, a file, an edit) waits
  up to :data:`HOLD_MS` for its smooth surface, so that the two appear together in one
  picture (a picture of the net alone drawn meanwhile took the cores from the smooth
  solve: the Amsler preset's whole picture came a fifth later); after that, and in a
  stream of edits (a slider moved), the net is shown alone and the smooth surface is
  hidden until its own frame is there. The smooth solution needs no net: outside drags
  and animations it is solved beside the net (a *prepare* job), so the smooth frame
  after the net only interpolates it and measures the distance.
* a key whose job failed is not tried again until something changes; the failure is
  reported once, and the readouts say so instead of "computing".
"""

from __future__ import annotations

from dataclasses import replace

from PySide6.QtCore import QObject, QTimer, Signal

from ..core.grid import check_grid, coarser
from ..core.pipeline import DISPLAY_MAX, FrameKey, NetFrame, Pipeline, SmoothFrame, needs_smooth
from ..core.session import Session
from . import jobs
from .model import SessionModel

__all__ = ["HOLD_MS", "PREVIEW_N", "FrameController"]

PREVIEW_N = 128  # cells a side while dragging (the full n when it is smaller)
HOLD_MS = 500  # a new surface's net waits this long at most for its smooth surface


def _net_job(
    ctx, pipe: Pipeline, s: Session, key: FrameKey, morph, preview: Pipeline | None = None
) -> tuple[NetFrame, SmoothFrame | str | None]:
    """The net frame, and with ``preview`` (the pipeline of a drag's smooth previews) its
    smooth preview too, computed right after it in the same job (no second job to wait
    for): (net, smooth frame, or why it failed; None without ``preview``)."""
    net = pipe.net_frame(
        s, key.n, key.lam, morph, most=DISPLAY_MAX, cancel=ctx.check, stages=_chain_shown(s)
    )
    if preview is None:
        return net, None
    try:
        smooth = preview.smooth_frame(
            s, key.n, key.lam, morph, net=net, most=DISPLAY_MAX, preview=True, cancel=ctx.check
        )
    except jobs.Cancelled:
        raise
    except Exception as exc:  # the net is shown without its smooth surface, and why
        return net, jobs.describe_error(exc, "smooth")
    return net, smooth


def _prepare_job(ctx, pipe: Pipeline, s: Session, key: FrameKey, morph) -> None:
    pipe.prepare_smooth(s, key.n, key.lam, morph)


def _chain_shown(s: Session) -> bool:
    """Whether the view shows every stage of the chain (so a net frame needs them all)."""
    return s.display.show_chain and bool(s.chain)


def _net_ok(frame: NetFrame | None, key: FrameKey, s: Session) -> bool:
    return (
        frame is not None
        and frame.key == key
        and (frame.F_stages is not None or not _chain_shown(s))
    )


def _smooth_job(ctx, pipe: Pipeline, net: NetFrame, morph, preview) -> SmoothFrame:
    k = net.key
    return pipe.smooth_frame(
        net.session, k.n, k.lam, morph, net=net, most=DISPLAY_MAX, preview=preview, cancel=ctx.check
    )


class FrameController(QObject):
    """``frameReady`` when net_frame / smooth_frame changed; ``busyChanged(text)`` with
    what is being computed ("" when idle); ``failed(message)`` once per failed job."""

    frameReady = Signal()
    busyChanged = Signal(str)
    failed = Signal(str)

    def __init__(self, model: SessionModel, parent: QObject | None = None) -> None:
        super().__init__(parent)
        self.model = model
        self.net_frame: NetFrame | None = None
        self.smooth_frame: SmoothFrame | None = None
        self.override: dict = {}  # lam / n / morph of an animation frame
        self.animating = False  # set by the animator while it plays
        # the drag's smooth previews have their own pipeline: the net job computes them
        # while a smooth job may still use the smooth one
        self._pipes = {name: Pipeline() for name in ("net", "smooth", "preview", "prepare")}
        # one job of each kind at a time, the latest request winning
        self._jobs = {
            name: jobs.LatestJob(self.update, self) for name in ("net", "smooth", "prepare")
        }
        self._held: NetFrame | None = None  # a net frame waiting for its smooth one
        self._hold = QTimer(self, singleShot=True, interval=HOLD_MS)  # outside drags
        self._hold.timeout.connect(self._release)
        # edits in a stream (lambda's or the Amsler angle's slider moved): no net is held,
        # each is shown as it comes (held, none would be shown until the stream ended),
        # until a smooth surface completes the picture
        self._stream = False
        self._prepared: FrameKey | None = None  # the key of the last prepare job started
        self.failures: dict[str, tuple[FrameKey, str]] = {}
        self._busy = ""
        self._shown = 0  # frameReady signals so far
        self._closed = False
        model.changed.connect(self._on_session_change)

    # --- what is wanted -------------------------------------------------------------
    @property
    def dragging(self) -> bool:
        return self.model.dragging

    def wanted(self) -> FrameKey:
        s = self.model.session
        n = self.override.get("n", s.n)
        if self.dragging:
            n = coarser(check_grid(s.r, n), PREVIEW_N)
        return FrameKey.of(s, n, self.override.get("lam"), self.override.get("morph"))

    def needs_smooth(self) -> bool:
        return needs_smooth(self.model.session)

    def is_current(self) -> bool:
        """The full net, and the full smooth surface if needed, of what is wanted are
        the frames shown (not during a drag)."""
        key = self.wanted()
        if self.dragging or not _net_ok(self.net_frame, key, self.model.session):
            return False
        if not self.needs_smooth():
            return True
        return self.smooth_ok(self.net_frame)

    def smooth_ok(self, net: NetFrame | None) -> bool:
        """The smooth frame shown belongs to ``net`` (and is the full-degree one unless a
        drag is on)."""
        f = self.smooth_frame
        return (
            net is not None
            and f is not None
            and f.key == net.key
            and f.max_distance is not None
            and (self.dragging or not f.preview)
        )

    def smooth_state(self) -> str:
        """'off', 'shown', 'computing' or 'failed: reason' for the smooth surface of the
        net shown."""
        if not self.needs_smooth():
            return "off"
        if self.smooth_ok(self.net_frame):
            return "shown"
        fail = self.failures.get("smooth") or (self.dragging and self.failures.get("preview"))
        if fail and self.net_frame is not None and fail[0] == self.net_frame.key:
            return f"failed: {fail[1]}"
        return "computing"

    def shown_is_stale(self) -> bool:
        """The net shown is of another surface than the one wanted (other curves, domain,
        chain, lambda, stage or sampling: a preset or a file just chosen, an edit being
        solved), outside drags and animations, which show their latest frame by design.
        The same surface at another n is not stale: it is what a finer solve will show."""
        f = self.net_frame
        if f is None or self.dragging or self.animating:
            return False
        want = self.wanted()
        return replace(f.key, n=want.n) != want

    # --- overrides (animations) -----------------------------------------------------
    def set_override(self, **values) -> None:
        """Show an animation frame: lam, n and/or morph (None removes one)."""
        new = {k: v for k, v in {**self.override, **values}.items() if v is not None}
        if new != self.override:
            self.override = new
            self.update()

    def clear_override(self) -> None:
        self.set_override(lam=None, n=None, morph=None)

    def keep_override(self) -> bool:
        """Write the animation frame's lambda / n into the session (one undoable edit)."""
        changes = {k: v for k, v in self.override.items() if k in ("lam", "n")}
        if "morph" in self.override:
            changes["stage"] = round(self.override["morph"])
        if not changes:
            return False
        self.override = {}
        return self.model.apply("Keep animation frame", **changes)

    # --- jobs -----------------------------------------------------------------------
    def _on_session_change(self, old: Session, new: Session) -> None:
        if not self.animating and replace(old, display=new.display) != new:
            self.override = {}  # an edit while paused: show the session again
        elif self.override.get("morph") is not None and new.chain != old.chain:
            self.override.pop("morph")  # a blend of another chain means nothing
        shown = self._shown
        self.update()
        if (
            old.display != new.display
            and self.net_frame is not None
            and shown == self._shown
            and not self.shown_is_stale()
        ):
            self._ready()  # display options: show at once what is there (once); another
            # surface shown (a preset just chosen) is not drawn again: it is drawn with its
            # own options, and the window dims it if its successor takes long (STALE_MS)

    def _ready(self) -> None:
        self._shown += 1
        self.frameReady.emit()

    def update(self) -> None:
        """Start what is missing for the wanted key (see the module docstring)."""
        if self._closed:
            return
        key, s = self.wanted(), self.model.session
        held = self._held
        if self._hold.isActive() and (self.dragging or held is None or held.key != key):
            self._hold.stop()  # a net held for a surface not wanted any more, or a drag
            self._held = None  # began: its frames come at the preview's n
            self._stream = True  # edits come faster than smooth surfaces: hold no more
        elif self._hold.isActive() and not needs_smooth(s):
            self._hold.stop()  # the smooth surface turned off: nothing to wait for
            self._held = None
            self._show_net(held)
        if not self.dragging:
            if not self._hold.isActive():
                self._held = None  # the drag ended: its held preview is not wanted
            self.failures.pop("preview", None)  # nor why a preview failed
        if self._held is None and not _net_ok(self.net_frame, key, s):
            self._want_net(s, key)
            if needs_smooth(s) and not (self.dragging or self.animating):
                self._prepare_smooth(s, key)
        target = self._held
        if target is None and self.net_frame is not None and self.net_frame.key == key:
            target = self.net_frame
        if needs_smooth(s) and target is not None and not self.smooth_ok(target):
            self._want_smooth(target)
        self._report_busy()

    def _want_net(self, s: Session, key: FrameKey) -> None:
        morph = self.override.get("morph")
        preview = self._pipes["preview"] if self.dragging and needs_smooth(s) else None
        job = self._jobs["net"].want(
            key,
            lambda: jobs.start(
                _net_job, self._pipes["net"], s, key, morph, preview, name="net", key=key
            ),
            cancel=not self.dragging,
            failed=self.failures.get("net", (None,))[0] == key,
        )
        if job is not None:
            job.succeeded.connect(self._net_done)
            job.failed.connect(lambda m, k=key: self._failed("net", k, m))

    def _prepare_smooth(self, s: Session, key: FrameKey) -> None:
        """Solve the smooth surface of ``key`` beside its net (into the shared store,
        where the smooth job finds it or waits for it); its failure is the smooth job's
        to report."""
        if key == self._prepared or self._pipes["smooth"].kept_smooth_frame(key, most=DISPLAY_MAX):
            return  # once a key: its end asks again while the net is still solved
        morph = self.override.get("morph")
        job = self._jobs["prepare"].want(
            key,
            lambda: jobs.start(
                _prepare_job, self._pipes["prepare"], s, key, morph, name="prepare", key=key
            ),
        )
        if job is not None:
            self._prepared = key

    def _want_smooth(self, net: NetFrame) -> None:
        preview = self.dragging
        pipe = self._pipes["smooth"]
        for p in (False, True) if preview else (False,):  # a full frame serves a drag too
            kept = pipe.kept_smooth_frame(net.key, preview=p, most=DISPLAY_MAX)
            if kept is not None and kept.max_distance is not None:
                self._smooth_arrived(kept)
                return
        slot = self._jobs["smooth"]
        failed = net.key in (
            self.failures.get("smooth", (None,))[0],
            self.failures.get("preview", (None,))[0],  # its drag preview failed: no retry
        )
        if slot.job is None and failed and self._held is net:
            self._held = None  # show the held net without its smooth surface
            self._hold.stop()
            self._show_net(net)
            return
        morph = None if isinstance(net.key.stage, int) else net.key.stage
        job = slot.want(
            net.key,
            lambda: jobs.start(_smooth_job, pipe, net, morph, preview, name="smooth", key=net.key),
            cancel=not self.dragging,
            failed=failed,
        )
        if job is not None:
            job.succeeded.connect(self._smooth_arrived)
            job.failed.connect(lambda m, k=net.key: self._failed("smooth", k, m))

    def _net_done(self, result: tuple[NetFrame, SmoothFrame | str | None]) -> None:
        frame, smooth = result
        if self._closed:
            return  # a frame that comes after the window closed is never shown
        if frame.key != self.wanted() and not self.dragging:
            return  # overtaken by an edit: never shown
        self.failures.pop("net", None)
        if not self.dragging and self._holds(frame):
            self._held = frame  # shown with its smooth frame, or alone after HOLD_MS
            self._hold.start()
        elif not (self.dragging and self.needs_smooth()):
            self._show_net(frame)
        elif isinstance(smooth, SmoothFrame):  # the drag's net with its preview
            self._held = None
            self.net_frame, self.smooth_frame = frame, smooth
            self.failures.pop("preview", None)
            self._ready()
        elif smooth is not None:  # the preview failed: the net alone, and why (that does
            self._held, self.net_frame = None, frame  # not stop the exact surface after)
            self._failed("preview", frame.key, smooth)  # shows it
        else:
            self._held = frame  # shown together with its smooth frame, from a smooth job

    def _holds(self, frame: NetFrame) -> bool:
        """Whether the net ``frame`` (the one wanted, outside drags) waits for its smooth
        surface: it is another surface than the one shown (or the first), outside
        animations, with the smooth surface on (so not a finer net of the surface
        shown: a large net is shown as soon as it is solved)."""
        shown = self.net_frame
        return (
            not self.animating
            and not self._stream
            and self.needs_smooth()
            and (shown is None or replace(shown.key, n=frame.key.n) != frame.key)
        )

    def _release(self) -> None:
        """HOLD_MS passed: show the held net alone (its smooth surface still to come)."""
        frame, self._held = self._held, None
        if frame is not None and not self.dragging and frame.key == self.wanted():
            self._show_net(frame)
        self.update()

    def _show_net(self, frame: NetFrame) -> None:
        self.net_frame = frame
        self._ready()

    def _smooth_arrived(self, frame: SmoothFrame) -> None:
        if self._closed or (frame is self.smooth_frame and self._held is None):
            return  # shown already (found kept before the end of its job was handled)
        self.failures.pop("smooth", None)
        if self._held is not None and frame.key == self._held.key:
            self.net_frame, self._held = self._held, None
            self._hold.stop()
        elif self.net_frame is None or frame.key != self.net_frame.key:
            return
        self._stream = False  # a whole picture: the next new surface may wait for its own
        self.smooth_frame = frame
        self._ready()

    def _failed(self, kind: str, key: FrameKey, message: str) -> None:
        if self._closed:
            return
        self.failures[kind] = (key, message)
        self.failed.emit(message)
        if kind != "net":
            self._ready()  # the readouts say why there is no smooth surface

    def _report_busy(self) -> None:
        parts = []
        net, smooth = self._jobs["net"].job, self._jobs["smooth"].job
        if net is not None:
            n = net.key.n
            cells = f"{n}" if isinstance(n, int) else f"{n[0]} x {n[1]}"
            parts.append(f"solving the net, n = {cells}")
        if smooth is not None:
            parts.append("computing the smooth surface")
        busy = ", ".join(parts)
        if busy != self._busy:
            self._busy = busy
            self.busyChanged.emit(busy)

    @property
    def holding(self) -> bool:
        """A new surface's net is solved and waits (up to HOLD_MS) for its smooth one."""
        return self._hold.isActive()

    @property
    def net_busy(self) -> bool:
        return self._jobs["net"].job is not None or self._held is not None

    def running_jobs(self) -> list[jobs.Job]:
        """The jobs computing frames to be shown (not a smooth solution prepared beside
        the net, which shows nothing)."""
        return [self._jobs[k].job for k in ("net", "smooth") if self._jobs[k].job is not None]

    def cancel(self) -> None:
        """Stop what is being computed."""
        for slot in self._jobs.values():
            if slot.job is not None:
                slot.job.cancel()

    def shutdown(self) -> None:
        """Cancel every job and stop starting new ones; returns at once (a job in a numba
        kernel ends at its next check, in the background)."""
        self._closed = True
        self.cancel()
        self._held = None
        self._hold.stop()

    # --- for exports of what is on screen ---------------------------------------------
    def shown_session(self) -> Session:
        """The session as shown (an animation frame's lambda / n applied)."""
        s = self.model.session
        changes = {k: v for k, v in self.override.items() if k in ("lam", "n")}
        return replace(s, **changes) if changes else s
