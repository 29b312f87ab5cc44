"""Animations and exports driven from the window."""

import imageio.v3 as iio
import numpy as np
import pytest
from PySide6.QtCore import Qt, QTimer
from PySide6.QtWidgets import QPushButton

from kviewer.core.net import solve_net
from kviewer.core.session import Session
from kviewer.core.smooth import solve_smooth


def points(w):
    return np.array(w.scene.meshes["net"].points)


def test_play_and_pause_the_family_animation(window, qtbot):
    window.animation.set_kind("family")
    lam0, pts0 = window.model.session.lam, points(window)
    qtbot.mouseClick(window.animation.play, Qt.LeftButton)
    assert window.animator.playing and window.animation.play.text() == "Pause"
    qtbot.waitUntil(lambda: abs(window.net_frame.lam - lam0) > 0.05, timeout=20000)
    assert np.abs(points(window) - pts0).max() > 1e-3
    assert window.model.undo_stack.count() == 0  # an animation is not an edit
    window.play_action.trigger()  # what Space does
    assert not window.animator.playing
    qtbot.waitUntil(window.is_current, timeout=20000)
    lam_paused = window.net_frame.lam
    qtbot.wait(300)
    assert window.net_frame.lam == lam_paused  # paused: the frame stays
    # lambda stays in its range [1/L, L]
    L = window.animation.L.value()
    assert 1 / L - 1e-9 <= lam_paused <= L + 1e-9


def test_pausing_the_family_leaves_the_session_alone_until_the_frame_is_kept(
    window, qtbot, tmp_path
):
    """Issue 7, case 9: pausing left lambda = 0.896 in the session, saved, not undoable."""
    window.animation.set_kind("family")
    lam0 = window.model.session.lam
    window.animator.start()
    qtbot.waitUntil(lambda: abs(window.net_frame.lam - lam0) > 0.05, timeout=20000)
    window.animator.stop()
    qtbot.waitUntil(window.is_current, timeout=20000)
    paused = window.net_frame.lam
    assert paused != lam0 and window.model.session.lam == lam0
    assert "animation frame" in window.status_grid.text()
    window.save_as(str(tmp_path / "s.json"))
    assert Session.load(tmp_path / "s.json").lam == lam0  # the file has the session
    assert window.model.undo_stack.count() == 0
    window.keep_frame_action.trigger()  # Animate > Keep this frame: one undoable edit
    assert window.model.session.lam == paused and window.model.undo_stack.count() == 1
    window.undo_action.trigger()
    assert window.model.session.lam == lam0
    qtbot.waitUntil(window.is_current, timeout=20000)
    assert window.net_frame.lam == lam0  # an edit shows the session, not the old frame


def test_keeping_a_paused_frame_says_at_once_that_it_is_the_session(window, qtbot):
    """Issue 15: after Animate > Keep this frame the status still said "animation frame
    ... (not in the session)" until the smooth surface arrived."""
    window.animation.set_kind("family")
    lam0 = window.model.session.lam
    window.animator.start()
    qtbot.waitUntil(lambda: abs(window.net_frame.lam - lam0) > 0.05, timeout=20000)
    window.animator.stop()
    qtbot.waitUntil(lambda: window.net_frame.key == window.controller.wanted(), timeout=20000)
    paused = window.net_frame.lam
    assert f"animation frame: lam = {paused:.4g} (not in the session)" in (
        window.status_grid.text()
    )
    window.keep_frame_action.trigger()  # at once, the smooth surface may still be computing
    assert window.model.session.lam == paused
    assert "animation frame" not in window.status_grid.text()
    message = window.statusBar().currentMessage()
    assert f"Kept the animation frame: lam = {paused:.4g} is now the session" in message
    qtbot.waitUntil(window.is_current, timeout=60000)
    assert "animation frame" not in window.status_grid.text()
    assert window.status_message.text() == ""


def test_space_toggles_play(window, qtbot):
    window.activateWindow()
    qtbot.waitUntil(window.isActiveWindow, timeout=5000)
    window.plotter.interactor.setFocus()
    qtbot.keyClick(window.plotter.interactor, Qt.Key_Space)
    assert window.animator.playing
    qtbot.keyClick(window.plotter.interactor, Qt.Key_Space)
    assert not window.animator.playing


def test_the_baecklund_animation_morphs_between_stages(make_window, qtbot):
    w = make_window(Session.from_preset("vacuum"))
    box = w.animation.kind
    texts = [box.itemText(i) for i in range(box.count())]
    assert "Baecklund chain (stages)" in texts and "backlund" not in " ".join(texts)
    w.animation.set_kind("backlund")
    w.animation.seconds.setValue(1.0)
    w.animator.start()
    s = w.model.session
    qtbot.waitUntil(lambda: 0.05 < w.net_frame.stage < 0.95, timeout=20000)
    f = w.net_frame
    # vertex by vertex between the straight line F0 and the pseudosphere F1
    u = f.stage
    F01 = solve_net(s.a0, s.b0, s.r, s.n, backlund=s.chain).surfaces(1.0, [0, 1])
    np.testing.assert_allclose(f.F, (1 - u) * F01[0] + u * F01[1], atol=1e-12)
    w.animator.back_to_session()
    qtbot.waitUntil(lambda: w.is_current() and w.net_frame.stage == 1, timeout=20000)


def test_pausing_the_chain_animation_shows_no_stale_smooth_surface(make_window, qtbot, tmp_path):
    """Issue 7, case 4: after play / pause of a two-step chain, a smooth surface of no
    shown stage stayed on screen (and in a PNG) and the status kept "..."."""
    s = Session.from_preset("generic")
    w = make_window(s.replace(chain=((1.3, 0.5), (0.7, 1.0))))
    w.animation.set_kind("backlund")
    w.animation.seconds.setValue(2.0)
    w.animator.start()
    qtbot.wait(1000)
    # pause inside the chain (each tick moves the blend by 2 / (fps x seconds) = 0.05)
    qtbot.waitUntil(lambda: 0.2 < w.net_frame.stage < 1.6, timeout=20000)
    w.animator.stop()
    # the smooth frame of exactly the paused blend comes, and the readout says its distance
    qtbot.waitUntil(w.is_current, timeout=60000)
    u = w.net_frame.stage
    assert 0 < u < 2 and u == w.controller.override["morph"]
    assert w.smooth_frame.key == w.net_frame.key and w.scene.is_visible("smooth")
    smooth_pts = np.array(w.scene.meshes["smooth"].points)
    sol = solve_smooth(w.model.session.a0, w.model.session.b0, 4.0, backlund=w.model.session.chain)
    k, t = int(u), u - int(u)
    G = (1 - t) * sol.surface(128, 1.0, k) + t * sol.surface(128, 1.0, k + 1)
    np.testing.assert_allclose(smooth_pts, G.transpose(1, 0, 2).reshape(-1, 3), atol=1e-8)
    assert "max |F^eps - F| = " in w.status_error_dist.text()
    running = w.controller.running_jobs()
    assert not running, [(j.name, j.key, j.state) for j in running]


def test_export_a_short_movie_from_the_menu(window, qtbot, tmp_path, answers):
    out = tmp_path / "family.gif"
    answers.queue("export-movie", {"path": str(out), "size": (240, 180), "fps": 5, "seconds": 1.0})
    window.model.apply("n", n=32)
    action = next(
        a
        for m in window.menuBar().findChildren(type(window.menuBar().actions()[0].menu()))
        for a in m.actions()
        if a.text().startswith("Movie")
    )
    action.trigger()
    job = window.exports.jobs[0]
    assert job.running  # in the background: the window goes on answering
    with qtbot.waitSignal(job.finished, timeout=120000):
        pass
    assert job.state == "done", job.error
    assert out.exists()
    assert len(list(iio.imiter(out))) == 5


def test_cancel_a_movie_export_leaves_no_file(window, qtbot, tmp_path):
    out = tmp_path / "x.mp4"
    window.animation.fps.setValue(10)
    window.animation.seconds.setValue(3.0)
    job = window.exports.movie(str(out))
    cancel = window.exports.progress.findChild(QPushButton)
    QTimer.singleShot(1500, cancel.click)  # the dialog's Cancel button
    with qtbot.waitSignal(job.finished, timeout=60000):
        pass
    assert job.state == "cancelled"
    assert list(tmp_path.iterdir()) == []


def test_screenshot_at_twice_the_view_size(window, tmp_path):
    out = tmp_path / "view.png"
    assert window.exports.screenshot(str(out), scale=2, transparent=True)
    img = iio.imread(out)
    size = window.plotter.window_size
    assert img.shape[1] == 2 * size[0] and img.shape[0] == 2 * size[1] and img.shape[2] == 4


@pytest.mark.parametrize("what,ext", [("net", "ply"), ("smooth", "vts"), ("lines", "obj")])
def test_mesh_export_from_the_window(window, qtbot, tmp_path, what, ext):
    import pyvista as pv

    out = tmp_path / f"{what}.{ext}"
    job = window.exports.mesh(str(out), what)
    with qtbot.waitSignal(job.finished, timeout=60000):
        pass
    assert job.state == "done", job.error
    n = window.model.session.n
    assert pv.read(out).n_points == (n + 1) ** 2 * (2 if what == "lines" else 1)


def test_convergence_study_dialog_plots_the_slope(window, qtbot):
    window.animation.k1.setValue(2)
    window.animation.k2.setValue(5)
    dlg = window.open_convergence_study()
    qtbot.waitUntil(lambda: dlg.result is not None, timeout=60000)
    assert 1.9 < dlg.result.slope_smooth < 2.1
    assert "slope" in dlg.status.text() and dlg.save.isEnabled()
    dlg.close()


def test_convergence_dialog_says_a_missing_slope_in_words_not_nan(window, qtbot):
    """Before: two values of k gave "slope nan against the finest net" in the status and
    the legend (a rate against the finest net needs three)."""
    window.animation.k1.setValue(3)
    window.animation.k2.setValue(4)
    dlg = window.open_convergence_study()
    qtbot.waitUntil(lambda: dlg.result is not None, timeout=60000)
    res = dlg.result
    assert dlg.status.text() == (
        f"{res.slope_text('smooth')}, {res.slope_text('finest')} ({res.seconds:.1f} s)"
    )
    assert dlg.status.text().startswith("slope ") and 1.9 < res.slope_smooth < 2.1
    assert "no slope against the finest net (a rate needs two nets coarser" in dlg.status.text()
    (ax,) = dlg.figure.axes
    legend = [t.get_text() for t in ax.get_legend().get_texts()]
    assert "nan" not in dlg.status.text() and not any("nan" in t for t in legend)
    assert [t.get_text() for t in ax.get_xticklabels()] == ["$2^{-3}$", "$2^{-4}$"]  # Fig. 3's
    dlg.close()
