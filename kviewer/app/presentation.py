"""Stepping through prepared views in presentation mode (F11), for a lecture.

:func:`slides` says what the steps are for a session (numbers only): the session as it
is (the preset), each stage of its Baecklund chain, the associated family at a few
lambdas. :class:`Slides` shows them in a :class:`~kviewer.app.window.MainWindow` as the
controller's animation frame (an override: the session and its undo history are not
touched): PageDown or Right the next, PageUp or Left the previous, only while the window
presents; leaving presentation mode gives back the frame that was shown before.
"""

from __future__ import annotations

from PySide6.QtCore import QObject, Qt, Signal
from PySide6.QtGui import QAction, QKeySequence

from ..core.session import Session

__all__ = ["LAM_FACTORS", "Slides", "slide_text", "slides"]

LAM_FACTORS = (0.5, 0.75, 1.5, 2.0)
"""The associated family is shown at the session's lambda times these."""


def slides(s: Session) -> list[dict]:
    """The steps of a lecture on ``s``, as animation frames: ``{}`` (the session as it
    is), ``{"morph": k}`` for each stage k of its Baecklund chain (none without one),
    ``{"lam": lam}`` for the associated family at lambda times :data:`LAM_FACTORS`."""
    out: list[dict] = [{}]
    if s.chain:
        out += [{"morph": float(k)} for k in range(len(s.chain) + 1)]
    out += [{"lam": s.lam * f} for f in LAM_FACTORS]
    return out


def slide_text(slide: dict, s: Session) -> str:
    """What a step shows, in words."""
    if "morph" in slide:
        k = round(slide["morph"])
        return "the seed (stage 0)" if k == 0 else f"Baecklund stage {k} of {len(s.chain)}"
    if "lam" in slide:
        return f"the associated family at lambda = {slide['lam']:.4g}"
    return "the session as it is"


class Slides(QObject):
    """See the module docstring. ``index`` is the step shown (0: the session);
    ``stepped(index, text)`` after each step."""

    stepped = Signal(int, str)

    def __init__(self, window) -> None:
        super().__init__(window)
        self.window = window
        self.index = 0
        self._before: dict = {}
        self.next_action = self._key_action("Next prepared view", (Qt.Key_PageDown, Qt.Key_Right))
        self.next_action.triggered.connect(lambda: self.step(1))
        self.previous_action = self._key_action(
            "Previous prepared view", (Qt.Key_PageUp, Qt.Key_Left)
        )
        self.previous_action.triggered.connect(lambda: self.step(-1))
        window.presentation_action.toggled.connect(self._on_presenting)

    def _key_action(self, text: str, keys) -> QAction:
        act = QAction(text, self.window)
        act.setShortcuts([QKeySequence(k) for k in keys])
        # enabled only while presenting: outside it the arrows belong to the editors
        act.setEnabled(False)
        self.window.addAction(act)
        return act

    def _on_presenting(self, on: bool) -> None:
        controller = self.window.controller
        self.next_action.setEnabled(on)
        self.previous_action.setEnabled(on)
        if on:
            self._before = dict(controller.override)
            self.index = 0
        else:
            controller.override = {}
            controller.set_override(**self._before)
            if not self._before:
                controller.update()
            self.index = 0

    def step(self, by: int) -> None:
        """Show the step ``by`` steps on (negative: back), clamped to the first and last."""
        s = self.window.model.session
        steps = slides(s)
        self.index = max(0, min(len(steps) - 1, self.index + by))
        slide = steps[self.index]
        self.window.controller.set_override(lam=slide.get("lam"), n=None, morph=slide.get("morph"))
        self.stepped.emit(self.index, slide_text(slide, s))
