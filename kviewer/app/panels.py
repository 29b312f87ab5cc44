"""Control panels: domain and resolution, lambda, display, and the Baecklund chain.

Each panel shows a Session (``show_session``) without emitting anything back, and reports user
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
from ..core.grid import K_MAX, K_MIN, Box, check_box, k_of_grid, origin_cells
from ..core.session import COLOR_MODES, Session, cells_spec, domain_changes
from ..core.text import format_number
from .feedback import clear_invalid, mark_invalid, submit, tell

__all__ = [
    "DOMAIN_KINDS",
    "BacklundPanel",
    "ControlsPanel",
    "LogSlider",
]

NO_K = K_MIN - 1  # the k box's value (shown as "k = -") when eps is not 2^-k

DOMAIN_KINDS = ("[0, r]^2", "[-r, r]^2", "box")
"""The domain selector: the square at the origin, the square around it, any box."""

SPIN_MAX = 50.0  # largest |x0|, |x1|, |y0|, |y1| and r the spin boxes take


def domain_kind(box: Box) -> str:
    """Which of :data:`DOMAIN_KINDS` ``box`` is (the first that describes it)."""
    if box.is_quadrant and box.x1 == box.y1:
        return DOMAIN_KINDS[0]
    if box.x0 == -box.x1 == box.y0 == -box.y1:
        return DOMAIN_KINDS[1]
    return DOMAIN_KINDS[2]


def _fits(kind: str, box: Box) -> bool:
    return kind == DOMAIN_KINDS[2] or domain_kind(box) == kind


def square(kind: str, R: float):
    """The domain of side parameter R of a square kind: [0, R]^2 or [-R, R]^2."""
    return R if kind == DOMAIN_KINDS[0] else ((-R, R), (-R, R))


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
    """The k box: an arrow step from "k = -" (eps not 2^-k) goes to the nearest k in that
    direction, not to the bottom of the range."""

    exact = 0.0  # -log2(eps) of the session shown (the geometric mean of eps_x, eps_y)

    def stepBy(self, steps: int) -> None:  # noqa: N802 - Qt's name
        if self.value() != NO_K:
            return super().stepBy(steps)
        base = math.floor(self.exact) if steps > 0 else math.ceil(self.exact)
        self.setValue(min(max(base + steps, K_MIN), K_MAX))


def _spin(lo: float, hi: float, tip: str) -> QDoubleSpinBox:
    box = QDoubleSpinBox(decimals=3, minimum=lo, maximum=hi, singleStep=0.25)
    box.setToolTip(tip)
    return box


class ControlsPanel(QWidget):
    """Domain (a square [0, r]^2 or [-r, r]^2, or a box [x0, x1] x [y0, y1]), cells (one n
    or nx and ny; eps shown, k when eps = 2^-k), sampling, lambda, Amsler angle, display
    options.

    Every domain or cell edit is one undoable edit; one the session refuses (an interval
    without the origin, a reversed one, the origin off the lattice) marks its field with
    the reason and changes nothing. A new range that would leave the origin off the
    lattice takes the nearest cells that keep it a vertex (the status bar says which), and
    the knots of a0 and b0 are kept inside the new intervals and extended to cover them
    (:func:`kviewer.core.session.domain_changes`; the status bar says so)."""

    edited = Signal(str, object, dict)
    resetCamera = Signal()

    def __init__(self, parent=None) -> None:
        super().__init__(parent)
        self._session: Session | None = None
        self._kind: str | None = None  # the kind chosen here; None: the domain's own
        self._own_box: Box | None = None  # the domain of this panel's last edit
        self._editing = False  # an edit of this panel is being applied
        self.domain = QComboBox()
        self.domain.addItems(DOMAIN_KINDS)
        self.domain.setToolTip(
            "[0, r]^2: the quadrant of the paper; [-r, r]^2: all four quadrants around "
            "the origin; box: any [x0, x1] x [y0, y1] containing the origin"
        )
        self.r = _spin(0.05, SPIN_MAX, "the side r of the square")
        self.x0 = _spin(-SPIN_MAX, SPIN_MAX, "left end x0 of the x-range (x0 <= 0)")
        self.x1 = _spin(-SPIN_MAX, SPIN_MAX, "right end x1 of the x-range (x1 >= 0)")
        self.y0 = _spin(-SPIN_MAX, SPIN_MAX, "lower end y0 of the y-range (y0 <= 0)")
        self.y1 = _spin(-SPIN_MAX, SPIN_MAX, "upper end y1 of the y-range (y1 >= 0)")
        self.n = QSpinBox(minimum=1, maximum=16384, singleStep=16)  # beyond 4096: asked
        self.n.setToolTip("cells along each side (along x when nx and ny differ)")
        self.ny = QSpinBox(minimum=1, maximum=16384, singleStep=16)
        self.ny.setToolTip("cells along y")
        self.same_n = QCheckBox("same n along x and y")
        self.same_n.setChecked(True)
        self.same_n.setToolTip("one n for both axes, or nx and ny apart")
        self.k = _KBox(minimum=NO_K, maximum=K_MAX)
        self.k.setPrefix("k = ")
        self.k.setSpecialValueText("k = -")  # eps is not 2^-k: no k to claim
        self.k.setToolTip("set eps = 2^-k along both axes; '-' when eps is not 2^-k")
        # the spin boxes apply each arrow step and each typed value on Enter (not each
        # keystroke): valueChanged with keyboard tracking off, one undo step each
        self._numbers = (self.r, self.x0, self.x1, self.y0, self.y1, self.n, self.ny, self.k)
        for box in self._numbers:
            box.setKeyboardTracking(False)
        self.eps = QLabel()
        self.sampling = QComboBox()
        self.sampling.addItems(["midpoint", "vertex"])
        self.sampling.setToolTip(
            "midpoint: each edge at its midpoint, O(eps^2); vertex: at its end nearer the "
            "origin, O(eps)"
        )
        self.lam = LogSlider(0.1, 10.0)
        self.amsler = QSlider(Qt.Horizontal)
        self.amsler.setRange(1, 313)  # the angle in hundredths of a radian, in (0, pi)
        self.amsler.setToolTip("the angle between the two straight asymptotic lines")
        self.amsler_value = QLabel()
        self.amsler_label = QLabel("Amsler angle")
        geo = QGroupBox("Domain and net")
        f = self._form = QFormLayout(geo)
        f.addRow("domain", self.domain)
        f.addRow("r", self.r)
        self.x_row, self.y_row = (
            self._pair_row(lo, "to", hi) for lo, hi in ((self.x0, self.x1), (self.y0, self.y1))
        )
        f.addRow("x", self.x_row)
        f.addRow("y", self.y_row)
        f.addRow("", self.same_n)
        self.n_row = self._pair_row(self.n, "x", self.ny, self.k)
        self.ny_times = self.n_row.findChild(QLabel)
        f.addRow("n", self.n_row)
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
        self.show_net.setToolTip("the net's faces, coloured as 'colour by' says")
        self.show_lines.setToolTip(
            "the net's asymptotic lines (every k-th at large n); shown without the faces too"
        )
        self.show_smooth.setToolTip(
            "the smooth K-surface of the same data, translucent, behind the net: it shows "
            "where the net departs from it (a coarse n); at a fine n the two coincide to a "
            "fraction of a pixel, and it is seen with 'net' unticked"
        )
        self.opacity.setToolTip("the smooth surface's opacity")
        self.show_axes = QCheckBox("axes")
        self.highlight_axes = QCheckBox("curves x = 0, y = 0")
        self.highlight_axes.setToolTip(
            "the images of the two coordinate axes, drawn thick (Amsler's straight lines)"
        )
        self.show_singular = QCheckBox("singular curves sin φ = 0")
        self.show_singular.setToolTip(
            "where the surface folds: the asymptotic lines are tangent there (sin phi = 0), "
            "a cuspidal edge of the K-surface; drawn on the net, from its phi"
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
        g.addRow(self.show_singular)
        r2 = QHBoxLayout()
        r2.addWidget(self.show_axes)
        r2.addWidget(self.reset)
        g.addRow(r2)
        lay = QVBoxLayout(self)
        lay.setContentsMargins(0, 0, 0, 0)
        lay.addWidget(geo)
        lay.addWidget(disp)

        e = self.edited.emit
        # Enter on an unchanged value (editingFinished) re-applies it, which changes
        # nothing: each handler leaves an edit that changes nothing out
        self.domain.activated.connect(self._domain_kind)
        for box in (self.r, self.x0, self.x1, self.y0, self.y1):
            box.valueChanged.connect(lambda _v, b=box: self._range(b))
            box.editingFinished.connect(lambda b=box: self._range(b))
        for box in (self.n, self.ny):
            box.valueChanged.connect(lambda _v, b=box: self._cells(b))
            box.editingFinished.connect(lambda b=box: self._cells(b))
        self.same_n.toggled.connect(self._same_n)
        self.sampling.activated.connect(
            lambda: e("Sampling", None, {"sampling": self.sampling.currentText()})
        )
        self.lam.valueChanged.connect(lambda v: e("Lambda", "lam", {"lam": v}))
        self.amsler.valueChanged.connect(self._amsler)
        self.k.valueChanged.connect(self._k)
        self.k.editingFinished.connect(self._k)
        self.show_net.toggled.connect(lambda v: e("Show net", None, {"show_net": v}))
        self.show_lines.toggled.connect(
            lambda v: e("Show asymptotic lines", None, {"show_lines": v})
        )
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
        self.show_singular.toggled.connect(
            lambda v: e("Singular curves", None, {"show_singular": v})
        )
        self.reset.clicked.connect(self.resetCamera)

    @staticmethod
    def _pair_row(first, between: str, second, *more) -> QWidget:
        row = QWidget()
        lay = QHBoxLayout(row)
        lay.setContentsMargins(0, 0, 0, 0)
        lay.addWidget(first, 1)
        lay.addWidget(QLabel(between))
        lay.addWidget(second, 1)
        for w in more:
            lay.addWidget(w)
        return row

    # --- domain and cells ---------------------------------------------------------------
    def _submit(
        self, target: QWidget, text: str, changes: dict, note: str = "", box: Box | None = None
    ) -> bool:
        """Hand one edit to the window (``box``: the domain it sets); a refusal marks
        ``target`` with the reason and the fields go back to the session. True if it was
        applied; then ``note`` goes to the status bar."""
        before = self._own_box
        if box is not None:
            self._own_box = box  # the session is shown during the edit: it is ours
        self._editing = True
        try:
            reason = submit(target, lambda: self.edited.emit(text, None, changes))
        finally:
            self._editing = False
        if reason is not None:
            self._own_box = before
            self._refused(target, reason)
            return False
        if note:
            tell(self, note)
        return True

    def _refused(self, target: QWidget, reason: str) -> None:
        if self._session is not None:
            self.show_session(self._session)
        mark_invalid(target, reason)

    def _edit_domain(self, target: QWidget, text: str, r) -> None:
        s = self._session
        if s is None:
            return
        try:
            box = check_box(r)
            if box == s.box:
                return  # nothing changes (Enter on an unchanged value)
            changes, note = domain_changes(s, r, self.same_n.isChecked())
        except ValueError as exc:
            self._refused(target, str(exc))
            return
        self._submit(target, text, changes, note, box)

    def _domain_kind(self, index: int) -> None:
        """The domain selector: a square kind puts the domain on its square of the side r
        shown (the largest distance of a side from the origin); "box" only shows the four
        ends (the domain stays)."""
        kind = DOMAIN_KINDS[index]
        s = self._session
        if s is None:
            return
        self._kind, self._own_box = kind, s.box
        if kind == DOMAIN_KINDS[2] or _fits(kind, s.box):
            self.show_session(s)
            return
        self._edit_domain(self.domain, f"Domain {kind}", square(kind, s.box.extent))

    def _range(self, target: QDoubleSpinBox) -> None:
        """r, or one end of a range: the others are the session's (not the spin boxes'
        rounded values)."""
        s = self._session
        if s is None:
            return
        b = s.box
        ends = {"x0": b.x0, "x1": b.x1, "y0": b.y0, "y1": b.y1, "r": b.x1}
        name = next(k for k in ends if getattr(self, k) is target)
        if target.value() == round(ends[name], target.decimals()):
            return  # the value shown (a domain from a file may have more decimals)
        if target is self.r:
            kind = self.domain.currentText()
            self._edit_domain(target, "Domain r", square(kind, target.value()))
            return
        ends[name] = target.value()
        axis = name[0]
        self._edit_domain(
            target,
            f"Domain {axis}-range",
            ((ends["x0"], ends["x1"]), (ends["y0"], ends["y1"])),
        )

    def _cells(self, target: QSpinBox) -> None:
        s = self._session
        if s is None:
            return
        nx, ny = s.cells
        if target is self.ny:
            n = (nx, target.value())
        elif self.same_n.isChecked():
            n = target.value()
        else:
            n = (target.value(), ny)
        n = cells_spec(n)
        if n == s.n:
            return
        self._submit(target, "Resolution n", {"n": n})

    def _same_n(self, on: bool) -> None:
        """On: one n for both axes (nx, or the nearest count that keeps the origin a
        vertex of both ranges); off: nx and ny apart (the session stays)."""
        s = self._session
        if s is None:
            return
        nx, ny = s.cells
        if not on or nx == ny:
            self.show_session(s)
            return
        (x0, x1), (y0, y1) = s.box.ranges
        m = origin_cells([(x0, x1), (y0, y1)], nx)
        if m is None:
            self._refused(
                self.same_n, f"no one n makes the origin a vertex of both ranges of {s.box}"
            )
            return
        self._submit(self.same_n, "Same n", {"n": m})

    def _amsler(self, v: int) -> None:
        self.amsler_value.setText(f"{v / 100:.2f}")
        self.edited.emit("Amsler angle", "amsler", {"b0": Constant(v / 100)})

    def _k(self, *_) -> None:
        s = self._session
        if self.k.value() == NO_K or s is None:
            return
        b, step = s.box, 2.0 ** self.k.value()
        n = cells_spec((max(1, round(b.width * step)), max(1, round(b.height * step))))
        if n != s.n:
            self._submit(self.k, "Resolution k", {"n": n})

    def _kind_for(self, box: Box) -> str:
        """The kind shown: the one chosen here while the domain is this panel's (so that
        typing the ends of a box that happens to be a square keeps the four fields), else
        the domain's own."""
        if box != self._own_box:
            self._kind = None
        if self._kind is None or not _fits(self._kind, box):
            return domain_kind(box)
        return self._kind

    def show_session(self, s: Session) -> None:
        """Show session ``s`` in the fields, emitting nothing."""
        widgets = [
            self.domain,
            *self._numbers,
            self.same_n,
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
            self.show_singular,
        ]
        old, self._session = self._session, s
        if s != old:  # a good edit clears the marks of refused ones
            for w in (self.domain, *self._numbers, self.same_n):
                clear_invalid(w)
        # back to one n when another edit (undo, a file) makes the lattice square again
        square_again = old is not None and old.cells[0] != old.cells[1] and s.n == s.cells[0]
        if square_again and not self._editing:
            self.same_n.blockSignals(True)
            self.same_n.setChecked(True)
            self.same_n.blockSignals(False)
        for w in widgets:
            w.blockSignals(True)
        try:
            d = s.display
            box, grid = s.box, s.grid
            kind = self._kind_for(box)
            self.domain.setCurrentText(kind)
            self.r.setValue(box.x1 if kind != DOMAIN_KINDS[2] else box.extent)
            for name in ("x0", "x1", "y0", "y1"):
                getattr(self, name).setValue(getattr(box, name))
            self._form.setRowVisible(self.r, kind != DOMAIN_KINDS[2])
            self._form.setRowVisible(self.x_row, kind == DOMAIN_KINDS[2])
            self._form.setRowVisible(self.y_row, kind == DOMAIN_KINDS[2])
            if grid.nx != grid.ny:
                self.same_n.setChecked(False)
            same = self.same_n.isChecked()
            self.n.setValue(grid.nx)
            self.ny.setValue(grid.ny)
            self.ny.setVisible(not same)
            self.ny_times.setVisible(not same)
            self._form.labelForField(self.n_row).setText("n" if same else "nx, ny")
            self.n.setToolTip(
                "cells along each side" if same else "cells along x (eps_x = (x1 - x0) / nx)"
            )
            self.eps.setText(
                f"eps = {grid.eps_x:.4g}"
                if grid.eps_x == grid.eps_y
                else f"eps_x = {grid.eps_x:.4g}, eps_y = {grid.eps_y:.4g}"
            )
            k = k_of_grid(grid)
            self.k.exact = -0.5 * math.log2(grid.eps_x * grid.eps_y)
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
            self.show_singular.setChecked(d.show_singular)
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
                return  # otherwise show_session() has rebuilt the rows, unmarked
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

    def show_session(self, s: Session) -> None:
        """Show the chain, the stage and the options of session ``s``, emitting nothing."""
        self.show_chain(s.chain, s.shown_stage)
        for box, on in (
            (self.segments, s.display.show_segments),
            (self.together, s.display.show_chain),
        ):
            box.blockSignals(True)
            box.setChecked(on)
            box.blockSignals(False)
