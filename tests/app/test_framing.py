"""The window's framing follows what the user changes: after a change of the Amsler
angle, of lambda to near its ends, or of the stages shown together, the surface spans at
least half the view and stays clear of the colour legend.

Measured through VTK's own camera (its composite projection matrix), as
tests/scene/test_pictures.py does, not through kviewer's camera module."""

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


def assert_framed(w, what: str) -> None:
    x0, x1, y0, y1 = framing(w)
    legend_top = -1.0 + 2.0 * w.scene.legend_fraction()
    assert max(x1 - x0, y1 - y0) / 2 >= 0.5, (what, x0, x1, y0, y1)
    assert x0 >= -1 and x1 <= 1 and y1 <= 1, (what, x0, x1, y0, y1)
    assert y0 >= legend_top, (what, y0, legend_top)  # clear of the phi legend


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
