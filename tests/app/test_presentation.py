"""Presentation mode (F11) for a lecture: only the 3D view, full screen, and PageDown /
PageUp through prepared views (the stages of the chain, the associated family); Esc
gives back every dock and panel and the frame that was shown."""

import pytest
from PySide6.QtCore import Qt

from kviewer.app.presentation import LAM_FACTORS, slides


def press(qtbot, window, key):
    window.activateWindow()
    qtbot.waitUntil(window.isActiveWindow, timeout=5000)
    qtbot.keyClick(window, key)


def test_the_steps_are_the_session_each_stage_and_the_associated_family():
    from kviewer.core.session import Session

    s = Session.from_preset("generic")
    assert slides(s) == [{}] + [{"lam": s.lam * f} for f in LAM_FACTORS]
    s2 = s.replace(chain=((0.4, 0.3), (0.6, 0.1)))
    assert [x.get("morph") for x in slides(s2)[1:4]] == [0.0, 1.0, 2.0]


def test_presentation_hides_every_dock_steps_and_restores_all(window, qtbot):
    qtbot.mouseClick(window.backlund.add, Qt.LeftButton)
    qtbot.waitUntil(window.is_current, timeout=60000)
    s = window.model.session
    assert len(s.chain) == 1
    window.inspector_dock.show()
    panels = [window.editor_panel, window.panel_scroll, window.menuBar(), window.statusBar()]
    docks = [window.inspector_dock]
    assert all(w.isVisible() for w in panels + docks)
    assert not window.views_dock.isVisible()

    press(qtbot, window, Qt.Key_F11)
    assert window.presenting
    qtbot.waitUntil(window.isFullScreen, timeout=5000)
    assert not any(w.isVisible() for w in panels + docks)
    assert window.plotter.interactor.isVisible()
    qtbot.waitUntil(lambda: window.plotter.interactor.width() >= 0.95 * window.width())

    seen = []
    for key, want in (
        (Qt.Key_PageDown, {"morph": 0.0}),
        (Qt.Key_Right, {"morph": 1.0}),
        (Qt.Key_PageDown, {"lam": s.lam * LAM_FACTORS[0]}),
    ):
        press(qtbot, window, key)
        assert window.controller.override == want
        qtbot.waitUntil(window.is_current, timeout=60000)
        seen.append((window.net_frame.stage, window.net_frame.key.lam))
    assert seen[0][0] == 0 and seen[1][0] == 1
    assert seen[2][1] == pytest.approx(s.lam * LAM_FACTORS[0])
    press(qtbot, window, Qt.Key_PageUp)
    assert window.controller.override == {"morph": 1.0}
    assert window.model.session == s  # nothing written into the session, no undo step

    press(qtbot, window, Qt.Key_Escape)
    assert not window.presenting
    qtbot.waitUntil(lambda: not window.isFullScreen(), timeout=5000)
    assert all(w.isVisible() for w in panels + docks)
    assert not window.views_dock.isVisible()
    assert window.controller.override == {}
    qtbot.waitUntil(window.is_current, timeout=60000)
    assert window.net_frame.stage == 1 and window.net_frame.key.lam == s.lam
    # outside presentation mode the arrows are not taken from the editors
    assert not window.slides.next_action.isEnabled()
