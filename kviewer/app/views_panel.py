"""The teaching views in the window: the Gauss map, the parameter plane and the Bianchi
quadrilateral beside the 3D surface, and the build animation, without ever freezing it.

:class:`ViewsPanel` has its own pyvistaqt view, a box to choose the view and the view's
note for a student under the picture. It follows the :class:`SessionModel`: when the
session changes and the panel is visible, the slow half of the view
(:func:`kviewer.scene.views.prepare_view`: solves, normals, contours) runs as a background
job (:func:`kviewer.app.jobs.start`) and the fast half (:func:`~kviewer.scene.views.draw_view`,
VTK only) on the GUI thread when it is done. Latest wins: a newer session cancels the job
in flight, whose result is then dropped, and the latest one is prepared when it ends (one
job at a time: the panel's Pipeline belongs to one thread at a time). While a knot is
dragged nothing is prepared; the view follows when the drag ends. A failure says why
under the picture and keeps the last picture. A hidden panel does no work.

Linked picking: :meth:`ViewsPanel.set_pick` marks a vertex (i, j) of the net in the
parameter plane and its normal on the Gauss map; a click in the parameter plane marks the
vertex nearest to it and emits ``picked(i, j)``.

:class:`BuildPlayer` plays :func:`~kviewer.scene.views.build_frames` in the panel's view
(about five seconds, frames skipped as the renderer needs). The
:class:`~kviewer.app.window.MainWindow` puts the panel into a dock of its own.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import replace

from PySide6.QtCore import QObject, Qt, QTimer, Signal
from PySide6.QtWidgets import (
    QCheckBox,
    QComboBox,
    QHBoxLayout,
    QLabel,
    QPushButton,
    QStackedWidget,
    QVBoxLayout,
    QWidget,
)
from pyvistaqt import QtInteractor
from vtkmodules.vtkInteractionStyle import vtkInteractorStyleUser

from ..core.pipeline import NetFrame, Pipeline
from ..core.session import Display, Session
from ..scene import views
from ..scene.scene import COLORS
from . import jobs
from .model import SessionModel

__all__ = ["MOST_CELLS", "PANEL_VIEWS", "BuildPlayer", "ViewsPanel"]

PANEL_VIEWS = {name: v.title for name, v in views.VIEWS.items() if v.panel}
"""The views the panel offers (the 3D surface stays in the main view): their titles by
name, from the views' registry (:data:`kviewer.scene.views.VIEWS`)."""

_REDRAW_MS = 150  # after a resize: the views are laid out in pixels
_SLOP = 4  # pixels a click may move


MOST_CELLS = 1024 * 1024
"""The panel prepares its views up to this many cells (n = 1024): it solves its own net
(and the Bianchi view four surfaces), beside the window's, so a larger net would double
the memory of a solve the window already holds."""


def _prepare(ctx, view: str, s: Session, pipe: Pipeline, aspect: float):
    nx, ny = s.cells
    if nx * ny > MOST_CELLS:
        raise ValueError(
            f"the teaching views are computed up to 1024 x 1024 cells, this net has "
            f"{nx} x {ny}: lower n to see them"
        )
    options = {"aspect": aspect} if "aspect" in views.VIEWS[view].prepare_options else {}
    return views.prepare_view(view, s, pipeline=pipe, cancel=ctx.check, **options)


def _relevant(s: Session) -> Session:
    """What a teaching view depends on: the session without its display options."""
    return replace(s, display=Display())


class ViewsPanel(QWidget):
    """See the module docstring. ``drawn(view)`` after a view's picture is on screen,
    ``busyChanged(text)`` ("" when idle), ``picked(i, j)`` after a click in the plane."""

    picked = Signal(int, int)
    drawn = Signal(str)
    busyChanged = Signal(str)

    def __init__(self, model: SessionModel, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self.model = model
        self.combo = QComboBox()
        for name, text in PANEL_VIEWS.items():
            self.combo.addItem(text, name)
            self.combo.setItemData(self.combo.count() - 1, views.NOTES[name], Qt.ToolTipRole)
        self.overlay = QCheckBox("One view, corresponding vertices joined")
        self.overlay.setToolTip(
            "Draw F, F1, F2, F12 over each other and join each vertex to its three "
            "partners (the quadrilateral F -> F1 -> F12 -> F2), instead of four panels"
        )
        # while the build animation plays, in the box's place: what the view shows
        self.building_label = QLabel("<b>Build the net</b>")
        self.building_label.setVisible(False)
        self.back = QPushButton("Back to the view")
        self.back.setToolTip("Stop the build animation and show the chosen view again")
        self.back.setVisible(False)
        self.status = QLabel()
        self.status.setWordWrap(True)
        self.note = QLabel()
        self.note.setWordWrap(True)
        self.note.setTextInteractionFlags(Qt.TextSelectableByMouse)
        self.stack = QStackedWidget()
        # like the main view: no MSAA (software GL), we render when something changed
        self.plotter = QtInteractor(self.stack, multi_samples=0, auto_update=False)
        self.stack.addWidget(self.plotter.interactor)
        # the plotters of views drawn in several panels (the Bianchi grid's 2 x 2), by
        # shape, made when needed
        self._grids: dict[tuple[int, int], QtInteractor] = {}
        top = QHBoxLayout()
        top.addWidget(self.combo, 1)
        top.addWidget(self.building_label, 1)
        top.addWidget(self.overlay)
        top.addWidget(self.back)
        lay = QVBoxLayout(self)
        lay.setContentsMargins(4, 4, 4, 4)
        lay.addLayout(top)
        lay.addWidget(self.stack, 1)
        lay.addWidget(self.status)
        lay.addWidget(self.note)

        self._pipe = Pipeline()
        # the window's frame shown, whose solved net the views take instead of solving
        # it again (set by the window)
        self.net_source: Callable[[], NetFrame | None] = lambda: None
        self._jobs = jobs.LatestJob(self._job_finished, self)  # the latest (view, session) wins
        self._data: dict[str, tuple[Session, object]] = {}  # view -> (key session, data)
        self._failed: dict[tuple, str] = {}
        self.result: views.ViewResult | None = None  # what is drawn
        self._drawn: tuple | None = None  # (view, layout, key session, size)
        self._fit_key: tuple | None = None
        self._pick: tuple[int, int] | None = None
        self._busy = ""
        self._closed = False
        self.building = False  # the build animation owns the view
        self.jobs_started = 0
        self._resize = QTimer(self, singleShot=True, interval=_REDRAW_MS)
        self._resize.timeout.connect(self._redraw)
        self._press: tuple[int, int] | None = None
        iren = self.plotter.iren.interactor
        iren.AddObserver("LeftButtonPressEvent", self._on_press, 1.0)
        iren.AddObserver("LeftButtonReleaseEvent", self._on_release, 1.0)
        self.plotter.iren.clear_key_event_callbacks()  # no "r"/"v"/"q": the layout is ours
        self.combo.currentIndexChanged.connect(self._on_view_change)
        self.overlay.toggled.connect(lambda _on: self.refresh())
        model.changed.connect(self._on_session_change)
        self.player = BuildPlayer(self)
        self.back.clicked.connect(self.player.stop)
        self.show_note()

    # --- what is shown ----------------------------------------------------------------
    def view(self) -> str:
        return self.combo.currentData()

    def set_view(self, name: str) -> None:
        """Choose a view by name (:data:`PANEL_VIEWS`), as the box does."""
        if name not in PANEL_VIEWS:
            raise ValueError(f"the panel's views are {', '.join(PANEL_VIEWS)}, got {name!r}")
        self.combo.setCurrentIndex(list(PANEL_VIEWS).index(name))

    def layout_name(self) -> str:
        return "overlay" if self.overlay.isChecked() else "grid"

    def current_plotter(self) -> QtInteractor:
        shape = views.VIEWS[self.view()].plotter_shape(self.layout_name())
        return self.plotter if shape == (1, 1) else self._grid_plotter(shape)

    def _grid_plotter(self, shape: tuple[int, int]) -> QtInteractor:
        grid = self._grids.get(shape)
        if grid is None:
            grid = self._grids[shape] = QtInteractor(
                self.stack, shape=shape, border=True, border_color="#c8ccd2", border_width=1,
                multi_samples=0, auto_update=False,
            )  # fmt: skip
            grid.iren.clear_key_event_callbacks()
            self.stack.addWidget(grid.interactor)
        return grid

    def show_note(self) -> None:
        name = "build" if self.building else self.view()
        note = views.NOTES[name]
        self.note.setText(note)
        has_grid = views.VIEWS[self.view()].grid is not None
        self.overlay.setVisible(has_grid and not self.building)
        self.back.setVisible(self.building)
        self.combo.setVisible(not self.building)
        self.building_label.setVisible(self.building)
        for w in (self.plotter.interactor, self.note, self.combo):
            w.setToolTip(note)
        for grid in self._grids.values():
            grid.interactor.setToolTip(note)

    def set_status(self, text: str, error: bool = False) -> None:
        self.status.setText(text)
        self.status.setStyleSheet("color: #b3261e;" if error else "color: #444;")

    def _set_busy(self, text: str) -> None:
        if text:
            self.set_status(text)
        elif not self.status.styleSheet().startswith("color: #b3261e"):
            self.set_status(self._caption_text())
        if text != self._busy:
            self._busy = text
            self.busyChanged.emit(text)

    def _caption_text(self) -> str:
        r = self.result
        v = None if r is None or self.building else views.VIEWS.get(r.view)
        return "" if v is None or v.report is None else v.report(r)

    @property
    def busy(self) -> bool:
        return self._jobs.job is not None

    # --- events -----------------------------------------------------------------------
    def _on_view_change(self, _index: int) -> None:
        self.player.stop()
        self.show_note()
        self.refresh()

    def _on_session_change(self, _old: Session, _new: Session) -> None:
        if self.player.playing or self.building:
            self.player.stop()
        self.refresh()

    def showEvent(self, event) -> None:  # noqa: N802
        super().showEvent(event)
        QTimer.singleShot(0, self.refresh)

    def hideEvent(self, event) -> None:  # noqa: N802
        super().hideEvent(event)
        self.player.stop()
        self.cancel_preparing()  # a hidden panel does no work

    def resizeEvent(self, event) -> None:  # noqa: N802
        super().resizeEvent(event)
        if self._drawn is not None:
            self._resize.start()

    # --- jobs -------------------------------------------------------------------------
    def refresh(self) -> None:
        """Prepare (in the background) and draw what the panel should show now."""
        if self._closed or self.building or not self.isVisible() or self.model.dragging:
            return
        view, s = self.view(), _relevant(self.model.session)
        have = self._data.get(view)
        if have is not None and have[0] == s:
            if self._drawn is None or self._drawn[:3] != (view, self.layout_name(), s):
                self._draw(view, have[1])
            self._set_busy("")
            return
        key = (view, s)

        def start() -> jobs.Job:
            w, h = self.current_plotter().window_size
            self._pipe.adopt(self.net_source())  # no job uses the pipeline now
            return jobs.start(
                _prepare, view, self.model.session, self._pipe, w / h if w and h else 4 / 3,
                name=f"the {PANEL_VIEWS[view]}", key=key,
            )  # fmt: skip

        # a failed key was said once; it is tried again when something changes
        job = self._jobs.want(key, start, failed=key in self._failed)
        if job is None:
            return
        self.jobs_started += 1
        job.succeeded.connect(lambda data, j=job: self._arrived(j, data))
        job.failed.connect(lambda message, j=job: self._job_failed(j, message))
        self._set_busy(views.VIEWS[view].busy)

    def cancel_preparing(self) -> None:
        """Cancel the view being prepared, if any (its result is dropped)."""
        if self._jobs.job is not None:
            self._jobs.job.cancel()

    def _arrived(self, job: jobs.Job, data) -> None:
        if self._closed:
            return
        view, s = job.key
        self._data[view] = (s, data)  # kept for a switch back to this view
        if (view, s) == (self.view(), _relevant(self.model.session)) and not self.building:
            self.set_status("")
            self._draw(view, data)

    def _job_failed(self, job: jobs.Job, message: str) -> None:
        self._failed[job.key] = message
        if job.key == (self.view(), _relevant(self.model.session)):
            self.set_status(f"Could not show the {PANEL_VIEWS[job.key[0]]}: {message}", True)

    def _job_finished(self) -> None:
        if len(self._failed) > 8:
            self._failed.clear()
        self._set_busy("")
        self.refresh()

    # --- drawing (GUI thread) ---------------------------------------------------------
    def _draw(self, view: str, data, *, fit: bool | None = None) -> None:
        plotter = self.current_plotter()
        layout = self.layout_name()
        s = data.session
        if self._pick is not None:
            try:
                views.check_pick(s, self._pick)
            except ValueError:
                self._pick = None  # a vertex of a net no longer shown
        fit_key = (view, layout, s.r, s.chain, s.shown_stage)
        if fit is None:
            fit = fit_key != self._fit_key
        for p in (self.plotter, *self._grids.values()):
            views.clear_view(p, self.result if plotter is p else None)
        self.result = None
        self.stack.setCurrentWidget(plotter.interactor)
        w, h = self.stack.width(), self.stack.height()
        if 0 in plotter.window_size and w > 0 and h > 0:
            plotter.window_size = (w, h)  # just made, not laid out yet: the stack's size
        self._style(plotter, view)
        # no caption in the picture: the box names the view, the line under it has the
        # view's number, and a caption long enough to say it is cut in a narrow dock
        options: dict = {"fit": fit, "caption": False}
        takes = views.VIEWS[view].draw_options
        if "pick" in takes:
            options["pick"] = self._pick
        if "layout" in takes:
            options["layout"] = layout
        for ren in plotter.renderers:
            ren.set_background(COLORS["background"])
        self.result = views.draw_view(plotter, data, **options)
        plotter.render()
        self._fit_key = fit_key
        self._drawn = (view, layout, _relevant(s), tuple(plotter.window_size))
        if not self._busy and not self.status.styleSheet().startswith("color: #b3261e"):
            self.set_status(self._caption_text())
        self.drawn.emit(view)

    def _redraw(self) -> None:
        """Draw the shown view again from its data (a resize: the layout is in pixels)."""
        if self._drawn is None or self.building or not self.isVisible():
            return
        view = self._drawn[0]
        have = self._data.get(view)
        plotter = self.current_plotter()
        if have is not None and tuple(plotter.window_size) != self._drawn[3]:
            # a view in several panels is framed for each panel's new shape
            panels = views.VIEWS[view].plotter_shape(self.layout_name())
            self._draw(view, have[1], fit=panels != (1, 1))

    @staticmethod
    def _style(plotter: QtInteractor, view: str) -> None:
        if views.VIEWS[view].vertex_at is not None:  # flat: clicks pick, nothing turns it
            plotter.iren.interactor.SetInteractorStyle(vtkInteractorStyleUser())
        else:
            plotter.enable_trackball_style()

    # --- picking ----------------------------------------------------------------------
    def set_pick(self, i: int, j: int) -> None:
        """Mark the vertex (i, j) of the net (full-resolution indices): a disc in the
        parameter plane, its normal on the Gauss map. A vertex outside the net is
        refused with a ValueError and changes nothing."""
        s = self.model.session
        pick = views.check_pick(s, (i, j))
        self._pick = pick
        self._mark()

    def clear_pick(self) -> None:
        self._pick = None
        self._mark()

    @property
    def pick(self) -> tuple[int, int] | None:
        return self._pick

    def _mark(self) -> None:
        r = self.result
        v = None if r is None else views.VIEWS.get(r.view)
        if v is None or v.mark is None or self.building:
            return
        have = self._data.get(r.view)
        if have is None:
            return
        try:
            views.mark_pick(self.plotter, have[1], r, self._pick)
        except ValueError:  # the drawn net is an older one than the session's
            views.mark_pick(self.plotter, have[1], r, None)
        self.plotter.render()

    def _on_press(self, iren, _event) -> None:
        self._press = iren.GetEventPosition()

    def _on_release(self, iren, _event) -> None:
        if self._press is None:
            return
        x, y = iren.GetEventPosition()
        x0, y0 = self._press
        self._press = None
        if abs(x - x0) <= _SLOP and abs(y - y0) <= _SLOP:
            self.pick_at(x, y)

    def pick_at(self, x: int, y: int) -> tuple[int, int] | None:
        """A click at display position (x, y) of the panel's view (VTK's: pixels, origin
        bottom left): in the parameter plane, marks the nearest vertex and emits
        ``picked(i, j)``; elsewhere nothing."""
        r = self.result
        v = None if r is None else views.VIEWS.get(r.view)
        if v is None or v.vertex_at is None or self.building:
            return None
        data = self._data[r.view][1]
        vertex = v.vertex_at(self.plotter.renderer, data, x, y)
        if vertex is None:
            return None
        self._pick = vertex
        self._mark()
        self.picked.emit(*vertex)
        return vertex

    def clear_view(self) -> None:
        """Empty the 3D view for the build animation (or after it): what was drawn is
        forgotten, and drawn afresh at the next refresh."""
        views.clear_view(self.plotter, self.result)
        self.result = None
        self._drawn = None
        self._fit_key = None
        self.stack.setCurrentWidget(self.plotter.interactor)
        self.plotter.enable_trackball_style()

    # --- the end ----------------------------------------------------------------------
    @property
    def closed(self) -> bool:
        """Shut down (its window closed): it does nothing any more."""
        return self._closed

    def shutdown(self) -> None:
        """Stop every job and timer and close the views (the window closes)."""
        if self._closed:
            return
        self._closed = True
        self.player.stop()
        self._resize.stop()
        self.cancel_preparing()
        for p in (self.plotter, *self._grids.values()):
            p.close()


def _build_job(ctx, s: Session):
    nx, ny = s.cells
    if nx * ny > MOST_CELLS:
        raise ValueError(f"the build animation solves up to 1024 x 1024 cells, not {nx} x {ny}")
    # the solve and the stages' surfaces: numpy only (the actors are made when shown)
    return views.build_frames(s, most=64, quality=False, caption=False)


class BuildPlayer(QObject):
    """The build animation in the panel's view: ``play()`` prepares the frames in the
    background and shows them on a timer for about :attr:`SECONDS` (the frame shown is
    the one due at that moment, so a slow renderer skips frames instead of dragging the
    animation out); the last frame stays until ``stop()``, an edit or another view.
    ``frameShown(t)`` per frame, ``playingChanged(on)``, ``failed(message)``."""

    SECONDS = 5.0
    TICK_MS = 40

    frameShown = Signal(int)
    playingChanged = Signal(bool)
    failed = Signal(str)

    def __init__(self, panel: ViewsPanel) -> None:
        super().__init__(panel)
        self.panel = panel
        self.anim: views.BuildAnimation | None = None
        self.shown: list[int] = []  # the frames shown so far
        self._job: jobs.Job | None = None
        self._t0 = 0.0
        self._timer = QTimer(self, interval=self.TICK_MS)
        self._timer.timeout.connect(self._tick)

    @property
    def playing(self) -> bool:
        return self._job is not None or self._timer.isActive()

    def play(self) -> None:
        """Build the session's net in the panel's view (the panel must be visible)."""
        self.stop()
        panel = self.panel
        if panel.closed:
            return
        panel.cancel_preparing()
        panel.building = True
        panel.show_note()
        panel.set_status("Solving the net for the build animation …")
        s = panel.model.session
        job = jobs.start(_build_job, s, name="the build animation", key=s)
        job.succeeded.connect(lambda anim, j=job: self._ready(j, anim))
        job.failed.connect(self._failed)
        self._job = job
        self.playingChanged.emit(True)

    def _ready(self, job: jobs.Job, anim: views.BuildAnimation) -> None:
        self._job = None
        panel = self.panel
        if panel.closed or not panel.building or job.key != panel.model.session:
            return
        panel.clear_view()
        self.anim, self.shown = anim, []
        self._show(0)
        self._t0 = time.perf_counter()
        self._timer.start()

    def _failed(self, message: str) -> None:
        self._job = None
        self.panel.building = False
        self.panel.show_note()
        self.panel.set_status(f"Could not build the net: {message}", True)
        self.playingChanged.emit(False)
        self.failed.emit(message)

    def _show(self, t: int) -> None:
        plotter = self.panel.plotter
        was = plotter.suppress_rendering
        plotter.suppress_rendering = True  # the first frame makes every actor
        try:
            self.panel.result = self.anim.show(plotter, t)
        finally:
            plotter.suppress_rendering = was
        plotter.render()
        self.panel.set_status(self.anim.caption_of(t))  # wraps, unlike a caption in 3D
        self.shown.append(t)
        self.frameShown.emit(t)

    def _tick(self) -> None:
        n = len(self.anim)
        due = min(n - 1, int((time.perf_counter() - self._t0) / self.SECONDS * n))
        if due > self.shown[-1]:
            self._show(due)
        if self.shown[-1] >= n - 1:
            self._timer.stop()  # the net is complete: it stays on screen
            nx, ny = self.anim.cells
            self.panel.set_status(
                f"The net is complete: {nx} x {ny} cells. "
                "Back to the view, or Animate > Build the net again."
            )
            self.playingChanged.emit(False)

    def stop(self) -> None:
        """Stop, and show the panel's view again."""
        was = self.playing or self.panel.building
        self._timer.stop()
        if self._job is not None:
            self._job.cancel()
            self._job = None
        if not self.panel.building:
            if was:
                self.playingChanged.emit(False)
            return
        self.panel.building = False
        self.anim = None
        self.panel.clear_view()
        self.panel.show_note()
        self.panel.set_status("")
        self.playingChanged.emit(False)
        if not self.panel.closed:
            QTimer.singleShot(0, self.panel.refresh)
