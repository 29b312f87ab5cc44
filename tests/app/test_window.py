"""The window driven as a person would: drag, type, click, undo, save, open."""

import json
import os
import resource
import subprocess
import sys

import numpy as np
import pytest
from PySide6.QtCore import QPoint, Qt

from kviewer.core.curves import Formula, Spline
from kviewer.core.net import solve_net
from kviewer.core.session import Session

from .conftest import open_file


def net_points(w):
    return np.array(w.scene.meshes["net"].points)


def wait_current(qtbot, w):
    qtbot.waitUntil(w.is_current, timeout=60000)


def test_opens_on_the_default_scene(window):
    s = window.model.session
    assert s.preset == "generic"
    assert window.scene.meshes["net"].n_points == (s.n + 1) ** 2
    assert window.scene.is_visible("smooth") and window.scene.is_visible("x_lines")
    assert "n = 128" in window.status_grid.text()
    d = window.max_distance()
    assert d is not None and 1e-5 < d < 1e-2  # O(eps^2) at eps = 1/32
    assert f"{d:.3e}" in window.status_error_dist.text()


def test_dragging_a_knot_with_the_mouse_moves_the_surface(window, qtbot):
    graph = window.editor_a.graph
    before = net_points(window)
    old_curve = window.model.session.a0
    start = graph.knot_pos(4).toPoint()
    qtbot.mousePress(graph.viewport(), Qt.LeftButton, pos=start)
    for dy in range(1, 41, 4):
        qtbot.mouseMove(graph.viewport(), QPoint(start.x(), start.y() - dy))
        qtbot.wait(5)
    qtbot.mouseRelease(graph.viewport(), Qt.LeftButton, pos=QPoint(start.x(), start.y() - 40))
    wait_current(qtbot, window)
    new_curve = window.model.session.a0
    assert new_curve.y[4] > old_curve.y[4]
    assert new_curve.x == old_curve.x  # a vertical drag keeps the abscissa
    after = net_points(window)
    assert after.shape == before.shape and np.abs(after - before).max() > 1e-3
    # the view shows exactly the net of the new data
    F = solve_net(new_curve, window.model.session.b0, 4.0, 128).surface()
    np.testing.assert_allclose(after, F.transpose(1, 0, 2).reshape(-1, 3), atol=1e-12)
    assert window.model.undo_stack.count() == 1
    assert window.model.undo_stack.text(0) == "Move knot"
    assert "solve" in window.status_time.text()


def test_resolution_by_k(window, qtbot):
    window.controls.k.setValue(4)  # eps = 2^-4 on r = 4: n = 64
    window.controls.k.editingFinished.emit()
    wait_current(qtbot, window)
    assert window.model.session.n == 64 and window.net_frame.n == 64


def test_resolution_and_sampling(window, qtbot):
    window.controls.n.setValue(64)
    window.controls.n.editingFinished.emit()
    wait_current(qtbot, window)
    assert window.scene.meshes["net"].n_points == 65**2
    assert "eps = 0.0625" in window.status_grid.text()
    d_midpoint = window.max_distance()
    vertex = window.controls.sampling.findText("vertex")
    window.controls.sampling.setCurrentIndex(vertex)
    window.controls.sampling.activated.emit(vertex)
    wait_current(qtbot, window)
    assert window.model.session.sampling == "vertex"
    # vertex sampling is first order: farther from the smooth surface than midpoint
    assert window.max_distance() > 2 * d_midpoint


def test_a_baecklund_row_moves_the_surface_by_a_constant_distance(window, qtbot):
    qtbot.mouseClick(window.backlund.add, Qt.LeftButton)
    wait_current(qtbot, window)
    s = window.model.session
    ((alpha, _),) = s.chain
    assert s.shown_stage == 1
    f = window.net_frame
    d = np.linalg.norm(f.F - f.F_prev, axis=-1)
    np.testing.assert_allclose(d, 2 * alpha / (1 + alpha**2), rtol=1e-10)
    np.testing.assert_allclose(net_points(window), f.F.transpose(1, 0, 2).reshape(-1, 3))
    # the segments appear on request
    window.backlund.segments.setChecked(True)
    assert window.scene.is_visible("segments")
    # back to the seed through the stage box
    window.backlund.stage.setValue(0)
    wait_current(qtbot, window)
    assert window.net_frame.stage == 0


def test_toggle_the_smooth_overlay(window, qtbot):
    window.controls.show_smooth.click()
    assert not window.model.session.display.show_smooth
    assert not window.scene.is_visible("smooth")
    window.controls.show_smooth.click()
    assert window.scene.is_visible("smooth")


def test_the_asymptotic_lines_without_the_net(window, qtbot):
    """Unticking "net" drew nothing although "asymptotic lines" stayed ticked (a
    usability trial): the lines are shown on their own, the Chebyshev net as a
    wireframe, and hidden by their own box."""
    window.controls.show_net.click()
    assert not window.model.session.display.show_net
    assert not window.scene.is_visible("net")
    assert window.scene.is_visible("x_lines") and window.scene.is_visible("y_lines")
    picture = np.asarray(window.scene.screenshot(None)[..., :3], dtype=int)
    assert (np.abs(picture - picture[0, 0]).sum(axis=-1) > 60).mean() > 0.01  # lines drawn
    window.controls.show_lines.click()
    assert not window.scene.is_visible("x_lines") and not window.scene.is_visible("y_lines")
    window.controls.show_net.click()
    assert window.scene.is_visible("net") and not window.scene.is_visible("x_lines")


def test_undo_and_redo(window, qtbot):
    s0 = window.model.session
    window.controls.n.setValue(96)
    window.controls.n.editingFinished.emit()
    window.controls.show_axes.click()
    assert window.model.session.n == 96
    window.undo_action.trigger()
    window.undo_action.trigger()
    assert window.model.session == s0
    assert window.controls.n.value() == 128
    window.redo_action.trigger()
    assert window.model.session.n == 96
    wait_current(qtbot, window)
    assert window.scene.meshes["net"].n_points == 97**2


def test_save_and_reopen_give_the_same_session(window, make_window, qtbot, tmp_path):
    window.model.apply("edit", lam=1.7, chain=((1.3, 0.5),), show_segments=True)
    path = str(tmp_path / "s.json")
    assert window.save_as(path)
    other = make_window(Session.from_preset("amsler"))
    assert open_file(qtbot, other, path)
    assert other.model.session == window.model.session
    wait_current(qtbot, other)
    np.testing.assert_allclose(net_points(other), net_points(window))
    assert path in [os.path.abspath(p) for p in other._recent()]


@pytest.mark.parametrize(
    "content",
    [
        "{ not json",
        json.dumps({"format": "other"}),
        json.dumps({"format": "kviewer-session", "version": 1, "a0": {"kind": "python"}}),
    ],
)
def test_a_broken_file_is_refused_and_nothing_is_lost(window, qtbot, tmp_path, content):
    before_session, before_points = window.model.session, net_points(window)
    bad = tmp_path / "bad.json"
    bad.write_text(content)
    with qtbot.waitSignal(window.errorShown, timeout=5000):
        assert not open_file(qtbot, window, bad)
    assert "Cannot open bad.json" in window.status_message.text()
    assert window.model.session == before_session
    np.testing.assert_array_equal(net_points(window), before_points)
    window._last_box.close()


def test_a_picture_with_two_sessions_is_refused_as_ambiguous(window, qtbot, tmp_path):
    """Before: File > Open of such a PNG opened the first session silently (issue 15)."""
    import struct
    import zlib

    from kviewer.core.provenance import SESSION_KEY, png_bytes

    before = window.model.session
    data = png_bytes(np.zeros((4, 4, 3), np.uint8), Session.from_preset("dini"))
    body = SESSION_KEY.encode() + b"\0" + Session.from_preset("amsler").to_json().encode()
    chunk = struct.pack(">I", len(body)) + b"tEXt" + body
    chunk += struct.pack(">I", zlib.crc32(b"tEXt" + body) & 0xFFFFFFFF)
    iend = data.rindex(b"IEND") - 4
    two = tmp_path / "two.png"
    two.write_bytes(data[:iend] + chunk + data[iend:])  # a second, different session
    with qtbot.waitSignal(window.errorShown, timeout=5000):
        assert not open_file(qtbot, window, two)
    text = window.status_message.text()
    assert "Cannot open two.png" in text and "two different kviewer sessions" in text
    assert window.model.session == before
    window._last_box.close()


def test_an_impossible_baecklund_parameter_shows_its_reason(window, qtbot):
    qtbot.mouseClick(window.backlund.add, Qt.LeftButton)
    wait_current(qtbot, window)
    good = window.model.session
    points = net_points(window)
    with qtbot.waitSignal(window.errorShown, timeout=5000):
        window.backlund.table.item(0, 0).setText("100")  # eps alpha / 2 = 1.56 >= 1
    assert "eps*alpha/2" in window.status_message.text()
    assert window.model.session == good
    assert (
        window.backlund.table.item(0, 0).text() != "100" or window.model.session.chain[0][0] != 100
    )
    np.testing.assert_array_equal(net_points(window), points)


def test_a_typed_formula_replaces_the_knots_and_a_bad_one_is_refused(window, qtbot):
    ed = window.editor_b
    ed.kind.setCurrentIndex(1)
    ed.kind.activated.emit(1)
    ed.formula.setText("1.2 + 0.2*sin(x)")
    ed.formula.editingFinished.emit()
    wait_current(qtbot, window)
    assert window.model.session.b0 == Formula("1.2 + 0.2*sin(x)")
    with qtbot.waitSignal(window.errorShown, timeout=5000):
        ed.formula.setText("__import__('os')")
        ed.formula.editingFinished.emit()
    assert window.model.session.b0 == Formula("1.2 + 0.2*sin(x)")


def test_keyboard_deletes_and_nudges_knots(window, qtbot):
    graph = window.editor_a.graph
    qtbot.mouseClick(graph.viewport(), Qt.LeftButton, pos=graph.knot_pos(2).toPoint())
    y = window.model.session.a0.y[2]
    qtbot.keyClick(graph, Qt.Key_Up)
    assert window.model.session.a0.y[2] > y
    count = len(window.model.session.a0.x)
    qtbot.mouseClick(graph.viewport(), Qt.LeftButton, pos=graph.knot_pos(3).toPoint())
    qtbot.keyClick(graph, Qt.Key_Delete)
    assert len(window.model.session.a0.x) == count - 1
    # a knot added by double-click
    p = graph.to_px(1.25, 0.3).toPoint()
    qtbot.mouseDClick(graph.viewport(), Qt.LeftButton, pos=p)
    a0 = window.model.session.a0
    assert len(a0.x) == count and np.isclose(min(abs(np.array(a0.x) - 1.25)), 0, atol=0.02)


def test_presets_menu_loads_amsler_with_its_lines(window, qtbot):
    window.load_preset("amsler")
    wait_current(qtbot, window)
    assert window.scene.is_visible("highlight")
    assert window.controls.amsler_row.isVisible()
    window.controls.amsler.setValue(90)  # the slider, in hundredths of a radian
    wait_current(qtbot, window)
    assert window.model.session.b0.value == pytest.approx(0.9)
    F, g = window.net_frame.F, window.net_frame.grid  # the lines cross at the origin
    i, j = g.i0, g.j0
    e1, e2 = F[i + 1, j] - F[i, j], F[i, j + 1] - F[i, j]
    angle = np.arccos(np.dot(e1, e2) / np.linalg.norm(e1) / np.linalg.norm(e2))
    assert angle == pytest.approx(0.9, abs=0.02)  # the angle between the two lines


def rss_mib():
    with open("/proc/self/statm") as fh:
        return int(fh.read().split()[1]) * resource.getpagesize() / 2**20


def test_an_edit_storm_stays_responsive_shows_the_last_edit_and_does_not_grow(window, qtbot):
    base = window.model.session.a0
    assert isinstance(base, Spline)

    def storm(seed):
        window.model.begin_drag()
        rng = np.random.default_rng(seed)
        for k in range(150):
            y = base.y[3] + 0.3 * np.sin(k / 10) + 0.01 * rng.standard_normal()
            window.model.preview(a0=base.with_knot(3, base.x[3], float(y)))
            if k % 10 == 0:
                qtbot.wait(1)  # the event loop runs between edits, as during a drag
        window.model.end_drag("storm")
        wait_current(qtbot, window)

    storm(0)
    first = rss_mib()
    for seed in (1, 2):
        storm(seed)
    grown = rss_mib() - first
    assert grown < 60, f"memory grew by {grown:.0f} MiB"
    last = window.model.session
    F = solve_net(last.a0, last.b0, last.r, last.n).surface()
    np.testing.assert_allclose(net_points(window), F.transpose(1, 0, 2).reshape(-1, 3), atol=1e-12)
    # responsive: a timer fires promptly after the storm
    qtbot.wait(20)
    assert window.model.undo_stack.count() == 3


def test_screenshot_command_line(tmp_path):
    out = tmp_path / "win.png"
    env = dict(os.environ)
    r = subprocess.run(
        [
            sys.executable,
            "-m",
            "kviewer",
            "--preset",
            "dini",
            "--screenshot",
            str(out),
            "--size",
            "1000",
            "700",
        ],
        capture_output=True,
        text=True,
        timeout=240,
        env=env,
    )
    assert r.returncode == 0, r.stderr
    from PIL import Image

    img = np.asarray(Image.open(out).convert("RGB")).astype(float)
    assert img.shape[0] > 500 and img.shape[1] > 900
    centre = img[
        img.shape[0] // 3 : 2 * img.shape[0] // 3, img.shape[1] // 3 : 2 * img.shape[1] // 3
    ]
    assert centre.std() > 10  # the 3D view is not blank


def test_screenshot_of_a_broken_session_exits_with_the_reason(tmp_path):
    bad = tmp_path / "x.json"
    bad.write_text("[]")
    r = subprocess.run(
        [sys.executable, "-m", "kviewer", str(bad), "--screenshot", str(tmp_path / "o.png")],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert r.returncode == 2 and "not a kviewer session" in r.stderr
    assert not (tmp_path / "o.png").exists()
