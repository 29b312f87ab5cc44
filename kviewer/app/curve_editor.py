"""The spline editor of one Goursat curve: a graph with draggable knots, a knot table,
and a formula or constant instead of knots.

Signals follow pyqtgraph's ROI: ``dragStarted`` when a knot is grabbed, ``curveChanging``
while it moves, ``curveEdited(curve, text)`` for every finished edit (the end of a drag,
a double-click, Delete, an arrow key, a typed value or formula).

A curve lives on an interval [lo, hi] containing 0 (a0 on the box's [x0, x1], b0 on its
[y0, y1]); the graph spans it and marks the origin with a vertical line.
"""

from __future__ import annotations

import math

import numpy as np
from PySide6.QtCore import QEvent, QPointF, QRectF, Qt, Signal
from PySide6.QtGui import (
    QAction,
    QColor,
    QFont,
    QFontMetricsF,
    QPainter,
    QPainterPath,
    QPen,
    QPolygonF,
)
from PySide6.QtWidgets import (
    QComboBox,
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
    ("formula", "Formula", "An expression in x, e.g. 0.5 + 0.3*sin(2*x)"),
    ("constant", "Constant", "One value everywhere"),
    (
        "pchip",
        "PCHIP spline",
        "Shape-preserving spline: monotone between monotone knots, no overshoot",
    ),
    ("akima", "Akima spline", "Akima spline: little overshoot; a knot moves the curve only nearby"),
)

KNOT_RADIUS = 5.0
HIT_RADIUS = 9.0
LABEL_GAP = KNOT_RADIUS + 4  # y labels clear of a knot drawn on the left edge
DRAG_START = 2  # pixels (Manhattan) a press must move before it is a drag, not a click
ZOOM_STEP = 0.85  # view span factor per wheel notch

GRAPH_HELP = (
    "Drag a knot to move it; hold Shift to move it only along the axis it mostly moves "
    "along. Double-click to add a knot, Delete removes the selected one, arrow keys nudge "
    "it (Shift: 10 times more). Mouse wheel zooms, dragging the empty plot pans; "
    "right-click > Reset view fits the curve again."
)


def interval(span) -> tuple[float, float]:
    """(lo, hi) of ``span``: a pair (lo, hi), or a number R for [0, R] (the old domain)."""
    if isinstance(span, (tuple, list)):
        lo, hi = span
        return float(lo), float(hi)
    return 0.0, float(span)


def _ticks(lo: float, hi: float, count: int) -> tuple[np.ndarray, float]:
    span = max(hi - lo, 1e-12)
    raw = span / count
    mag = 10 ** math.floor(math.log10(raw))
    step = min((m * mag for m in (1, 2, 2.5, 5, 10) if m * mag >= raw), default=10 * mag)
    t = np.arange(math.ceil(lo / step - 1e-9) * step, hi + 1e-9 * step, step)
    return t[(t >= lo - 1e-9 * step) & (t <= hi + 1e-9 * step)], step


def _tick_text(t: float, step: float) -> str:
    """A tick label with as many decimals as the step needs (0.25 steps: two)."""
    decimals = max(0, -math.floor(math.log10(step) + 1e-9))
    if abs(round(step * 10**decimals) - step * 10**decimals) > 1e-6:
        decimals += 1  # 2.5, 0.25, ...
    text = f"{t:.{decimals}f}"
    return "0" if float(text) == 0 else text


class CurveGraph(QWidget):
    """The plot: axes, grid, the curve, the samples the net uses, and knots.

    The view (x and y ranges) fits the curve after each edit, and only then: during a
    drag it stays still, so the knot stays under the cursor. Once the user zooms (wheel)
    or pans (drag of the empty plot), the view is theirs until "Reset view"."""

    dragStarted = Signal()
    curveChanging = Signal(object)
    curveEdited = Signal(object, str)

    def __init__(self, label: str, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self.label = label
        self.curve: Curve = Constant(0.0)
        self.lo, self.hi = 0.0, 1.0  # the interval the curve lives on
        self.samples = np.empty(0)
        self.selected: int | None = None
        self._drag: int | None = None  # the knot pressed
        self._dragging = False  # the press has moved: a drag, not a click
        self._press = QPointF()
        self._origin = (0.0, 0.0)  # the pressed knot's data coordinates at the press
        self._pan: tuple[QPointF, tuple, tuple] | None = None
        self._xrange = (0.0, 1.0)
        self._yrange = (-1.0, 1.0)
        self.auto_view = True  # fit the view to the curve after edits
        self._layout_key = None
        self._left = 0.0  # left margin (the y labels' width)
        self.setFocusPolicy(Qt.StrongFocus)
        self.setMinimumSize(260, 150)
        self.setSizePolicy(QSizePolicy.Expanding, QSizePolicy.Expanding)
        self.setMouseTracking(True)
        self.setToolTip(GRAPH_HELP)

    # --- data ---------------------------------------------------------------------
    @property
    def yrange(self) -> tuple[float, float]:
        return self._yrange

    @property
    def xrange(self) -> tuple[float, float]:
        return self._xrange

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
        if not isinstance(curve, Spline) or (self.selected or 0) >= len(curve.x):
            self.selected = None
        if self._drag is None and not self.auto_view and not new_r:
            lo, hi = self._content()
            if hi < self._yrange[0] or lo > self._yrange[1]:  # a zoomed view shows nothing
                self.auto_view = True
        if self._drag is None and (self.auto_view or new_r):
            self.auto_view = True
            self._fit(force=new_r)
        self.update()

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
        self._xrange = (self.lo, self.hi)
        self._left = 0.0
        lo, hi = self._content()
        pad = max(0.15 * (hi - lo), 0.25)
        want = (lo - pad, hi + pad)
        old_lo, old_hi = self._yrange
        inside = old_lo <= lo - 0.02 * (old_hi - old_lo) and hi + 0.02 * (old_hi - old_lo) <= old_hi
        fills = (want[1] - want[0]) >= 0.6 * (old_hi - old_lo)
        if force or not (inside and fills):
            self._yrange = want

    def reset_view(self) -> None:
        """Fit the view to the curve again and follow edits (context menu)."""
        self.auto_view = True
        self._fit(force=True)
        self.update()

    # --- geometry -----------------------------------------------------------------
    def _small_font(self) -> QFont:
        small = QFont(self.font())
        small.setPointSizeF(max(7.0, small.pointSizeF() * 0.85))
        return small

    def _layout(self) -> tuple[QRectF, list[tuple[QRectF, str, float]], list]:
        """The plot rectangle and the tick labels: (rect, text, value) for x and y.

        Margins are measured from the labels' text, so no label is clipped: the top tick
        label fits above the plot, the widest y label to its left, the last x label
        inside the right edge."""
        key = (self.width(), self.height(), self._xrange, self._yrange, self.font().key())
        if key == self._layout_key:
            return self._layout_cache
        fm = QFontMetricsF(self._small_font())
        h = fm.height()
        (x0, x1), (y0, y1) = self._xrange, self._yrange
        yt, ystep = _ticks(y0, y1, 5)
        xt, xstep = _ticks(x0, x1, 6)
        ytext = [_tick_text(t, ystep) for t in yt]
        xtext = [_tick_text(t, xstep) for t in xt]
        left = max([fm.horizontalAdvance(t) for t in ytext] + [20.0]) + LABEL_GAP + 3
        # the margin only grows while the user zooms and pans (the plot does not jitter
        # under the cursor as labels get wider and narrower); a fit starts it afresh
        left = self._left = max(left, self._left)
        right = max([fm.horizontalAdvance(t) for t in xtext[-1:]] + [0.0]) / 2 + 4
        top, bottom = h / 2 + 3, h + 8
        R = QRectF(left, top, max(10.0, self.width() - left - right), 0)
        R.setHeight(max(10.0, self.height() - top - bottom))
        ylabels, xlabels = [], []
        for t, text in zip(yt, ytext):
            py = R.bottom() - (t - y0) / (y1 - y0) * R.height()
            w = fm.horizontalAdvance(text)
            ylabels.append((QRectF(R.left() - LABEL_GAP - w, py - h / 2, w, h), text, float(t)))
        for t, text in zip(xt, xtext):
            px = R.left() + (t - x0) / (x1 - x0) * R.width()
            w = fm.horizontalAdvance(text)
            px = min(max(px - w / 2, 0.0), self.width() - w)
            xlabels.append((QRectF(px, R.bottom() + 3, w, h), text, float(t)))
        self._layout_key, self._layout_cache = key, (R, xlabels, ylabels)
        return self._layout_cache

    def _plot_rect(self) -> QRectF:
        return self._layout()[0]

    def tick_labels(self) -> list[tuple[QRectF, str]]:
        """Where each tick label is drawn (x labels, then y labels), and its text."""
        _, xl, yl = self._layout()
        return [(rect, text) for rect, text, _ in xl + yl]

    def to_px(self, x: float, y: float) -> QPointF:
        px, py = self._px(x, y)
        return QPointF(float(px), float(py))

    def _px(self, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Vectorised to_px: pixel coordinates of arrays of data points."""
        R = self._plot_rect()
        (x0, x1), (y0, y1) = self._xrange, self._yrange
        px = R.left() + (np.asarray(x) - x0) / (x1 - x0) * R.width()
        py = R.bottom() - (np.asarray(y) - y0) / (y1 - y0) * R.height()
        return np.clip(px, -1e4, 1e4), np.clip(py, -1e4, 1e4)

    def _per_px(self) -> tuple[float, float]:
        """Data units per pixel along x and y."""
        R = self._plot_rect()
        (x0, x1), (y0, y1) = self._xrange, self._yrange
        return (x1 - x0) / R.width(), (y1 - y0) / R.height()

    def to_data(self, p: QPointF) -> tuple[float, float]:
        R = self._plot_rect()
        (x0, x1), (y0, y1) = self._xrange, self._yrange
        return (
            x0 + (p.x() - R.left()) / R.width() * (x1 - x0),
            y0 + (R.bottom() - p.y()) / R.height() * (y1 - y0),
        )

    def knot_at(self, p: QPointF) -> int | None:
        if not isinstance(self.curve, Spline):
            return None
        px, py = self._px(self.curve.x, self.curve.y)
        d = np.hypot(px - p.x(), py - p.y())
        k = int(np.argmin(d))
        return k if d[k] <= HIT_RADIUS else None

    def knot_pos(self, k: int) -> QPointF:
        return self.to_px(self.curve.x[k], self.curve.y[k])

    # --- painting -----------------------------------------------------------------
    def paintEvent(self, event) -> None:  # noqa: N802 - Qt's name
        p = QPainter(self)
        p.setRenderHint(QPainter.Antialiasing)
        R, xlabels, ylabels = self._layout()
        p.fillRect(self.rect(), self.palette().window())
        p.fillRect(R, QColor("#ffffff"))
        p.setFont(self._small_font())
        grid = QPen(QColor("#e3e3e3"))
        for rect, text, t in xlabels:
            q = self.to_px(t, 0.0)
            p.setPen(grid)
            p.drawLine(QPointF(q.x(), R.top()), QPointF(q.x(), R.bottom()))
            p.setPen(QColor("#555555"))
            p.drawText(rect, Qt.AlignCenter, text)
        for rect, text, t in ylabels:
            q = self.to_px(0.0, t)
            p.setPen(grid)
            p.drawLine(QPointF(R.left(), q.y()), QPointF(R.right(), q.y()))
            p.setPen(QColor("#555555"))
            p.drawText(rect, Qt.AlignRight | Qt.AlignVCenter, text)
        lo, hi = self._yrange
        if lo < 0 < hi:
            p.setPen(QPen(QColor("#9a9a9a"), 1))
            q = self.to_px(0, 0)
            p.drawLine(QPointF(R.left(), q.y()), QPointF(R.right(), q.y()))
        x0, x1 = self._xrange
        if x0 < 0 < x1:  # the origin: where the other curve's axis crosses this one
            p.setPen(QPen(QColor("#9a9a9a"), 1))
            q = self.to_px(0, 0)
            p.drawLine(QPointF(q.x(), R.top()), QPointF(q.x(), R.bottom()))
        p.setPen(QPen(QColor("#777777"), 1))
        p.drawRect(R)
        p.drawText(QRectF(R.left() + 6, R.top() + 2, 120, 16), Qt.AlignLeft, self.label)
        p.setClipRect(R)
        x0, x1 = max(self._xrange[0], self.lo), min(self._xrange[1], self.hi)
        if x1 > x0:
            x = np.linspace(x0, x1, max(200, int(R.width())))
            px, py = self._px(x, self.curve(x))
            path = QPainterPath()
            path.addPolygon(QPolygonF([QPointF(a, b) for a, b in zip(px, py) if np.isfinite(b)]))
            p.setPen(QPen(QColor("#1d3557"), 1.6))
            p.drawPath(path)
        if self.samples.size:
            p.setPen(Qt.NoPen)
            # the samples the net uses at the current eps, drawn over the curve
            dense = self.samples.size > R.width() / 6
            p.setBrush(QColor(214, 40, 40, 110 if dense else 170))
            rad = 1.6 if dense else 2.6
            for a, b in zip(*self._px(self.samples, self.curve(self.samples))):
                if np.isfinite(b):
                    p.drawEllipse(QPointF(a, b), rad, rad)
        if isinstance(self.curve, Spline):
            m = KNOT_RADIUS + 2  # knots at the ends of [lo, hi] are drawn whole
            p.setClipRect(R.adjusted(-m, -m, m, m))
            for k, (xx, yy) in enumerate(zip(self.curve.x, self.curve.y)):
                sel = k == self.selected
                p.setPen(QPen(QColor("#1d3557"), 1.5))
                p.setBrush(QColor("#f4a261") if sel else QColor("#ffffff"))
                p.drawEllipse(
                    self.to_px(xx, yy),
                    KNOT_RADIUS + (1 if sel else 0),
                    KNOT_RADIUS + (1 if sel else 0),
                )
        p.end()

    # --- interaction --------------------------------------------------------------
    def _moved(self, k: int, x: float, y: float) -> Spline:
        s = self.curve
        gap = 1e-3 * self.span
        lo = s.x[k - 1] + gap if k > 0 else self.lo
        hi = s.x[k + 1] - gap if k + 1 < len(s.x) else self.hi
        x = min(max(x, lo), hi) if lo <= hi else s.x[k]
        return s.with_knot(k, float(x), float(y))

    def mousePressEvent(self, e) -> None:  # noqa: N802
        self.setFocus()
        k = self.knot_at(e.position())
        self.selected = k
        if e.button() == Qt.LeftButton:
            self._press = QPointF(e.position())
            self._dragging = False
            if k is not None:
                # the drag starts once the press moves (a click is no edit)
                self._drag = k
                self._origin = (self.curve.x[k], self.curve.y[k])
            else:
                self._pan = (QPointF(e.position()), self._xrange, self._yrange)
        self.update()

    def mouseMoveEvent(self, e) -> None:  # noqa: N802
        pos = e.position()
        if self._pan is not None and e.buttons() & Qt.LeftButton:
            start, (x0, x1), (y0, y1) = self._pan
            d = pos - start
            if self._dragging or d.manhattanLength() >= DRAG_START:
                self._dragging = True
                self.auto_view = False
                sx, sy = (
                    (x1 - x0) / self._plot_rect().width(),
                    (y1 - y0) / self._plot_rect().height(),
                )
                self._xrange = (x0 - d.x() * sx, x1 - d.x() * sx)
                self._yrange = (y0 + d.y() * sy, y1 + d.y() * sy)
                self.update()
            return
        if self._drag is None:
            self.setCursor(
                Qt.PointingHandCursor if self.knot_at(pos) is not None else Qt.ArrowCursor
            )
            return
        d = pos - self._press
        if not self._dragging:
            if d.manhattanLength() < DRAG_START:
                return
            self._dragging = True
            self.dragStarted.emit()
        dx, dy = d.x(), d.y()
        if e.modifiers() & Qt.ShiftModifier:  # lock to the axis it mostly moved along
            dx, dy = (dx, 0.0) if abs(dx) > abs(dy) else (0.0, dy)
        # the knot keeps its offset to the cursor: it moves by the cursor's motion, and
        # a coordinate the cursor did not move along stays exactly what it was
        ux, uy = self._per_px()
        x0, y0 = self._origin
        x = x0 + dx * ux if dx else x0
        y = y0 - dy * uy if dy else y0
        new = self._moved(self._drag, x, y)
        if new != self.curve:
            self.curve = new
            self.update()
            self.curveChanging.emit(new)

    def mouseReleaseEvent(self, e) -> None:  # noqa: N802
        if e.button() != Qt.LeftButton:
            return
        self._pan = None
        if self._drag is not None:
            dragged, self._drag, self._dragging = self._dragging, None, False
            if dragged:
                if self.auto_view:
                    self._fit()
                self.curveEdited.emit(self.curve, "Move knot")
            self.update()
        self._dragging = False

    def wheelEvent(self, e) -> None:  # noqa: N802
        notches = e.angleDelta().y() / 120.0
        if not notches or self._drag is not None:
            return
        f = ZOOM_STEP**notches
        cx, cy = self.to_data(e.position())
        (x0, x1), (y0, y1) = self._xrange, self._yrange
        size = max(self.span, 1.0)
        if (x1 - x0) * f < 1e-6 * size or (x1 - x0) * f > 1e3 * size:
            return
        self._xrange = (cx + (x0 - cx) * f, cx + (x1 - cx) * f)
        self._yrange = (cy + (y0 - cy) * f, cy + (y1 - cy) * f)
        for _ in range(2):  # the new labels may move the plot: keep (cx, cy) under the cursor
            ex, ey = self.to_data(e.position())
            (x0, x1), (y0, y1) = self._xrange, self._yrange
            self._xrange, self._yrange = (x0 + cx - ex, x1 + cx - ex), (y0 + cy - ey, y1 + cy - ey)
        self.auto_view = False
        self.update()
        e.accept()

    def mouseDoubleClickEvent(self, e) -> None:  # noqa: N802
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
        lo, hi = self._yrange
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
        for k, (name, text, tip) in enumerate(KINDS):
            self.kind.addItem(text, name)
            self.kind.setItemData(k, tip, Qt.ToolTipRole)
        self.formula = FormulaField()
        self.formula.setPlaceholderText("expression in x, e.g. 0.5 + 0.3*sin(2*x)")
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
        check_curve(curve, *self.graph.interval, "the curve")  # on all of [lo, hi], as the net does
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
                new = before.with_knot(k, *((v, y) if c == 0 else (x, v)))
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
