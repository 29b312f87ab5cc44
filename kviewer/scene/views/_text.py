"""Text in the views' pictures: the font's symbols, labels and captions placed in pixels,
the phi colour legend and the coloured line legend. Shared by every view module.

Sizes follow the renderer's height (:meth:`ColorLegend.font_size`), so a large export
reads like the window. With DejaVu Sans (:data:`~kviewer.scene.legend.FONT_FILE`) the text
has φ, ₀ and "∣"; without it, ASCII (:func:`plain`).
"""

from __future__ import annotations

import textwrap
from collections.abc import Sequence

import numpy as np
import pyvista as pv

from .. import _vtk as vtk
from ..legend import FONT_FILE, ColorLegend, text_property
from ..scene import CMAPS

__all__ = [
    "INK",
    "add_caption",
    "add_line_legend",
    "add_text",
    "bars",
    "font",
    "phi_legend",
    "plain",
    "subscript",
    "text_box",
]

INK = (0.15, 0.15, 0.15)


def plain() -> bool:
    """Whether the text is ASCII only (no DejaVu Sans found)."""
    return FONT_FILE is None


def bars(text: str) -> str:
    """|text|: VTK's text rendering drops "|", so DejaVu's "∣" (U+2223) stands in."""
    bar = "|" if plain() else "∣"
    return f"{bar}{text}{bar}"


def subscript(text: str) -> str:
    """F12 -> F₁₂ where the font has subscripts."""
    if plain():
        return text
    return text.translate(str.maketrans("0123456789", "₀₁₂₃₄₅₆₇₈₉"))


def phi_legend(renderer, scale: float = 1.0) -> ColorLegend:
    """The legend of the phi colour map (0 to pi) at the bottom of ``renderer``."""
    legend = ColorLegend(renderer)
    legend.scale = scale
    if plain():
        title, ticks = "phi, angle of the asymptotic lines", ["0", "pi/2", "pi"]
    else:
        title, ticks = "φ, angle of the asymptotic lines", ["0", "π/2", "π"]
    values = (0.0, np.pi / 2, np.pi)
    legend.set(pv.LookupTable(CMAPS["phi"]), 0.0, np.pi, list(zip(values, ticks)), title)
    return legend


def font(renderer, scale: float = 1.0) -> int:
    """The text size (pixels) of the views in ``renderer``, times ``scale``."""
    h = renderer.GetSize()[1] or 400
    return round(ColorLegend.font_size(h) * scale)


def add_text(
    renderer,
    text: str,
    x: float,
    y: float,
    size: int,
    color=INK,
    *,
    bold=False,
    halign="left",
    valign="bottom",
) -> vtk.vtkTextActor:
    """A text actor at pixel (x, y) of the renderer's viewport."""
    a = vtk.vtkTextActor()
    a.SetInput(text)
    prop = a.GetTextProperty()
    text_property(prop, size, color)
    prop.SetBold(bold)
    {
        "left": prop.SetJustificationToLeft,
        "center": prop.SetJustificationToCentered,
        "right": prop.SetJustificationToRight,
    }[halign]()
    {
        "bottom": prop.SetVerticalJustificationToBottom,
        "top": prop.SetVerticalJustificationToTop,
        "center": prop.SetVerticalJustificationToCentered,
    }[valign]()
    a.SetPosition(float(x), float(y))
    renderer.AddViewProp(a)
    fit_width(a, renderer, x, halign)
    return a


MIN_FONT = 7  # px: smaller than this a label is not worth reading


def fit_width(a: vtk.vtkTextActor, renderer, x: float, halign: str) -> None:
    """Shrink the actor's font until its text fits the viewport's width from ``x`` (a
    narrow dock cut the Bianchi caption to "max |F12 - F21| = 3.6x10^-1" of 3.6e-13)."""
    w = renderer.GetSize()[0]
    room = {"left": w - x, "right": x, "center": 2 * min(x, w - x)}[halign] - 2
    if renderer.GetRenderWindow() is None or room <= 0:
        return
    prop, box = a.GetTextProperty(), [0.0] * 4
    while True:
        a.GetBoundingBox(renderer, box)
        size = prop.GetFontSize()
        if box[1] - box[0] <= room or size <= MIN_FONT:
            return
        prop.SetFontSize(max(MIN_FONT, int(size * room / (box[1] - box[0]))))
        if prop.GetFontSize() == size:
            prop.SetFontSize(size - 1)


def add_caption(renderer, title: str, note: str | None, scale: float = 1.0) -> float:
    """The title at the top left (and the note wrapped under it); returns the fraction of
    the viewport's height it takes."""
    w, h = renderer.GetSize()
    w, h = max(w, 1), max(h, 1)  # a window not laid out yet
    fs = font(renderer, scale)
    lines = [title] if title else []
    if note:
        lines += textwrap.wrap(note, max(20, int(w / (0.55 * 0.85 * fs))))
    y = h - 0.6 * fs
    for k, line in enumerate(lines):
        size = fs if k == 0 else round(0.85 * fs)
        add_text(renderer, line, 0.8 * fs, y, size, valign="top", bold=(k == 0 and bool(title)))
        y -= 1.3 * size
    return (h - y) / h if lines else 0.0


def add_line_legend(
    renderer, entries: Sequence[tuple[str, object]], top: float, scale: float = 1.0
) -> None:
    """Coloured entries "── text" (text, colour) at the top right, starting ``top`` (a
    fraction of the height) from the top."""
    w, h = renderer.GetSize()
    fs = font(renderer, scale)
    dash = "--" if plain() else "━━"
    y = h * (1 - top) - 0.6 * fs
    for text, color in entries:
        add_text(
            renderer,
            f"{dash} {text}",
            w - 0.8 * fs,
            y,
            fs,
            pv.Color(color).float_rgb,
            halign="right",
            valign="top",
        )
        y -= 1.3 * fs


def text_box(actor: vtk.vtkTextActor, renderer) -> tuple[float, float, float, float]:
    """Where a text actor's text lies in display pixels: (x0, x1, y0, y1), measured by
    VTK (its anchor through its position coordinate, world-anchored labels too, plus
    the text's own bounding box about the anchor)."""
    box = [0.0] * 4
    actor.GetBoundingBox(renderer, box)
    x, y = actor.GetPositionCoordinate().GetComputedDisplayValue(renderer)
    return x + box[0], x + box[1], y + box[2], y + box[3]
