"""The window's exports: a picture of the frames shown (rendered off-screen on a worker
thread), a screenshot of the view, a movie (``kviewer movie`` in a separate process, its
animation passed as the settings object's JSON and its progress read in the protocol of
:mod:`kviewer.core.progress`) and meshes; each with a progress dialog that leaves the
window usable, and its outcome in the status bar."""

from __future__ import annotations

import json
import os
import shutil
import tempfile

from PySide6.QtCore import QObject, Qt
from PySide6.QtWidgets import QFileDialog, QProgressDialog

from ..core.animation import AnimationSettings
from ..core.budget import OverBudget, picture_estimate
from ..core.files import check_output
from ..scene.camera import widen_view
from ..scene.export import MESH_FORMATS, export_session_mesh
from ..scene.movie import check_movie
from ..scene.render import check_background, picture_format, render_frames, save_png
from . import jobs
from .export_dialogs import MovieDialog, PictureDialog

__all__ = ["MOVIE_SIZE", "Exports"]

MOVIE_SIZE = (960, 720)  # the size of `kviewer movie`'s frames unless asked


class Exports(QObject):
    """The exports of ``window`` (a :class:`~kviewer.app.window.MainWindow`); ``jobs``
    are those being written, ``progress`` the last progress dialog."""

    def __init__(self, window) -> None:
        super().__init__(window)
        self.window = window
        self.jobs: list[jobs.Job] = []
        self.progress: QProgressDialog | None = None

    def cancel_all(self) -> None:
        for job in list(self.jobs):
            job.cancel()

    def picture_dialog(self) -> None:
        try:
            view = self.window.scene.screenshot(None)
        except (RuntimeError, ValueError):
            view = None
        name = os.path.splitext(os.path.basename(self.window.path or "kviewer"))[0]
        values = self.window.prompter.fill(PictureDialog(self.window, view, name))
        if values:
            self.picture(**values)

    def picture(
        self,
        path: str,
        size: tuple[int, int] = (1920, 1080),
        scale: int = 1,
        transparent: bool = False,
        background: str | None = None,
        tubes: bool = False,
    ) -> jobs.Job | None:
        """A PNG (carrying the session shown), SVG or PDF of the frames shown, rendered
        off-screen at exactly ``size`` times ``scale`` and framed for it, on a worker
        thread (the window stays usable; an off-screen plotter in a thread beside the
        on-screen view was tried: it renders correctly while the view renders).
        Checked first (format, size, colour, folder); returns the job, None if refused."""
        net = self.window.net_frame
        if net is None:
            self.window.show_error("nothing to export yet: the surface is being computed")
            return None
        s = self.window.controller.shown_session()
        smooth = self.window.smooth_frame if self.window.controller.smooth_ok(net) else None
        try:
            picture_format(path)
            check_background(background)
            picture_estimate(tuple(size), scale).check(True)
            check_output(path)
        except (OSError, ValueError) as exc:
            self.window.show_error(f"Cannot write {os.path.basename(path)}: {exc}")
            return None
        opts = dict(size=tuple(size), scale=scale, transparent=transparent, tubes=tubes)
        # the window's camera, widened to the picture's aspect: all the view shows, as the
        # dialog previews it
        opts["view"] = widen_view(
            self.window.scene.view(), self.window.scene.aspect(), size[0] / size[1]
        )
        job = jobs.start(
            lambda _ctx: render_frames(s, net, smooth, path, background=background, **opts),
            name=f"picture {os.path.basename(path)}",
        )
        self._track(job, "Writing picture", path)
        return job

    def screenshot(self, path: str, scale: int = 1, transparent: bool = False) -> bool:
        """PNG of the 3D view at its size times ``scale``, written atomically."""
        try:
            img = self.window.scene.screenshot(None, scale=scale, transparent=transparent)
            save_png(img, path, self.window.controller.shown_session())  # atomic, with the session
        except (OSError, ValueError, RuntimeError) as exc:
            self.window.show_error(f"Cannot save {path}: {exc}")
            return False
        self.window.plotter.render()
        return True

    def movie_dialog(self) -> None:
        values = self.window.prompter.fill(
            MovieDialog(self.window, self.window.animation.settings())
        )
        if values:
            self.movie(**values)

    def movie(
        self,
        path: str,
        settings: AnimationSettings | None = None,
        size: tuple[int, int] = MOVIE_SIZE,
    ) -> jobs.Job | None:
        """Render the panel's animation into ``path`` in a separate process (the command
        line's ``kviewer movie``), with a progress dialog that does not block the window;
        Cancel leaves no file. Checked first (format, folder, sizes); a movie over the
        time or memory budget is asked for. ``settings``: the animation panel's by
        default. Returns the job, None if refused."""
        self.window.animator.stop()
        s = self.window.model.session
        settings = settings or self.window.animation.settings()
        size = tuple(int(v) for v in size)
        try:
            try:
                check_movie(s, settings, path, size)
                yes = False
            except OverBudget as exc:
                if not self.window.prompter.ask("confirm", f"{exc} Render it anyway?"):
                    return None
                yes = True
        except ValueError as exc:
            self.window.show_error(f"Cannot write {os.path.basename(path)}: {exc}")
            return None
        folder = tempfile.mkdtemp(prefix="kviewer-movie-")
        session_file = os.path.join(folder, "session.json")
        settings_file = os.path.join(folder, "animation.json")
        s.save(session_file)
        with open(settings_file, "w", encoding="utf-8") as fh:
            json.dump(settings.to_dict(), fh)
        args = ["movie", session_file, "--settings", settings_file, "--out", path]
        args += ["--size", str(size[0]), str(size[1])] + ["--yes"] * yes
        out_dir = os.path.dirname(os.path.abspath(path))
        job = jobs.start_process(args, name=f"movie {os.path.basename(path)}", folder=out_dir)
        job.finished.connect(lambda: shutil.rmtree(folder, ignore_errors=True))
        self._track(job, "Writing movie", path)
        return job

    def _track(self, job: jobs.Job, what: str, path: str) -> None:
        """A progress dialog that leaves the window usable; the outcome in the status."""
        text = f"{what} {os.path.basename(path)}..."
        progress = QProgressDialog(text, "Cancel", 0, 100, self.window)
        progress.setWindowModality(Qt.NonModal)
        progress.setMinimumDuration(300)
        progress.setAutoClose(False)
        progress.setAutoReset(False)
        progress.canceled.connect(job.cancel)
        job.progressed.connect(lambda f, _text: progress.setValue(round(100 * f)))
        job.succeeded.connect(lambda _r: self.window.statusBar().showMessage(f"Wrote {path}", 6000))
        job.failed.connect(
            lambda m: self.window.show_error(f"Cannot write {os.path.basename(path)}: {m}")
        )
        job.cancelled.connect(
            lambda: self.window.statusBar().showMessage(f"{what}: cancelled", 6000)
        )
        job.finished.connect(progress.close)
        job.finished.connect(lambda: self.jobs.remove(job))
        self.progress = progress
        self.jobs.append(job)

    def mesh_dialog(self, what: str) -> None:
        filters = "Meshes (" + " ".join(f"*.{e}" for e in MESH_FORMATS) + ")"
        path, _ = QFileDialog.getSaveFileName(self.window, "Export mesh", f"{what}.vtp", filters)
        if path:
            self.mesh(path, what)

    def mesh(self, path: str, what: str = "net") -> jobs.Job:
        """Write a mesh of what is shown (at the full n) on a worker thread."""
        s = self.window.controller.shown_session()
        job = jobs.start(lambda _ctx: export_session_mesh(s, path, what), name="mesh export")
        self._track(job, "Writing mesh", path)
        return job
