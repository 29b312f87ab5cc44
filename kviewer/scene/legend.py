"""A colour legend laid out by hand: the bar, its ticks below it, its title above it.

VTK's scalar bar puts the title and the tick labels on the same side of a horizontal
bar (they overlap at small sizes) and formats ticks only with printf formats (no
"π/2"). This legend is a 2D strip coloured through the mapper's lookup table, tick marks
and text actors placed in pixels from the window's size (re-laid out when it changes),
with fonts in proportion to the window's height, so a 1920 x 1080 export reads like the
window. The text uses DejaVu Sans (it has π, ε, superscripts and the minus sign); without
it, ASCII ("pi/2", "1.2e-03").
"""

from __future__ import annotations

import math
import os

import numpy as np

from . import _vtk as vtk

__all__ = ["FONT_FILE", "ColorLegend", "sci", "text_property"]


def _font_file() -> str | None:
    places = ["/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf"]
    try:
        import matplotlib

        places.append(os.path.join(matplotlib.get_data_path(), "fonts", "ttf", "DejaVuSans.ttf"))
    except ImportError:
        pass
    return next((p for p in places if os.path.isfile(p)), None)


FONT_FILE = _font_file()
_SUP = str.maketrans("-0123456789", "⁻⁰¹²³⁴⁵⁶⁷⁸⁹")


def sci(v: float, digits: int = 2) -> str:
    """A number in scientific notation: "2.5×10⁻³" (DejaVu), "2.5e-03" otherwise; "0"."""
    if v == 0 or not math.isfinite(v):
        return "0" if v == 0 else str(v)
    e = int(math.floor(math.log10(abs(v))))
    m = v / 10**e
    if round(abs(m), digits - 1) >= 10:
        m, e = m / 10, e + 1
    if FONT_FILE is None:
        return f"{m:.{digits - 1}f}e{e:+03d}"
    return f"{m:.{digits - 1}f}×10{str(e).translate(_SUP)}"


def text_property(prop: vtk.vtkTextProperty, size: int, color=(0.2, 0.2, 0.2)) -> None:
    """DejaVu Sans (when found) at ``size`` pixels, no shadow."""
    if FONT_FILE is not None:
        prop.SetFontFamily(vtk.VTK_FONT_FILE)
        prop.SetFontFile(FONT_FILE)
    prop.SetFontSize(int(size))
    prop.SetColor(*color)
    prop.SetShadow(False)
    prop.SetBold(False)


class ColorLegend:
    """A horizontal colour legend centred at the bottom of a renderer.

    ``set(lut, lo, hi, ticks, title)`` with ticks as (value, text); ``layout()`` is
    called before each render (an observer) and places everything in pixels.
    """

    N = 64  # colour steps of the strip
    MARGIN = 0.94  # the widest title, a fraction of the window's width

    def __init__(self, renderer) -> None:
        self.renderer = renderer
        self.visible = True
        self.scale = 1.0  # text larger by this factor (the window's presentation mode)
        self._size = None
        self._ticks: list[tuple[float, str]] = []
        self._lo, self._hi = 0.0, 1.0
        m = self.N + 1
        self._strip = vtk.vtkPolyData()
        pts = vtk.vtkPoints()
        pts.SetNumberOfPoints(2 * m)
        self._strip.SetPoints(pts)
        quads = vtk.vtkCellArray()
        for i in range(self.N):
            quads.InsertNextCell(4, [2 * i, 2 * i + 2, 2 * i + 3, 2 * i + 1])
        self._strip.SetPolys(quads)
        self._mapper = vtk.vtkPolyDataMapper2D()
        self._mapper.SetInputData(self._strip)
        self._bar = vtk.vtkActor2D()
        self._bar.SetMapper(self._mapper)
        self._marks = vtk.vtkPolyData()
        marks_mapper = vtk.vtkPolyDataMapper2D()
        marks_mapper.SetInputData(self._marks)
        self._marks_actor = vtk.vtkActor2D()
        self._marks_actor.SetMapper(marks_mapper)
        self._marks_actor.GetProperty().SetColor(0.2, 0.2, 0.2)
        self.title = vtk.vtkTextActor()
        self.labels: list[vtk.vtkTextActor] = []
        for a in (self._bar, self._marks_actor, self.title):
            renderer.AddViewProp(a)
        self._observer = renderer.AddObserver("StartEvent", lambda *_: self.layout())

    def set(self, lut, lo: float, hi: float, ticks: list[tuple[float, str]], title: str) -> None:
        self._lo, self._hi = float(lo), float(hi)
        values = np.linspace(self._lo, self._hi, self.N + 1).repeat(2)
        arr = vtk.vtkDoubleArray()
        arr.SetNumberOfValues(len(values))
        for i, v in enumerate(values):
            arr.SetValue(i, float(v))
        self._strip.GetPointData().SetScalars(arr)
        self._mapper.SetLookupTable(lut)
        self._mapper.SetScalarRange(self._lo, self._hi if self._hi > self._lo else self._lo + 1)
        self._mapper.ScalarVisibilityOn()
        self.title.SetInput(title)
        while len(self.labels) < len(ticks):
            a = vtk.vtkTextActor()
            self.renderer.AddViewProp(a)
            self.labels.append(a)
        self._ticks = list(ticks)
        for a, (_, text) in zip(self.labels, ticks):
            a.SetInput(text)
        self._size = None  # lay out again
        self.set_visible(self.visible)

    def content(self) -> tuple[object, float, float, list[tuple[float, str]], str]:
        """What the legend shows: (lookup table, lo, hi, ticks as (value, text), title),
        for a front end that draws the legend itself (the HTML scene: vtk.js and WebGL
        views have no VTK 2D actors)."""
        return (
            self._mapper.GetLookupTable(),
            self._lo,
            self._hi,
            list(self._ticks),
            (self.title.GetInput() or ""),
        )

    def detach(self) -> None:
        """Stop following the renderer's renders (its actors are about to be removed,
        for another view)."""
        self.renderer.RemoveObserver(self._observer)

    def set_visible(self, on: bool) -> None:
        self.visible = bool(on)
        for a in (self._bar, self._marks_actor, self.title):
            a.SetVisibility(self.visible)
        for i, a in enumerate(self.labels):
            a.SetVisibility(self.visible and i < len(self._ticks))

    @staticmethod
    def font_size(h: int) -> int:
        """Text height in pixels for a window ``h`` pixels high."""
        return int(min(48, max(11, round(0.024 * h))))

    def geometry(self, w: int, h: int) -> dict[str, float]:
        """The layout in pixels: the bar's x0, x1, y0, y1, the labels' baseline and the
        title's baseline, and ``top``, the highest pixel the legend uses."""
        fs = round(self.font_size(h) * self.scale)
        x0, x1 = 0.32 * w, 0.68 * w
        label_y = 0.6 * fs
        y0 = label_y + 1.5 * fs
        y1 = y0 + 0.85 * fs
        title_y = y1 + 0.45 * fs
        return {
            "fs": fs,
            "x0": x0,
            "x1": x1,
            "y0": y0,
            "y1": y1,
            "label_y": label_y,
            "title_y": title_y,
            "top": title_y + 1.35 * fs,
        }

    def top_fraction(self, h: int) -> float:
        """The fraction of the window's height the legend takes (0 when hidden)."""
        return self.geometry(1, h)["top"] / h if self.visible else 0.0

    def layout(self) -> None:
        w, h = self.renderer.GetSize()
        if w <= 0 or h <= 0 or (w, h) == self._size:
            return
        self._size = (w, h)
        g = self.geometry(w, h)
        fs = g["fs"]
        pts = self._strip.GetPoints()
        for i in range(self.N + 1):
            x = g["x0"] + (g["x1"] - g["x0"]) * i / self.N
            pts.SetPoint(2 * i, x, g["y0"], 0.0)
            pts.SetPoint(2 * i + 1, x, g["y1"], 0.0)
        pts.Modified()
        self._strip.Modified()
        marks_pts = vtk.vtkPoints()
        lines = vtk.vtkCellArray()
        span = self._hi - self._lo or 1.0
        for k, ((value, _), a) in enumerate(zip(self._ticks, self.labels)):
            x = g["x0"] + (g["x1"] - g["x0"]) * (value - self._lo) / span
            marks_pts.InsertNextPoint(x, g["y0"] - 0.35 * fs, 0.0)
            marks_pts.InsertNextPoint(x, g["y0"], 0.0)
            lines.InsertNextCell(2, [2 * k, 2 * k + 1])
            prop = a.GetTextProperty()
            text_property(prop, fs)
            prop.SetJustificationToCentered()
            prop.SetVerticalJustificationToBottom()
            a.SetPosition(x, g["label_y"])
        self._marks.SetPoints(marks_pts)
        self._marks.SetLines(lines)
        self._marks.Modified()
        self._marks_actor.GetProperty().SetLineWidth(max(1.0, fs / 12))
        prop = self.title.GetTextProperty()
        text_property(prop, fs)
        prop.SetJustificationToCentered()
        prop.SetVerticalJustificationToBottom()
        self.title.SetPosition((g["x0"] + g["x1"]) / 2, g["title_y"])
        self._fit_title(w)

    def _fit_title(self, w: int) -> None:
        """A smaller font for a title wider than the view (a narrow window): it stays
        inside the window, no lower than the baseline it had."""
        prop = self.title.GetTextProperty()
        for _ in range(3):  # text widths are not quite proportional to the font size
            b = [0.0] * 4
            self.title.GetBoundingBox(self.renderer, b)
            room = self.MARGIN * w
            if b[1] - b[0] <= room or prop.GetFontSize() <= 1:
                return
            prop.SetFontSize(max(1, int(prop.GetFontSize() * room / (b[1] - b[0]))))

    def text_boxes(self) -> dict[str, tuple[float, float, float, float]]:
        """Pixel boxes (x0, x1, y0, y1) of the title, each visible label and the bar, as
        VTK measures them (for tests of the layout)."""
        self._size = None
        self.layout()
        out = {}
        for name, a in [("title", self.title)] + [
            (f"label{i}", a) for i, a in enumerate(self.labels[: len(self._ticks)])
        ]:
            b = [0.0] * 4
            a.GetBoundingBox(self.renderer, b)  # relative to the actor's position
            x, y = a.GetPosition()
            out[name] = (b[0] + x, b[1] + x, b[2] + y, b[3] + y)
        g = self.geometry(*self.renderer.GetSize())
        out["bar"] = (g["x0"], g["x1"], g["y0"], g["y1"])
        return out
