"""The vertex inspector, used as a person would: click a vertex of the net in the 3D view,
read its numbers, compare them with the core."""

import numpy as np
import pytest
import vtk
from PySide6.QtCore import QPoint, Qt
from vtkmodules.util import numpy_support

from kviewer.core.instruments import vertex_star
from kviewer.core.session import Session
from kviewer.core.text import format_number


def wait_current(qtbot, w):
    qtbot.waitUntil(w.is_current, timeout=60000)


def widget_pixel(w, point) -> QPoint:
    """Where a 3D point is drawn, in the Qt coordinates of the 3D view."""
    c = vtk.vtkCoordinate()
    c.SetCoordinateSystemToWorld()
    c.SetValue(*map(float, point))
    x, y = c.GetComputedDoubleDisplayValue(w.plotter.renderer)
    view = w.plotter.interactor  # the widget in the window
    ratio = view.devicePixelRatioF()
    return QPoint(round(x / ratio), round(view.height() - y / ratio))


def visible_vertex(w):
    """A vertex of the net that the camera sees unoccluded (its pick lands on itself)."""
    F = w.net_frame.F_full
    for i, j in [(64, 64), (40, 80), (90, 30), (20, 20), (100, 100)]:
        p = widget_pixel(w, F[i, j])
        view = w.plotter.interactor
        if 0 < p.x() < view.width() and 0 < p.y() < view.height():
            ratio = view.devicePixelRatioF()
            w.picker.blockSignals(True)  # a probe: opening the inspector would move the view
            try:
                hit = w.picker.pick(round(p.x() * ratio), round((view.height() - p.y()) * ratio))
            finally:
                w.picker.blockSignals(False)
            if hit == (i, j):  # every vertex is drawn at n = 128
                return i, j, p
    raise AssertionError(  # the default view shows the net: a test that cannot pick fails
        "none of the test vertices is visible and picked from the default camera"
    )


def click(qtbot, w, p: QPoint):
    qtbot.mousePress(w.plotter.interactor, Qt.LeftButton, pos=p)
    qtbot.mouseRelease(w.plotter.interactor, Qt.LeftButton, pos=p)


def test_clicking_a_vertex_shows_its_star_with_the_cores_numbers(window, qtbot):
    wait_current(qtbot, window)
    assert not window.inspector_dock.isVisible()
    i, j, p = visible_vertex(window)
    window.inspector.clear()
    click(qtbot, window, p)
    qtbot.waitUntil(lambda: window.inspector.vertex is not None, timeout=5000)
    assert window.inspector.vertex == (i, j) and window.inspector_dock.isVisible()
    frame = window.net_frame
    star = vertex_star(frame.F_full, frame.phi_full, i, j, net=frame.net)
    shown = window.inspector.star
    assert shown.phi == star.phi and shown.lengths == star.lengths
    assert shown.planarity < 1e-10  # the five points of a K-net's star lie in one plane
    text = window.inspector.label.text()
    assert f"vertex ({i}, {j})" in text and format_number(star.phi) in text
    assert len(star.squares) == 4 and all(sq.hirota < 1e-13 for sq in star.squares)
    # every x-edge has the theory's length eps l
    e = frame.grid.eps_x
    assert star.lengths[0] == pytest.approx(e / (1 + e**2 / 4), rel=1e-12)
    # the star is drawn in the 3D view: the vertex and its four neighbours
    pts = np.array(window.scene.meshes["star"].points)
    F = frame.F_full
    expected = [F[i, j], F[i + 1, j], F[i, j + 1], F[i - 1, j], F[i, j - 1]]
    np.testing.assert_allclose(pts, expected, atol=1e-12)
    assert window.scene.is_visible("star")


def test_a_drag_rotates_and_picks_nothing(window, qtbot):
    wait_current(qtbot, window)
    _, _, p = visible_vertex(window)
    window.inspector.clear()
    camera = window.plotter.camera.position
    view = window.plotter.interactor
    qtbot.mousePress(view, Qt.LeftButton, pos=p)
    for dx in range(0, 60, 6):
        qtbot.mouseMove(view, QPoint(p.x() + dx, p.y()))
        qtbot.wait(5)
    qtbot.mouseRelease(view, Qt.LeftButton, pos=QPoint(p.x() + 60, p.y()))
    qtbot.wait(50)
    assert window.inspector.vertex is None
    assert window.plotter.camera.position != camera


def test_the_inspected_vertex_follows_the_edits(window, qtbot):
    """After an edit the inspector shows the same vertex of the new net; Ctrl+I hides it."""
    wait_current(qtbot, window)
    window.inspect_vertex(30, 50)
    before = window.inspector.star
    window.model.apply("lambda", lam=1.7)
    wait_current(qtbot, window)
    after = window.inspector.star
    assert window.inspector.vertex == (30, 50) and after.phi == before.phi  # phi: no lambda
    e = window.net_frame.grid.eps_x
    assert after.lengths[0] == pytest.approx(e * 1.7 / (1 + e**2 * 1.7**2 / 4), rel=1e-12)
    window.model.apply("n", n=16)  # the vertex is no longer in the net
    wait_current(qtbot, window)
    assert window.inspector.star is None and not window.scene.is_visible("star")
    window.activateWindow()
    qtbot.waitUntil(window.isActiveWindow, timeout=5000)
    qtbot.keyClick(window, Qt.Key_I, Qt.ControlModifier)
    assert not window.inspector_dock.isVisible()


def test_singular_curves_are_the_pseudospheres_rim(window, qtbot):
    """Display > singular curves: on the pseudosphere (phi = 4 arctan exp(x + y)) sin phi
    vanishes on x + y = 0, whose image is the cuspidal rim, a circle of radius 1."""
    window.load_preset("pseudosphere")
    wait_current(qtbot, window)
    assert not window.scene.is_visible("singular")
    window.controls.show_singular.click()
    wait_current(qtbot, window)
    assert window.model.session.display.show_singular and window.scene.is_visible("singular")
    P = np.array(window.scene.meshes["singular"].points)
    c = P.mean(axis=0)
    _, sv, vt = np.linalg.svd(P - c)
    assert sv[-1] / sv[0] < 1e-2  # in one plane
    u, v = (P - c) @ vt[0], (P - c) @ vt[1]  # in that plane: fit a circle (an arc of it)
    (a, b, k), *_ = np.linalg.lstsq(np.c_[2 * u, 2 * v, np.ones_like(u)], u**2 + v**2)
    radius = np.sqrt(k + a**2 + b**2)
    assert radius == pytest.approx(1.0, abs=0.01)  # the unit circle, to the net's eps
    assert np.abs(np.hypot(u - a, v - b) - radius).max() < 0.01
    window.model.undo_stack.undo()
    wait_current(qtbot, window)
    assert not window.scene.is_visible("singular")


# --- clicks on a box net at stage 1 (issue 15) ---------------------------------------------
def display_points(w, P: np.ndarray) -> np.ndarray:
    """VTK display positions and depths (x, y, z in [0, 1]) of points P, float (N, 3)."""
    ren = w.plotter.renderer
    out = []
    for X in P:
        ren.SetWorldPoint(*map(float, X), 1.0)
        ren.WorldToDisplay()
        out.append(ren.GetDisplayPoint())
    return np.array(out)


def zbuffer(w) -> np.ndarray:
    """The depth buffer of the 3D view, float (height, width), row 0 at the bottom."""
    w.plotter.render()
    f = vtk.vtkWindowToImageFilter()
    f.SetInput(w.plotter.render_window)
    f.SetInputBufferTypeToZBuffer()
    f.ReadFrontBufferOff()
    f.Update()
    img = f.GetOutput()
    nx, ny, _ = img.GetDimensions()
    return numpy_support.vtk_to_numpy(img.GetPointData().GetScalars()).reshape(ny, nx)


def click_display(qtbot, w, x: int, y: int) -> None:
    """A click at VTK's display pixel (x, y) (pyvistaqt maps Qt's y to height - 1 - y)."""
    click(qtbot, w, QPoint(x, w.plotter.interactor.height() - 1 - y))


def test_clicks_on_vertices_of_a_box_net_at_stage_1_pick_them(make_window, qtbot):
    """Issue 15: on a 60 x 80 box at stage 1 clicks at vertices picked nothing. Vertices
    on the outline and on the folds (the cuspidal edges of the transform), where the quads
    are seen edge on, let the pointer's ray pass beside the net; they are picked now, as
    are the inner ones, and a click beside the net says so."""
    s = Session.from_preset("generic").replace(
        r=((-2.0, 2.0), (-2.0, 2.0)), n=(60, 80), chain=((1.0, np.pi / 2),), stage=1
    )
    window = make_window(s.replace(show_smooth=False))
    # View > Vertex inspector first: the view keeps its size while it is clicked
    window.inspector_dock.toggleViewAction().trigger()
    qtbot.waitUntil(window.inspector_dock.isVisible, timeout=5000)
    qtbot.wait(200)
    frame = window.net_frame
    assert frame.key.stage == 1 and frame.F.shape == (61, 81, 3)
    F = frame.F.reshape(-1, 3)
    d = display_points(window, F)
    z = zbuffer(window)
    h, w = z.shape
    px = np.rint(d[:, :2]).astype(int)
    inside = (px[:, 0] > 4) & (px[:, 0] < w - 5) & (px[:, 1] > 4) & (px[:, 1] < h - 5)
    depth = np.where(inside, z[px[:, 1].clip(0, h - 1), px[:, 0].clip(0, w - 1)], 0.0)
    edge = inside & (depth == 1.0)  # nothing drawn at its pixel: it is on the outline
    seen = inside & (np.abs(depth - d[:, 2]) < 1e-4)  # the front-most thing at its pixel
    picks = []
    for which in (edge, seen):
        ids = np.flatnonzero(which)
        assert len(ids) >= 4
        picks += list(ids[np.linspace(0, len(ids) - 1, 6).astype(int)])
    for pid in picks:
        i, j = np.unravel_index(pid, frame.F.shape[:2])
        window.inspector.clear()
        click_display(qtbot, window, *px[pid])
        assert window.inspector.vertex is not None, f"vertex ({i}, {j}) picked nothing"
        # the vertex itself, or one drawn as near the pointer (the quads there are seen
        # edge on: their corners are drawn a pixel apart)
        k, m = window.inspector.vertex
        drawn = display_points(window, frame.F[k, m][None])[0, :2]
        assert np.hypot(*(drawn - px[pid])) <= np.hypot(*(d[pid, :2] - px[pid])) + 1.0
    exact = 0
    for pid in picks:  # mostly the vertex itself
        i, j = np.unravel_index(pid, frame.F.shape[:2])
        click_display(qtbot, window, *px[pid])
        exact += window.inspector.vertex == (i, j)
    assert exact >= 0.75 * len(picks)
    # a click where no vertex is drawn picks nothing, and says so
    window.inspector.clear()
    click_display(qtbot, window, 2, 2)
    assert window.inspector.vertex is None
    assert window.statusBar().currentMessage() == "no vertex under the pointer"
