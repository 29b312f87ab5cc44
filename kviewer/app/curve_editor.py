"""The spline editor of one Goursat curve: a graph with draggable knots, a knot table,
and a formula or constant instead of knots.

The graph is pyqtgraph's PlotWidget: its axes, ticks, grid, wheel zoom and pan. The
editor adds the knots (a ScatterPlotItem that drags them: grab offset kept, Shift locks
an axis), the view that fits the curve after an edit and stays still during a drag, and
its signals. They follow pyqtgraph's ROI: ``dragStarted`` when a knot is grabbed,
``curveChanging`` while it moves, ``curveEdited(curve, text)`` for every finished edit
(the end of a drag, a double-click, Delete, an arrow key, a typed value or formula).

A curve lives on an interval [lo, hi] containing 0 (a0 on the box's [x0, x1], b0 on its
[y0, y1]); the graph spans it and marks the origin with a vertical line.
"""

from __future__ import annotations

import math

import numpy as np
import pyqtgraph as pg
from PySide6.QtCore import QEvent, QPointF, QRectF, QSize, Qt, Signal
from PySide6.QtGui import (
    QAction,
    QColor,
    QFont,
    QFontMetricsF,
    QImage,
    QPainter,
    QPainterPath,
    QPalette,
)
from PySide6.QtWidgets import (
    QComboBox,
    QGraphicsSimpleTextItem,
    QHBoxLayout,
    QHeaderView,
    QLabel,
    QLineEdit,
    QMenu,
    QSizePolicy,
    QTableWidget,
    QTableWidgetItem,
    QVBoxLayout,
    QWidget,
)

from ..core.curves import (
    SPLINE_METHODS,
    Constant,
    Curve,
    Formula,
    Spline,
    check_curve,
    formula_text,
    kind_of,
)
from ..core.text import format_number
from .feedback import clear_invalid, is_invalid, mark_invalid, submit

__all__ = ["CurveEditor", "CurveGraph", "interval"]

# the kind box, each item named by its kind (its itemData): a spline method of
# SPLINE_METHODS, "formula" or "constant"; the shape-preserving splines last
KINDS = (
    ("cubic", "Cubic spline", "Cubic spline through the knots (smoothest; may overshoot them)"),
    ("formula", "Formula", "An expression in its argument (x or y), e.g. 0.5 + 0.3*sin(2*x)"),
    ("constant", "Constant", "One value everywhere"),
    (
        "pchip",
        "PCHIP spline",
        "Shape-preserving spline: monotone between monotone knots, no overshoot",
    ),
    ("akima", "Akima spline", "Akima spline: little overshoot; a knot moves the curve only nearby"),
)

KNOT_RADIUS = 5.0
HIT_RADIUS = 9.0  # pixels from a knot's centre that still grab it
DRAG_START = 2  # pixels (Manhattan) a press must move before it is a drag, not a click
ZOOM_STEP = 0.85  # view span factor per wheel notch
ZOOM_RANGE = (1e-6, 1e3)  # the x span a wheel may zoom to, in units of max(hi - lo, 1)

INK = "#1d3557"  # the curve and the knots' rims
FRAME = "#777777"  # the plot's frame, axes and ticks (the grid is its faint version)
TEXT = "#555555"  # tick labels
ORIGIN = "#9a9a9a"  # the lines x = 0 and y = 0
SELECTED = "#f4a261"
GRID_ALPHA = 0.22

# pyqtgraph drops a mouse move that comes within 1/100 s of the one before (its
# "mouseRateLimit"): the last move before the mouse stops can be lost, and a dragged knot
# would stop short of the cursor. A knot redraws cheaply, so every move is taken. It is a
# global option (no plot has its own), set here where the only plots are.
pg.setConfigOption("mouseRateLimit", -1)

GRAPH_HELP = (
    "Drag a knot to move it; hold Shift to move it only along the axis it mostly moves "
    "along. Double-click to add a knot, Delete removes the selected one, arrow keys nudge "
    "it (Shift: 10 times more). Mouse wheel zooms (over an axis: along that axis), "
    "dragging the empty plot pans; right-click > Reset view fits the curve again."
)


def interval(span) -> tuple[float, float]:
    """(lo, hi) of ``span``: a pair (lo, hi), or a number R for [0, R] (the old domain)."""
    if isinstance(span, (tuple, list)):
        lo, hi = span
        return float(lo), float(hi)
    return 0.0, float(span)


class KnotItem(pg.ScatterPlotItem):
    """Knots the mouse drags, in three phases as pyqtgraph's ROI has them.

    ``grabbed(k)`` once a press on knot k has moved DRAG_START pixels (a click or a
    tremor is no drag), ``moved(k, x, y)`` with where the knot goes, ``released(k)``.
    The knot moves by the cursor's motion, so it keeps its offset to the cursor (a knot
    grabbed off-centre does not jump); a coordinate the cursor did not move along stays
    exactly what it was, and with Shift the knot moves only along the axis the cursor
    mostly moved along."""

    grabbed = Signal(int)
    moved = Signal(int, float, float)
    released = Signal(int)

    def __init__(self) -> None:
        super().__init__(pxMode=True, antialias=True)
        self.setZValue(10)
        self._grab: tuple[int, float, float] | None = None  # knot, its x and y at the press
        self._moving = False

    def pixelPadding(self) -> float:
        # pyqtgraph offers a drag to the items whose bounds hold the press: a press within
        # HIT_RADIUS of an outer knot must reach this item
        return max(super().pixelPadding(), HIT_RADIUS)

    def knot_at(self, scene_pos: QPointF) -> int | None:
        """The knot within HIT_RADIUS pixels of a scene point (scene units are pixels)."""
        x, y = self.getData()
        view = self.getViewBox()
        if view is None or not len(x):
            return None
        px = [view.mapViewToScene(QPointF(a, b)) for a, b in zip(x, y)]
        d = np.hypot([p.x() - scene_pos.x() for p in px], [p.y() - scene_pos.y() for p in px])
        k = int(np.argmin(d))
        return k if d[k] <= HIT_RADIUS else None

    def mouseDragEvent(self, ev) -> None:  # noqa: N802 - pyqtgraph's name
        if ev.button() != Qt.LeftButton:
            ev.ignore()
            return
        if ev.isStart():
            k = self.knot_at(ev.buttonDownScenePos())
            if k is None:
                ev.ignore()  # the empty plot: the view box below pans
                return
            x, y = self.getData()
            self._grab, self._moving = (k, float(x[k]), float(y[k])), False
        if self._grab is None:
            ev.ignore()
            return
        ev.accept()
        k, x0, y0 = self._grab
        d = ev.scenePos() - ev.buttonDownScenePos()
        if not self._moving and d.manhattanLength() >= DRAG_START:
            self._moving = True
            self.grabbed.emit(k)
        if self._moving:
            dx, dy = d.x(), d.y()
            if ev.modifiers() & Qt.ShiftModifier:  # lock to the axis it mostly moved along
                dx, dy = (dx, 0.0) if abs(dx) > abs(dy) else (0.0, dy)
            ux, uy = self.getViewBox().viewPixelSize()  # data units per pixel
            self.moved.emit(k, x0 + dx * ux if dx else x0, y0 - dy * uy if dy else y0)
        if ev.isFinish():
            self._grab = None
            if self._moving:
                self._moving = False
                self.released.emit(k)


class PlotBox(pg.ViewBox):
    """The plot area: pans when the empty plot is dragged, zooms by ZOOM_STEP a wheel
    notch about the cursor (over an axis, along that axis), not while ``still`` (a knot
    is dragged: the axes stay still) nor past ``x_spans``.

    Its children are clipped to a rectangle a knot wider than itself at the left and
    right, so that knots at the ends of the curve's interval (the view's edges after a
    fit) are drawn whole."""

    def __init__(self) -> None:
        super().__init__(enableMenu=False, defaultPadding=0.0)
        self.still = False
        self.x_spans = (0.0, math.inf)

    def shape(self) -> QPainterPath:
        m = KNOT_RADIUS + 2
        path = QPainterPath()
        path.addRect(self.boundingRect().adjusted(-m, 0, m, 0))
        return path

    def wheelEvent(self, ev, axis=None) -> None:  # noqa: N802 - pyqtgraph's name
        if self.still or ev.orientation() != Qt.Vertical or not ev.delta():
            ev.ignore()
            return
        ev.accept()
        f = ZOOM_STEP ** (ev.delta() / 120.0)
        (x0, x1), _ = self.viewRange()
        if axis != 1 and not self.x_spans[0] <= (x1 - x0) * f <= self.x_spans[1]:
            return
        scale = [f if axis in (None, 0) else None, f if axis in (None, 1) else None]
        self.scaleBy(scale, self.mapSceneToView(ev.scenePos()))
        self.sigRangeChangedManually.emit([s is not None for s in scale])


class TickAxis(pg.AxisItem):
    """An axis whose end labels may reach ``hideOverlappingLabels`` pixels past its ends
    (pyqtgraph honours that tolerance only on an axis without a grid): the labels at the
    ends of the curve's interval are shown, in the margin the plot keeps for them."""

    def boundingRect(self) -> QRectF:
        rect = super().boundingRect()
        m = self.style["hideOverlappingLabels"]
        if self.grid is False or isinstance(m, bool):
            return rect
        if self.orientation in ("left", "right"):
            return rect.adjusted(0, -m, 0, m)
        return rect.adjusted(-m, 0, m, 0)


def _pixel_decimals(v: float, pixel: float) -> float:
    """``v`` rounded to the decimals that resolve a tenth of ``pixel`` (data units)."""
    if not (math.isfinite(pixel) and pixel > 0):
        return v
    return round(v, -math.floor(math.log10(pixel / 10)))


class CurveGraph(pg.PlotWidget):
    """The plot of one curve: pyqtgraph's axes, ticks and grid, the curve on its interval,
    the samples the net uses, and the knots.

    The view (x and y ranges) fits the curve after each edit, and only then: during a
    drag it stays still, so the knot stays under the cursor. Once the user zooms (wheel)
    or pans (drag of the empty plot), the view is theirs until "Reset view".

    Mouse events reach it, as any QGraphicsView, through its ``viewport()``; positions
    (``to_px``, ``knot_pos``, ``tick_labels``) are the viewport's pixels."""

    dragStarted = Signal()
    curveChanging = Signal(object)
    curveEdited = Signal(object, str)

    def __init__(self, label: str, parent: QWidget | None = None) -> None:
        super().__init__(
            parent,
            background=QPalette().color(QPalette.Window),
            viewBox=PlotBox(),
            axisItems={"left": TickAxis("left"), "bottom": TickAxis("bottom")},
        )
        self.label = label
        self.curve: Curve = Constant(0.0)
        self.lo, self.hi = 0.0, 1.0  # the interval the curve lives on
        self.samples = np.empty(0)
        self.selected: int | None = None
        self._drag: int | None = None  # the knot being dragged
        self.auto_view = True  # fit the view to the curve after edits
        self.box: PlotBox = self.getViewBox()
        plot = self.getPlotItem()
        plot.hideButtons()  # pyqtgraph's "A" (auto-range) button: Reset view does that
        plot.setMenuEnabled(False)  # its menu is pyqtgraph's; the graph has its own
        self.box.disableAutoRange()  # the view fits after edits only (see _fit)
        self.box.setBackgroundColor("w")
        self.box.sigRangeChangedManually.connect(self._on_view_change_by_user)
        self.box.sigRangeChanged.connect(self._draw_curve)
        self.box.sigResized.connect(self._draw_curve)
        self._style_axes(plot)
        for angle in (0, 90):  # y = 0, and the origin: where the other curve's axis crosses
            line = pg.InfiniteLine(0.0, angle, pen=pg.mkPen(ORIGIN))
            line.setZValue(-5)
            plot.addItem(line, ignoreBounds=True)
        self.line = pg.PlotCurveItem(pen=pg.mkPen(INK, width=1.6), antialias=True)
        self.dots = pg.ScatterPlotItem(pen=None, antialias=True)
        self.knots = KnotItem()
        for item in (self.line, self.dots, self.knots):
            plot.addItem(item)
        self.title = QGraphicsSimpleTextItem(label, self.box)  # in the plot's top left
        self.title.setPos(6, 2)
        self.title.setBrush(QColor(FRAME))
        self.title.setZValue(20)
        self.knots.grabbed.connect(self._on_knot_grabbed)
        self.knots.moved.connect(self._on_knot_moved)
        self.knots.released.connect(self._on_knot_released)
        self.scene().setMoveDistance(DRAG_START)  # a press moving this far drags
        self.setFocusPolicy(Qt.StrongFocus)
        self.setMinimumSize(260, 150)
        self.setSizePolicy(QSizePolicy.Expanding, QSizePolicy.Expanding)
        self.setToolTip(GRAPH_HELP)

    def sizeHint(self) -> QSize:  # noqa: N802 - Qt's name
        # a QGraphicsView asks for the size of its scene, here the size it last had: the
        # editors, back in the window's side column from a wide tab, would claim its width
        return self.minimumSize()

    def _style_axes(self, plot: pg.PlotItem) -> None:
        """A frame of four axes, values left and below; small tick labels, each whole: the
        plot keeps margins above (for the top y label) and right (for the last x label),
        a label that would not fit is left out, and the y labels keep clear of a knot
        drawn on the left edge."""
        plot.showAxes(True, showValues=(True, False, False, True))
        font = QFont(self.font())
        font.setPointSizeF(max(7.0, font.pointSizeF() * 0.85))
        fm = QFontMetricsF(font)
        top = math.ceil(fm.height() / 2) + 2
        right = math.ceil(fm.horizontalAdvance("-0.00") / 2) + 2
        plot.setContentsMargins(2, top, right, 2)
        for name in ("left", "top", "right", "bottom"):
            axis = plot.getAxis(name)
            axis.setPen(pg.mkPen(FRAME))
            axis.setTextPen(pg.mkPen(TEXT))
        for name, overhang, offset in (
            ("left", top - 1, KNOT_RADIUS + 4),
            ("bottom", right - 1, 3),
        ):
            axis = plot.getAxis(name)
            axis.setTickFont(font)
            # ticks, labels and faint grid lines at two levels (pyqtgraph draws three)
            axis.setStyle(
                hideOverlappingLabels=overhang, tickTextOffset=int(offset), maxTickLevel=1
            )
            axis.setGrid(int(255 * GRID_ALPHA))

    # --- data ---------------------------------------------------------------------
    @property
    def yrange(self) -> tuple[float, float]:
        lo, hi = self.box.viewRange()[1]
        return float(lo), float(hi)

    @property
    def xrange(self) -> tuple[float, float]:
        lo, hi = self.box.viewRange()[0]
        return float(lo), float(hi)

    @property
    def interval(self) -> tuple[float, float]:
        return self.lo, self.hi

    @property
    def span(self) -> float:
        """hi - lo."""
        return self.hi - self.lo

    def set_curve(self, curve: Curve, span, samples: np.ndarray) -> None:
        """Show ``curve`` on ``span`` ((lo, hi), or R for [0, R]) with the net's samples."""
        lo, hi = interval(span)
        # a new domain or another kind of curve (a preset, an opened file) is a new view
        new_r = (lo, hi) != self.interval or curve.kind != self.curve.kind
        self.curve, self.lo, self.hi, self.samples = curve, lo, hi, samples
        size = max(self.span, 1.0)
        self.box.x_spans = (ZOOM_RANGE[0] * size, ZOOM_RANGE[1] * size)
        if not isinstance(curve, Spline) or (self.selected or 0) >= len(curve.x):
            self.selected = None
        if self._drag is None and not self.auto_view and not new_r:
            lo, hi = self._content()
            y0, y1 = self.yrange
            if hi < y0 or lo > y1:  # a zoomed view shows nothing
                self.auto_view = True
        if self._drag is None and (self.auto_view or new_r):
            self.auto_view = True
            self._fit(force=new_r)
        self._draw()

    def _content(self) -> tuple[float, float]:
        x = np.linspace(self.lo, self.hi, 200)
        y = self.curve(x)
        if isinstance(self.curve, Spline):
            y = np.concatenate([y, self.curve.y])
        y = y[np.isfinite(y)]
        return (float(y.min()), float(y.max())) if y.size else (-1.0, 1.0)

    def _fit(self, force: bool = False) -> None:
        """Fit the view to the curve on [lo, hi]; keep the y-range if the curve still lies
        well inside it and fills much of it (a small edit does not rescale the plot)."""
        lo, hi = self._content()
        pad = max(0.15 * (hi - lo), 0.25)
        want = (lo - pad, hi + pad)
        old_lo, old_hi = self.yrange
        inside = old_lo <= lo - 0.02 * (old_hi - old_lo) and hi + 0.02 * (old_hi - old_lo) <= old_hi
        fills = (want[1] - want[0]) >= 0.6 * (old_hi - old_lo)
        y = want if force or not (inside and fills) else (old_lo, old_hi)
        self.box.setRange(xRange=(self.lo, self.hi), yRange=y, padding=0.0)

    def reset_view(self) -> None:
        """Fit the view to the curve again and follow edits (context menu)."""
        self.auto_view = True
        self._fit(force=True)

    def _on_view_change_by_user(self, _mask) -> None:
        self.auto_view = False

    # --- drawing ------------------------------------------------------------------
    def _draw(self) -> None:
        self._draw_curve()
        self._draw_knots()

    def _draw_curve(self, *_) -> None:
        """The curve on the visible part of [lo, hi], a point or more a pixel, and the
        samples the net uses at the current eps on it."""
        (x0, x1), width = self.xrange, self.box.width()
        x0, x1 = max(x0, self.lo), min(x1, self.hi)
        if x1 > x0:
            x = np.linspace(x0, x1, max(200, int(width)))
            self.line.setData(x, self.curve(x), connect="finite")
        else:
            self.line.setData([], [])
        t = self.samples
        dense = t.size > width / 6
        if dense:  # at most a dot every 6 px: denser, they were a solid band over the curve
            t = t[:: math.ceil(t.size / max(width / 6, 1))]
        y = self.curve(t) if t.size else t
        ok = np.isfinite(y)
        self.dots.setData(
            t[ok],
            y[ok],
            size=3.2 if dense else 5.2,
            brush=pg.mkBrush(214, 40, 40, 110 if dense else 170),
        )

    def _draw_knots(self) -> None:
        if not isinstance(self.curve, Spline):
            self.knots.setData([], [])
            return
        sel = np.arange(len(self.curve.x)) == (-1 if self.selected is None else self.selected)
        self.knots.setData(
            np.array(self.curve.x),
            np.array(self.curve.y),
            size=np.where(sel, 2 * KNOT_RADIUS + 2, 2 * KNOT_RADIUS),
            pen=pg.mkPen(INK, width=1.5),
            brush=[pg.mkBrush(SELECTED if s else "w") for s in sel],
        )

    # --- geometry (viewport pixels) -------------------------------------------------
    def plot_rect(self) -> QRectF:
        """The plot area (the view box) in the viewport's pixels."""
        return self.viewportTransform().mapRect(self.box.sceneBoundingRect())

    def to_px(self, x: float, y: float) -> QPointF:
        return self.viewportTransform().map(self.box.mapViewToScene(QPointF(x, y)))

    def _to_scene(self, p: QPointF) -> QPointF:
        return self.viewportTransform().inverted()[0].map(QPointF(p))

    def to_data(self, p: QPointF) -> tuple[float, float]:
        q = self.box.mapSceneToView(self._to_scene(p))
        return q.x(), q.y()

    def knot_at(self, p: QPointF) -> int | None:
        if not isinstance(self.curve, Spline):
            return None
        return self.knots.knot_at(self._to_scene(p))

    def knot_pos(self, k: int) -> QPointF:
        return self.to_px(self.curve.x[k], self.curve.y[k])

    def tick_labels(self) -> list[tuple[QRectF, str]]:
        """The tick labels the axes draw (x labels, then y labels): the rectangle of each
        text in the viewport's pixels, and the text."""
        out = []
        image = QImage(1, 1, QImage.Format_ARGB32)
        p = QPainter(image)
        try:
            for name in ("bottom", "left"):
                axis = self.getPlotItem().getAxis(name)
                p.setFont(axis.style["tickFont"])
                _, _, texts = axis.generateDrawSpecs(p)
                for rect, flags, text in texts:
                    drawn = axis.mapRectToScene(p.boundingRect(rect, int(flags), text))
                    out.append((self.viewportTransform().mapRect(drawn), text))
        finally:
            p.end()
        return out

    # --- interaction --------------------------------------------------------------
    def _moved(self, k: int, x: float, y: float) -> Spline:
        s = self.curve
        # in round decimals, a tenth of a pixel or finer: a dragged knot read 0.528708 in
        # its table beside the presets' 0.4821 (a usability trial)
        px, py = self.box.viewPixelSize()
        x, y = _pixel_decimals(x, px), _pixel_decimals(y, py)
        gap = 1e-3 * self.span
        lo = s.x[k - 1] + gap if k > 0 else self.lo
        hi = s.x[k + 1] - gap if k + 1 < len(s.x) else self.hi
        x = min(max(x, lo), hi) if lo <= hi else s.x[k]
        return s.with_knot(k, float(x), float(y))

    def _on_knot_grabbed(self, k: int) -> None:
        self._drag = k
        self.box.still = True
        self.dragStarted.emit()

    def _on_knot_moved(self, k: int, x: float, y: float) -> None:
        new = self._moved(k, x, y)
        if new != self.curve:
            self.curve = new
            self._draw()
            self.curveChanging.emit(new)

    def _on_knot_released(self, _k: int) -> None:
        self._drag = None
        self.box.still = False
        if self.auto_view:
            self._fit()
        self._draw()
        self.curveEdited.emit(self.curve, "Move knot")

    def mousePressEvent(self, e) -> None:  # noqa: N802 - Qt's name
        self.setFocus()
        self.selected = self.knot_at(e.position())  # a press selects (a click is no edit)
        self._draw_knots()
        super().mousePressEvent(e)

    def mouseMoveEvent(self, e) -> None:  # noqa: N802
        if not e.buttons():
            over = self.knot_at(e.position()) is not None
            self.viewport().setCursor(Qt.PointingHandCursor if over else Qt.ArrowCursor)
        super().mouseMoveEvent(e)

    def mouseDoubleClickEvent(self, e) -> None:  # noqa: N802
        super().mouseDoubleClickEvent(e)
        if not isinstance(self.curve, Spline) or self.knot_at(e.position()) is not None:
            return
        x, y = self.to_data(e.position())
        s = self.curve
        if not self.lo <= x <= self.hi or np.any(np.isclose(s.x, x, atol=1e-3 * self.span)):
            return
        k = int(np.searchsorted(s.x, x))
        new = s.with_knots(s.x[:k] + (float(x),) + s.x[k:], s.y[:k] + (float(y),) + s.y[k:])
        self.selected = k
        self.curveEdited.emit(new, "Add knot")

    def delete_selected(self) -> None:
        s = self.curve
        if isinstance(s, Spline) and self.selected is not None and len(s.x) > 2:
            k = self.selected
            self.selected = None
            self.curveEdited.emit(
                s.with_knots(s.x[:k] + s.x[k + 1 :], s.y[:k] + s.y[k + 1 :]), "Delete knot"
            )

    def contextMenuEvent(self, e) -> None:  # noqa: N802
        k = self.knot_at(QPointF(e.pos()))
        menu = QMenu(self)
        if k is not None:
            self.selected = k
            self._draw_knots()
            act = QAction("Delete knot", menu)
            act.setEnabled(len(self.curve.x) > 2)
            act.triggered.connect(self.delete_selected)
            menu.addAction(act)
        reset = QAction("Reset view", menu)
        reset.triggered.connect(self.reset_view)
        menu.addAction(reset)
        menu.exec(e.globalPos())

    def keyPressEvent(self, e) -> None:  # noqa: N802
        key = e.key()
        if key in (Qt.Key_Delete, Qt.Key_Backspace):
            self.delete_selected()
            return
        if self.selected is None or not isinstance(self.curve, Spline):
            return super().keyPressEvent(e)
        big = 10.0 if e.modifiers() & Qt.ShiftModifier else 1.0
        lo, hi = self.yrange
        dy, dx = 0.01 * (hi - lo) * big, 0.01 * self.span * big
        k = self.selected
        x, y = self.curve.x[k], self.curve.y[k]
        moves = {
            Qt.Key_Up: (x, y + dy),
            Qt.Key_Down: (x, y - dy),
            Qt.Key_Left: (x - dx, y),
            Qt.Key_Right: (x + dx, y),
        }
        if key in moves:
            self.curveEdited.emit(self._moved(k, *moves[key]), "Nudge knot")
        else:
            super().keyPressEvent(e)


class FormulaField(QLineEdit):
    """The formula line. Escape in a refused (marked) formula emits ``reverted``: the
    field takes the key before any window shortcut on Escape does."""

    reverted = Signal()

    def event(self, e) -> bool:
        if e.type() == QEvent.ShortcutOverride and e.key() == Qt.Key_Escape and is_invalid(self):
            e.accept()
            return True
        return super().event(e)

    def keyPressEvent(self, e) -> None:  # noqa: N802
        if e.key() == Qt.Key_Escape and is_invalid(self):
            self.reverted.emit()
            return
        super().keyPressEvent(e)


class CurveEditor(QWidget):
    """Graph, kind selector (spline / formula / constant), formula field, knot table."""

    dragStarted = Signal()
    curveChanging = Signal(object)
    curveEdited = Signal(object, str)

    def __init__(self, name: str, var: str, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self.name, self.var = name, var
        self.graph = CurveGraph(f"{name}({var})")
        self.kind = QComboBox()
        for k, (kind, text, tip) in enumerate(KINDS):
            self.kind.addItem(text, kind)
            self.kind.setItemData(k, tip, Qt.ToolTipRole)
        self.formula = FormulaField()
        self.formula.setPlaceholderText(f"expression in {var}, e.g. 0.5 + 0.3*sin(2*{var})")
        self.table = QTableWidget(0, 2)
        self.table.setHorizontalHeaderLabels([var, f"{name}({var})"])
        self.table.horizontalHeader().setSectionResizeMode(QHeaderView.Stretch)
        self.table.verticalHeader().setVisible(False)
        self.table.setMaximumHeight(110)
        top = QHBoxLayout()
        top.addWidget(QLabel(f"<b>{name}</b>"))
        top.addWidget(self.kind)
        top.addWidget(self.formula, 1)
        lay = QVBoxLayout(self)
        lay.setContentsMargins(2, 2, 2, 2)
        lay.addLayout(top)
        lay.addWidget(self.graph, 1)
        lay.addWidget(self.table)
        self._curve: Curve = Constant(0.0)
        self._updating = False
        self.graph.dragStarted.connect(self.dragStarted)
        self.graph.curveChanging.connect(self._on_graph_changing)
        self.graph.curveEdited.connect(self.curveEdited)
        self.kind.activated.connect(self._on_kind_chosen)
        self.formula.editingFinished.connect(self._on_formula_entered)
        self.formula.reverted.connect(self._revert_formula)  # Escape: the formula in use
        self.table.itemChanged.connect(self._on_table_edited)

    @property
    def curve(self) -> Curve:
        return self._curve

    def set_curve(self, curve: Curve, span, samples: np.ndarray) -> None:
        """Show a curve from the model on its interval ``span`` ((lo, hi), or R for
        [0, R]) with the net's samples (no signal goes back); nothing to do if unchanged."""
        g = self.graph
        same_span = interval(span) == g.interval
        if curve == self._curve and same_span and np.array_equal(samples, g.samples):
            return
        self._updating = True
        try:
            if curve != self._curve:
                clear_invalid(self.formula)  # the model moved on: an old refusal is moot
            self._curve = curve
            self.graph.set_curve(curve, span, samples)
            kind = kind_of(curve)
            index = self.kind.findData(kind)
            self.kind.setCurrentIndex(index if index >= 0 else self.kind.findData("formula"))
            self.formula.setEnabled(curve.kind != "spline")
            self._show_formula(formula_text(curve))
            self._fill_table(curve)
        finally:
            self._updating = False

    def _fill_table(self, curve: Curve) -> None:
        knots = list(zip(curve.x, curve.y)) if isinstance(curve, Spline) else []
        self.table.setRowCount(len(knots))
        for k, (x, y) in enumerate(knots):
            for c, v in enumerate((x, y)):
                self.table.setItem(k, c, QTableWidgetItem(format_number(v)))
        self.table.setVisible(bool(knots))

    def _on_graph_changing(self, curve: Curve) -> None:
        self._curve = curve
        self._updating = True
        self._fill_table(curve)
        self._updating = False
        self.curveChanging.emit(curve)

    def _show_formula(self, text: str) -> None:
        """Show a formula from its start (a long one is read from the left)."""
        self.formula.setText(text)
        self.formula.setCursorPosition(0)

    def _on_kind_chosen(self, index: int) -> None:
        lo, hi = self.graph.interval
        kind = self.kind.itemData(index)
        method = kind if kind in SPLINE_METHODS else None
        if method is not None and isinstance(self._curve, Spline):
            if self._curve.method != method:
                new = Spline(self._curve.x, self._curve.y, method)
                self.curveEdited.emit(new, self.kind.itemText(index))
        elif method is not None:
            x = np.linspace(lo, hi, 9)
            y = self._curve(x)
            self.curveEdited.emit(
                Spline(tuple(np.round(x, 6)), tuple(np.round(y, 6)), method), "Knots from curve"
            )
        elif kind == "formula" and not isinstance(self._curve, Formula):
            text = format_number(self._curve(np.array([0.0]))[0], 12)
            self.curveEdited.emit(Formula(text), "Formula")
        elif kind == "constant" and not isinstance(self._curve, Constant):
            self.curveEdited.emit(Constant(float(self._curve(np.array([0.0]))[0])), "Constant")

    def _parse(self, text: str) -> Curve:
        """The curve typed in the formula field, checked on its whole interval [lo, hi]."""
        if self.kind.currentData() == "constant":
            try:
                value = float(text)
            except ValueError:
                raise ValueError(f"a constant must be a number, got {text!r}") from None
            curve = Constant(value)
        else:
            curve = Formula(text)
        check_curve(curve, *self.graph.interval, "the curve", var=self.var)  # as the net does
        return curve

    def _on_formula_entered(self) -> None:
        """Enter in the formula field. A refused formula stays in the field for
        correction, marked and with its reason (a typed formula is work: one wrong
        character should not throw it away); the surface keeps the last good curve, and
        Escape puts its formula back."""
        text = self.formula.text().strip()
        if self._updating or not text:
            return
        try:
            curve = self._parse(text)
        except ValueError as exc:
            mark_invalid(self.formula, f"{self.name}: {exc}")
            return
        except (ArithmeticError, RecursionError, TypeError, MemoryError) as exc:
            # the parser's contract is ValueError only; should anything else slip out,
            # it is still a refusal shown in the window, not a traceback on the terminal
            mark_invalid(self.formula, f"{self.name}: formula refused ({type(exc).__name__})")
            return
        if curve == self._curve:
            clear_invalid(self.formula)
            return
        reason = submit(self.formula, lambda: self.curveEdited.emit(curve, "Edit formula"))
        if reason is None:
            clear_invalid(self.formula)
        else:
            mark_invalid(self.formula, reason)

    def _revert_formula(self) -> None:
        self._updating = True
        try:
            self._show_formula(formula_text(self._curve))
        finally:
            self._updating = False
        clear_invalid(self.formula)

    def _on_table_edited(self, item: QTableWidgetItem) -> None:
        """A typed knot coordinate: applied, or refused (the cell goes back to the value
        the curve has, is marked with the reason, and the reason is shown)."""
        if self._updating or not isinstance(self._curve, Spline):
            return
        before = self._curve
        k, c = item.row(), item.column()
        coord = self.var if c == 0 else f"{self.name}({self.var})"
        try:
            v = float(item.text())
        except ValueError:
            reason = f"{self.name}: knot {k + 1}: {coord} must be a number, got {item.text()!r}"
        else:
            x, y = before.x[k], before.y[k]
            try:  # core's checks: finite, between the neighbours, a finite spline
                new = before.with_knot(k, *((v, y) if c == 0 else (x, v)), var=self.var)
            except ValueError as exc:
                reason = f"{self.name}: {exc}"  # "a0: knot 3: ..."
            else:
                reason = submit(item, lambda: self.curveEdited.emit(new, "Edit knot"))
                if reason is None:
                    if self._curve is before:  # nothing changed: the same cell, unmark it
                        clear_invalid(item)
                    return  # otherwise set_curve has refilled the table, unmarked
        self._updating = True
        try:
            item.setText(format_number((before.x[k], before.y[k])[c]))  # the last good value
        finally:
            self._updating = False
        mark_invalid(item, reason)
