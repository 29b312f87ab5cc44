"""The curve editor as a person uses it: knots dragged by the mouse keep their offset to
the cursor, a vertical drag keeps x, a click is no edit, the axes stay still during a
drag, labels are not clipped, wheel zoom and pan, the spline kinds, the formula text."""

import numpy as np
import pytest
from PySide6.QtCore import QEvent, QPoint, QPointF, Qt, QTimer
from PySide6.QtGui import QContextMenuEvent, QFontMetricsF, QMouseEvent, QPalette, QWheelEvent
from PySide6.QtWidgets import QApplication

from kviewer.app.curve_editor import CurveEditor, CurveGraph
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
    """A mouse event at ``pos`` on the graph's viewport (the widget the mouse is over)."""
    button = Qt.NoButton if kind == QEvent.MouseMove else buttons
    if kind == QEvent.MouseButtonRelease:
        buttons = Qt.NoButton
    p = QPointF(pos)
    surface = graph.viewport()
    e = QMouseEvent(kind, p, surface.mapToGlobal(p), button, buttons, mods)
    QApplication.sendEvent(surface, e)


def wheel(graph, pos, notches=1):
    p = QPointF(pos)
    surface = graph.viewport()
    e = QWheelEvent(
        p, surface.mapToGlobal(p), QPoint(), QPoint(0, 120 * notches), Qt.NoButton,
        Qt.NoModifier, Qt.NoScrollPhase, False,
    )  # fmt: skip
    QApplication.sendEvent(surface, e)


def drag(graph, start, moves, mods=Qt.NoModifier, during=None):
    """Press at ``start``, move through the offsets ``moves``, release at the last."""
    send(graph, QEvent.MouseButtonPress, start)
    for d in moves:
        send(graph, QEvent.MouseMove, start + d, mods=mods)
        if during is not None:
            during()
    send(graph, QEvent.MouseButtonRelease, start + moves[-1], mods=mods)


def choose_from_menu(graph, pos, text):
    """Right-click at ``pos`` and choose ``text`` in the menu that opens; the menu's texts."""
    offered = []

    def choose():
        menu = QApplication.activePopupWidget()
        offered.extend(a.text() for a in menu.actions())
        for a in menu.actions():
            if a.text() == text:
                a.trigger()
        menu.close()

    QTimer.singleShot(50, choose)
    surface = graph.viewport()
    p = QPointF(pos).toPoint()
    send(graph, QEvent.MouseButtonPress, pos, buttons=Qt.RightButton)
    QApplication.sendEvent(
        surface, QContextMenuEvent(QContextMenuEvent.Mouse, p, surface.mapToGlobal(p))
    )
    send(graph, QEvent.MouseButtonRelease, pos, buttons=Qt.RightButton)
    return offered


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
    qtbot.mouseClick(graph.viewport(), Qt.LeftButton, pos=graph.knot_pos(3).toPoint())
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
    g = CurveGraph("a0(x)")
    qtbot.addWidget(g)
    g.set_curve(curve, R, np.empty(0))
    g.resize(*size)
    g.show()
    qtbot.waitExposed(g)
    qtbot.wait(20)  # the plot's layout settles (axes take the width their labels need)
    fm = QFontMetricsF(g.getPlotItem().getAxis("left").style["tickFont"])
    labels = g.tick_labels()  # where pyqtgraph's axes draw each label's text
    assert len(labels) >= 6
    inside = g.viewport().rect().toRectF()
    for rect, text in labels:
        assert inside.contains(rect), (text, rect, inside)
        assert rect.width() >= fm.horizontalAdvance(text) - 1e-9
    xs = [float(text) for rect, text in labels if rect.top() > g.plot_rect().bottom()]
    assert min(xs) == 0.0 and max(xs) == R  # the ends of the interval are labelled
    ys = sorted(rect.top() for rect, _ in labels if rect.right() < g.plot_rect().left())
    assert len(ys) >= 2
    assert all(b - a >= fm.height() - 1e-9 for a, b in zip(ys, ys[1:]))  # no overlap
    assert not g.grab().isNull()  # and it paints


def test_wheel_zooms_empty_drag_pans_and_reset_view_fits(editor):
    g = editor.graph
    x0 = g.xrange
    c = g.to_px(2.0, 0.5)
    wheel(g, c)
    assert g.xrange[1] - g.xrange[0] == pytest.approx(0.85 * (x0[1] - x0[0]))
    cx, cy = g.to_data(c)
    assert (cx, cy) == pytest.approx((2.0, 0.5), abs=1e-3)  # zoomed about the cursor
    empty = g.to_px(0.3, g.yrange[0] + 0.02 * (g.yrange[1] - g.yrange[0]))
    assert g.knot_at(empty) is None
    before = g.xrange
    got = recorder(editor)
    drag(g, empty, [QPointF(10, 0), QPointF(40, 0)])
    assert g.xrange[0] < before[0] and got["edited"] == []  # panned, no edit
    assert not g.auto_view
    assert choose_from_menu(g, empty, "Reset view") == ["Reset view"]  # no knot there
    assert g.xrange == (0.0, R) and g.auto_view


def test_the_wheel_over_an_axis_zooms_along_that_axis_alone(editor):
    g = editor.graph
    x0, y0 = g.xrange, g.yrange
    left = g.plot_rect().left()
    wheel(g, QPointF(left - 12, g.plot_rect().center().y()))  # over the y labels
    assert g.xrange == x0
    assert g.yrange[1] - g.yrange[0] == pytest.approx(0.85 * (y0[1] - y0[0]))


def test_the_wheel_does_not_zoom_during_a_drag(editor):
    g = editor.graph
    got = recorder(editor)
    view = (g.xrange, g.yrange)
    start = g.knot_pos(3)
    send(g, QEvent.MouseButtonPress, start)
    send(g, QEvent.MouseMove, start + QPointF(0, -10))
    wheel(g, start + QPointF(0, -10), notches=3)
    assert (g.xrange, g.yrange) == view
    send(g, QEvent.MouseMove, start + QPointF(0, -20))
    assert g.knot_pos(3).y() == pytest.approx(start.y() - 20, abs=0.01)  # still in hand
    send(g, QEvent.MouseButtonRelease, start + QPointF(0, -20))
    assert got["started"] == 1 and [t for _, t in got["edited"]] == ["Move knot"]


def test_a_double_click_adds_a_knot_there_but_not_on_a_knot(editor, qtbot):
    g = editor.graph
    got = recorder(editor)
    a0 = editor.curve
    qtbot.mouseDClick(g.viewport(), Qt.LeftButton, pos=g.knot_pos(3).toPoint())
    assert got["edited"] == []
    y = float(a0(np.array([1.25]))[0]) + 0.1
    qtbot.mouseDClick(g.viewport(), Qt.LeftButton, pos=g.to_px(1.25, y).toPoint())
    ((curve, text),) = got["edited"]
    assert text == "Add knot" and len(curve.x) == len(a0.x) + 1
    k = g.selected
    assert (curve.x[k], curve.y[k]) == pytest.approx((1.25, y), abs=0.02)  # under the cursor
    assert curve.x[k - 1] < 1.25 < curve.x[k + 1]


def test_right_click_and_the_delete_key_remove_a_knot(editor, qtbot):
    g = editor.graph
    got = recorder(editor)
    a0 = editor.curve
    offered = choose_from_menu(g, g.knot_pos(2), "Delete knot")
    assert offered == ["Delete knot", "Reset view"]
    curve, text = got["edited"][-1]
    assert text == "Delete knot" and curve.x == a0.x[:2] + a0.x[3:]
    editor.set_curve(a0, R, g.samples)
    qtbot.mouseClick(g.viewport(), Qt.LeftButton, pos=g.knot_pos(4).toPoint())  # selects
    qtbot.keyClick(g, Qt.Key_Delete)
    curve, text = got["edited"][-1]
    assert text == "Delete knot" and curve.x == a0.x[:4] + a0.x[5:]


def test_the_plot_is_light_and_shows_the_curve_on_its_interval_with_whole_end_knots(editor):
    g = editor.graph
    image = g.grab().toImage()
    window = editor.palette().color(QPalette.Window)
    assert image.pixelColor(1, 1) == window  # the app's background around the plot, not black
    r = g.plot_rect()
    empty = g.to_px(0.3, g.yrange[0] + 0.03 * (g.yrange[1] - g.yrange[0])).toPoint()
    assert image.pixelColor(empty).lightness() > 235  # the plot area is white
    # the knots at the ends of [0, R] sit on the plot's edges and are drawn whole: their
    # rims outside the plot area are there, in the curve's ink
    for k, side in ((0, -1), (-1, 1)):
        c = g.knot_pos(k)
        assert abs(c.x() - (r.left() if side < 0 else r.right())) < 1
        rim = [image.pixelColor(round(c.x() + side * d), round(c.y())) for d in (4, 5, 6)]
        assert min(p.lightness() for p in rim) < 120, rim
    # the curve is drawn on its interval only, also when the view shows more
    drag(g, g.to_px(1.0, g.yrange[0] + 0.03 * (g.yrange[1] - g.yrange[0])), [QPointF(60, 0)])
    x, _ = g.line.getData()
    assert g.xrange[0] < 0 and x.min() == 0.0 and x.max() <= R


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
    wheel(g, g.to_px(2.0, 0.5), notches=2)
    view = (g.xrange, g.yrange)
    a0 = editor.curve
    editor.set_curve(a0.with_knot(4, a0.x[4], a0.y[4] + 0.01), R, g.samples)
    assert (g.xrange, g.yrange) == view and not g.auto_view
    far = Spline(a0.x, tuple(y + 50 for y in a0.y))
    editor.set_curve(far, R, g.samples)
    assert g.auto_view and g.yrange[0] < min(far.y) and max(far.y) < g.yrange[1]


def test_samples_denser_than_pixels_are_dotted_not_a_band(editor):
    """At n = 4096 the 4097 sample dots covered the curve as a thick bright band (a
    usability trial; at n = 128 a thin dark line with red dots): the editor shows at most
    one dot every 6 pixels, every k-th sample, on the curve."""
    g = editor.graph
    a0 = get_preset("generic").a0
    width = g.box.width()
    for n in (32, 4096):
        t = np.linspace(0, R, n + 1)
        editor.set_curve(a0, R, t)
        x, y = g.dots.getData()
        np.testing.assert_allclose(y, a0(x))
        if n == 32:  # sparse samples: every one
            np.testing.assert_array_equal(x, t)
        else:  # every k-th, a dot every 6 px or more
            k = round((x[1] - x[0]) / (t[1] - t[0]))
            assert 1 < k and len(x) <= width / 6 + 1
            np.testing.assert_array_equal(x, t[::k])


def test_a_dragged_knot_lands_on_round_decimals_within_a_pixel(editor):
    """A dragged knot read 0.528708 in its table beside the presets' 0.4821 (a
    usability trial): it lands on the decimals that resolve a tenth of a pixel."""
    g = editor.graph
    got = recorder(editor)
    start = g.knot_pos(3)
    drag(g, start, [QPointF(3, -7), QPointF(7, -23)])
    curve = got["edited"][-1][0]
    px, py = g.box.viewPixelSize()
    for v, pixel in ((curve.x[3], px), (curve.y[3], py)):
        digits = len(repr(v).split(".")[1]) if "." in repr(v) else 0
        assert 10.0**-digits >= pixel / 100, (v, pixel)  # no finer than a tenth of a pixel
    editor.set_curve(curve, R, g.samples)
    assert abs(g.knot_pos(3).y() - (start.y() - 23)) <= 1.0  # still under the cursor
    assert abs(g.knot_pos(3).x() - (start.x() + 7)) <= 1.0
    assert editor.table.item(3, 1).text() == repr(curve.y[3])
