"""The curve editor as a person uses it: knots dragged by the mouse keep their offset to
the cursor, a vertical drag keeps x, a click is no edit, the axes stay still during a
drag, labels are not clipped, wheel zoom and pan, the spline kinds, the formula text."""

import numpy as np
import pytest
from PySide6.QtCore import QEvent, QPoint, QPointF, Qt
from PySide6.QtGui import QFontMetricsF, QMouseEvent, QWheelEvent
from PySide6.QtWidgets import QApplication

from kviewer.app.curve_editor import CurveEditor
from kviewer.core import Formula, Spline, get_preset

R = 4.0


@pytest.fixture
def editor(qtbot):
    ed = CurveEditor("a0", "x")
    qtbot.addWidget(ed)
    ed.resize(420, 320)
    ed.set_curve(get_preset("generic").a0, R, np.linspace(0, R, 33))
    ed.show()
    qtbot.waitExposed(ed)
    return ed


def send(graph, kind, pos, buttons=Qt.LeftButton, mods=Qt.NoModifier):
    button = Qt.NoButton if kind == QEvent.MouseMove else Qt.LeftButton
    if kind == QEvent.MouseButtonRelease:
        buttons = Qt.NoButton
    p = QPointF(pos)
    e = QMouseEvent(kind, p, graph.mapToGlobal(p), button, buttons, mods)
    QApplication.sendEvent(graph, e)


def drag(graph, start, moves, mods=Qt.NoModifier, during=None):
    """Press at ``start``, move through the offsets ``moves``, release at the last."""
    send(graph, QEvent.MouseButtonPress, start)
    for d in moves:
        send(graph, QEvent.MouseMove, start + d, mods=mods)
        if during is not None:
            during()
    send(graph, QEvent.MouseButtonRelease, start + moves[-1], mods=mods)


def recorder(ed):
    got = {"started": 0, "changing": 0, "edited": []}
    ed.dragStarted.connect(lambda: got.__setitem__("started", got["started"] + 1))
    ed.curveChanging.connect(lambda c: got.__setitem__("changing", got["changing"] + 1))
    ed.curveEdited.connect(lambda c, text: got["edited"].append((c, text)))
    return got


def test_a_grabbed_knot_keeps_its_offset_to_the_cursor(editor):
    g = editor.graph
    got = recorder(editor)
    centre = g.knot_pos(4)
    start = centre + QPointF(0, 3)  # grabbed 3 px below its centre
    seen = []
    drag(
        g,
        start,
        [QPointF(0, -dy) for dy in range(2, 21, 2)],
        during=lambda: seen.append(g.knot_pos(4)),
    )
    # during the drag the knot moved with the cursor: 20 px up, not 23 (to the cursor)
    assert seen[-1].y() == pytest.approx(centre.y() - 20, abs=0.01)
    assert seen[-1].x() == centre.x()
    assert got["started"] == 1 and got["changing"] >= 5
    ((curve, text),) = got["edited"]
    assert text == "Move knot" and curve.x == get_preset("generic").a0.x  # x kept exactly
    assert curve.y[4] > get_preset("generic").a0.y[4]


def test_shift_locks_the_drag_to_the_axis_it_mostly_moves_along(editor):
    g = editor.graph
    a0 = get_preset("generic").a0
    got = recorder(editor)
    start = g.knot_pos(3)
    drag(g, start, [QPointF(1, -10), QPointF(3, -30)], mods=Qt.ShiftModifier)
    curve = got["edited"][-1][0]
    assert curve.x == a0.x and curve.y[3] > a0.y[3]
    editor.set_curve(a0, R, g.samples)
    start = g.knot_pos(3)
    drag(g, start, [QPointF(10, 2), QPointF(30, 4)], mods=Qt.ShiftModifier)
    curve = got["edited"][-1][0]
    assert curve.y == a0.y and curve.x[3] > a0.x[3]
    editor.set_curve(a0, R, g.samples)
    drag(g, g.knot_pos(3), [QPointF(10, -10), QPointF(20, -20)])  # no Shift: both move
    curve = got["edited"][-1][0]
    assert curve.x[3] > a0.x[3] and curve.y[3] > a0.y[3]
    assert "Shift" in g.toolTip()


def test_a_click_on_a_knot_that_does_not_move_is_no_edit(editor):
    g = editor.graph
    got = recorder(editor)
    p = g.knot_pos(2)
    send(g, QEvent.MouseButtonPress, p)
    send(g, QEvent.MouseMove, p + QPointF(1, 0))  # a tremor below the drag threshold
    send(g, QEvent.MouseButtonRelease, p + QPointF(1, 0))
    assert got == {"started": 0, "changing": 0, "edited": []}
    assert g.selected == 2  # but the knot is selected


def test_a_click_in_the_window_leaves_the_undo_stack_empty(window, qtbot):
    graph = window.editor_a.graph
    before = window.model.session
    qtbot.mouseClick(graph, Qt.LeftButton, pos=graph.knot_pos(3).toPoint())
    assert window.model.undo_stack.count() == 0
    assert not window.model.dragging and window.model.session is before


def test_the_axes_stay_still_during_a_drag_and_refit_after(editor):
    g = editor.graph
    y0 = g.yrange
    x0 = g.xrange
    top = g.to_px(0.0, y0[1]).y()
    start = g.knot_pos(5)
    ranges = []
    moves = [QPointF(0, -dy) for dy in range(5, int(start.y() - top) + 60, 5)]  # past the top
    drag(g, start, moves, during=lambda: ranges.append((g.xrange, g.yrange)))
    assert all(r == (x0, y0) for r in ranges)  # still during the drag
    y = editor.curve.y[5]
    assert y > y0[1]  # the knot left the old view ...
    assert g.yrange != y0 and g.yrange[0] < y < g.yrange[1]  # ... and the view refits


def test_a_small_edit_does_not_rescale_the_plot(editor):
    g = editor.graph
    y0 = g.yrange
    g.selected = 2
    g.setFocus()
    edited = []
    editor.curveEdited.connect(lambda c, t: edited.append(c))
    from PySide6.QtTest import QTest

    QTest.keyClick(g, Qt.Key_Up)
    editor.set_curve(edited[-1], R, g.samples)  # as the model sends it back
    assert g.yrange == y0


@pytest.mark.parametrize("size", [(300, 160), (420, 320), (800, 500)])
@pytest.mark.parametrize(
    "curve", [get_preset("generic").a0, Formula("-1200*x/1000 + 0.001"), Formula("0.25*x")]
)
def test_tick_labels_are_inside_the_widget_and_not_cut(qtbot, curve, size):
    ed = CurveEditor("a0", "x")
    qtbot.addWidget(ed)
    ed.set_curve(curve, R, np.empty(0))
    g = ed.graph
    g.resize(*size)
    fm = QFontMetricsF(g._small_font())
    labels = g.tick_labels()
    assert len(labels) >= 6
    inside = g.rect().toRectF()
    for rect, text in labels:
        assert inside.contains(rect), (text, rect, inside)
        assert rect.width() >= fm.horizontalAdvance(text) - 1e-9
    ys = sorted(
        rect.top() for rect, _ in labels[len(labels) // 2 :] if rect.right() < g._plot_rect().left()
    )
    assert all(b - a >= fm.height() - 1e-9 for a, b in zip(ys, ys[1:]))  # no overlap
    assert not g.grab().isNull()  # and it paints


def test_wheel_zooms_empty_drag_pans_and_reset_view_fits(editor):
    g = editor.graph
    x0 = g.xrange
    c = g.to_px(2.0, 0.5)
    e = QWheelEvent(
        c,
        g.mapToGlobal(c),
        QPoint(),
        QPoint(0, 120),
        Qt.NoButton,
        Qt.NoModifier,
        Qt.NoScrollPhase,
        False,
    )
    QApplication.sendEvent(g, e)
    assert g.xrange[1] - g.xrange[0] == pytest.approx(0.85 * (x0[1] - x0[0]))
    cx, cy = g.to_data(c)
    assert (cx, cy) == pytest.approx((2.0, 0.5), abs=1e-3)  # zoomed about the cursor
    empty = g.to_px(0.3, g.yrange[0] + 0.02 * (g.yrange[1] - g.yrange[0]))
    assert g.knot_at(empty) is None
    before = g.xrange
    got = recorder(editor)
    drag(g, empty, [QPointF(10, 0), QPointF(40, 0)])
    assert g.xrange[0] < before[0] and got["edited"] == []  # panned, no edit
    g.reset_view()
    assert g.xrange == (0.0, R) and g.auto_view


def test_the_kind_box_offers_shape_preserving_splines(editor):
    got = recorder(editor)
    editor.kind.setCurrentIndex(3)
    editor.kind.activated.emit(3)
    curve, text = got["edited"][-1]
    assert isinstance(curve, Spline) and curve.method == "pchip"
    assert curve.x == editor.curve.x and curve.y == editor.curve.y
    editor.set_curve(curve, R, editor.graph.samples)
    assert editor.kind.currentText() == "PCHIP spline"
    # a drag keeps the method
    drag(editor.graph, editor.graph.knot_pos(2), [QPointF(0, -10), QPointF(0, -20)])
    assert got["edited"][-1][0].method == "pchip"


def test_the_formula_field_shows_the_start_and_the_table_reads_cleanly(editor):
    p = get_preset("two-soliton")
    editor.set_curve(p.a0, R, np.empty(0))
    assert editor.formula.cursorPosition() == 0 and editor.formula.text() == p.a0.expression
    editor.set_curve(
        Spline((0.0, 0.1 + 0.2, 4.0), (1 / 3, -0.0, 4.555555555555555)), R, np.empty(0)
    )
    cells = [editor.table.item(k, c).text() for k in range(3) for c in range(2)]
    assert cells == ["0", "0.333333", "0.3", "0", "4", "4.55556"]


def test_the_baecklund_table_uses_the_same_number_format(qtbot):
    from kviewer.app.panels import BacklundPanel

    panel = BacklundPanel()
    qtbot.addWidget(panel)
    panel.show_chain(((1.0, 2 * np.arctan(np.exp(-4.0))), (0.1 + 0.2, -0.0)), 1)
    cells = [panel.table.item(k, c).text() for k in range(2) for c in range(2)]
    assert cells == ["1", "0.0366272", "0.3", "0"]


def test_a_zoomed_view_is_kept_over_edits_until_it_shows_nothing(editor):
    g = editor.graph
    c = g.to_px(2.0, 0.5)
    e = QWheelEvent(
        c, g.mapToGlobal(c), QPoint(), QPoint(0, 240), Qt.NoButton, Qt.NoModifier,
        Qt.NoScrollPhase, False,
    )  # fmt: skip
    QApplication.sendEvent(g, e)
    view = (g.xrange, g.yrange)
    a0 = editor.curve
    editor.set_curve(a0.with_knot(4, a0.x[4], a0.y[4] + 0.01), R, g.samples)
    assert (g.xrange, g.yrange) == view and not g.auto_view
    far = Spline(a0.x, tuple(y + 50 for y in a0.y))
    editor.set_curve(far, R, g.samples)
    assert g.auto_view and g.yrange[0] < min(far.y) and max(far.y) < g.yrange[1]
