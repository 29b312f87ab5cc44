"""Animations in the window (play / pause, loop or ping-pong, speed) and the exports that
belong to them: movies with a progress dialog, the convergence study with its plot.

An animation never changes the session: each frame is an *override* of the frame
controller (lambda for the family, n for the convergence animation, the blend parameter
for the Baecklund chain). Pausing keeps the frame on screen; Animate > Keep frame writes it
into the session as one undoable edit, and Animate > Back to the session (or any edit)
drops it. The smooth overlay follows as its worker delivers.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from PySide6.QtCore import QObject, QTimer, Signal
from PySide6.QtWidgets import (
    QComboBox,
    QDialog,
    QDoubleSpinBox,
    QFormLayout,
    QGroupBox,
    QHBoxLayout,
    QLabel,
    QPushButton,
    QSpinBox,
    QVBoxLayout,
)

from ..core.animation import ANIMATIONS, AnimationSettings, FrameSpec
from ..core.session import Session
from . import jobs

if TYPE_CHECKING:  # the study's module loads numba: at the study, not at the window's start
    from ..core.convergence import ConvergenceResult

__all__ = ["TITLES", "AnimationPanel", "Animator", "ConvergenceDialog"]

TITLES = {
    "family": "associated family (lambda)",
    "backlund": "Baecklund chain (stages)",
    "convergence": "convergence (eps = 2^-k)",
}
"""The animation box's text for each kind (the core's name "backlund" is not shown)."""


class AnimationPanel(QGroupBox):
    """Kind, range, mode, speed; Play/Pause; movie export and the convergence study."""

    def __init__(self, parent=None) -> None:
        super().__init__("Animation", parent)
        self.kind = QComboBox()
        for kind in ANIMATIONS:
            self.kind.addItem(TITLES[kind], kind)
        self.L = QDoubleSpinBox(decimals=2, minimum=1.05, maximum=20.0, value=3.0, singleStep=0.25)
        self.L.setToolTip("family: lambda = exp(t) over [1/L, L]")
        self.mode = QComboBox()
        self.mode.addItems(["ping-pong", "loop"])
        self.fps = QSpinBox(minimum=1, maximum=60, value=20)
        self.seconds = QDoubleSpinBox(decimals=1, minimum=0.5, maximum=120.0, value=4.0)
        self.k1 = QSpinBox(minimum=0, maximum=11, value=3)
        self.k2 = QSpinBox(minimum=0, maximum=11, value=7)
        self.play = QPushButton("Play")
        self.play.setCheckable(True)
        self.play.setToolTip("Space")
        self.movie = QPushButton("Export movie...")
        self.study = QPushButton("Convergence study...")
        f = QFormLayout(self)
        f.addRow("animate", self.kind)
        f.addRow("family range L", self.L)
        f.addRow("mode", self.mode)
        row = QHBoxLayout()
        row.addWidget(self.fps)
        row.addWidget(QLabel("fps, sweep"))
        row.addWidget(self.seconds)
        row.addWidget(QLabel("s"))
        f.addRow("speed", row)
        krow = QHBoxLayout()
        krow.addWidget(self.k1)
        krow.addWidget(QLabel("to"))
        krow.addWidget(self.k2)
        f.addRow("eps = 2^-k, k", krow)
        f.addRow(self.play)
        buttons = QHBoxLayout()
        buttons.addWidget(self.movie)
        buttons.addWidget(self.study)
        f.addRow(buttons)

    def ks(self) -> tuple[int, ...]:
        lo, hi = sorted((self.k1.value(), self.k2.value()))
        return tuple(range(lo, hi + 1))

    def set_kind(self, kind: str) -> None:
        """Choose an animation by its kind (:data:`~kviewer.core.animation.ANIMATIONS`)."""
        self.kind.setCurrentIndex(ANIMATIONS.index(kind))

    def settings(self) -> AnimationSettings:
        """What the panel shows, as the one settings object the animator, the movie
        export and the command line read."""
        return AnimationSettings(
            kind=self.kind.currentData(),
            fps=float(self.fps.value()),
            seconds=float(self.seconds.value()),
            L=float(self.L.value()),
            mode=self.mode.currentText(),
            ks=self.ks(),
        )

    def frames(self, s: Session) -> list[FrameSpec]:
        return self.settings().frames(s)


class Animator(QObject):
    """Steps through the frames of the panel's animation on a timer. A tick whose
    previous frame is not on screen yet is skipped (frames drop, edits never queue up)."""

    started = Signal()
    stopped = Signal()

    def __init__(self, window, panel: AnimationPanel) -> None:
        super().__init__(window)
        self.window, self.panel = window, panel
        self.timer = QTimer(self)
        self.timer.timeout.connect(self._tick)
        self.specs: list[FrameSpec] = []
        self.index = 0
        self.kind = ""
        panel.play.toggled.connect(self._on_play)

    @property
    def playing(self) -> bool:
        return self.timer.isActive()

    def toggle(self) -> None:
        self.panel.play.toggle()

    def _on_play(self, on: bool) -> None:
        if on:
            self.start()
        else:
            self.stop()

    def start(self) -> None:
        s = self.window.model.session
        kind = self.panel.kind.currentData()
        if kind != self.kind:  # resuming the same animation goes on where it paused
            self.window.controller.clear_override()
            self.index = 0
        self.kind = kind
        try:
            if self.kind == "backlund" and not s.chain:
                raise ValueError("add a Baecklund step to animate the chain")
            self.specs = self.panel.frames(s)
        except ValueError as exc:
            self.window.show_error(str(exc))
            self._set_button(False)
            return
        self.timer.start(max(1, round(1000 / self.panel.fps.value())))
        self.window.controller.animating = True
        self._set_button(True)
        self.started.emit()
        self._tick()

    def stop(self) -> None:
        """Pause: the frame shown stays (an override, not an edit)."""
        if not self.timer.isActive():
            return
        self.timer.stop()
        self.window.controller.animating = False
        self._set_button(False)
        self.stopped.emit()

    def back_to_session(self) -> None:
        """Stop and show the session itself again."""
        self.stop()
        self.window.controller.clear_override()

    def _set_button(self, on: bool) -> None:
        self.panel.play.blockSignals(True)
        self.panel.play.setChecked(on)
        self.panel.play.setText("Pause" if on else "Play")
        self.panel.play.blockSignals(False)

    def _tick(self) -> None:
        c = self.window.controller
        if c.net_busy:
            return  # the last frame is still being computed: drop this tick
        spec = self.specs[self.index % len(self.specs)]
        self.index += 1
        if self.kind == "family":
            c.set_override(lam=spec.lam)
        elif self.kind == "convergence":
            c.set_override(n=spec.n)
        else:
            c.set_override(morph=spec.morph)


def _study(ctx, s: Session, ks) -> ConvergenceResult:
    from ..core.convergence import convergence_study

    return convergence_study(
        s.a0, s.b0, s.r, ks, sampling=s.sampling, lam=s.lam, backlund=s.chain, progress=ctx.progress
    )


class ConvergenceDialog(QDialog):
    """Runs the Fig. 3 study off the GUI thread and plots it on log-log axes."""

    def __init__(self, s: Session, ks, parent=None) -> None:
        super().__init__(parent)
        from matplotlib.backends.backend_qtagg import FigureCanvasQTAgg
        from matplotlib.figure import Figure

        self.setWindowTitle("Convergence study")
        self.session, self.ks = s, ks
        self.result: ConvergenceResult | None = None
        self.figure = Figure(figsize=(6, 4.2), dpi=100)
        self.canvas = FigureCanvasQTAgg(self.figure)
        self.status = QLabel("running...")
        self.status.setWordWrap(True)  # "no slope against the finest net (why)" is long
        self.save = QPushButton("Save CSV and PNG...")
        self.save.setEnabled(False)
        lay = QVBoxLayout(self)
        lay.addWidget(self.canvas)
        lay.addWidget(self.status)
        lay.addWidget(self.save)
        self.save.clicked.connect(self._save_dialog)
        self.job = jobs.start(_study, s, ks, name="convergence study")
        self.job.progressed.connect(lambda f, m: self.status.setText(f"{100 * f:.0f}%  {m}"))
        self.job.succeeded.connect(self._show)
        self.job.failed.connect(lambda m: self.status.setText(f"failed: {m}"))
        self.finished.connect(self.job.cancel)  # closing the dialog stops the study

    def _show(self, res: ConvergenceResult) -> None:
        from ..scene.convergence_plot import draw_convergence  # the CLI's Fig. 3, too

        self.result = res
        self.figure.clear()
        draw_convergence(self.figure, res)
        self.canvas.draw()
        self.status.setText(
            f"{res.slope_text('smooth')}, {res.slope_text('finest')} ({res.seconds:.1f} s)"
        )
        self.save.setEnabled(True)

    def _save_dialog(self) -> None:
        from PySide6.QtWidgets import QFileDialog

        from ..scene.export import write_convergence

        path, _ = QFileDialog.getSaveFileName(self, "Save convergence data", "convergence", "")
        if path and self.result is not None:
            write_convergence(self.result, path.removesuffix(".csv").removesuffix(".png"))
