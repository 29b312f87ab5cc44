"""The window's framing follows what the user changes: after a change of the Amsler
angle, of lambda to near its ends, or of the stages shown together, the surface spans at
least half the view and stays clear of the colour legend.

Measured twice: through VTK's own camera (its composite projection matrix), as
tests/scene/test_pictures.py does, not through kviewer's camera module; and on the
picture the view renders (the drawn pixels, with the legend hidden for the moment)."""

from __future__ import annotations

import numpy as np
import pytest


def wait_current(qtbot, w):
    qtbot.waitUntil(w.is_current, timeout=60000)


def framing(w) -> tuple[float, float, float, float]:
    """(x0, x1, y0, y1) in normalised device coordinates of what the window shows."""
    cam = w.plotter.camera
    width, height = w.plotter.window_size
    M = cam.GetCompositeProjectionTransformMatrix(width / height, -1, 1)
    m = np.array([[M.GetElement(i, j) for j in range(4)] for i in range(4)])
    P = w.scene.frame_points()
    q = np.c_[P, np.ones(len(P))] @ m.T
    q = q[:, :2] / q[:, 3:4]
    return q[:, 0].min(), q[:, 0].max(), q[:, 1].min(), q[:, 1].max()


def drawn_pixels(w) -> np.ndarray:
    """What the view draws but its legend, bool (H, W): the pixels unlike the
    background in a picture rendered with the legend hidden for the moment."""
    import pyvista as pv

    from kviewer.scene.scene import COLORS

    legend = w.scene._legend
    legend.set_visible(False)
    try:
        w.plotter.render()  # pyvista's screenshot reads the window as it was last rendered
        img = w.plotter.screenshot(None)[..., :3].astype(float)
    finally:
        legend.set_visible(True)
        w.plotter.render()
    bg = np.array(pv.Color(COLORS["background"]).int_rgb, float)
    return np.abs(img - bg).max(axis=-1) > 12


def assert_framed(w, what: str) -> None:
    x0, x1, y0, y1 = framing(w)
    legend_top = -1.0 + 2.0 * w.scene.legend_fraction()
    assert max(x1 - x0, y1 - y0) / 2 >= 0.5, (what, x0, x1, y0, y1)
    assert x0 >= -1 and x1 <= 1 and y1 <= 1, (what, x0, x1, y0, y1)
    assert y0 >= legend_top, (what, y0, legend_top)  # clear of the phi legend
    # the same on the rendered picture
    d = drawn_pixels(w)
    h, wd = d.shape
    ys, xs = np.nonzero(d)
    assert max((np.ptp(xs) + 1) / wd, (np.ptp(ys) + 1) / h) >= 0.5, what
    edge = d[0].sum() + d[:, 0].sum() + d[:, -1].sum()
    assert edge <= 3, (what, "the surface runs off the view", edge)
    box = d[h - int(np.ceil(w.scene.legend_fraction() * h)) :, int(0.25 * wd) : int(0.75 * wd)]
    assert box.sum() <= 0.002 * box.size, (what, "the surface is over the legend", box.sum())


def test_amsler_angle_keeps_the_surface_framed_and_off_the_legend(window, qtbot):
    window.load_preset("amsler")
    wait_current(qtbot, window)
    assert_framed(window, "amsler")
    window.controls.amsler.setValue(248)  # hundredths of a radian
    wait_current(qtbot, window)
    assert window.model.session.b0.value == pytest.approx(2.48)
    assert_framed(window, "amsler 2.48")


@pytest.mark.parametrize("lam", [0.12, 8.0])
def test_lambda_near_its_ends_keeps_the_surface_framed(window, qtbot, lam):
    window.load_preset("two-soliton")
    wait_current(qtbot, window)
    window.model.apply("Lambda", lam=lam)  # as the lambda slider's edit does
    wait_current(qtbot, window)
    assert_framed(window, f"lambda {lam}")


def test_all_stages_together_keeps_the_chain_framed(window, qtbot):
    window.load_preset("vacuum")
    wait_current(qtbot, window)
    window.backlund.together.setChecked(True)
    wait_current(qtbot, window)
    assert window.model.session.display.show_chain
    assert_framed(window, "all stages together")
