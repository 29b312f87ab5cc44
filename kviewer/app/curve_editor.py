"""The spline editor of one Goursat curve: a graph with draggable knots, a knot table,
and a formula or constant instead of knots.

Signals follow pyqtgraph's ROI: ``dragStarted`` when a knot is grabbed, ``curveChanging``
while it moves, ``curveEdited(curve, text)`` for every finished edit (the end of a drag,
a double-click, Delete, an arrow key, a typed value or formula).
"""

from __future__ import annotations

import math

import numpy as np
from PySide6.QtCore import QEvent, QPointF, QRectF, Qt, Signal
from PySide6.QtGui import (
    QAction,
    QColor,
    QFont,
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

from ..core.curves import Constant, Curve, Formula, Spline, check_curve
from .feedback import clear_invalid, is_invalid, mark_invalid, submit

__all__ = ["CurveEditor", "CurveGraph"]

KNOT_RADIUS = 5.0
HIT_RADIUS = 9.0


def nice_ticks(lo: float, hi: float, count: int = 6) -> np.ndarray:
    """Round tick positions covering [lo, hi] with about ``count`` steps."""
    span = max(hi - lo, 1e-12)
    raw = span / count
    mag = 10 ** math.floor(math.log10(raw))
    step = min((m * mag for m in (1, 2, 2.5, 5, 10) if m * mag >= raw), default=10 * mag)
    return np.arange(math.ceil(lo / step) * step, hi + 0.5 * step, step)


class CurveGraph(QWidget):
    """The plot: axes, grid, the curve, the samples the net uses, and knots."""

    dragStarted = Signal()
    curveChanging = Signal(object)
    curveEdited = Signal(object, str)

    def __init__(self, label: str, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self.label = label
        self.curve: Curve = Constant(0.0)
        self.r = 1.0
        self.samples = np.empty(0)
        self.selected: int | None = None
        self._drag: int | None = None
        self._yrange = (-1.0, 1.0)
        self.setFocusPolicy(Qt.StrongFocus)
        self.setMinimumSize(260, 150)
        self.setSizePolicy(QSizePolicy.Expanding, QSizePolicy.Expanding)
        self.setMouseTracking(True)

    # --- data ---------------------------------------------------------------------
    def set_curve(self, curve: Curve, r: float, samples: np.ndarray) -> None:
        self.curve, self.r, self.samples = curve, r, samples
        if not isinstance(curve, Spline) or (self.selected or 0) >= len(curve.x):
            self.selected = None
        if self._drag is None:
            self._fit_y()
        self.update()

    def _fit_y(self) -> None:
        x = np.linspace(0, self.r, 200)
        y = self.curve(x)
        if isinstance(self.curve, Spline):
            y = np.concatenate([y, self.curve.y])
        y = y[np.isfinite(y)]
        lo, hi = (float(y.min()), float(y.max())) if y.size else (-1.0, 1.0)
        pad = max(0.15 * (hi - lo), 0.25)
        self._yrange = (lo - pad, hi + pad)

    # --- geometry -----------------------------------------------------------------
    def _plot_rect(self) -> QRectF:
        return QRectF(46, 10, max(10, self.width() - 58), max(10, self.height() - 36))

    def to_px(self, x: float, y: float) -> QPointF:
        R = self._plot_rect()
        lo, hi = self._yrange
        return QPointF(
            R.left() + x / self.r * R.width(), R.bottom() - (y - lo) / (hi - lo) * R.height()
        )

    def _px(self, x: np.ndarray, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """Vectorised to_px: pixel coordinates of arrays of data points."""
        R = self._plot_rect()
        lo, hi = self._yrange
        px = R.left() + np.asarray(x) / self.r * R.width()
        py = R.bottom() - (np.asarray(y) - lo) / (hi - lo) * R.height()
        return px, np.clip(py, -1e4, 1e4)

    def to_data(self, p: QPointF) -> tuple[float, float]:
        R = self._plot_rect()
        lo, hi = self._yrange
        return (
            (p.x() - R.left()) / R.width() * self.r,
            lo + (R.bottom() - p.y()) / R.height() * (hi - lo),
        )

    def knot_at(self, p: QPointF) -> int | None:
        if not isinstance(self.curve, Spline):
            return None
        best, best_d = None, HIT_RADIUS
        for k, (x, y) in enumerate(zip(self.curve.x, self.curve.y)):
            q = self.to_px(x, y)
            d = math.hypot(q.x() - p.x(), q.y() - p.y())
            if d <= best_d:
                best, best_d = k, d
        return best

    def knot_pos(self, k: int) -> QPointF:
        return self.to_px(self.curve.x[k], self.curve.y[k])

    # --- painting -----------------------------------------------------------------
    def paintEvent(self, event) -> None:  # noqa: N802 - Qt's name
        p = QPainter(self)
        p.setRenderHint(QPainter.Antialiasing)
        R = self._plot_rect()
        p.fillRect(self.rect(), self.palette().window())
        p.fillRect(R, QColor("#ffffff"))
        small = QFont(self.font())
        small.setPointSizeF(max(7.0, small.pointSizeF() * 0.85))
        p.setFont(small)
        lo, hi = self._yrange
        grid = QPen(QColor("#e3e3e3"))
        for t in nice_ticks(0, self.r):
            q = self.to_px(t, lo)
            p.setPen(grid)
            p.drawLine(QPointF(q.x(), R.top()), QPointF(q.x(), R.bottom()))
            p.setPen(QColor("#555555"))
            p.drawText(QRectF(q.x() - 20, R.bottom() + 2, 40, 14), Qt.AlignCenter, f"{t:g}")
        for t in nice_ticks(lo, hi, 5):
            q = self.to_px(0, t)
            p.setPen(grid)
            p.drawLine(QPointF(R.left(), q.y()), QPointF(R.right(), q.y()))
            p.setPen(QColor("#555555"))
            p.drawText(
                QRectF(0, q.y() - 7, R.left() - 4, 14), Qt.AlignRight | Qt.AlignVCenter, f"{t:.3g}"
            )
        if lo < 0 < hi:
            p.setPen(QPen(QColor("#9a9a9a"), 1))
            q = self.to_px(0, 0)
            p.drawLine(QPointF(R.left(), q.y()), QPointF(R.right(), q.y()))
        p.setPen(QPen(QColor("#777777"), 1))
        p.drawRect(R)
        p.drawText(QRectF(R.left() + 6, R.top() + 2, 120, 16), Qt.AlignLeft, self.label)
        p.setClipRect(R)
        x = np.linspace(0, self.r, max(200, int(R.width())))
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
        gap = 1e-3 * self.r
        lo = s.x[k - 1] + gap if k > 0 else 0.0
        hi = s.x[k + 1] - gap if k + 1 < len(s.x) else self.r
        x = min(max(x, lo), hi) if lo <= hi else s.x[k]
        return s.with_knot(k, float(x), float(y))

    def mousePressEvent(self, e) -> None:  # noqa: N802
        self.setFocus()
        k = self.knot_at(e.position())
        self.selected = k
        if e.button() == Qt.LeftButton and k is not None:
            self._drag = k
            self.dragStarted.emit()
        self.update()

    def mouseMoveEvent(self, e) -> None:  # noqa: N802
        if self._drag is None:
            self.setCursor(
                Qt.PointingHandCursor if self.knot_at(e.position()) is not None else Qt.ArrowCursor
            )
            return
        x, y = self.to_data(e.position())
        new = self._moved(self._drag, x, y)
        if new != self.curve:
            self.curve = new
            self.update()
            self.curveChanging.emit(new)

    def mouseReleaseEvent(self, e) -> None:  # noqa: N802
        if self._drag is not None and e.button() == Qt.LeftButton:
            self._drag = None
            self._fit_y()
            self.curveEdited.emit(self.curve, "Move knot")
            self.update()

    def mouseDoubleClickEvent(self, e) -> None:  # noqa: N802
        if not isinstance(self.curve, Spline) or self.knot_at(e.position()) is not None:
            return
        x, y = self.to_data(e.position())
        s = self.curve
        if not 0 <= x <= self.r or np.any(np.isclose(s.x, x, atol=1e-3 * self.r)):
            return
        k = int(np.searchsorted(s.x, x))
        new = Spline(s.x[:k] + (float(x),) + s.x[k:], s.y[:k] + (float(y),) + s.y[k:])
        self.selected = k
        self.curveEdited.emit(new, "Add knot")

    def delete_selected(self) -> None:
        s = self.curve
        if isinstance(s, Spline) and self.selected is not None and len(s.x) > 2:
            k = self.selected
            self.selected = None
            self.curveEdited.emit(
                Spline(s.x[:k] + s.x[k + 1 :], s.y[:k] + s.y[k + 1 :]), "Delete knot"
            )

    def contextMenuEvent(self, e) -> None:  # noqa: N802
        k = self.knot_at(QPointF(e.pos()))
        if k is None:
            return
        self.selected = k
        menu = QMenu(self)
        act = QAction("Delete knot", menu)
        act.setEnabled(len(self.curve.x) > 2)
        act.triggered.connect(self.delete_selected)
        menu.addAction(act)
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
        dy, dx = 0.01 * (hi - lo) * big, 0.01 * self.r * big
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
    error = Signal(str)

    def __init__(self, name: str, var: str, parent: QWidget | None = None) -> None:
        super().__init__(parent)
        self.name, self.var = name, var
        self.graph = CurveGraph(f"{name}({var})")
        self.kind = QComboBox()
        self.kind.addItems(["Spline", "Formula", "Constant"])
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

    def set_curve(self, curve: Curve, r: float, samples: np.ndarray) -> None:
        """Show a curve from the model (no signal goes back); nothing to do if unchanged."""
        g = self.graph
        if curve == self._curve and r == g.r and np.array_equal(samples, g.samples):
            return
        self._updating = True
        try:
            if curve != self._curve:
                clear_invalid(self.formula)  # the model moved on: an old refusal is moot
            self._curve = curve
            self.graph.set_curve(curve, r, samples)
            kind = {"spline": 0, "formula": 1, "constant": 2}.get(curve.kind, 1)
            self.kind.setCurrentIndex(kind)
            self.formula.setEnabled(kind != 0)
            self.formula.setText(self._formula_text(curve))
            self._fill_table(curve)
        finally:
            self._updating = False

    def _fill_table(self, curve: Curve) -> None:
        knots = list(zip(curve.x, curve.y)) if isinstance(curve, Spline) else []
        self.table.setRowCount(len(knots))
        for k, (x, y) in enumerate(knots):
            for c, v in enumerate((x, y)):
                self.table.setItem(k, c, QTableWidgetItem(f"{v:.6g}"))
        self.table.setVisible(bool(knots))

    def _on_graph_changing(self, curve: Curve) -> None:
        self._curve = curve
        self._updating = True
        self._fill_table(curve)
        self._updating = False
        self.curveChanging.emit(curve)

    def _on_kind_chosen(self, index: int) -> None:
        r = self.graph.r
        if index == 0 and not isinstance(self._curve, Spline):
            x = np.linspace(0, r, 9)
            y = self._curve(x)
            self.curveEdited.emit(
                Spline(tuple(np.round(x, 6)), tuple(np.round(y, 6))), "Knots from curve"
            )
        elif index == 1 and not isinstance(self._curve, Formula):
            text = f"{self._curve(np.array([0.0]))[0]:g}"
            self.curveEdited.emit(Formula(text), "Formula")
        elif index == 2 and not isinstance(self._curve, Constant):
            self.curveEdited.emit(Constant(float(self._curve(np.array([0.0]))[0])), "Constant")

    @staticmethod
    def _formula_text(curve: Curve) -> str:
        if isinstance(curve, Formula):
            return curve.expression
        if isinstance(curve, Constant):
            return f"{curve.value:g}"
        return ""

    def _parse(self, text: str) -> Curve:
        """The curve typed in the formula field, checked on the whole domain [0, r]."""
        if self.kind.currentIndex() == 2:
            try:
                value = float(text)
            except ValueError:
                raise ValueError(f"a constant must be a number, got {text!r}") from None
            curve = Constant(value)
        else:
            curve = Formula(text)
        check_curve(curve, 0.0, self.graph.r, "the curve")  # on all of [0, r], as the net does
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
            self.formula.setText(self._formula_text(self._curve))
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
            x, y = (v, y) if c == 0 else (x, v)
            xs = np.array(before.x)
            xs[k] = x
            if not math.isfinite(v):
                reason = f"{self.name}: knot {k + 1}: {coord} must be finite"
            elif np.any(np.diff(xs) <= 0):
                lo = f"{before.x[k - 1]:g}" if k > 0 else "-inf"
                hi = f"{before.x[k + 1]:g}" if k + 1 < len(xs) else "inf"
                reason = (
                    f"{self.name}: knot abscissae must be strictly increasing "
                    f"({self.var} of knot {k + 1} must lie between {lo} and {hi})"
                )
            else:
                new = before.with_knot(k, x, y)
                reason = submit(item, lambda: self.curveEdited.emit(new, "Edit knot"))
                if reason is None:
                    if self._curve is before:  # nothing changed: the same cell, unmark it
                        clear_invalid(item)
                    return  # otherwise set_curve has refilled the table, unmarked
        self._updating = True
        try:
            item.setText(f"{(before.x[k], before.y[k])[c]:.6g}")  # the last good value
        finally:
            self._updating = False
        mark_invalid(item, reason)
