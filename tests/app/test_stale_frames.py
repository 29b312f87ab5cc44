"""What is on screen while a new surface is being solved (issue 15): the previous frame,
drawn as it was (its lines, its legend, its display options) and dimmed, never the new
session's lines over the old net; the busy state says so."""

import time

import numpy as np
from PySide6.QtCore import Qt
from PySide6.QtGui import QAction

from kviewer.core.curves import Constant
from kviewer.core.pipeline import FrameKey
from kviewer.core.session import Session
from kviewer.scene.meshes import grid_points
from kviewer.scene.render import axis_lines
from kviewer.scene.scene import COLORS


def ink(window) -> float:
    """How far the 3D view's pixels are from the background, on average (0: empty)."""
    img = np.asarray(window.scene.screenshot(None)[..., :3], dtype=float)
    bg = np.array([int(COLORS["background"][k : k + 2], 16) for k in (1, 3, 5)], dtype=float)
    return float(np.abs(img - bg).mean())


def preset_action(window, title: str) -> QAction:
    menu = next(m for m in window.menuBar().actions() if m.text() == "&Presets").menu()
    return next(a for a in menu.actions() if a.text() == title)


def test_a_chosen_preset_dims_the_old_surface_and_draws_none_of_the_new_lines_on_it(
    window, qtbot, monkeypatch
):
    import time

    import kviewer.core.pipeline as pipeline

    solve = pipeline.solve_net

    def slow(*args, **kwargs):  # a slower machine, or a larger net: longer than STALE_MS
        time.sleep(1.5)
        return solve(*args, **kwargs)

    monkeypatch.setattr(pipeline, "solve_net", slow)
    old = window.net_frame
    assert not window.scene.is_visible("highlight")
    clear = ink(window)
    preset_action(window, "Amsler surface").trigger()  # Presets > Amsler surface
    # at once: the generic net as it was drawn (not drawn again, not yet dimmed)
    s = window.model.session
    assert s.preset == "amsler" and s.display.highlight_axes
    assert window.net_frame is old and not window.is_current()
    net = window.scene.meshes["net"]
    np.testing.assert_array_equal(np.asarray(net.points), grid_points(old.F))
    assert not window.scene.is_visible("highlight") and not window.scene.dimmed
    # after STALE_MS, while the Amsler net is solved: the generic net as it was, dimmed;
    # Amsler's axes are not drawn over it
    qtbot.waitUntil(lambda: window.scene.dimmed, timeout=5000)
    assert window.net_frame is old and not window.is_current()
    np.testing.assert_array_equal(np.asarray(net.points), grid_points(old.F))
    assert not window.scene.is_visible("highlight")
    assert ink(window) < 0.6 * clear
    assert window.status_busy.text().startswith("previous surface (dimmed) while solving")
    # the Amsler net arrives: with its axes, not dimmed, and the busy state says nothing
    # of a previous surface
    qtbot.waitUntil(
        lambda: window.net_frame.key.data == FrameKey.of(window.model.session).data,
        timeout=60000,
    )
    frame = window.net_frame
    assert not window.scene.dimmed and window.scene.is_visible("highlight")
    np.testing.assert_allclose(
        np.asarray(window.scene.meshes["highlight"].points), np.concatenate(axis_lines(frame))
    )
    np.testing.assert_array_equal(np.asarray(net.points), grid_points(frame.F))
    assert "previous" not in window.status_busy.text()
    assert ink(window) > 0.6 * clear


def _count_drawn(monkeypatch) -> list:
    import kviewer.app.window as window_module

    drawn = []
    show = window_module.show_frames

    def counted(scene, s, net, smooth):
        drawn.append((net, smooth))
        return show(scene, s, net, smooth)

    monkeypatch.setattr(window_module, "show_frames", counted)
    return drawn


def _slow_smooth_frames(monkeypatch, seconds: float = 1.0) -> None:
    """Every smooth frame of the window's controller comes ``seconds`` late."""
    import kviewer.app.controller as controller_module

    job = controller_module._smooth_job

    def slow(*args):
        time.sleep(seconds)
        return job(*args)

    monkeypatch.setattr(controller_module, "_smooth_job", slow)


def test_a_preset_solved_quickly_is_drawn_once_with_its_smooth_surface(window, qtbot, monkeypatch):
    """Choosing a preset drew the previous surface again at once, dimmed, before the new
    net that came some 20 ms later (a render of 100-150 ms in software GL, spent before
    the new surface could be drawn); the smooth frame was drawn twice when the
    controller found it kept before its job's end was handled (a second render of 250 ms);
    and the new net was drawn alone before its smooth surface came, a render that took
    the cores from the smooth solve (the whole picture of the Amsler preset came 25 %
    later). Now the new net waits for its smooth surface (at most HOLD_MS) and the
    two are drawn in one picture."""
    drawn = _count_drawn(monkeypatch)
    window._stale_timer.setInterval(60000)  # however slow the machine: never dimmed here
    window.controller._hold.setInterval(60000)  # nor shown alone
    preset_action(window, "Amsler surface").trigger()
    qtbot.waitUntil(window.is_current, timeout=60000)
    new = FrameKey.of(window.model.session).data
    assert [net.key.data for net, _ in drawn] == [new]
    assert drawn[0][1] is window.smooth_frame
    assert not window.scene.dimmed


def test_a_new_net_whose_smooth_surface_is_slow_is_shown_alone_after_the_hold(
    window, qtbot, monkeypatch
):
    """The hold has an end: a net whose smooth surface takes longer than HOLD_MS is
    drawn alone (not dimmed: it is the surface asked for), then with its smooth surface."""
    drawn = _count_drawn(monkeypatch)
    window._stale_timer.setInterval(60000)
    window.controller._hold.setInterval(50)
    _slow_smooth_frames(monkeypatch)
    preset_action(window, "Amsler surface").trigger()
    qtbot.waitUntil(window.is_current, timeout=60000)
    new = FrameKey.of(window.model.session).data
    assert [net.key.data for net, _ in drawn] == [new, new]
    assert drawn[0][1] is None and drawn[1][1] is window.smooth_frame
    assert not window.scene.dimmed


def test_a_drag_begun_while_a_new_net_waits_shows_the_drags_frames_not_the_held_one(
    window, qtbot, monkeypatch
):
    """A knot grabbed while the new surface's net waited for its smooth surface: the held
    net (at the full n) outlived the hold into the drag, kept the drag's nets from being
    solved until its smooth surface came, and was then drawn, stale, among them."""
    drawn = _count_drawn(monkeypatch)
    window._stale_timer.setInterval(60000)
    window.controller._hold.setInterval(60000)
    _slow_smooth_frames(monkeypatch)
    preset_action(window, "Amsler surface").trigger()
    qtbot.waitUntil(lambda: window.controller.holding, timeout=60000)
    full = FrameKey.of(window.model.session)
    window.model.begin_drag()
    window.model.preview(a0=Constant(0.05))
    c = window.controller
    qtbot.waitUntil(
        lambda: c.net_frame is not None and c.net_frame.key == c.wanted(), timeout=60000
    )
    assert c.wanted().n < full.n  # the drag's preview resolution
    assert all(net.key != full for net, _ in drawn)  # the held net never drawn
    window.model.end_drag("Drag")
    qtbot.waitUntil(window.is_current, timeout=60000)


def test_the_smooth_surface_turned_off_while_a_new_net_waits_shows_the_net_at_once(
    window, qtbot, monkeypatch
):
    window.controller._hold.setInterval(60000)
    _slow_smooth_frames(monkeypatch)
    preset_action(window, "Amsler surface").trigger()
    qtbot.waitUntil(lambda: window.controller.holding, timeout=60000)
    window.model.apply("Smooth surface", show_smooth=False)
    assert not window.controller.holding and window.is_current()  # no wait for the hold


def test_lambdas_slider_moved_on_shows_its_nets_before_their_smooth_surfaces(
    window, qtbot, monkeypatch
):
    """Edits in a stream (lambda's slider moved on while the smooth surfaces take longer
    than the steps): each net waited for its smooth surface, the next edit dropped it,
    and no net was shown until the slider stopped."""
    window.controller._hold.setInterval(60000)
    _slow_smooth_frames(monkeypatch)
    c = window.controller
    for k in range(4):
        window.model.apply("Lambda", lam=1.1 + 0.1 * k)
        qtbot.waitUntil(
            lambda: c.holding or (c.net_frame is not None and c.net_frame.key == c.wanted()),
            timeout=60000,
        )
    # the last net is shown while its smooth surface is still being computed
    qtbot.waitUntil(lambda: c.net_frame.key == c.wanted(), timeout=3000)
    assert not c.smooth_ok(c.net_frame)
    qtbot.waitUntil(window.is_current, timeout=60000)


def test_an_edit_that_is_quickly_undone_leaves_the_surface_undimmed(window, qtbot):
    window.model.apply("lambda", lam=2.0)
    window.model.undo_stack.undo()  # back to the frame shown before it was replaced
    assert not window.controller.shown_is_stale()
    qtbot.wait(400)  # longer than STALE_MS
    assert not window.scene.dimmed and "previous" not in window.status_busy.text()


def test_a_slow_edit_dims_the_surface_until_its_own_arrives(make_window, qtbot, monkeypatch):
    import time

    import kviewer.core.pipeline as pipeline

    window = make_window(Session.from_preset("amsler").replace(n=2048))
    old = window.net_frame
    net = window.scene.meshes["net"]
    solve = pipeline.solve_net

    def slow(*args, **kwargs):  # a slower machine, or a larger net: longer than STALE_MS
        time.sleep(1.5)
        return solve(*args, **kwargs)

    monkeypatch.setattr(pipeline, "solve_net", slow)
    window.controls.amsler.setFocus()
    qtbot.keyClick(window.controls.amsler, Qt.Key_Right)  # b0 = 1.21: 2049^2 vertices
    assert window.model.session.b0 == Constant(1.21)
    qtbot.waitUntil(lambda: window.scene.dimmed or window.net_frame is not old, timeout=60000)
    # after STALE_MS, and before the new net: the old one, as it was, dimmed
    assert window.net_frame is old and window.scene.dimmed
    np.testing.assert_array_equal(np.asarray(net.points), grid_points(old.F))
    assert window.scene.is_visible("highlight")  # its own axes (the session's as well)
    assert window.status_busy.text().startswith("previous surface (dimmed) while solving")
    qtbot.waitUntil(lambda: window.net_frame is not old, timeout=60000)
    assert not window.scene.dimmed and window.net_frame.key.data[1] == Constant(1.21)
    assert "previous" not in window.status_busy.text()
