"""The window on boxes around the origin (issue 10): the domain selector, the ranges, one n
or nx and ny, driven with the keyboard and the mouse as a person would, and what changes:
the net's shape and its origin vertex, the spline editors' intervals and knots, the undo
history, refusals with their reason, files."""

import json

import numpy as np
import pytest
from PySide6.QtCore import QPointF, Qt

from kviewer.app.feedback import invalid_reason, is_invalid
from kviewer.core.curves import Formula
from kviewer.core.grid import Box
from kviewer.core.net import sample_points
from kviewer.core.session import Session

from .conftest import open_file


def wait_current(qtbot, w):
    qtbot.waitUntil(w.is_current, timeout=60000)


def net_points(w):
    return np.array(w.scene.meshes["net"].points)


def type_into_spinbox(qtbot, box, text):
    box.setFocus()
    box.selectAll()
    qtbot.keyClicks(box, text)
    qtbot.keyClick(box, Qt.Key_Return)


def choose(qtbot, combo, text):
    """Open the combo box's list with a click, go to ``text`` with the arrow keys and
    press Enter (only that item is chosen)."""
    target = combo.findText(text)
    assert target >= 0
    qtbot.mouseClick(combo, Qt.LeftButton)
    view = combo.view()
    qtbot.waitUntil(view.isVisible, timeout=5000)
    while view.currentIndex().row() != target:
        down = view.currentIndex().row() < target
        qtbot.keyClick(view, Qt.Key_Down if down else Qt.Key_Up)
    qtbot.keyClick(view, Qt.Key_Return)
    qtbot.waitUntil(lambda: not view.isVisible(), timeout=5000)


def origin_vertex(frame):
    g = frame.grid
    return g.i0, g.j0


# --- the symmetric square ---------------------------------------------------------------
def test_the_symmetric_square_puts_the_origin_in_the_middle(window, qtbot):
    c, s0 = window.controls, window.model.session
    assert c.domain.currentText() == "[0, r]^2" and not c.x_row.isVisible()
    choose(qtbot, c.domain, "[-r, r]^2")
    assert window.model.session.box == Box(-4.0, 4.0, -4.0, 4.0)  # the r shown, around 0
    type_into_spinbox(qtbot, c.r, "2")
    wait_current(qtbot, window)
    s = window.model.session
    n = s0.n
    assert s.box == Box(-2.0, 2.0, -2.0, 2.0) and s.n == n
    F = window.net_frame.F
    assert F.shape == (n + 1, n + 1, 3)
    assert origin_vertex(window.net_frame) == (n // 2, n // 2)
    assert np.abs(F[n // 2, n // 2]).max() == 0.0  # F = 0 at the origin
    assert np.abs(F[0, 0]).max() > 0.5  # and the corner (-2, -2) is far from it
    # the editors span [-2, 2]; their dots are the net's samples
    for ed, t in zip((window.editor_a, window.editor_b), sample_points(s.grid, s.sampling)):
        assert ed.graph.interval == (-2.0, 2.0) and ed.graph.xrange == (-2.0, 2.0)
        np.testing.assert_array_equal(ed.graph.samples, t)
        assert t.min() < 0 < t.max()
    # the knots beyond x = 2 went with the edit that moved the range; the rest stayed,
    # and the side x < 0 has the mirror images of the knots (issue 15)
    assert max(s.a0.x) == 2.0 and min(s.a0.x) == -2.0
    old = dict(zip(s0.a0.x, s0.a0.y))
    assert all(old[x] == y for x, y in zip(s.a0.x, s.a0.y) if x >= 0)
    assert all(old[-x] == y for x, y in zip(s.a0.x, s.a0.y) if x < 0)
    assert window.model.undo_stack.count() == 2  # the kind, then r: one edit each
    assert c.eps.text() == f"eps = {4 / n:.4g}" and c.k.text() == "k = 5"
    # a double-click left of the origin, between two knots, adds a knot there
    g = window.editor_a.graph
    y = float(s.a0(np.array([-1.25]))[0])
    qtbot.mouseDClick(g.viewport(), Qt.LeftButton, pos=g.to_px(-1.25, y).toPoint())
    a0 = window.model.session.a0
    added = sorted(set(a0.x) - set(s.a0.x))
    assert len(a0.x) == len(s.a0.x) + 1 and added == [pytest.approx(-1.25, abs=0.03)]


def test_the_symmetric_square_mirrors_the_splines_instead_of_extrapolating_them(window, qtbot):
    """Issue 15: [-r, r]^2 from [0, r]^2 extrapolated the cubic splines beyond their knots
    (far outside the values drawn); now each gets knots on the new side, the mirror image
    of its own, the old knots stay, and the status bar says so in one line."""
    c, s0 = window.controls, window.model.session
    choose(qtbot, c.domain, "[-r, r]^2")
    s = window.model.session
    assert s.box == Box(-4.0, 4.0, -4.0, 4.0)
    t = np.linspace(-4.0, 4.0, 1601)
    for name, editor in (("a0", window.editor_a), ("b0", window.editor_b)):
        old, new = getattr(s0, name), getattr(s, name)
        assert (new.x[0], new.x[-1]) == (-4.0, 4.0)  # the knots cover the new interval
        assert set(zip(old.x, old.y)) <= set(zip(new.x, new.y))  # the old ones unchanged
        lo, hi = min(old.y), max(old.y)
        slack = 0.01 * (hi - lo)
        assert lo - slack <= new(t).min() and new(t).max() <= hi + slack
        assert np.ptp(old(t)) > 2 * (hi - lo)  # what it was: extrapolated far beyond
        assert editor.graph.curve == new  # the editor shows the knots on [-4, 0]
    message = window.statusBar().currentMessage()
    assert "a0 on [-4, 0]" in message and "b0 on [-4, 0]" in message and "mirrored" in message
    assert "\n" not in message
    window.undo_action.trigger()  # one edit: the domain and both curves
    assert window.model.session == s0


def test_a_formula_keeps_its_own_values_on_the_symmetric_square(window, qtbot):
    ed = window.editor_a
    ed.kind.setCurrentIndex(1)
    ed.kind.activated.emit(1)
    ed.formula.setText("1 + 0.3*sin(x)")
    qtbot.keyClick(ed.formula, Qt.Key_Return)
    s0 = window.model.session
    choose(qtbot, window.controls.domain, "[-r, r]^2")
    s = window.model.session
    assert s.box == Box(-4.0, 4.0, -4.0, 4.0)
    assert s.a0 == Formula("1 + 0.3*sin(x)")  # its own values, no knots to add
    assert s.b0.x[0] == -4.0 and set(s0.b0.x) <= set(s.b0.x)
    message = window.statusBar().currentMessage()
    assert "b0 on [-4, 0]" in message and "a0" not in message


# --- a box, nx != ny, undo ------------------------------------------------------------------
def test_a_box_with_its_own_nx_and_ny_and_undo_back_to_the_square(window, qtbot):
    c, s0 = window.controls, window.model.session
    points0 = net_points(window)
    choose(qtbot, c.domain, "box")
    assert window.model.session == s0  # choosing "box" shows the ends; it changes nothing
    assert c.x_row.isVisible() and c.y_row.isVisible() and not c.r.isVisible()
    assert (c.x0.value(), c.x1.value(), c.y0.value(), c.y1.value()) == (0, 4, 0, 4)
    type_into_spinbox(qtbot, c.x0, "-1")
    # [-1, 4] with 128 cells misses the origin: the nearest n that keeps it is chosen
    assert window.model.session.box == Box(-1.0, 4.0, 0.0, 4.0)
    assert window.model.session.n == 130
    assert window.statusBar().currentMessage() == (
        "n = 130 (not 128): the origin stays a vertex; "
        "new knots for a0 on [-1, 0]: mirrored at the ends, not extrapolated"
    )
    type_into_spinbox(qtbot, c.x1, "3")
    type_into_spinbox(qtbot, c.y0, "-2")
    type_into_spinbox(qtbot, c.y1, "2")
    assert c.domain.currentText() == "box"  # the four fields stay while they are typed
    c.same_n.click()
    assert c.ny.isVisible() and c.n_row.isVisible()
    type_into_spinbox(qtbot, c.ny, "64")
    wait_current(qtbot, window)
    s = window.model.session
    nx = s.cells[0]
    assert s.box == Box(-1.0, 3.0, -2.0, 2.0) and s.cells == (nx, 64) and nx != 64
    assert nx % 4 == 0  # x0 / eps_x = -nx / 4 is whole
    f = window.net_frame
    assert f.F.shape == (nx + 1, 65, 3)
    i0, j0 = origin_vertex(f)
    assert (i0, j0) == (nx // 4, 32)
    assert np.abs(f.F[i0, j0]).max() == 0.0
    assert f"n = {nx} x 64" in window.status_grid.text()
    assert f"eps_x = {4 / nx:.4g}, eps_y = 0.0625" in window.status_grid.text()
    assert c.eps.text() == f"eps_x = {4 / nx:.4g}, eps_y = 0.0625" and c.k.text() == "k = -"
    assert window.editor_a.graph.interval == (-1.0, 3.0)
    assert window.editor_b.graph.interval == (-2.0, 2.0)
    assert max(s.a0.x) <= 3.0 and max(s.b0.x) <= 2.0
    assert window.model.undo_stack.count() == 5  # x0, x1, y0, y1, ny
    # undo, all the way: the square again, its net, its controls
    while window.model.undo_stack.canUndo():
        window.undo_action.trigger()
    assert window.model.session == s0
    wait_current(qtbot, window)
    np.testing.assert_array_equal(net_points(window), points0)
    assert c.domain.currentText() == "[0, r]^2" and c.r.isVisible() and not c.x_row.isVisible()
    assert c.same_n.isChecked() and not c.ny.isVisible() and c.n.value() == s0.n
    assert window.editor_a.graph.interval == (0.0, 4.0)


def test_the_same_n_toggle_makes_one_n_again(window, qtbot):
    c = window.controls
    c.same_n.click()
    assert window.model.session.n == 128  # unticking alone changes nothing
    type_into_spinbox(qtbot, c.ny, "64")
    assert window.model.session.n == (128, 64)
    c.same_n.click()
    assert window.model.session.n == 128 and not c.ny.isVisible()
    wait_current(qtbot, window)
    assert window.net_frame.F.shape == (129, 129, 3)


# --- refusals --------------------------------------------------------------------------------
def test_a_bad_range_is_refused_with_its_reason_and_nothing_changes(window, qtbot):
    c, s0 = window.controls, window.model.session
    points = net_points(window)
    choose(qtbot, c.domain, "box")
    for box, text, reason in (
        (c.x0, "0.5", "the x-interval [0.5, 4] must contain 0"),
        (c.x1, "-1", "the x-interval [0, -1] is empty or reversed"),
        (c.y1, "-3", "the y-interval [0, -3] is empty or reversed"),
    ):
        type_into_spinbox(qtbot, box, text)
        assert window.model.session == s0
        assert is_invalid(box) and invalid_reason(box).startswith(reason)
        assert window.status_message.text().startswith(reason)
        assert box.value() == getattr(
            s0.box, next(k for k in "x0 x1 y0 y1".split() if getattr(c, k) is box)
        )
    assert window.model.undo_stack.count() == 0
    qtbot.wait(200)
    assert window.is_current()
    np.testing.assert_array_equal(net_points(window), points)
    # the next good edit clears the mark and the message
    type_into_spinbox(qtbot, c.x0, "-2")
    assert window.model.session.box == Box(-2.0, 4.0, 0.0, 4.0)
    assert not is_invalid(c.y1) and window.status_message.text() == ""


def test_cells_that_leave_the_origin_off_the_lattice_are_refused(window, qtbot):
    c = window.controls
    choose(qtbot, c.domain, "[-r, r]^2")
    s0 = window.model.session
    wait_current(qtbot, window)
    points = net_points(window)
    type_into_spinbox(qtbot, c.n, "127")  # [-4, 4] in 127 cells: 0 is no vertex
    assert window.model.session == s0 and c.n.value() == 128
    assert is_invalid(c.n) and "origin is not a vertex" in invalid_reason(c.n)
    assert "origin is not a vertex" in window.status_message.text()
    np.testing.assert_array_equal(net_points(window), points)


def test_a_range_the_curve_cannot_take_is_refused_with_the_curves_reason(window, qtbot):
    c, ed = window.controls, window.editor_a
    ed.kind.setCurrentIndex(1)
    ed.kind.activated.emit(1)
    ed.formula.setText("1 + sqrt(x)")
    qtbot.keyClick(ed.formula, Qt.Key_Return)
    s0 = window.model.session
    assert s0.a0 == Formula("1 + sqrt(x)")
    choose(qtbot, c.domain, "[-r, r]^2")
    assert window.model.session == s0 and c.domain.currentText() == "[0, r]^2"
    assert is_invalid(c.domain) and "a0" in invalid_reason(c.domain)


# --- files ---------------------------------------------------------------------------------
def test_a_box_saved_and_opened_again_is_the_same_session(window, qtbot, tmp_path):
    c = window.controls
    choose(qtbot, c.domain, "box")
    type_into_spinbox(qtbot, c.x0, "-1")
    type_into_spinbox(qtbot, c.x1, "3")
    c.same_n.click()
    type_into_spinbox(qtbot, c.ny, "96")
    s = window.model.session
    assert s.box == Box(-1.0, 3.0, 0.0, 4.0) and s.n == (132, 96)
    path = tmp_path / "box.json"
    assert window.save_as(str(path))
    assert json.loads(path.read_text())["version"] == 2
    window.load_preset("amsler")
    wait_current(qtbot, window)
    assert open_file(qtbot, window, path)
    assert window.model.session == s
    wait_current(qtbot, window)
    assert window.net_frame.F.shape == (133, 97, 3)
    assert c.domain.currentText() == "box"
    assert (c.x0.value(), c.x1.value(), c.n.value(), c.ny.value()) == (-1, 3, 132, 96)
    assert window.editor_a.graph.interval == (-1.0, 3.0)


def test_a_version_1_file_still_opens(window, qtbot, tmp_path):
    d = Session.from_preset("generic").to_dict()
    d.update(version=1, r=3.0, n=96)
    d["a0"]["x"] = [x * 0.75 for x in d["a0"]["x"]]
    d["b0"]["x"] = [x * 0.75 for x in d["b0"]["x"]]
    path = tmp_path / "v1.json"
    path.write_text(json.dumps(d))
    assert open_file(qtbot, window, path)
    s = window.model.session
    assert s.r == 3.0 and s.n == 96 and s.box == Box(0.0, 3.0, 0.0, 3.0)
    wait_current(qtbot, window)
    assert window.net_frame.F.shape == (97, 97, 3)
    c = window.controls
    assert c.domain.currentText() == "[0, r]^2" and c.r.value() == 3.0 and c.n.value() == 96
    assert c.k.text() == "k = 5"
    assert window.editor_b.graph.interval == (0.0, 3.0)


def test_the_drag_preview_on_a_box_keeps_the_origin_a_vertex(window, qtbot):
    window.model.apply("box", r=((-1.0, 3.0), (-2.0, 2.0)), n=(256, 512))
    wait_current(qtbot, window)
    g = window.editor_a.graph
    k = 3
    start = g.knot_pos(k)
    qtbot.mousePress(g.viewport(), Qt.LeftButton, pos=start.toPoint())
    for dy in (4, 8, 12):
        qtbot.mouseMove(g.viewport(), (start + QPointF(0, -dy)).toPoint())
    qtbot.waitUntil(lambda: window.net_frame.key.n != (256, 512), timeout=60000)
    f = window.net_frame
    i0, j0 = origin_vertex(f)
    assert np.abs(f.F[i0, j0]).max() == 0.0 and f.grid.nx <= 128 and f.grid.ny <= 128
    qtbot.mouseRelease(g.viewport(), Qt.LeftButton, pos=(start + QPointF(0, -12)).toPoint())
    wait_current(qtbot, window)
    assert window.net_frame.key.n == (256, 512)


# --- animations on a box ------------------------------------------------------------------
def box_window(make_window, r, n):
    return make_window(Session.from_preset("generic").replace(r=r, n=n))


def test_the_convergence_animation_on_a_box_keeps_eps_x_eps_y_and_the_origin(make_window, qtbot):
    w = box_window(make_window, ((-1.0, 3.0), (-1.0, 1.0)), (64, 32))
    w.animation.set_kind("convergence")
    w.animation.k1.setValue(3)
    w.animation.k2.setValue(4)
    qtbot.mouseClick(w.animation.play, Qt.LeftButton)
    seen = set()

    def frame_seen():
        f = w.net_frame
        if f is not None and f.key.n in ((32, 16), (64, 32)):
            i0, j0 = origin_vertex(f)
            assert f.F.shape == (f.grid.nx + 1, f.grid.ny + 1, 3)
            assert f.grid.eps == (2.0 ** -np.log2(f.grid.nx / 4),) * 2
            assert np.abs(f.F[i0, j0]).max() == 0.0
            seen.add(f.key.n)
        return len(seen) == 2

    qtbot.waitUntil(frame_seen, timeout=30000)
    w.play_action.trigger()
    qtbot.waitUntil(w.is_current, timeout=20000)
    shown = w.net_frame.key.n
    assert f"animation frame: n = {shown[0]} x {shown[1]}" in w.status_grid.text()
    w.keep_frame_action.trigger()  # one undoable edit: the frame's nx and ny
    assert w.model.session.n == shown and w.controls.ny.value() == shown[1]


def test_the_convergence_study_dialog_on_a_box(make_window, qtbot):
    w = box_window(make_window, ((-2.0, 2.0), (-1.0, 1.0)), 64)
    w.animation.k1.setValue(2)
    w.animation.k2.setValue(5)
    dlg = w.open_convergence_study()
    qtbot.waitUntil(lambda: dlg.result is not None, timeout=60000)
    assert dlg.result.box == Box(-2.0, 2.0, -1.0, 1.0)
    assert 1.8 < dlg.result.slope_smooth < 2.2  # midpoint sampling: second order
    dlg.close()


def test_the_large_solve_question_counts_nx_times_ny_vertices(window, qtbot, monkeypatch):
    questions = []
    monkeypatch.setattr(
        window.prompter, "ask", lambda kind, text, start="": questions.append(text) or False
    )
    c = window.controls
    c.same_n.click()
    type_into_spinbox(qtbot, c.n, "8192")  # 8193 x 129 vertices: a quick solve, not asked
    assert not questions and window.model.session.n == (8192, 128)
    wait_current(qtbot, window)
    type_into_spinbox(qtbot, c.ny, "6144")  # 50 million vertices: asked first
    assert questions and "8192 x 6144 cells" in questions[0] and "GiB" in questions[0]
    assert window.model.session.n == (8192, 128) and c.ny.value() == 128  # declined
    assert not window.controller.running_jobs()


def test_the_k_box_on_a_box_sets_eps_along_both_axes(make_window, qtbot):
    w = box_window(make_window, ((-1.0, 3.0), (-1.0, 1.0)), (64, 32))
    c = w.controls
    assert c.k.text() == "k = 4" and c.eps.text() == "eps = 0.0625"  # eps_x = eps_y
    assert not c.same_n.isChecked() and c.ny.isVisible()
    c.k.setFocus()
    qtbot.keyClick(c.k, Qt.Key_Up)
    assert w.model.session.n == (128, 64) and c.k.text() == "k = 5"
    type_into_spinbox(qtbot, c.ny, "48")  # eps_y = 1/24: no k to claim
    assert w.model.session.n == (128, 48) and c.k.text() == "k = -"
    assert c.eps.text() == "eps_x = 0.03125, eps_y = 0.04167"
    wait_current(qtbot, w)
    assert w.net_frame.F.shape == (129, 49, 3)


def test_enter_on_a_range_shown_rounded_changes_nothing(make_window, qtbot):
    w = make_window(Session.from_preset("amsler").replace(r=((-3.14159, 3.14159),) * 2, n=128))
    c = w.controls
    assert c.domain.currentText() == "[-r, r]^2" and c.r.value() == 3.142
    c.r.setFocus()
    qtbot.keyClick(c.r, Qt.Key_Return)  # Enter on the value shown
    choose(qtbot, c.domain, "box")
    c.x1.setFocus()
    qtbot.keyClick(c.x1, Qt.Key_Tab)  # leaving the field
    assert w.model.session.box.x1 == 3.14159 and w.model.undo_stack.count() == 0
