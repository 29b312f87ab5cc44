"""Every rejected input is treated one way: the field is marked, the reason is shown in the
window, the value goes back to the last good one (the one the surface uses), and the next
good edit clears the mark and the message. Driven with keys and typing, as a person would."""

import time

import numpy as np
import pytest
from PySide6.QtCore import Qt
from PySide6.QtWidgets import QLineEdit

from kviewer.app.feedback import is_invalid
from kviewer.core.curves import Formula


def net_points(w):
    return np.array(w.scene.meshes["net"].points)


def wait_current(qtbot, w):
    qtbot.waitUntil(w.is_current, timeout=60000)


def activate(qtbot, w):
    w.activateWindow()
    qtbot.waitUntil(w.isActiveWindow, timeout=5000)


def type_into_cell(qtbot, table, row, col, text):
    """Double-click-like editing: open the cell's editor, replace its text, press Enter."""
    table.setCurrentCell(row, col)
    table.editItem(table.item(row, col))
    editor = table.viewport().findChild(QLineEdit)
    assert editor is not None
    editor.selectAll()
    qtbot.keyClicks(editor, text)
    qtbot.keyClick(editor, Qt.Key_Return)
    qtbot.waitUntil(lambda: table.viewport().findChild(QLineEdit) is None, timeout=2000)


def type_into_spinbox(qtbot, box, text):
    box.setFocus()
    box.selectAll()
    qtbot.keyClicks(box, text)
    qtbot.keyClick(box, Qt.Key_Return)


def no_nan_warnings(qtlog):
    return [r.message for r in qtlog.records if "nan" in r.message.lower()]


# --- case 3: redo on both shortcuts ------------------------------------------------------
def test_undo_and_redo_with_the_keyboard(window, qtbot, qtlog):
    activate(qtbot, window)
    s0 = window.model.session
    window.controls.show_axes.click()
    s1 = window.model.session
    assert s1 != s0
    for redo in ((Qt.Key_Z, Qt.ControlModifier | Qt.ShiftModifier), (Qt.Key_Y, Qt.ControlModifier)):
        qtbot.keyClick(window, Qt.Key_Z, Qt.ControlModifier)
        assert window.model.session == s0
        qtbot.keyClick(window, *redo)
        assert window.model.session == s1, f"redo on {redo} did nothing"
    assert not [r for r in qtlog.records if "Ambiguous" in r.message]


# --- case 6: the Baecklund table ------------------------------------------------------------
@pytest.mark.parametrize(
    "typed, reason",
    [
        ("100", "eps*alpha/2"),
        ("0", "must be positive"),
        ("-1", "must be positive"),
        ("nan", "finite"),
        ("abc", "must be a number"),
    ],
)
def test_a_refused_alpha_reverts_is_marked_and_says_why(window, qtbot, typed, reason):
    qtbot.mouseClick(window.backlund.add, Qt.LeftButton)
    wait_current(qtbot, window)
    good = window.model.session
    ((alpha, _),) = good.chain
    points = net_points(window)
    table = window.backlund.table
    type_into_cell(qtbot, table, 0, 0, typed)
    item = table.item(0, 0)
    assert item.text() == f"{alpha:.6g}"  # the value the surface uses
    assert window.model.session == good
    np.testing.assert_array_equal(net_points(window), points)
    assert reason in window.status_message.text()
    assert is_invalid(item) and reason in item.toolTip()
    # the next good edit clears the mark and the message
    type_into_cell(qtbot, table, 0, 0, "1.5")
    assert window.model.session.chain[0][0] == 1.5
    assert not is_invalid(table.item(0, 0))
    assert window.status_message.text() == ""
    wait_current(qtbot, window)


# --- case 7: the knot table -----------------------------------------------------------------
def test_a_knot_out_of_order_reverts_is_marked_and_says_why(window, qtbot):
    ed = window.editor_a
    a0 = window.model.session.a0
    x_next = a0.x[3]
    type_into_cell(qtbot, ed.table, 2, 0, f"{x_next + 0.1:g}")
    item = ed.table.item(2, 0)
    assert item.text() == f"{a0.x[2]:.6g}"
    assert window.model.session.a0 == a0
    msg = window.status_message.text()
    assert "knot abscissae must be strictly increasing" in msg
    assert is_invalid(item) and "strictly increasing" in item.toolTip()
    type_into_cell(qtbot, ed.table, 2, 1, "0.8")  # a good edit, in another cell
    assert window.model.session.a0.y[2] == 0.8
    assert not is_invalid(ed.table.item(2, 0))
    assert window.status_message.text() == ""


@pytest.mark.parametrize("coord", ["x", "y"])
def test_a_knot_of_1e308_reverts_is_marked_and_says_why_not_on_stderr(window, qtbot, capfd, coord):
    """Issue 15: 1e308 stayed in the cell, the surface kept the old value, and only
    stderr showed the ValueError (the spline through such a knot overflows)."""
    ed = window.editor_a
    a0 = window.model.session.a0
    row, col = (len(a0.x) - 1, 0) if coord == "x" else (2, 1)
    wait_current(qtbot, window)
    points = net_points(window)
    capfd.readouterr()
    type_into_cell(qtbot, ed.table, row, col, "1e308")
    item = ed.table.item(row, col)
    assert item.text() == f"{(a0.x, a0.y)[col][row]:.6g}"  # the value the surface uses
    assert window.model.session.a0 == a0
    np.testing.assert_array_equal(net_points(window), points)
    msg = window.status_message.text()
    assert msg.startswith(f"a0: knot {row + 1}:") and "not finite" in msg
    assert is_invalid(item) and item.toolTip() == msg
    assert "Error" not in capfd.readouterr().err
    type_into_cell(qtbot, ed.table, row, col, "0.5" if coord == "y" else "4.5")
    assert not is_invalid(ed.table.item(row, col)) and window.status_message.text() == ""


# --- cases 1 and 2: the formula field -------------------------------------------------------
BAD_FORMULAS = [
    "9**9**9",
    "10**400",
    "(-8)**(1/3)",
    "+".join(["x"] * 200_000),
    "1/(x-2)",
    "sqrt(-1-x)",
]


@pytest.mark.parametrize("bad", BAD_FORMULAS, ids=lambda t: t[:12])
def test_a_bad_formula_is_refused_quickly_marked_and_the_surface_stays(window, qtbot, qtlog, bad):
    ed = window.editor_a
    ed.kind.setCurrentIndex(1)  # the kind box: Formula
    ed.kind.activated.emit(1)
    good_text = "0.5 + 0.3*sin(2*x)"
    ed.formula.setText(good_text)
    qtbot.keyClick(ed.formula, Qt.Key_Return)
    wait_current(qtbot, window)
    good = window.model.session
    assert good.a0 == Formula(good_text)
    points, readout = net_points(window), window.status_error_dist.text()
    assert "..." not in readout

    ed.formula.setText(bad)  # pasted
    t0 = time.perf_counter()
    qtbot.keyClick(ed.formula, Qt.Key_Return)
    elapsed = time.perf_counter() - t0
    assert elapsed < 0.25, f"the GUI thread was busy {elapsed * 1e3:.0f} ms"  # aim: 50 ms
    assert window.model.session == good
    assert is_invalid(ed.formula) and ed.formula.toolTip().startswith("a0:")
    assert window.status_message.text().startswith("a0:")
    assert ed.formula.text() == bad[: ed.formula.maxLength()]  # kept for correction, marked
    qtbot.wait(300)  # the surface and its readout stay those of the last good formula
    assert window.is_current()
    np.testing.assert_array_equal(net_points(window), points)
    assert window.status_error_dist.text() == readout
    ed.graph.repaint()
    assert not no_nan_warnings(qtlog)
    # Escape brings back the formula in use
    qtbot.keyClick(ed.formula, Qt.Key_Escape)
    assert ed.formula.text() == good_text and not is_invalid(ed.formula)


def test_a_good_formula_after_a_bad_one_clears_the_mark_and_the_message(window, qtbot):
    ed = window.editor_b
    ed.kind.setCurrentIndex(1)
    ed.kind.activated.emit(1)
    ed.formula.setText("sqrt(-1-x)")
    qtbot.keyClick(ed.formula, Qt.Key_Return)
    assert is_invalid(ed.formula) and window.status_message.text()
    ed.formula.setText("1.2 + 0.2*cos(x)")
    qtbot.keyClick(ed.formula, Qt.Key_Return)
    assert window.model.session.b0 == Formula("1.2 + 0.2*cos(x)")
    assert not is_invalid(ed.formula) and window.status_message.text() == ""
    wait_current(qtbot, window)


def test_b0_takes_a_formula_in_y(window, qtbot):
    """b0's formula box said "expression in x" and refused y, the name of b0's argument
    (a usability trial)."""
    ed = window.editor_b
    assert "in y" in ed.formula.placeholderText()
    assert "in x" in window.editor_a.formula.placeholderText()
    ed.kind.setCurrentIndex(1)
    ed.kind.activated.emit(1)
    ed.formula.setText("1.2 + 0.2*cos(y)")
    qtbot.keyClick(ed.formula, Qt.Key_Return)
    assert window.model.session.b0 == Formula("1.2 + 0.2*cos(y)")
    assert not is_invalid(ed.formula) and window.status_message.text() == ""
    wait_current(qtbot, window)
    y, b = ed.graph.line.getData()  # the curve drawn in b0's editor
    np.testing.assert_allclose(b, 1.2 + 0.2 * np.cos(y), atol=1e-12)


# --- case 8: n and k ---------------------------------------------------------------------------
def test_the_k_box_claims_a_k_only_when_n_is_r_2_to_the_k(window, qtbot):
    c = window.controls
    assert window.model.session.r == 4.0
    for n, k_text in ((192, "k = -"), (256, "k = 6"), (100, "k = -"), (64, "k = 4")):
        type_into_spinbox(qtbot, c.n, str(n))
        assert window.model.session.n == n
        assert c.k.text() == k_text, (n, c.k.text())
    wait_current(qtbot, window)


def test_the_n_arrows_apply_each_step_as_one_undoable_edit(window, qtbot):
    c = window.controls
    stack = window.model.undo_stack
    c.n.setFocus()
    qtbot.keyClick(c.n, Qt.Key_Up)  # 128 + 16
    assert window.model.session.n == 144 and stack.count() == 1
    assert c.k.text() == "k = -"
    qtbot.keyClick(c.n, Qt.Key_Up)
    assert window.model.session.n == 160 and stack.count() == 2
    stack.undo()
    assert window.model.session.n == 144 and c.n.value() == 144
    # from "k = -" the k box's up arrow goes to the next power of two above n
    c.k.setFocus()
    qtbot.keyClick(c.k, Qt.Key_Up)
    assert window.model.session.n == 256 and c.k.text() == "k = 6"
    wait_current(qtbot, window)
