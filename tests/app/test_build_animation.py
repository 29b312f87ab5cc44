"""Animate > Build the net in the window: the panel says it is building (not the view
chosen before), says when the net is complete, and its labels count the session's net,
with the indices the vertex inspector uses."""

from PySide6.QtCore import Qt

LONG = 60000


def test_build_the_net_says_what_it_shows_when_it_ends_and_counts_the_sessions_net(window, qtbot):
    panel, player = window.views_panel, window.views_panel.player
    with qtbot.waitSignal(player.playingChanged, timeout=LONG, check_params_cb=lambda on: on):
        window.build_action.trigger()
    assert window.views_dock.isVisible()
    # the box of views (still on the Gauss map) gives its place to what is shown
    assert not panel.combo.isVisible()
    assert panel.building_label.isVisible() and "Build the net" in panel.building_label.text()
    qtbot.waitUntil(lambda: player.anim is not None and bool(player.shown), timeout=LONG)
    anim = player.anim
    g = window.model.session.grid
    # the shown net is every k-th vertex; the labels count the session's lattice
    assert anim.F[0].shape[0] - 1 < g.nx
    last = max(g.i0, g.nx - g.i0) + max(g.j0, g.ny - g.j0)
    hirota = [t for t, fr in enumerate(anim.frames) if fr.phase == "hirota"]
    assert anim.reached(hirota[-1]) == (last, last)
    assert f"≤ {last} (of {last})" in anim.caption_of(hirota[-1]).replace("  ", " ")
    assert anim.reached(hirota[1])[0] >= 1
    qtbot.waitUntil(lambda: not player.playing, timeout=LONG)
    assert f"The net is complete: {g.nx} x {g.ny} cells" in panel.status.text()
    assert panel.back.isVisible()
    qtbot.mouseClick(panel.back, Qt.LeftButton)
    assert panel.combo.isVisible() and not panel.building_label.isVisible()
