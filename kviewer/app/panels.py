"""Control panels: domain and resolution, lambda, display, and the Baecklund chain.

Each panel shows a Session (``show``) without emitting anything back, and reports user
edits as ``edited(text, merge_key, changes)`` for the window to apply to the model.
"""

from __future__ import annotations

import math

from PySide6.QtCore import Qt, Signal
from PySide6.QtWidgets import (
    QAbstractItemView,
    QCheckBox,
    QComboBox,
    QDoubleSpinBox,
    QFormLayout,
    QGroupBox,
    QHBoxLayout,
    QHeaderView,
    QLabel,
    QPushButton,
    QSlider,
    QSpinBox,
    QTableWidget,
    QTableWidgetItem,
    QVBoxLayout,
    QWidget,
)

from ..core.curves import Constant
from ..core.session import COLOR_MODES, Session
from ..core.text import format_number
from .feedback import clear_invalid, mark_invalid, submit

__all__ = ["BacklundPanel", "ControlsPanel", "LogSlider", "k_of"]

K_MIN, K_MAX = -4, 13
NO_K = K_MIN - 1  # the k box's value (shown as "k = -") when n is not r 2^k


def k_of(r: float, n: int) -> int | None:
    """The k with n = r 2^k (eps = 2^-k), or None if n is not of that form."""
    k = round(math.log2(n / r))
    return k if K_MIN <= k <= K_MAX and math.isclose(n, r * 2.0**k, rel_tol=1e-9) else None


class LogSlider(QWidget):
    """A slider on a log scale with its value beside it: ``valueChanged(float)``."""

    valueChanged = Signal(float)

    def __init__(self, lo: float, hi: float, steps: int = 400, parent=None) -> None:
        super().__init__(parent)
        self.lo, self.hi, self.steps = lo, hi, steps
        self.slider = QSlider(Qt.Horizontal)
        self.slider.setRange(0, steps)
        self.label = QLabel()
        self.label.setMinimumWidth(48)
        lay = QHBoxLayout(self)
        lay.setContentsMargins(0, 0, 0, 0)
        lay.addWidget(self.slider, 1)
        lay.addWidget(self.label)
        self.slider.valueChanged.connect(self._moved)

    def _to_value(self, pos: int) -> float:
        return math.exp(
            math.log(self.lo) + pos / self.steps * (math.log(self.hi) - math.log(self.lo))
        )

    def _moved(self, pos: int) -> None:
        v = self._to_value(pos)
        self.label.setText(f"{v:.3g}")
        self.valueChanged.emit(v)

    def setValue(self, v: float) -> None:  # noqa: N802 - Qt style
        v = min(max(v, self.lo), self.hi)
        pos = round(
            (math.log(v) - math.log(self.lo)) / (math.log(self.hi) - math.log(self.lo)) * self.steps
        )
        self.slider.blockSignals(True)
        self.slider.setValue(pos)
        self.slider.blockSignals(False)
        self.label.setText(f"{v:.3g}")

    def value(self) -> float:
        return self._to_value(self.slider.value())


class _KBox(QSpinBox):
    """The k box: an arrow step from "k = -" (n not r 2^k) goes to the nearest k in that
    direction, not to the bottom of the range."""

    exact = 0.0  # log2(n / r) of the session shown

    def stepBy(self, steps: int) -> None:  # noqa: N802 - Qt's name
        if self.value() != NO_K:
            return super().stepBy(steps)
        base = math.floor(self.exact) if steps > 0 else math.ceil(self.exact)
        self.setValue(min(max(base + steps, K_MIN), K_MAX))


class ControlsPanel(QWidget):
    """Domain r, resolution n (eps), sampling, lambda, Amsler angle, display options."""

    edited = Signal(str, object, dict)
    resetCamera = Signal()

    def __init__(self, parent=None) -> None:
        super().__init__(parent)
        self.r = QDoubleSpinBox(decimals=3, minimum=0.05, maximum=50.0, singleStep=0.25)
        self.n = QSpinBox(minimum=1, maximum=16384, singleStep=16)  # beyond 4096: asked
        self.n.setToolTip("cells per side; eps = r / n")
        # the spin boxes apply each arrow step and each typed value on Enter (not each
        # keystroke): valueChanged with keyboard tracking off, one undo step each
        for box in (self.r, self.n):
            box.setKeyboardTracking(False)
        self.eps = QLabel()
        self.sampling = QComboBox()
        self.sampling.addItems(["midpoint", "vertex"])
        self.sampling.setToolTip("midpoint: a0((i + 1/2) eps), O(eps^2); vertex: a0(i eps), O(eps)")
        self.lam = LogSlider(0.1, 10.0)
        self.amsler = QSlider(Qt.Horizontal)
        self.amsler.setRange(1, 313)  # the angle in hundredths of a radian, in (0, pi)
        self.amsler.setToolTip("the angle between the two straight asymptotic lines")
        self.amsler_value = QLabel()
        self.amsler_label = QLabel("Amsler angle")
        self.k = _KBox(minimum=NO_K, maximum=K_MAX)
        self.k.setPrefix("k = ")
        self.k.setSpecialValueText("k = -")  # n is not r 2^k: no k to claim
        self.k.setKeyboardTracking(False)
        self.k.setToolTip("set eps = 2^-k (n = r 2^k); '-' when n is not r 2^k")
        geo = QGroupBox("Domain and net")
        f = QFormLayout(geo)
        f.addRow("r", self.r)
        row = QHBoxLayout()
        row.addWidget(self.n)
        row.addWidget(self.k)
        f.addRow("n", row)
        f.addRow("", self.eps)
        f.addRow("sampling", self.sampling)
        f.addRow("lambda", self.lam)
        arow = QHBoxLayout()
        arow.setContentsMargins(0, 0, 0, 0)
        arow.addWidget(self.amsler, 1)
        arow.addWidget(self.amsler_value)
        self.amsler_row = QWidget()
        self.amsler_row.setLayout(arow)
        f.addRow(self.amsler_label, self.amsler_row)

        self.show_net = QCheckBox("net")
        self.show_lines = QCheckBox("asymptotic lines")
        self.show_smooth = QCheckBox("smooth surface")
        self.opacity = QSlider(Qt.Horizontal)
        self.opacity.setRange(0, 100)
        self.color_by = QComboBox()
        self.color_by.addItems(COLOR_MODES)
        self.show_axes = QCheckBox("axes")
        self.highlight_axes = QCheckBox("curves x = 0, y = 0")
        self.highlight_axes.setToolTip(
            "the images of the two coordinate axes, drawn thick (Amsler's straight lines)"
        )
        self.reset = QPushButton("Reset camera")
        disp = QGroupBox("Display")
        g = QFormLayout(disp)
        r1 = QHBoxLayout()
        r1.addWidget(self.show_net)
        r1.addWidget(self.show_lines)
        g.addRow(r1)
        g.addRow(self.show_smooth)
        g.addRow("opacity", self.opacity)
        g.addRow("colour by", self.color_by)
        g.addRow(self.highlight_axes)
        r2 = QHBoxLayout()
        r2.addWidget(self.show_axes)
        r2.addWidget(self.reset)
        g.addRow(r2)
        lay = QVBoxLayout(self)
        lay.setContentsMargins(0, 0, 0, 0)
        lay.addWidget(geo)
        lay.addWidget(disp)

        e = self.edited.emit
        self.r.valueChanged.connect(lambda v: e("Domain r", None, {"r": v}))
        self.n.valueChanged.connect(lambda v: e("Resolution n", None, {"n": v}))
        # Enter on an unchanged value re-applies it: the model ignores an edit that
        # changes nothing, so no undo step comes of it
        self.r.editingFinished.connect(lambda: e("Domain r", None, {"r": self.r.value()}))
        self.n.editingFinished.connect(lambda: e("Resolution n", None, {"n": self.n.value()}))
        self.sampling.activated.connect(
            lambda: e("Sampling", None, {"sampling": self.sampling.currentText()})
        )
        self.lam.valueChanged.connect(lambda v: e("Lambda", "lam", {"lam": v}))
        self.amsler.valueChanged.connect(self._amsler)
        self.k.valueChanged.connect(self._k)
        self.k.editingFinished.connect(self._k)
        self.show_net.toggled.connect(lambda v: e("Show net", None, {"show_net": v}))
        self.show_lines.toggled.connect(lambda v: e("Show lines", None, {"show_lines": v}))
        self.show_smooth.toggled.connect(
            lambda v: e("Show smooth surface", None, {"show_smooth": v})
        )
        self.opacity.valueChanged.connect(
            lambda v: e("Opacity", "opacity", {"smooth_opacity": v / 100})
        )
        self.color_by.activated.connect(
            lambda: e("Colour", None, {"color_by": self.color_by.currentText()})
        )
        self.show_axes.toggled.connect(lambda v: e("Axes", None, {"show_axes": v}))
        self.highlight_axes.toggled.connect(lambda v: e("Axis curves", None, {"highlight_axes": v}))
        self.reset.clicked.connect(self.resetCamera)

    def _amsler(self, v: int) -> None:
        self.amsler_value.setText(f"{v / 100:.2f}")
        self.edited.emit("Amsler angle", "amsler", {"b0": Constant(v / 100)})

    def _k(self, *_) -> None:
        if self.k.value() == NO_K:
            return
        n = self.r.value() * 2.0 ** self.k.value()
        self.edited.emit("Resolution k", None, {"n": max(1, int(round(n)))})

    def show(self, s: Session) -> None:  # noqa: A003 - shows a session, not the widget
        widgets = [
            self.r,
            self.n,
            self.k,
            self.sampling,
            self.lam,
            self.amsler,
            self.show_net,
            self.show_lines,
            self.show_smooth,
            self.opacity,
            self.color_by,
            self.show_axes,
            self.highlight_axes,
        ]
        for w in widgets:
            w.blockSignals(True)
        try:
            d = s.display
            self.r.setValue(s.r)
            self.n.setValue(s.n)
            self.eps.setText(f"eps = {s.grid.eps_x:.4g}")
            k = k_of(s.r, s.n)
            self.k.exact = math.log2(s.n / s.r)
            self.k.setValue(NO_K if k is None else k)
            self.sampling.setCurrentText(s.sampling)
            self.lam.setValue(s.lam)
            amsler = s.preset == "amsler" and s.b0.kind == "constant"
            self.amsler_row.setVisible(amsler)
            self.amsler_label.setVisible(amsler)
            if amsler:
                self.amsler.setValue(round(s.b0.value * 100))
                self.amsler_value.setText(f"{s.b0.value:.2f}")
            self.show_net.setChecked(d.show_net)
            self.show_lines.setChecked(d.show_lines)
            self.show_smooth.setChecked(d.show_smooth)
            self.opacity.setValue(round(d.smooth_opacity * 100))
            self.color_by.setCurrentText(d.color_by)
            self.show_axes.setChecked(d.show_axes)
            self.highlight_axes.setChecked(d.highlight_axes)
        finally:
            for w in widgets:
                w.blockSignals(False)


class BacklundPanel(QGroupBox):
    """Rows (alpha, theta0) to add, remove, reorder, edit; the stage shown; segments."""

    edited = Signal(str, object, dict)

    def __init__(self, parent=None) -> None:
        super().__init__("Baecklund chain", parent)
        self.table = QTableWidget(0, 2)
        self.table.setHorizontalHeaderLabels(["alpha", "theta0"])
        self.table.horizontalHeader().setSectionResizeMode(QHeaderView.Stretch)
        self.table.setSelectionBehavior(QAbstractItemView.SelectRows)
        self.table.setSelectionMode(QAbstractItemView.SingleSelection)
        self.table.setMaximumHeight(130)
        self.add = QPushButton("Add")
        self.remove = QPushButton("Remove")
        self.up = QPushButton("\u2191")
        self.down = QPushButton("\u2193")
        self.up.setToolTip("move the selected step up")
        self.down.setToolTip("move the selected step down")
        self.stage = QSpinBox(minimum=0, maximum=0)
        self.stage.setToolTip("0 = the seed surface, k = after k steps")
        self.segments = QCheckBox("segments F -> F~")
        self.together = QCheckBox("all stages together")
        self.together.setToolTip("earlier stages ghosted and labelled F0, F1, ...")
        buttons = QHBoxLayout()
        for b in (self.add, self.remove, self.up, self.down):
            buttons.addWidget(b)
        row = QHBoxLayout()
        row.addWidget(QLabel("show stage"))
        row.addWidget(self.stage)
        row.addStretch(1)
        lay = QVBoxLayout(self)
        lay.addWidget(self.table)
        lay.addLayout(buttons)
        lay.addLayout(row)
        extras = QHBoxLayout()
        extras.addWidget(self.segments)
        extras.addWidget(self.together)
        lay.addLayout(extras)
        self._chain: tuple = ()
        self._updating = False
        self.add.clicked.connect(self._add)
        self.remove.clicked.connect(self._remove)
        self.up.clicked.connect(lambda: self._move(-1))
        self.down.clicked.connect(lambda: self._move(1))
        self.table.itemChanged.connect(self._cell)
        self.stage.valueChanged.connect(lambda v: self.edited.emit("Stage", None, {"stage": v}))
        self.segments.toggled.connect(
            lambda v: self.edited.emit("Segments", None, {"show_segments": v})
        )
        self.together.toggled.connect(
            lambda v: self.edited.emit("Stages together", None, {"show_chain": v})
        )

    def _row(self) -> int:
        rows = self.table.selectionModel().selectedRows()
        return rows[0].row() if rows else len(self._chain) - 1

    def _emit_chain(self, chain: list, text: str, stage: int = -1) -> None:
        self.edited.emit(text, None, {"chain": tuple(chain), "stage": stage})

    def _add(self) -> None:
        alpha = 1.0 + 0.25 * len(self._chain)
        self._emit_chain(list(self._chain) + [(alpha, 1.0)], "Add Baecklund step")

    def _remove(self) -> None:
        if self._chain:
            chain = list(self._chain)
            chain.pop(self._row())
            self._emit_chain(chain, "Remove Baecklund step")

    def _move(self, d: int) -> None:
        k = self._row()
        if 0 <= k < len(self._chain) and 0 <= k + d < len(self._chain):
            chain = list(self._chain)
            chain[k], chain[k + d] = chain[k + d], chain[k]
            self._emit_chain(chain, "Reorder Baecklund steps")
            self.table.selectRow(k + d)

    def _cell(self, item: QTableWidgetItem) -> None:
        """A typed alpha or theta0: applied, or refused (the cell goes back to the value
        the surface uses, is marked with the reason, and the reason is shown)."""
        if self._updating:
            return
        k, c = item.row(), item.column()
        name = ("alpha", "theta0")[c]
        try:
            v = float(item.text())
        except ValueError:
            reason = f"Baecklund step {k + 1}: {name} must be a number, got {item.text()!r}"
        else:
            before = self._chain
            chain = [list(s) for s in before]
            chain[k][c] = v
            reason = submit(
                item,
                lambda: self.edited.emit(
                    "Edit Baecklund step", None, {"chain": tuple(map(tuple, chain))}
                ),
            )
            if reason is None:
                if self._chain is before:  # nothing changed: the same item, still marked
                    clear_invalid(item)
                return  # otherwise show() has rebuilt the rows, unmarked
        self._updating = True
        try:
            item.setText(format_number(self._chain[k][c]))  # the last good value
        finally:
            self._updating = False
        mark_invalid(item, reason)

    def show_chain(self, chain: tuple, stage: int) -> None:
        self._updating = True
        self.blockSignals(True)
        try:
            self._chain = chain
            self.table.setRowCount(len(chain))
            for k, (alpha, theta0) in enumerate(chain):
                self.table.setItem(k, 0, QTableWidgetItem(format_number(alpha)))
                self.table.setItem(k, 1, QTableWidgetItem(format_number(theta0)))
            self.stage.blockSignals(True)
            self.stage.setMaximum(len(chain))
            self.stage.setValue(stage)
            self.stage.blockSignals(False)
        finally:
            self.blockSignals(False)
            self._updating = False

    def show(self, s: Session) -> None:  # noqa: A003
        self.show_chain(s.chain, s.shown_stage)
        for box, on in (
            (self.segments, s.display.show_segments),
            (self.together, s.display.show_chain),
        ):
            box.blockSignals(True)
            box.setChecked(on)
            box.blockSignals(False)
