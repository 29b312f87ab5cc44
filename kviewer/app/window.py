"""The main window: two curve editors, the 3D view, control panels, menus, status bar.

Data flow: widgets -> SessionModel (validated, undoable) -> FrameController (jobs on
worker threads, see :mod:`kviewer.app.controller`) -> ``frameReady`` -> ``_show`` ->
KScene, updated in place. The window holds widgets and shows what the controller has;
it never solves, checks a large file or writes an export on the GUI thread.
"""

from __future__ import annotations

import os
import time

import numpy as np
from PySide6.QtCore import QSettings, Qt, QTimer, Signal
from PySide6.QtGui import QAction, QKeySequence
from PySide6.QtWidgets import (
    QDockWidget,
    QLabel,
    QMainWindow,
    QMessageBox,
    QPushButton,
    QSplitter,
    QWidget,
)
from pyvistaqt import QtInteractor

from ..core.budget import available_memory
from ..core.grid import check_cells
from ..core.net import sample_points
from ..core.pipeline import FrameKey, estimate_net
from ..core.presets import PRESETS
from ..core.provenance import SESSION_KEY, is_picture
from ..core.session import Session
from ..core.warm import warm_in_background
from ..scene.camera import needs_refit
from ..scene.render import show_frames
from ..scene.scene import KScene
from ..scene.views import NOTES
from .animation import AnimationPanel, Animator, ConvergenceDialog
from .controller import PREVIEW_N, FrameController
from .curve_editor import CurveEditor
from .document import Document
from .exports import Exports
from .feedback import BusyClock, Notice, refused
from .help import HelpMenu
from .inspector import HINT, InspectorPanel, VertexPicker
from .layout import WindowLayout, default_size
from .model import SessionModel
from .panels import BacklundPanel, ControlsPanel
from .presentation import Slides
from .prompter import Prompter
from .views_panel import ViewsPanel

__all__ = ["MainWindow", "PREVIEW_N"]

# a solve estimated beyond these (seconds, bytes) is asked for first
LARGE_SOLVE = (20.0, 3 * 2**30)
MAX_RECENT = 8
# an edit whose surface takes longer than this dims the previous one (a quicker one
# shows its new surface without a flash of the dimmed old one)
STALE_MS = 300


def _frame_text(values: dict) -> str:
    """An animation frame's values (lam, n, morph) as the status says them."""
    return ", ".join(
        f"{'stage' if k == 'morph' else k} = "
        + (f"{v[0]} x {v[1]}" if isinstance(v, tuple) else f"{v:.4g}")
        for k, v in values.items()
    )


class MainWindow(QMainWindow):
    """``surfaceShown`` fires whenever the view shows the full-resolution net, and the
    smooth surface if it is asked for, of the current session. Every question to the
    user goes through ``prompter`` (see :mod:`kviewer.app.prompter`; default: Qt's
    dialogs)."""

    surfaceShown = Signal()
    errorShown = Signal(str)

    def __init__(self, session: Session | None = None, prompter=None) -> None:
        super().__init__()
        self.setWindowTitle("kviewer")
        self.prompter = prompter or Prompter(self)
        self.settings = QSettings("kviewer", "kviewer")
        self.model = SessionModel(session or Session.from_preset("generic"), self)
        self.document = Document(self, self.model)  # its file, modified state, recovery
        self.controller = FrameController(self.model, self)
        self.exports = Exports(self)  # pictures, movies and meshes being written
        self._shown_once = False  # False: the next frame resets the camera (a new document)
        self._fit_key = None  # the frame key the camera was last fitted to
        self._drag_frames: list[float] = []
        self.presenting = False  # presentation mode (F11)
        self._busy = ""  # what the controller computes ("" when idle)
        self._drawn = None  # (the net frame drawn, the session whose display it was drawn with)
        self._stale_timer = QTimer(self, singleShot=True, interval=STALE_MS)
        self._stale_timer.timeout.connect(self._check_stale)
        self._asking = False  # the large-solve question is open

        self.editor_a = CurveEditor("a0", "x")
        self.editor_b = CurveEditor("b0", "y")
        self.controls = ControlsPanel()
        self.backlund = BacklundPanel()
        self.animation = AnimationPanel()
        # no MSAA and no timer-driven re-renders: with software GL (llvmpipe) MSAA triples
        # the cost of a frame; we render when something changed
        self.plotter = QtInteractor(self, multi_samples=0, auto_update=False)
        self.scene = KScene(self.plotter)
        self.inspector = InspectorPanel()
        self._inspected: tuple[int, int] | None = None
        self.picker = VertexPicker(self.plotter, lambda: self.scene.actors.get("net"))
        self.picker.picked.connect(self._picked_vertex)
        self.picker.missed.connect(
            lambda: self.statusBar().showMessage("no vertex under the pointer", 4000)
        )
        self._build_layout()
        self._build_docks()
        self._build_menus()
        self._build_status()
        self.help = HelpMenu(self)  # after every other menu: the shortcuts are read when asked
        self.slides = Slides(self)  # PageDown / PageUp in presentation mode
        self.views_panel.picked.connect(self.inspect_vertex)

        self.controller.frameReady.connect(self._show)
        self.controller.failed.connect(self.show_error)
        self.controller.busyChanged.connect(self._on_busy)
        self.model.changed.connect(self._on_session_change)
        self.model.error.connect(self.show_error)
        for editor, name in ((self.editor_a, "a0"), (self.editor_b, "b0")):
            editor.dragStarted.connect(self.model.begin_drag)
            editor.curveChanging.connect(lambda c, k=name: self.model.preview(**{k: c}))
            editor.curveEdited.connect(lambda c, text, k=name: self._curve_edited(k, c, text))
        self.controls.edited.connect(self._panel_edited)
        self.backlund.edited.connect(self._panel_edited)
        self.controls.resetCamera.connect(self._reset_camera)
        self.animator = Animator(self, self.animation)
        self.animation.movie.clicked.connect(self.exports.movie_dialog)
        self.animation.study.clicked.connect(self.open_convergence_study)

        geometry = self.settings.value("geometry")
        if geometry is not None:
            self.restoreGeometry(geometry)
        else:
            self.resize(default_size(self.screen()))
        self._refresh_widgets(self.model.session)
        self.controller.update()

    # --- layout ---------------------------------------------------------------------
    def _build_layout(self) -> None:
        left = QSplitter(Qt.Vertical)
        left.addWidget(self.editor_a)
        left.addWidget(self.editor_b)
        self.layout_fit = WindowLayout(
            self,
            left,
            self.plotter.interactor,
            [
                ("Net && display", [self.controls]),
                ("Chain && animation", [self.backlund, self.animation]),
            ],
        )
        self.editor_panel, self.panel_scroll = left, self.layout_fit.scroll
        self.setCentralWidget(self.layout_fit.split)

    def _build_docks(self) -> None:
        """The vertex inspector and the teaching views, on the right, hidden until asked
        for (View > Vertex inspector, Ctrl+I; View > Teaching views, F9)."""
        self.inspector_dock = self._dock("Vertex inspector", "inspector", self.inspector)
        self.inspector_dock.setToolTip(HINT)
        self.views_panel = ViewsPanel(self.model)
        self.views_panel.net_source = lambda: self.net_frame
        self.views_dock = self._dock("Teaching views", "teaching-views", self.views_panel)

    def _dock(self, title: str, name: str, widget: QWidget) -> QDockWidget:
        dock = QDockWidget(title, self)
        dock.setObjectName(name)
        dock.setWidget(widget)
        self.addDockWidget(Qt.RightDockWidgetArea, dock)
        dock.hide()
        return dock

    def _dock_action(self, menu, dock: QDockWidget, text: str, shortcut) -> QAction:
        act = dock.toggleViewAction()
        act.setText(text)
        act.setShortcut(QKeySequence(shortcut))
        menu.addAction(act)
        return act

    def play_build(self) -> None:
        """Animate > Build the net: the teaching views' build animation, in their dock."""
        self.views_dock.show()
        self.views_dock.raise_()
        QTimer.singleShot(0, self.views_panel.player.play)  # once the dock is shown and sized

    def _action(self, menu, text, slot, shortcut=None) -> QAction:
        act = QAction(text, self)
        if shortcut is not None:
            act.setShortcut(QKeySequence(shortcut))
        act.triggered.connect(slot)
        menu.addAction(act)
        return act

    def _build_menus(self) -> None:
        bar = self.menuBar()
        f = bar.addMenu("&File")
        self._action(f, "&New", lambda: self.load_preset("generic"), QKeySequence.New)
        self._action(f, "&Open...", self._open_dialog, QKeySequence.Open)
        self.recent_menu = f.addMenu("Open &Recent")
        self._action(f, "&Save", self.save, QKeySequence.Save)
        self._action(f, "Save &As...", self._save_as_dialog, QKeySequence.SaveAs)
        f.addSeparator()
        x = f.addMenu("&Export")
        ex = self.exports
        self._action(x, "Picture (PNG, SVG, PDF)...", ex.picture_dialog)
        self._action(x, "Movie (MP4, GIF)...", ex.movie_dialog)
        self._action(x, "Mesh of the net...", lambda: ex.mesh_dialog("net"))
        self._action(x, "Mesh of the smooth surface...", lambda: ex.mesh_dialog("smooth"))
        self._action(x, "Asymptotic polylines...", lambda: ex.mesh_dialog("lines"))
        self._action(x, "Convergence study...", self.open_convergence_study)
        f.addSeparator()
        self._action(f, "&Quit", self.close, QKeySequence.Quit)
        e = bar.addMenu("&Edit")
        undo = self.model.undo_stack.createUndoAction(self, "&Undo")
        undo.setShortcut(QKeySequence.Undo)
        redo = self.model.undo_stack.createRedoAction(self, "&Redo")
        # Ctrl+Shift+Z and Ctrl+Y, each once: the platform's Redo binding already holds
        # Ctrl+Shift+Z on Linux, and a key in two shortcuts is an ambiguous overload
        keys = QKeySequence.keyBindings(QKeySequence.Redo) + [QKeySequence("Ctrl+Y")]
        keys = [QKeySequence("Ctrl+Shift+Z")] + keys
        redo.setShortcuts(list({k.toString(): k for k in keys if not k.isEmpty()}.values()))
        e.addAction(undo)
        e.addAction(redo)
        self.undo_action, self.redo_action = undo, redo
        p = bar.addMenu("&Presets")
        for name, preset in PRESETS.items():
            self._action(p, preset.title, lambda _=False, k=name: self.load_preset(k))
        v = bar.addMenu("&View")
        self._action(v, "Reset &Camera", self._reset_camera, "R")
        self._dock_action(v, self.inspector_dock, "Vertex &inspector", "Ctrl+I")
        self._dock_action(v, self.views_dock, "&Teaching views", Qt.Key_F9)
        self.presentation_action = self._action(
            v, "&Presentation mode", self.toggle_presentation, Qt.Key_F11
        )
        self.presentation_action.setCheckable(True)
        # Esc leaves presentation mode. Outside it Esc is the status bar's Cancel (the
        # button's shortcut): Qt gives a key to one enabled, visible shortcut only, so
        # this one is enabled only in presentation mode, where the bar is hidden
        self.leave_presentation_action = self._action(
            self, "Leave presentation mode", lambda: self.toggle_presentation(False), Qt.Key_Escape
        )
        self.leave_presentation_action.setEnabled(False)
        a = bar.addMenu("&Animate")
        self.play_action = self._action(
            a, "Play / Pause", lambda: self.animator.toggle(), Qt.Key_Space
        )
        self.keep_frame_action = self._action(
            a, "&Keep this frame", self.keep_animation_frame, "Ctrl+K"
        )
        self._action(a, "&Back to the session", lambda: self.animator.back_to_session())
        self.build_action = self._action(a, "&Build the net", self.play_build)
        self.build_action.setToolTip(NOTES["build"])
        self._update_recent_menu()

    def _build_status(self) -> None:
        sb = self.statusBar()
        self.status_grid = QLabel()
        self.status_time = QLabel()
        self.status_fps = QLabel()
        self.status_error_dist = QLabel()
        self.status_message = QLabel()
        self.status_message.setStyleSheet("color: #b00020;")
        self.status_busy = QLabel()
        self.busy_clock = BusyClock()  # not an animated bar: see BusyClock
        self.cancel_button = QPushButton("Cancel")
        self.cancel_button.setToolTip("Stop the computation; undo the edit that asked for it (Esc)")
        self.cancel_button.setShortcut(Qt.Key_Escape)
        self.cancel_button.clicked.connect(self.cancel_work)
        self.cancel_button.setVisible(False)
        for w in (
            self.status_busy,
            self.busy_clock,
            self.cancel_button,
            self.status_grid,
            self.status_time,
            self.status_fps,
            self.status_error_dist,
        ):
            sb.addPermanentWidget(w)
        sb.addWidget(self.status_message, 1)
        # the readouts that change during a drag are as wide as their longest text, so that
        # none moves the others (a label that appeared mid-drag was drawn cut, "solve 19.4 m")
        fm = self.status_time.fontMetrics()
        for label, longest in (
            (self.status_time, "solve 99999.9 ms"),
            (self.status_fps, "99 fps"),
            (self.status_error_dist, "max |F^eps - F| ≈ 9.999e-03 (preview)"),
        ):
            label.setMinimumWidth(fm.horizontalAdvance(longest) + 4)

    # --- presentation mode ----------------------------------------------------------------
    PRESENTATION_FONT_SCALE = 1.8

    def toggle_presentation(self, on: bool | None = None) -> None:
        """Presentation mode (F11): only the 3D view, full screen, with large text; F11
        or Esc leaves it and restores the panels, the editors and the window's state."""
        if on is None:
            on = not self.presenting
        if on == self.presenting:
            self.presentation_action.setChecked(on)
            return
        self.presenting = on
        self.presentation_action.setChecked(on)
        self.leave_presentation_action.setEnabled(on)
        if on:
            self._before_presentation = self.windowState()
            self._hidden_for_presentation = [
                w
                for w in (
                    self.editor_panel,
                    self.panel_scroll,
                    self.menuBar(),
                    self.statusBar(),
                    *self.findChildren(QDockWidget),  # the inspector, the teaching views
                )
                if w.isVisible()
            ]
            for w in self._hidden_for_presentation:
                w.hide()
            self.addAction(self.presentation_action)  # F11 without the menu bar
            self.scene.set_font_scale(self.PRESENTATION_FONT_SCALE)
            self.showFullScreen()
        else:
            for w in self._hidden_for_presentation:
                w.show()
            self.scene.set_font_scale(1.0)
            self.setWindowState(self._before_presentation)
        if self.net_frame is not None:
            self._show()
            self.scene.fit()
            self.plotter.render()

    # --- edits ------------------------------------------------------------------------
    def _curve_edited(self, name: str, curve, text: str) -> None:
        if self.model.dragging:
            self.model.preview(**{name: curve})
            self.model.end_drag(text)
        else:
            self.model.apply(text, **{name: curve})

    def _panel_edited(self, text: str, merge, changes: dict) -> None:
        n = changes.get("n")
        if n is not None:
            if self._asking:
                # the question's dialog took the focus, and the field handed its value
                # over again on leaving: the question that is open decides
                return
            reason = self._large_solve_refusal(n)
            if reason is not None:
                self.show_error(reason)  # the field is marked and shows the session again
                return
        self.model.apply(text, merge, **changes)

    def _large_solve_refusal(self, n) -> str | None:
        """Why a solve of n (or (nx, ny)) cells is not started, None to go ahead. Only a
        net with more vertices than the session's is judged: one beyond the memory this
        machine has is refused at once; one that takes long or much memory (see
        LARGE_SOLVE) is asked for first, and No is the reason."""
        try:
            nx, ny = check_cells(n)
        except ValueError:
            return None  # the model refuses it with the reason
        s = self.model.session
        sx, sy = s.cells
        vertices = (nx + 1) * (ny + 1)
        if vertices <= (sx + 1) * (sy + 1):
            return None
        seconds, nbytes = estimate_net((nx, ny), len(s.chain) + 1)
        cells = f"n = {nx}" if nx == ny else f"{nx} x {ny} cells"
        have = available_memory()
        if have and nbytes > have:
            return (
                f"A net of {cells} ({vertices:,} vertices) needs about "
                f"{nbytes / 2**30:.1f} GiB, more than the {have / 2**30:.1f} GiB of memory "
                "this machine has available: refused (choose a smaller n)"
            )
        if seconds < LARGE_SOLVE[0] and nbytes < LARGE_SOLVE[1]:
            return None
        text = (
            f"A net of {cells} ({vertices:,} vertices) takes about "
            f"{seconds:.0f} s and {nbytes / 2**30:.1f} GiB "
            "(the window stays usable, and Cancel stops it). Solve it?"
        )
        self._asking = True
        try:
            yes = bool(self.prompter.ask("confirm", text))
        finally:
            self._asking = False
        if yes:
            return None
        now = f"n = {sx}" if sx == sy else f"{sx} x {sy} cells"
        return f"A net of {cells} not solved (answered No): the net stays {now}"

    def load_preset(self, name: str) -> bool:
        """Start a new untitled document on a preset (after Save / Discard / Cancel if the
        current one is modified)."""
        if not self.document.maybe_save():
            return False
        self.document.start(Session.from_preset(name))
        self._shown_once = False  # the camera is reset on the new surface's first frame
        return True

    def customEvent(self, e) -> None:  # noqa: N802 (Qt's name)
        # not event(): an override of event() is called for every event of the window,
        # and holds the GIL through the window's native painting (20-30 ms a repaint in
        # software GL), which stalled the workers; Qt calls customEvent for user types only
        if e.type() == Notice.TYPE:  # a widget's message (see kviewer.app.feedback)
            if e.error:
                self.show_error(e.text)
            else:
                self.statusBar().showMessage(e.text, 10000)
            e.accept()

    def show_error(self, message: str) -> None:
        refused(message)  # an input being submitted learns that it was refused, and why
        self.status_message.setText(message)
        self.errorShown.emit(message)

    # --- session changes -> solves ----------------------------------------------------
    def _refresh_widgets(self, s: Session) -> None:
        samples = sample_points(s.grid, s.sampling)
        box = s.box
        for editor, curve, t, span in (
            (self.editor_a, s.a0, samples[0], (box.x0, box.x1)),
            (self.editor_b, s.b0, samples[1], (box.y0, box.y1)),
        ):
            if editor.graph._drag is None:  # the dragged graph already shows its curve
                editor.set_curve(curve, span, t)
        self.controls.show_session(s)
        self.backlund.show_session(s)
        self.document.update_title()

    def _on_session_change(self, old: Session, new: Session) -> None:
        self.status_message.clear()
        self._refresh_widgets(new)
        if self.net_frame is not None:
            self._update_status()  # a drag's end: its preview's readout is not the answer
        if not self.model.dragging:
            self._drag_frames.clear()
            if self.scene.dimmed and not self.controller.shown_is_stale():
                self._check_stale()  # back to the surface shown (an undo): not dimmed
            self._stale_timer.start()

    def _check_stale(self) -> None:
        """Dim the surface shown once it has been the previous one for STALE_MS, or show
        it plainly again when it is the one wanted."""
        stale = self.controller.shown_is_stale()
        if self.net_frame is None or self.scene.dimmed == stale or self.controller.holding:
            return  # (a new net waiting for its smooth surface is shown soon, with it)
        if self._drawn is None or self._drawn[0] is not self.net_frame:
            self._show()
            return
        self.scene.set_dimmed(stale)  # the frame is drawn already: only the veil changes
        self._refresh_busy()
        self.plotter.render()

    # the frames shown are the controller's
    @property
    def net_frame(self):
        return self.controller.net_frame

    @property
    def smooth_frame(self):
        return self.controller.smooth_frame

    def is_current(self) -> bool:
        """The full net, and the smooth surface if needed, of what is wanted are shown."""
        return self.controller.is_current()

    def _show(self) -> None:
        net = self.net_frame
        if net is None:
            return
        s = self.model.session
        smooth = self.smooth_frame if self.controller.smooth_ok(net) else None
        # a frame that is not the one wanted (the previous preset's net while the new one
        # is solved) is drawn as it was, with the display options it had, and dimmed: the
        # new session's lines (Amsler's axes, the singular curves) never go over it
        stale = self.controller.shown_is_stale()
        if not stale or self._drawn is None or self._drawn[0] is not net:
            self._drawn = (net, net.session if stale and net.session is not None else s)
        show_frames(self.scene, self._drawn[1], net, smooth)
        self.scene.set_dimmed(stale)
        self._refresh_busy()
        if not self._shown_once and net.key.data == FrameKey.of(s).data:  # not a stale frame
            self.scene.reset_camera()
            self._shown_once = True
        elif needs_refit(self._fit_key, net.key, self.model.dragging) or (
            not self.model.dragging and self.scene.needs_fit()
        ):
            self.scene.fit()
        if not self.model.dragging:
            self._fit_key = net.key
        if self.model.dragging:
            self._drag_frames.append(time.perf_counter())
        self._refresh_inspector()
        self.scene.set_quick(self.model.dragging)
        self.plotter.render()
        self._update_status()
        if self.is_current():
            self.surfaceShown.emit()
            warm_in_background()  # numba's kernels for the drags, once a surface is up

    # --- the vertex inspector ---------------------------------------------------------
    def _picked_vertex(self, k: int, m: int) -> None:
        """A click on the net: inspect the vertex picked (k, m of the arrays drawn, every
        k-th vertex of a large net: the frame's ``shown`` gives the lattice's indices)."""
        frame = self.net_frame
        if frame is not None and k < frame.F.shape[0] and m < frame.F.shape[1]:
            ix, iy = frame.shown
            self.inspect_vertex(int(ix[k]), int(iy[m]))

    def inspect_vertex(self, i: int, j: int) -> None:
        """Show vertex (i, j) (full-resolution indices) in the inspector and its star in
        the 3D view; opens the inspector."""
        if not self.inspector_dock.isVisible():
            self.inspector_dock.show()
            self.resizeDocks([self.inspector_dock], [460], Qt.Vertical)  # room for its rows
        self._inspected = (i, j)
        self._refresh_inspector()
        self.plotter.render()
        try:
            self.views_panel.set_pick(i, j)  # the same vertex in the teaching views
        except ValueError:  # the views' net is another size (it follows the session)
            self.views_panel.clear_pick()

    def _refresh_inspector(self) -> None:
        """The inspected vertex of the frame now shown (its numbers follow the edits)."""
        frame, at = self.net_frame, self._inspected
        star = None
        if frame is not None and at is not None:
            g = frame.grid
            if at[0] <= g.nx and at[1] <= g.ny:
                star = self.inspector.show_vertex(frame, *at)
            else:
                self.inspector.clear()
        if star is None:
            self.scene.update_star(None)
            return
        pts = [star.point] + [star.point + e for e in star.edges if e is not None]
        self.scene.update_star(np.array(pts))

    def keep_animation_frame(self) -> None:
        """Write the paused animation frame (lambda, n or stage) into the session."""
        self.animator.stop()
        over = self.controller.override
        if not over:
            self.show_error("no animation frame to keep: play an animation and pause it")
            return
        if self.controller.keep_override():
            kept = {k: round(v) if k == "morph" else v for k, v in over.items()}
            self.statusBar().showMessage(
                f"Kept the animation frame: {_frame_text(kept)} is now the session "
                "(Undo takes it back)",
                8000,
            )
        if self.net_frame is not None:
            self._update_status()  # at once: the frame may be the session's already

    def _on_busy(self, text: str) -> None:
        self._busy = text
        self._refresh_busy()

    def _refresh_busy(self) -> None:
        """The busy state: what is computed, and whether the surface shown is the previous
        one."""
        text = self._busy
        if self.scene.dimmed:
            text = "previous surface (dimmed)" + (f" while {text}" if text else "")
        self.status_busy.setText(text)
        self.busy_clock.set_busy(self._busy)
        self.cancel_button.setVisible(bool(self._busy))

    def cancel_work(self) -> None:
        """Stop the solve in flight; the edit that asked for it is undone, so that what is
        shown is again what the session says."""
        shown = self.net_frame
        self.controller.cancel()
        self.animator.stop()
        if (
            shown is not None
            and shown.key != self.controller.wanted()
            and self.model.undo_stack.canUndo()
        ):
            self.model.undo_stack.undo()
        self.statusBar().showMessage("Cancelled", 4000)

    def _update_status(self) -> None:
        f = self.net_frame
        g = f.grid
        cells = f"n = {g.nx}" if g.nx == g.ny else f"n = {g.nx} x {g.ny}"
        eps = (
            f"eps = {g.eps_x:.4g}"
            if g.eps_x == g.eps_y
            else (f"eps_x = {g.eps_x:.4g}, eps_y = {g.eps_y:.4g}")
        )
        mx, my = f.F.shape[0] - 1, f.F.shape[1] - 1
        note = "" if (mx, my) == (g.nx, g.ny) else f"   (shown {mx} x {my})"
        over = self.controller.override
        if over:
            note += f"   animation frame: {_frame_text(over)} (not in the session)"
        self.status_grid.setText(f"{cells}   {eps}{note}")
        self.status_time.setText(f"solve {f.solve_ms:.1f} ms")
        now = time.perf_counter()
        recent = [t for t in self._drag_frames if now - t < 1.0]
        self._drag_frames = recent
        self.status_fps.setText(
            f"{len(recent)} fps" if self.model.dragging and len(recent) > 1 else ""
        )
        state = self.controller.smooth_state()
        d = self.max_distance()
        if d is not None and self.smooth_frame.preview:  # a drag's: say so, the exact one
            text = f"max |F^eps - F| ≈ {d:.3e} (preview)"  # comes after the release
        elif d is not None:
            text = f"max |F^eps - F| = {d:.3e}"
        elif state == "off":
            text = "smooth surface off"
        elif state == "computing":
            text = "smooth surface: computing..."
        else:
            text = f"smooth surface {state.split(':')[0]}"
        self.status_error_dist.setText(text)
        self.status_error_dist.setToolTip(state)

    def max_distance(self) -> float | None:
        """max |F^eps - F| over every vertex of the net shown, None if not known."""
        if not self.controller.smooth_ok(self.net_frame):
            return None
        return self.smooth_frame.max_distance

    def _reset_camera(self) -> None:
        self.scene.reset_camera()
        self.plotter.render()

    # --- files ------------------------------------------------------------------------
    @property
    def path(self) -> str | None:
        """The document's file (None: untitled)."""
        return self.document.path

    @path.setter
    def path(self, value: str | None) -> None:
        self.document.path = value

    def open_file(self, path: str):
        """Open a session file as a new document (after Save / Discard / Cancel if the
        current one is modified): it is read and parsed in a job, returned at once (None
        if the user cancelled); ``document.opened`` tells the result. On any problem the
        reason is shown and nothing changes."""
        if not self.document.maybe_save():
            return None
        self.statusBar().showMessage(f"Opening {os.path.basename(path)} ...", 4000)
        return self.document.read(path, self._file_read)

    def _file_read(self, path: str, session: Session | None, reason: str) -> bool:
        if session is None:
            self.show_error(f"Cannot open {os.path.basename(path)}: {reason}")
            box = QMessageBox(
                QMessageBox.Warning, "kviewer", f"Cannot open {path}:\n{reason}", parent=self
            )
            box.open()
            self._last_box = box
            return False
        # a picture gives its scene as a new untitled document: Save must not write
        # JSON over the picture
        self.document.start(session, None if is_picture(path) else path)
        self._add_recent(path)
        self._shown_once = False  # the camera is reset on the new surface's first frame
        self.statusBar().showMessage(f"Opened {path}", 4000)
        return True

    def save(self) -> bool:
        """Save to the document's file; an untitled document asks for a name."""
        if self.path is None:
            return self._save_as_dialog()
        return self.save_as(self.path)

    def save_as(self, path: str) -> bool:
        try:
            self.model.session.save(path)
        except (OSError, TypeError) as exc:
            self.show_error(f"Cannot save {path}: {exc}")
            return False
        self.document.saved(path)
        self._add_recent(path)
        self.statusBar().showMessage(f"Saved {path}", 4000)
        return True

    def _open_dialog(self) -> None:
        path = self.prompter.ask("open-path", "Open session", os.path.dirname(self.path or ""))
        if path:
            self.open_file(path)

    def _save_as_dialog(self) -> bool:
        path = self.prompter.ask("save-path", "Save session", self.path or "session.json")
        return self.save_as(path) if path else False

    def open_convergence_study(self) -> ConvergenceDialog:
        """Run the Fig. 3 study in a dialog (a job: closing the dialog cancels it)."""
        dlg = ConvergenceDialog(self.model.session, self.animation.ks(), self)
        dlg.show()
        return dlg

    def _recent(self) -> list[str]:
        value = self.settings.value("recent", [])
        return [value] if isinstance(value, str) else list(value or [])

    def _add_recent(self, path: str) -> None:
        path = os.path.abspath(path)
        files = [path] + [p for p in self._recent() if p != path]
        self.settings.setValue("recent", files[:MAX_RECENT])
        self._update_recent_menu()

    def _update_recent_menu(self) -> None:
        self.recent_menu.clear()
        for p in self._recent():
            self._action(
                self.recent_menu, os.path.basename(p), lambda _=False, q=p: self.open_file(q)
            )
        self.recent_menu.setEnabled(bool(self._recent()))

    def save_window_screenshot(self, path: str) -> bool:
        """A picture of the whole window (what a person sees), a PNG carrying the session
        shown (a tEXt chunk ``kviewer-session``)."""
        self.plotter.render()
        img = self.grab().toImage()
        img.setText(SESSION_KEY, self.controller.shown_session().to_json())
        return img.save(path, "PNG")

    def closeEvent(self, event) -> None:  # noqa: N802
        if not self.document.maybe_save():  # Cancel: the window stays, nothing stops
            event.ignore()
            return
        self.document.close()  # a clean close: no recovery file left
        self.animator.stop()
        self.exports.cancel_all()
        self.views_panel.shutdown()
        for dlg in self.findChildren(ConvergenceDialog):
            dlg.job.cancel()
        self.settings.setValue("geometry", self.saveGeometry())
        self.controller.shutdown()
        self.plotter.close()
        super().closeEvent(event)
