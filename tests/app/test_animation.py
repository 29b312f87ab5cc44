"""Animations and exports driven from the window."""

import imageio.v3 as iio
import numpy as np
import pytest
from PySide6.QtCore import Qt, QTimer
from PySide6.QtWidgets import QFileDialog

from kviewer.core.session import Session


def points(w):
    return np.array(w.scene.meshes["net"].points)


def test_play_and_pause_the_family_animation(window, qtbot):
    window.animation.kind.setCurrentText("family")
    lam0, pts0 = window.model.session.lam, points(window)
    qtbot.mouseClick(window.animation.play, Qt.LeftButton)
    assert window.animator.playing and window.animation.play.text() == "Pause"
    qtbot.waitUntil(lambda: abs(window.net_frame.lam - lam0) > 0.05, timeout=20000)
    assert np.abs(points(window) - pts0).max() > 1e-3
    assert window.model.undo_stack.count() == 0  # an animation is not an edit
    window.play_action.trigger()  # what Space does
    assert not window.animator.playing
    lam_paused = window.model.session.lam
    qtbot.wait(300)
    assert window.model.session.lam == lam_paused
    # lambda stays in its range [1/L, L]
    L = window.animation.L.value()
    assert 1 / L - 1e-9 <= lam_paused <= L + 1e-9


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
    w.animation.kind.setCurrentText("backlund")
    w.animation.seconds.setValue(1.0)
    w.animator.start()
    qtbot.waitUntil(lambda: 0.05 < w.net_frame.stage < 0.95, timeout=20000)
    f = w.net_frame
    # vertex by vertex between the straight line F0 and the pseudosphere F1
    u = f.stage
    F01 = w.service._workers["net"].pipeline.net(w.model.session).surfaces(1.0, [0, 1])
    np.testing.assert_allclose(f.F, (1 - u) * F01[0] + u * F01[1], atol=1e-12)
    w.animator.stop()
    qtbot.waitUntil(lambda: w.is_current() and w.net_frame.stage == 1, timeout=20000)


def test_export_a_short_movie_from_the_menu(window, qtbot, tmp_path, monkeypatch):
    out = tmp_path / "family.gif"
    monkeypatch.setattr(QFileDialog, "getSaveFileName", lambda *a, **k: (str(out), ""))
    window.animation.fps.setValue(5)
    window.animation.seconds.setValue(1.0)
    window.model.apply("n", n=32)
    action = next(
        a
        for m in window.menuBar().findChildren(type(window.menuBar().actions()[0].menu()))
        for a in m.actions()
        if a.text().startswith("Movie")
    )
    action.trigger()
    assert out.exists()
    assert len(list(iio.imiter(out))) == 5


def test_cancel_a_movie_export_leaves_no_file(window, qtbot, tmp_path):
    out = tmp_path / "x.mp4"
    window.animation.fps.setValue(10)
    window.animation.seconds.setValue(3.0)
    QTimer.singleShot(0, lambda: window.movie_progress.cancel())
    assert not window.export_movie(str(out))
    assert list(tmp_path.iterdir()) == []


def test_screenshot_at_twice_the_view_size(window, tmp_path):
    out = tmp_path / "view.png"
    assert window.export_screenshot(str(out), scale=2, transparent=True)
    img = iio.imread(out)
    size = window.plotter.window_size
    assert img.shape[1] == 2 * size[0] and img.shape[0] == 2 * size[1] and img.shape[2] == 4


@pytest.mark.parametrize("what,ext", [("net", "ply"), ("smooth", "vts"), ("lines", "obj")])
def test_mesh_export_from_the_window(window, tmp_path, what, ext):
    import pyvista as pv

    out = tmp_path / f"{what}.{ext}"
    assert window.export_mesh(str(out), what)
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
