"""The main window: two curve editors, the 3D view, control panels, menus, status bar.

Data flow: widgets -> SessionModel (validated, undoable) -> ``_on_session_change`` ->
SolveService (worker threads) -> ``_on_net_ready`` / ``_on_smooth_ready`` -> KScene,
updated in place. While a knot is dragged, the net is re-solved at the preview
resolution, throttled on the leading edge: an edit is solved at once when no preview is
in flight, otherwise the latest edit is solved as soon as the one in flight is shown
(so the rate follows the machine and edits never queue up). When the drag ends the net
is solved at full resolution, and the smooth reference is recomputed in its own worker.
"""

from __future__ import annotations

import os
import time

from PySide6.QtCore import QSettings, Qt, Signal
from PySide6.QtGui import QAction, QKeySequence
from PySide6.QtWidgets import (
    QApplication,
    QFileDialog,
    QInputDialog,
    QLabel,
    QMainWindow,
    QMessageBox,
    QProgressDialog,
    QScrollArea,
    QSplitter,
    QVBoxLayout,
    QWidget,
)
from pyvistaqt import QtInteractor

from ..core.files import atomic_path
from ..core.net import sample_points
from ..core.pipeline import data_key
from ..core.presets import PRESETS
from ..core.session import Session
from ..scene.export import MESH_FORMATS, export_session_mesh
from ..scene.movie import Cancelled, write_movie
from ..scene.render import distance, show_frames
from ..scene.scene import KScene
from .animation import AnimationPanel, Animator, ConvergenceDialog
from .curve_editor import CurveEditor
from .model import SessionModel
from .panels import BacklundPanel, ControlsPanel
from .workers import SolveService

__all__ = ["MainWindow", "PREVIEW_N"]

PREVIEW_N = 128  # cells a side while dragging (the full n when it is smaller)
MAX_RECENT = 8
_NET_FIELDS = ("a0", "b0", "r", "n", "sampling", "chain", "lam", "stage")
_SMOOTH_FIELDS = ("a0", "b0", "r", "n", "chain", "lam", "stage")


def _changed(old: Session, new: Session, names) -> bool:
    return any(getattr(old, f) != getattr(new, f) for f in names)


class MainWindow(QMainWindow):
    """``surfaceShown`` fires whenever the view shows the full-resolution net, and the
    smooth surface if it is asked for, of the current session."""

    surfaceShown = Signal()
    errorShown = Signal(str)

    def __init__(self, session: Session | None = None) -> None:
        super().__init__()
        self.setWindowTitle("kviewer")
        self.settings = QSettings("kviewer", "kviewer")
        self.model = SessionModel(session or Session.from_preset("generic"), self)
        self.path: str | None = None
        self.net_frame = None
        self.smooth_frame = None
        self.morph: float | None = None  # Baecklund blend shown by the chain animation
        self._studies: list = []  # convergence dialogs whose thread may still run
        self._shown_once = False
        self._drag_frames: list[float] = []

        self.editor_a = CurveEditor("a0", "x")
        self.editor_b = CurveEditor("b0", "y")
        self.controls = ControlsPanel()
        self.backlund = BacklundPanel()
        self.animation = AnimationPanel()
        # no MSAA and no timer-driven re-renders: with software GL (llvmpipe) MSAA triples
        # the cost of a frame; we render when something changed
        self.plotter = QtInteractor(self, multi_samples=0, auto_update=False)
        self.scene = KScene(self.plotter)
        self._build_layout()
        self._build_menus()
        self._build_status()

        self.service = SolveService(self)
        self.service.netReady.connect(self._on_net_ready)
        self.service.smoothReady.connect(self._on_smooth_ready)
        self.service.failed.connect(self.show_error)
        self._preview_dirty = False  # an edit came while a preview was in flight
        self._smooth_requested: tuple | None = None  # the smooth frame asked for last

        self.model.changed.connect(self._on_session_change)
        self.model.error.connect(self.show_error)
        for editor, name in ((self.editor_a, "a0"), (self.editor_b, "b0")):
            editor.dragStarted.connect(self.model.begin_drag)
            editor.curveChanging.connect(lambda c, k=name: self.model.preview(**{k: c}))
            editor.curveEdited.connect(lambda c, text, k=name: self._curve_edited(k, c, text))
            editor.error.connect(self.show_error)
        self.controls.edited.connect(self._panel_edited)
        self.backlund.edited.connect(self._panel_edited)
        self.controls.resetCamera.connect(self._reset_camera)
        self.animator = Animator(self, self.animation)
        self.animation.movie.clicked.connect(self._movie_dialog)
        self.animation.study.clicked.connect(self.open_convergence_study)

        geometry = self.settings.value("geometry")
        if geometry is not None:
            self.restoreGeometry(geometry)
        else:
            self.resize(1600, 1000)
        self._refresh_widgets(self.model.session)
        self._request_full(self.model.session)

    # --- layout ---------------------------------------------------------------------
    def _build_layout(self) -> None:
        left = QSplitter(Qt.Vertical)
        left.addWidget(self.editor_a)
        left.addWidget(self.editor_b)
        right = QWidget()
        lay = QVBoxLayout(right)
        lay.addWidget(self.controls)
        lay.addWidget(self.backlund)
        lay.addWidget(self.animation)
        lay.addStretch(1)
        scroll = QScrollArea()
        scroll.setWidget(right)
        scroll.setWidgetResizable(True)
        scroll.setMinimumWidth(right.sizeHint().width() + 24)
        scroll.setHorizontalScrollBarPolicy(Qt.ScrollBarAlwaysOff)
        split = QSplitter(Qt.Horizontal)
        split.addWidget(left)
        split.addWidget(self.plotter.interactor)
        split.addWidget(scroll)
        split.setStretchFactor(0, 3)
        split.setStretchFactor(1, 6)
        split.setStretchFactor(2, 2)
        split.setSizes([420, 820, 360])
        self.setCentralWidget(split)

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
        self._action(f, "&Open...", self._open_dialog, QKeySequence.Open)
        self.recent_menu = f.addMenu("Open &Recent")
        self._action(f, "&Save", self.save, QKeySequence.Save)
        self._action(f, "Save &As...", self._save_as_dialog, QKeySequence.SaveAs)
        f.addSeparator()
        x = f.addMenu("&Export")
        self._action(x, "Screenshot (PNG)...", self._screenshot_dialog)
        self._action(x, "Movie (MP4, GIF)...", self._movie_dialog)
        self._action(x, "Mesh of the net...", lambda: self._mesh_dialog("net"))
        self._action(x, "Mesh of the smooth surface...", lambda: self._mesh_dialog("smooth"))
        self._action(x, "Asymptotic polylines...", lambda: self._mesh_dialog("lines"))
        self._action(x, "Convergence study...", self.open_convergence_study)
        f.addSeparator()
        self._action(f, "&Quit", self.close, QKeySequence.Quit)
        e = bar.addMenu("&Edit")
        undo = self.model.undo_stack.createUndoAction(self, "&Undo")
        undo.setShortcut(QKeySequence.Undo)
        redo = self.model.undo_stack.createRedoAction(self, "&Redo")
        redo.setShortcuts([QKeySequence("Ctrl+Shift+Z"), QKeySequence.Redo])
        e.addAction(undo)
        e.addAction(redo)
        self.undo_action, self.redo_action = undo, redo
        p = bar.addMenu("&Presets")
        for name, preset in PRESETS.items():
            self._action(p, preset.title, lambda _=False, k=name: self.load_preset(k))
        v = bar.addMenu("&View")
        self._action(v, "Reset &Camera", self._reset_camera, "R")
        a = bar.addMenu("&Animate")
        self.play_action = self._action(
            a, "Play / Pause", lambda: self.animator.toggle(), Qt.Key_Space
        )
        self._update_recent_menu()

    def _build_status(self) -> None:
        sb = self.statusBar()
        self.status_grid = QLabel()
        self.status_time = QLabel()
        self.status_fps = QLabel()
        self.status_error_dist = QLabel()
        self.status_message = QLabel()
        self.status_message.setStyleSheet("color: #b00020;")
        for w in (self.status_grid, self.status_time, self.status_fps, self.status_error_dist):
            sb.addPermanentWidget(w)
        sb.addWidget(self.status_message, 1)

    # --- edits ------------------------------------------------------------------------
    def _curve_edited(self, name: str, curve, text: str) -> None:
        if self.model.dragging:
            self.model.preview(**{name: curve})
            self.model.end_drag(text)
        else:
            self.model.apply(text, **{name: curve})

    def _panel_edited(self, text: str, merge, changes: dict) -> None:
        self.model.apply(text, merge, **changes)

    def load_preset(self, name: str) -> None:
        self.model.reset(Session.from_preset(name), f"Preset {name}")
        self.scene.reset_camera()

    def show_error(self, message: str) -> None:
        self.status_message.setText(message)
        self.errorShown.emit(message)

    # --- session changes -> solves ----------------------------------------------------
    def _refresh_widgets(self, s: Session) -> None:
        for editor, curve in ((self.editor_a, s.a0), (self.editor_b, s.b0)):
            if editor.graph._drag is None:  # the dragged graph already shows its curve
                editor.set_curve(curve, s.r, sample_points(s.r, s.n, s.sampling))
        self.controls.show(s)
        self.backlund.show(s)
        title = os.path.basename(self.path) if self.path else (s.preset or "untitled")
        self.setWindowTitle(f"kviewer - {title}")

    def _on_session_change(self, old: Session, new: Session) -> None:
        self.status_message.clear()
        self._refresh_widgets(new)
        if self.model.dragging:
            if self.service.pending["net"]:
                self._preview_dirty = True
            else:
                self._solve_preview()
            return
        self._drag_frames.clear()
        self._request_smooth_if_needed(new)
        if _changed(old, new, _NET_FIELDS):
            self.service.request_net(new, morph=self.morph)  # shown when it arrives
        else:
            self._show()  # display options only: at once

    @staticmethod
    def _needs_smooth(s: Session) -> bool:
        """The smooth surface is computed only while it is shown or colours the net."""
        return s.display.show_smooth or s.display.color_by == "distance"

    def _smooth_key(self, s: Session) -> tuple:
        stage = s.shown_stage if self.morph is None else float(self.morph)
        return (data_key(s), s.n, s.lam, stage)

    def _request_smooth_if_needed(self, s: Session) -> None:
        f = self.smooth_frame
        have = f is not None and (f.data, f.n, f.lam, f.stage) == self._smooth_key(s)
        if not self._needs_smooth(s) or have:
            return
        kept = self.service.kept_smooth(s, morph=self.morph)
        if kept is not None:  # computed before (an animation's earlier loop): no new work
            self.smooth_frame = kept
        elif self._smooth_requested != self._smooth_key(s):
            self._smooth_requested = self._smooth_key(s)
            self.service.request_smooth(s, morph=self.morph)

    def _request_full(self, s: Session) -> None:
        self.service.request_net(s, morph=self.morph)
        self._request_smooth_if_needed(s)

    def set_morph(self, u: float | None) -> None:
        """Show the blend of the chain's stages at u in [0, R] (None: the session's stage)."""
        self.morph = u
        self._request_full(self.model.session)

    def _solve_preview(self) -> None:
        s = self.model.session
        self._preview_dirty = False
        self.service.request_net(s, min(s.n, PREVIEW_N))

    def _on_net_ready(self, frame) -> None:
        self.net_frame = frame
        if self.model.dragging:
            self._drag_frames.append(time.perf_counter())
        self._show()
        if self._preview_dirty and self.model.dragging:
            self._solve_preview()

    def _on_smooth_ready(self, frame) -> None:
        self.smooth_frame = frame
        self._show()
        self._request_smooth_if_needed(self.model.session)  # if the session moved on

    def _show(self) -> None:
        if self.net_frame is None:
            return
        s = self.model.session
        show_frames(self.scene, s, self.net_frame, self.smooth_frame)
        if not self._shown_once:
            self.scene.reset_camera()
            self._shown_once = True
        self.plotter.render()
        self._update_status()
        if self.is_current():
            self.surfaceShown.emit()

    def is_current(self) -> bool:
        """The full net, and the smooth surface if shown, of the current session are up."""
        s = self.model.session
        net = self.net_frame
        stage = s.shown_stage if self.morph is None else float(self.morph)
        now = (data_key(s), s.n, s.lam, stage, s.sampling)
        if net is None or (net.data, net.n, net.lam, net.stage, net.sampling) != now:
            return False
        if self._needs_smooth(s):
            return net.matches(self.smooth_frame)
        return True

    def _update_status(self) -> None:
        f = self.net_frame
        eps = self.model.session.r / f.n
        self.status_grid.setText(f"n = {f.n}   eps = {eps:.4g}")
        self.status_time.setText(f"solve {f.solve_ms:.1f} ms")
        now = time.perf_counter()
        recent = [t for t in self._drag_frames if now - t < 1.0]
        self._drag_frames = recent
        self.status_fps.setText(
            f"{len(recent)} fps" if self.model.dragging and len(recent) > 1 else ""
        )
        d = distance(f, self.smooth_frame)
        if d is not None:
            text = f"max |F^eps - F| = {d.max():.3e}"
        elif self._needs_smooth(self.model.session):
            text = "max |F^eps - F| = ..."
        else:
            text = "smooth surface off"
        self.status_error_dist.setText(text)

    def max_distance(self) -> float | None:
        d = distance(self.net_frame, self.smooth_frame) if self.net_frame is not None else None
        return None if d is None else float(d.max())

    def _reset_camera(self) -> None:
        self.scene.reset_camera()
        self.plotter.render()

    # --- files ------------------------------------------------------------------------
    def open_file(self, path: str) -> bool:
        """Load a session file; on any problem show why and change nothing."""
        try:
            session = Session.load(path)
        except ValueError as exc:
            self.show_error(f"Cannot open {os.path.basename(path)}: {exc}")
            box = QMessageBox(
                QMessageBox.Warning, "kviewer", f"Cannot open {path}:\n{exc}", parent=self
            )
            box.open()
            self._last_box = box
            return False
        self.path = path
        self.model.reset(session, f"Open {os.path.basename(path)}")
        self.model.undo_stack.setClean()
        self._add_recent(path)
        self.scene.reset_camera()
        return True

    def save(self) -> bool:
        if self.path is None:
            return self._save_as_dialog()
        return self.save_as(self.path)

    def save_as(self, path: str) -> bool:
        try:
            self.model.session.save(path)
        except (OSError, TypeError) as exc:
            self.show_error(f"Cannot save {path}: {exc}")
            return False
        self.path = path
        self.model.undo_stack.setClean()
        self._add_recent(path)
        self._refresh_widgets(self.model.session)
        self.statusBar().showMessage(f"Saved {path}", 4000)
        return True

    def _open_dialog(self) -> None:
        path, _ = QFileDialog.getOpenFileName(self, "Open session", "", "kviewer sessions (*.json)")
        if path:
            self.open_file(path)

    def _save_as_dialog(self) -> bool:
        path, _ = QFileDialog.getSaveFileName(
            self, "Save session", self.path or "session.json", "kviewer sessions (*.json)"
        )
        return self.save_as(path) if path else False

    def _screenshot_dialog(self) -> None:
        path, _ = QFileDialog.getSaveFileName(self, "Save screenshot", "kviewer.png", "PNG (*.png)")
        if not path:
            return
        scale, ok = QInputDialog.getInt(self, "Screenshot", "scale (x view size)", 1, 1, 8)
        if not ok:
            return
        bg, ok = QInputDialog.getItem(
            self, "Screenshot", "background", ["opaque", "transparent"], 0, False
        )
        if ok:
            self.export_screenshot(path, scale=scale, transparent=bg == "transparent")

    def export_screenshot(self, path: str, scale: int = 1, transparent: bool = False) -> bool:
        """PNG of the 3D view at its size times ``scale``, written atomically."""
        try:
            with atomic_path(path) as tmp:
                self.scene.screenshot(tmp, scale=scale, transparent=transparent)
        except (OSError, ValueError) as exc:
            self.show_error(f"Cannot save {path}: {exc}")
            return False
        self.plotter.render()
        return True

    def _movie_dialog(self) -> None:
        path, _ = QFileDialog.getSaveFileName(
            self, "Export movie", f"{self.animation.kind.currentText()}.mp4", "Movies (*.mp4 *.gif)"
        )
        if path:
            self.export_movie(path)

    def export_movie(self, path: str) -> bool:
        """Render the panel's animation off-screen into ``path`` with a progress dialog;
        Cancel leaves no file. Returns True when the movie was written."""
        p = self.animation
        progress = QProgressDialog("Rendering movie...", "Cancel", 0, 1, self)
        progress.setWindowModality(Qt.WindowModal)
        progress.setMinimumDuration(0)
        self.movie_progress = progress

        def step(i: int, n: int) -> None:
            progress.setMaximum(n)
            progress.setValue(i)
            QApplication.processEvents()

        self.animator.stop()
        try:
            write_movie(
                self.model.session,
                p.kind.currentText(),
                path,
                fps=p.fps.value(),
                seconds=p.seconds.value(),
                L=p.L.value(),
                mode=p.mode.currentText(),
                ks=p.ks(),
                progress=step,
                cancelled=progress.wasCanceled,
            )
        except Cancelled:
            self.statusBar().showMessage("Movie export cancelled", 4000)
            return False
        except (ValueError, OSError) as exc:
            self.show_error(f"Cannot write {os.path.basename(path)}: {exc}")
            return False
        finally:
            progress.close()
        self.statusBar().showMessage(f"Wrote {path}", 4000)
        return True

    def _mesh_dialog(self, what: str) -> None:
        filters = "Meshes (" + " ".join(f"*.{e}" for e in MESH_FORMATS) + ")"
        path, _ = QFileDialog.getSaveFileName(self, "Export mesh", f"{what}.vtp", filters)
        if path:
            self.export_mesh(path, what)

    def export_mesh(self, path: str, what: str = "net") -> bool:
        try:
            export_session_mesh(self.model.session, path, what)
        except (ValueError, OSError) as exc:
            self.show_error(f"Cannot export {os.path.basename(path)}: {exc}")
            return False
        self.statusBar().showMessage(f"Wrote {path}", 4000)
        return True

    def open_convergence_study(self) -> ConvergenceDialog:
        """Run the Fig. 3 study in a dialog. Closing it does not wait for the study; the
        window keeps its dialogs (a running QThread must not be destroyed)."""
        dlg = ConvergenceDialog(self.model.session, self.animation.ks(), self)
        self._studies.append(dlg)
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
        """A picture of the whole window (what a person sees)."""
        self.plotter.render()
        return self.grab().save(path)

    def closeEvent(self, event) -> None:  # noqa: N802
        self.animator.stop()
        for dlg in self._studies:
            dlg.thread_.wait()  # a QThread must not be destroyed while it runs
        self.settings.setValue("geometry", self.saveGeometry())
        self.service.shutdown()
        self.plotter.close()
        super().closeEvent(event)
