"""The teaching views panel (kviewer.app.views_panel), driven as a person would: choose a
view in its box, edit the session, drag a knot, click in the parameter plane, play the
build animation; and check what the panel's own 3D view then holds."""

from __future__ import annotations

import time
from dataclasses import replace

import numpy as np
import pytest
from PySide6.QtCore import QPoint, Qt

from kviewer.core.consistency import bianchi_quadrilateral
from kviewer.core.instruments import star_normals
from kviewer.core.pipeline import Pipeline
from kviewer.core.session import Session
from kviewer.scene import views
from kviewer.scene.scene import COLORS

LONG = 120000  # ms: a loaded machine with software GL


@pytest.fixture
def make_panel(qtbot):
    from kviewer.app.model import SessionModel
    from kviewer.app.views_panel import ViewsPanel

    made = []

    def make(session: Session | None = None, view: str | None = None):
        model = SessionModel(session or Session.from_preset("generic"))
        panel = ViewsPanel(model)
        qtbot.addWidget(panel)
        panel.resize(760, 720)
        if view is not None:
            panel.set_view(view)
        with qtbot.waitSignal(panel.drawn, timeout=LONG):
            panel.show()
        made.append(panel)
        return model, panel

    yield make
    for p in made:
        p.shutdown()


def actor_meshes(plotter) -> list:
    """The datasets of every actor in the plotter's renderers (what is on screen)."""
    out = []
    for ren in plotter.renderers:
        for actor in ren.actors.values():
            mapper = getattr(actor, "mapper", None)
            if mapper is not None and getattr(mapper, "dataset", None) is not None:
                out.append(mapper.dataset)
    return out


def on_screen(panel, name: str) -> bool:
    mesh = panel.result.meshes[name]
    return any(m is mesh for m in actor_meshes(panel.current_plotter()))


def choose(qtbot, panel, view: str) -> None:
    """Pick ``view`` in the box with the keyboard, as a person would."""
    from kviewer.app.views_panel import PANEL_VIEWS

    combo = panel.combo
    combo.setFocus()
    target = list(PANEL_VIEWS).index(view)
    key = Qt.Key_Down if target > combo.currentIndex() else Qt.Key_Up
    with qtbot.waitSignal(panel.drawn, timeout=LONG, check_params_cb=lambda v: v == view):
        while combo.currentIndex() != target:
            qtbot.keyClick(combo, key)


def pv_rgb(color: str) -> tuple[int, int, int]:
    import pyvista as pv

    return pv.Color(color).int_rgb


def display_of(renderer, point) -> tuple[float, float]:
    renderer.SetWorldPoint(*map(float, point), 1.0)
    renderer.WorldToDisplay()
    x, y, _ = renderer.GetDisplayPoint()
    return x, y


# --- in the window ---------------------------------------------------------------------


def test_the_window_panel_shows_each_view_of_the_window_session(qtbot, window):
    panel = window.views_panel
    try:
        assert window.views_panel is panel and not window.views_dock.isVisible()
        titles = [a.text() for a in window.menuBar().actions()]
        assert any("View" in t for t in titles)
        assert window.build_action.text().replace("&", "") == "Build the net"
        assert panel.jobs_started == 0  # hidden: no work
        with qtbot.waitSignal(panel.drawn, timeout=LONG):
            window.views_dock.toggleViewAction().trigger()  # View > Teaching views
        s = window.model.session
        # the Gauss map: the star normals of the session's net, on the unit sphere
        assert panel.result.view == "gauss" and on_screen(panel, "gauss")
        N = np.asarray(panel.result.meshes["gauss"].points)
        np.testing.assert_allclose(np.linalg.norm(N, axis=1), 1.0, atol=1e-12)
        net = Pipeline().net(s)
        expect = star_normals(net.surface(s.lam), net.phi(0))
        np.testing.assert_allclose(N, expect.transpose(1, 0, 2).reshape(-1, 3), atol=1e-12)
        assert views.NOTES["gauss"] == panel.note.text() == panel.plotter.interactor.toolTip()

        # the parameter plane: the Goursat axes where x = 0 and y = 0
        choose(qtbot, panel, "domain")
        assert panel.result.view == "domain"
        for name, coord in (("axis_x0", 0), ("axis_y0", 1)):
            assert on_screen(panel, name)
            np.testing.assert_allclose(np.asarray(panel.result.meshes[name].points)[:, coord], 0)
        # and on screen: the pixel of (0, y) in the middle of the box is the axis' blue
        img = panel.plotter.screenshot(None)
        b = s.box
        x, y = display_of(panel.plotter.renderer, (0.0, (b.y0 + b.y1) / 2, 0.0))
        pixel = img[int(img.shape[0] - y), int(x), :3].astype(float)
        blue = np.array(pv_rgb(COLORS["y_lines"]), float)
        assert np.linalg.norm(pixel - blue) < 40, (pixel, blue)
        assert panel.note.text() == views.NOTES["domain"]

        # the Bianchi quadrilateral: four panels, the closing error under the picture
        choose(qtbot, panel, "bianchi")
        q = bianchi_quadrilateral(s.a0, s.b0, s.r, s.n, *views.bianchi_steps(s), lam=s.lam)
        assert panel.result.numbers["closing"] == pytest.approx(q.closing)
        assert f"{q.closing:.2e}" in panel.status.text()
        grid = panel.current_plotter()
        assert grid is not panel.plotter and len(grid.renderers) == 4
        np.testing.assert_allclose(
            np.asarray(panel.result.meshes["F12"].points)[:5], q.F12[:5, 0], atol=1e-12
        )
    finally:
        panel.shutdown()


def test_window_edit_updates_the_panel_after_its_job(qtbot, window):
    panel = window.views_panel
    try:
        panel.set_view("domain")
        with qtbot.waitSignal(panel.drawn, timeout=LONG):
            window.views_dock.show()
        before = panel.result.meshes["plane"]
        assert before.n_points == 129 * 129
        started = panel.jobs_started
        with qtbot.waitSignal(panel.drawn, timeout=LONG):
            qtbot.keyClick(window.controls.n, Qt.Key_Up)  # the window's own spinner: n + 16
        assert window.model.session.n == 144
        assert panel.jobs_started == started + 1
        after = panel.result.meshes["plane"]
        assert after is not before and after.n_points == 145 * 145
        assert on_screen(panel, "plane")
        window.close()  # the panel stops with its window
        qtbot.waitUntil(lambda: panel._closed, timeout=5000)
    finally:
        panel.shutdown()


def test_the_views_take_the_windows_solved_net_instead_of_solving_it_again(
    qtbot, window, monkeypatch
):
    import kviewer.core.pipeline as pipeline

    def no_second_solve(*args, **kwargs):
        raise AssertionError("the views solved the net the window has")

    monkeypatch.setattr(pipeline, "solve_net", no_second_solve)
    panel = window.views_panel
    panel.set_view("domain")
    with qtbot.waitSignal(panel.drawn, timeout=LONG):
        window.views_dock.show()
    assert panel.result.view == "domain" and panel.status.text() == ""
    assert panel._pipe.net(window.model.session) is window.net_frame.net


# --- background work ---------------------------------------------------------------------


def test_an_edit_is_prepared_off_the_gui_thread_and_then_drawn(qtbot, make_panel):
    model, panel = make_panel()  # the default session, the Gauss map
    old = np.asarray(panel.result.meshes["gauss"].points).copy()
    events = []
    panel.drawn.connect(lambda *_: events.append("drawn"))
    model.apply("lambda", lam=1.4)
    events.append("apply returned")
    assert panel.busy and "Gauss map" in panel.status.text()
    # the smooth normals of a new lambda take seconds: the edit returned before the drawing
    assert events == ["apply returned"]
    with qtbot.waitSignal(panel.drawn, timeout=LONG):
        pass
    assert events == ["apply returned", "drawn"]
    new = np.asarray(panel.result.meshes["gauss"].points)
    assert new.shape == old.shape and np.abs(new - old).max() > 1e-3
    np.testing.assert_allclose(np.linalg.norm(new, axis=1), 1.0, atol=1e-12)
    assert not panel.busy


def test_latest_session_wins(qtbot, make_panel, monkeypatch):
    model, panel = make_panel(view="domain")
    real = views.prepare_view

    def slow(view, s, **kw):
        data = real(view, s, **kw)
        if s.n == 256:
            time.sleep(0.5)  # past its last check: this result arrives after the next edit
        return data

    monkeypatch.setattr(views, "prepare_view", slow)
    sizes = []
    panel.drawn.connect(lambda _v: sizes.append(panel.result.meshes["plane"].n_points))
    model.apply("n", n=256)
    qtbot.wait(150)
    model.apply("n", n=32)
    qtbot.waitUntil(lambda: not panel.busy and bool(sizes), timeout=LONG)
    qtbot.wait(200)
    assert sizes == [33 * 33]  # n = 256 was overtaken: never drawn


def test_a_drag_starts_no_job_and_the_view_follows_when_it_ends(qtbot, make_panel):
    model, panel = make_panel(Session.from_preset("generic").replace(n=64), view="domain")
    before = panel.result.meshes["plane"]
    started = panel.jobs_started
    model.begin_drag()
    a0 = model.session.a0
    for k in range(5):
        y = list(a0.y)
        y[3] += 0.05 * (k + 1)
        model.preview(a0=replace(a0, y=tuple(y)))
        qtbot.wait(30)
    assert panel.jobs_started == started and not panel.busy
    assert panel.result.meshes["plane"] is before
    with qtbot.waitSignal(panel.drawn, timeout=LONG):
        model.end_drag("Drag a0")
    assert panel.jobs_started == started + 1
    phi = Pipeline().net(model.session).phi(0)
    shown = np.asarray(panel.result.meshes["plane"].point_data["phi"])
    np.testing.assert_allclose(shown, np.arccos(np.cos(phi)).T.ravel(), atol=1e-12)


def test_hidden_panel_does_no_work(qtbot, make_panel):
    model, panel = make_panel(view="domain")
    panel.hide()
    started = panel.jobs_started
    model.apply("n", n=64)
    qtbot.wait(300)
    assert panel.jobs_started == started
    with qtbot.waitSignal(panel.drawn, timeout=LONG):
        panel.show()
    assert panel.result.meshes["plane"].n_points == 65 * 65


def test_a_failure_says_why_and_keeps_the_last_picture(qtbot, make_panel, monkeypatch):
    model, panel = make_panel(view="domain")
    before = panel.result
    real = views.prepare_view

    def refuse(view, s, **kw):
        if s.n == 64:
            raise ValueError("the net has NaN at vertex (3, 4)")
        return real(view, s, **kw)

    monkeypatch.setattr(views, "prepare_view", refuse)
    model.apply("n", n=64)
    qtbot.waitUntil(lambda: not panel.busy, timeout=LONG)
    assert "NaN at vertex (3, 4)" in panel.status.text()
    assert panel.result is before and on_screen(panel, "plane")
    with qtbot.waitSignal(panel.drawn, timeout=LONG):
        model.apply("n", n=32)  # the next good edit shows again
    assert "NaN" not in panel.status.text()


def test_a_net_too_large_for_the_panel_is_refused_with_its_reason(qtbot, make_panel):
    model, panel = make_panel(view="domain")
    before = panel.result
    model.apply("n", n=2048)
    qtbot.waitUntil(lambda: not panel.busy, timeout=LONG)
    assert "up to 1024 x 1024 cells" in panel.status.text() and "2048" in panel.status.text()
    assert panel.result is before


# --- picking ---------------------------------------------------------------------------


def test_set_pick_marks_the_vertex_in_the_plane_and_its_normal_on_the_sphere(qtbot, make_panel):
    s = Session.from_preset("generic").replace(n=64)
    model, panel = make_panel(s, view="domain")
    panel.set_pick(20, 45)
    g = s.grid
    disc = panel.result.meshes["pick"]
    np.testing.assert_allclose(disc.center[:2], (g.xs[20], g.ys[45]), atol=1e-9)
    assert on_screen(panel, "pick")
    img = panel.plotter.screenshot(None)
    x, y = display_of(panel.plotter.renderer, (g.xs[20], g.ys[45], 0.0))
    h = img.shape[0]
    patch = img[int(h - y) - 1 : int(h - y) + 2, int(x) - 1 : int(x) + 2, :3].astype(float)
    orange = np.array([0xFF, 0x9F, 0x1C], float)
    assert np.linalg.norm(patch - orange, axis=-1).max() < 40
    with pytest.raises(ValueError, match="outside the net"):
        panel.set_pick(65, 0)
    assert panel.pick == (20, 45)

    choose(qtbot, panel, "gauss")  # the same vertex: its normal, on the sphere
    net = Pipeline().net(s)
    N = star_normals(net.surface(s.lam), net.phi(0))[20, 45]
    ball = panel.result.meshes["pick"]
    np.testing.assert_allclose(ball.center, 1.01 * N, atol=1e-3)
    assert on_screen(panel, "pick")


def test_a_click_in_the_plane_picks_the_nearest_vertex(qtbot, make_panel):
    s = Session.from_preset("generic").replace(n=64)
    model, panel = make_panel(s, view="domain")
    g = s.grid
    # a point a third of a cell off the vertex (30, 12), towards (31, 13)
    P = (g.xs[30] + g.eps_x / 3, g.ys[12] + g.eps_y / 3, 0.0)
    x, y = display_of(panel.plotter.renderer, P)
    widget = panel.plotter.interactor
    ratio = widget.devicePixelRatioF()
    h = panel.plotter.window_size[1]
    pos = QPoint(round(x / ratio), round((h - y) / ratio))
    with qtbot.waitSignal(panel.picked, timeout=5000) as sig:
        qtbot.mouseClick(widget, Qt.LeftButton, Qt.NoModifier, pos)
    assert sig.args == [30, 12]
    assert panel.pick == (30, 12)
    np.testing.assert_allclose(panel.result.meshes["pick"].center[:2], (g.xs[30], g.ys[12]))
    # outside the box: nothing
    assert panel.pick_at(2, 2) is None


# --- the build animation ---------------------------------------------------------------


def test_build_animation_plays_in_about_five_seconds_and_gives_the_view_back(qtbot, make_panel):
    model, panel = make_panel(view="domain")
    player = panel.player
    t = time.perf_counter()
    with qtbot.waitSignal(player.playingChanged, timeout=LONG, check_params_cb=lambda on: on):
        player.play()
    qtbot.waitUntil(lambda: not player.playing, timeout=LONG)
    elapsed = time.perf_counter() - t
    anim = player.anim
    assert player.shown[0] == 0 and player.shown[-1] == len(anim) - 1
    assert player.shown == sorted(set(player.shown))  # forward, no frame twice
    assert elapsed > 0.8 * player.SECONDS, elapsed  # played, not jumped to the end
    # the last frame is the whole net, on screen
    assert panel.result.meshes["net"].n_points == anim.F[0].shape[0] * anim.F[0].shape[1]
    assert panel.note.text() == views.NOTES["build"]
    assert "The net is complete" in panel.status.text() and panel.back.isVisible()
    with qtbot.waitSignal(panel.drawn, timeout=LONG):
        qtbot.mouseClick(panel.back, Qt.LeftButton)  # Back to the view
    assert not panel.building and not panel.back.isVisible()
    assert panel.result.view == "domain" and on_screen(panel, "plane")


def test_an_edit_stops_the_build_animation(qtbot, make_panel):
    model, panel = make_panel(Session.from_preset("generic").replace(n=64), view="domain")
    player = panel.player
    player.play()
    qtbot.waitUntil(lambda: len(player.shown) >= 2, timeout=LONG)
    with qtbot.waitSignal(panel.drawn, timeout=LONG):
        model.apply("n", n=32)
    assert not player.playing and not panel.building
    assert panel.result.meshes["plane"].n_points == 33 * 33


def test_the_cube_is_offered_by_the_panel_and_its_labels_stay_inside(qtbot, make_panel):
    """The Baecklund cube, a registry entry only, is in the panel's box; chosen with the
    keyboard it is drawn with its closing error in the status and every label inside."""
    import vtk

    from kviewer.app.views_panel import PANEL_VIEWS

    assert PANEL_VIEWS["cube"] == "Baecklund cube"
    model, panel = make_panel(Session.from_preset("generic").replace(n=32))
    choose(qtbot, panel, "cube")
    res = panel.result
    assert res.view == "cube" and res.numbers["closing"] < 1e-12
    ren = panel.current_plotter().renderer
    w, h = ren.GetSize()
    for a in res.actors["labels"]:
        box = [0.0] * 4
        a.GetBoundingBox(ren, box)
        x, y = a.GetPositionCoordinate().GetComputedDisplayValue(ren)
        assert 0 <= x + box[0] and x + box[1] <= w and 0 <= y + box[2] and y + box[3] <= h
        assert isinstance(a, vtk.vtkTextActor)
