"""The window at a projector's 1024 x 768 and at 800 x 600 (issue 18): the 3D view keeps
most of the width, the side panel needs no scrolling at 1024 x 768, and the legend's
title stays inside the 3D view at any width."""

import pytest


def _resize(qtbot, window, w, h):
    window.resize(w, h)
    qtbot.waitUntil(lambda: window.size().toTuple() == (w, h), timeout=5000)
    qtbot.wait(50)
    window.plotter.render()


def _inside(box, renderer):
    w, h = renderer.GetSize()
    x0, x1, y0, y1 = box
    return 0 <= x0 and x1 <= w and 0 <= y0 and y1 <= h


@pytest.mark.parametrize("size", [(1024, 768), (800, 600)])
def test_the_3d_view_gets_most_of_the_width_and_the_legend_title_fits(qtbot, window, size):
    _resize(qtbot, window, *size)
    assert window.plotter.interactor.width() >= 0.45 * window.width()
    legend = window.scene._legend
    assert legend is not None and legend.visible
    box = legend.text_boxes()["title"]
    assert _inside(box, window.plotter.renderer), (box, window.plotter.renderer.GetSize())


def test_at_1024_x_768_the_side_panel_needs_no_scrolling_on_any_tab(qtbot, window):
    _resize(qtbot, window, 1024, 768)
    tabs = window.layout_fit.tabs
    for i in range(tabs.count()):
        tabs.setCurrentIndex(i)
        qtbot.wait(20)
        assert window.panel_scroll.verticalScrollBar().maximum() == 0, tabs.tabText(i)
        assert tabs.minimumSizeHint().height() <= window.panel_scroll.viewport().height()


def test_in_a_narrow_window_the_curve_editors_are_a_tab_and_come_back_when_it_widens(qtbot, window):
    _resize(qtbot, window, 800, 600)
    tabs = window.layout_fit.tabs
    assert tabs.indexOf(window.editor_panel) == 0
    _resize(qtbot, window, 1500, 950)
    assert tabs.indexOf(window.editor_panel) == -1 and window.editor_panel.isVisible()
    assert window.plotter.interactor.width() >= 0.45 * window.width()


def test_a_new_window_fits_its_screen(window):
    avail = window.screen().availableGeometry()
    assert window.width() <= avail.width() and window.height() <= avail.height()


def test_the_default_size_is_fitted_to_a_small_screen():
    from PySide6.QtCore import QRect

    from kviewer.app.layout import default_size

    class Screen:
        def availableGeometry(self):
            return QRect(0, 0, 1024, 740)  # 1024 x 768 less a task bar

    s = default_size(Screen())
    assert s.width() <= 1024 and s.height() <= 740


def test_a_legend_title_is_made_smaller_to_fit_a_very_narrow_view():
    import numpy as np
    import pyvista as pv

    from kviewer.scene.legend import ColorLegend

    p = pv.Plotter(off_screen=True, window_size=(140, 400))
    p.add_mesh(pv.Sphere(), scalars=np.linspace(0, 1, pv.Sphere().n_points))
    legend = ColorLegend(p.renderer)
    lut = p.mapper.lookup_table
    legend.set(lut, 0.0, 1.0, [(0.0, "0"), (1.0, "1")], "phi, the angle of the asymptotic lines")
    p.render()
    box = legend.text_boxes()["title"]
    inside = _inside(box, p.renderer)
    p.close()
    assert inside, box
