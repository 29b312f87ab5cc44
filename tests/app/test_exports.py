"""The export dialogs, the pictures they write (size, provenance, vector formats) and
presentation mode, driven as a person would."""

from __future__ import annotations

import os
import xml.etree.ElementTree as ET

import numpy as np
from PIL import Image
from PySide6.QtCore import Qt

from kviewer.core.session import Session
from tests.test_provenance import LINE_COLOURS, svg_stroke_paths


def _wait(qtbot, job):
    assert job is not None
    with qtbot.waitSignal(job.finished, timeout=120000):
        pass
    assert job.state == "done", job.error


def press(qtbot, window, key):
    """A key as a person presses it: into the active window (shortcuts need one)."""
    window.activateWindow()
    qtbot.waitUntil(window.isActiveWindow, timeout=5000)
    qtbot.keyClick(window, key)


def _menu_action(window, text):
    for menu in window.menuBar().findChildren(type(window.menuBar().actions()[0].menu())):
        for a in menu.actions():
            if a.text().startswith(text):
                return a
    raise AssertionError(f"no menu action {text!r}")


def test_picture_dialog_remembers_its_values_and_writes_the_size_asked(
    window, qtbot, tmp_path, answers
):
    from kviewer.app.export_dialogs import PictureDialog

    first = PictureDialog(window)
    assert first.values()["size"] == (1920, 1080)  # the default
    out = tmp_path / "pic.png"
    answers.queue(
        "export-picture",
        {"path": str(out), "size": (800, 450), "background": "#ffffff", "scale": 1},
    )
    _menu_action(window, "Picture").trigger()
    job = window.exports.jobs[0]
    assert job.running  # on a worker: the window goes on answering
    _wait(qtbot, job)
    img = Image.open(out)
    assert img.size == (800, 450)  # exactly the size asked, not the view's
    assert np.asarray(img)[2, 2, :3].tolist() == [255, 255, 255]  # the background asked
    assert Session.load(out) == window.controller.shown_session()
    again = PictureDialog(window)  # the next opening starts where the last one ended
    v = again.values()
    assert v["size"] == (800, 450) and v["background"] == "#ffffff"
    assert os.path.dirname(v["path"]) == str(tmp_path)


def test_a_picture_opens_as_the_scene_it_shows(window, qtbot, tmp_path, answers):
    window.load_preset("amsler")
    qtbot.waitUntil(window.is_current, timeout=60000)
    window.model.apply("n", n=40)
    qtbot.waitUntil(window.is_current, timeout=60000)
    shown = window.model.session
    out = tmp_path / "amsler.png"
    _wait(qtbot, window.exports.picture(str(out), size=(640, 360)))
    window.load_preset("generic")
    qtbot.waitUntil(window.is_current, timeout=60000)
    answers.queue("open-path", str(out))
    _menu_action(window, "&Open").trigger()  # File > Open
    qtbot.waitUntil(lambda: window.model.session == shown, timeout=30000)
    assert window.path is None  # untitled: Save never writes JSON over the picture
    qtbot.waitUntil(window.is_current, timeout=60000)


def test_vector_pictures_from_the_window(window, qtbot, tmp_path):
    window.model.apply("n", n=32)
    qtbot.waitUntil(window.is_current, timeout=60000)
    svg, pdf = tmp_path / "v.svg", tmp_path / "v.pdf"
    _wait(qtbot, window.exports.picture(str(svg), size=(640, 360)))
    root = ET.parse(svg).getroot()
    assert root.get("width").startswith("640") and root.get("height").startswith("360")
    counts = svg_stroke_paths(svg)
    assert all(counts.get(c, 0) >= 10 for c in LINE_COLOURS), counts
    _wait(qtbot, window.exports.picture(str(pdf), size=(640, 360)))
    assert pdf.read_bytes().startswith(b"%PDF") and pdf.stat().st_size > 10000


def test_a_refused_picture_says_why_and_writes_nothing(window, tmp_path):
    assert window.exports.picture(str(tmp_path / "x.jpg")) is None
    assert ".png, .svg or .pdf" in window.status_message.text()
    assert window.exports.picture(str(tmp_path / "x.png"), background="nocolour") is None
    assert "background" in window.status_message.text()
    assert list(tmp_path.iterdir()) == []


def test_movie_dialog_remembers_and_the_movie_carries_its_session(window, qtbot, tmp_path, answers):
    from kviewer.app.export_dialogs import MovieDialog

    window.model.apply("n", n=16)
    qtbot.waitUntil(window.is_current, timeout=60000)
    out = tmp_path / "fam.gif"
    answers.queue(
        "export-movie",
        {"path": str(out), "size": (160, 120), "fps": 4, "seconds": 1.0, "framing": "fixed"},
    )
    _menu_action(window, "Movie").trigger()
    _wait(qtbot, window.exports.jobs[0])
    img = Image.open(out)
    assert img.size == (160, 120) and img.n_frames == 4
    assert Session.from_json(img.info["comment"]) == window.model.session
    v = MovieDialog(window, window.animation.settings()).values()
    assert v["size"] == (160, 120) and v["settings"].fps == 4
    assert v["settings"].framing == "fixed" and v["path"].endswith(".gif")


def test_presentation_mode_shows_only_the_view_and_f11_or_escape_leave_it(window, qtbot):
    panels = (window.editor_panel, window.panel_scroll, window.menuBar(), window.statusBar())
    assert all(w.isVisible() for w in panels)
    legend = window.scene._legend
    fs = legend.geometry(100, 800)["fs"]
    press(qtbot, window, Qt.Key_F11)
    assert window.presenting
    qtbot.waitUntil(window.isFullScreen, timeout=5000)
    assert not any(w.isVisible() for w in panels)
    assert window.plotter.interactor.isVisible()
    assert legend.geometry(100, 800)["fs"] > 1.5 * fs  # large text
    press(qtbot, window, Qt.Key_F11)  # F11 works without the (hidden) menu bar
    assert not window.presenting
    qtbot.waitUntil(lambda: not window.isFullScreen(), timeout=5000)
    assert all(w.isVisible() for w in panels)
    assert legend.geometry(100, 800)["fs"] == fs
    press(qtbot, window, Qt.Key_F11)
    assert window.presenting
    press(qtbot, window, Qt.Key_Escape)
    assert not window.presenting and all(w.isVisible() for w in panels)


def test_escape_is_still_the_status_bars_cancel_outside_presentation_mode(window, qtbot):
    """Qt gives a key to one enabled shortcut: outside presentation mode Esc belongs to
    the status bar's Cancel; the action that leaves presentation mode is enabled only in
    it (where the status bar, and the button, are hidden)."""
    assert window.cancel_button.shortcut().toString() == "Esc"
    assert not window.leave_presentation_action.isEnabled()
    window.toggle_presentation(True)
    assert window.leave_presentation_action.isEnabled()
    assert not window.cancel_button.isVisible()
    window.toggle_presentation(False)
    assert not window.leave_presentation_action.isEnabled()
    window.controls.n.setValue(4096)
    window.controls.n.editingFinished.emit()
    qtbot.waitUntil(lambda: window.cancel_button.isVisible(), timeout=5000)
    window.cancel_button.animateClick()  # what its shortcut does
    qtbot.waitUntil(lambda: window.model.session.n == 128, timeout=5000)
    qtbot.waitUntil(window.is_current, timeout=60000)


def test_the_picture_written_is_the_picture_previewed(window, qtbot, tmp_path):
    """The teacher turns the view, exports: the PNG shows that view, as the dialog's
    preview does (the window's camera goes to the off-screen render, widened to the
    aspect)."""
    from kviewer.app.export_dialogs import PictureDialog

    window.plotter.camera.Azimuth(50)
    window.plotter.camera.Elevation(20)
    window.plotter.render()
    dialog = PictureDialog(window, window.scene.screenshot(None))
    dialog.width_box.setValue(640)
    dialog.height_box.setValue(400)
    shown = (
        dialog.preview.pixmap()
        .toImage()
        .convertToFormat(dialog.preview.pixmap().toImage().Format.Format_RGB888)
    )
    pw, ph = shown.width(), shown.height()
    preview = np.frombuffer(shown.constBits(), np.uint8).reshape(ph, shown.bytesPerLine())
    preview = preview[:, : 3 * pw].reshape(ph, pw, 3).astype(float)
    out = tmp_path / "turned.png"
    _wait(qtbot, window.exports.picture(str(out), size=(pw, ph)))
    written = np.asarray(Image.open(out).convert("RGB"), dtype=float)
    assert written.shape == preview.shape
    bg = np.array([0xEE, 0xF0, 0xF2], dtype=float)
    # the surface's pixels in each, above the legend (the picture's own, sized for it)
    top = round(0.7 * ph)
    a = np.abs(preview[:top] - bg).sum(axis=2) > 40
    b = np.abs(written[:top] - bg).sum(axis=2) > 40
    overlap = np.count_nonzero(a & b) / np.count_nonzero(a | b)
    assert overlap > 0.8, overlap  # a view framed anew (as before) overlaps 0.25
    assert np.abs(preview[:top] - written[:top]).mean() < 15


def test_a_picture_of_a_tall_view_keeps_all_the_view_shows(make_window, qtbot, tmp_path):
    """A teacher paused the Amsler surface's family at lambda = 0.35 (a long, thin
    surface) in a tall 3D view and exported the default 1920 x 1080 picture: the view
    was cut to 16:9 about its centre, and the surface's ends were missing. The picture
    now shows all the view does, with more room at the sides."""
    window = make_window(Session.from_preset("amsler"))
    window.resize(1100, 1000)
    window.model.apply("lambda", lam=0.35)
    qtbot.waitUntil(window.is_current, timeout=60000)
    w, h = window.plotter.window_size
    assert w / h < 1.2, (w, h)  # a view taller than the picture's 16:9
    bg = np.array([0xEE, 0xF0, 0xF2], dtype=float)

    def drawn_rows(img: np.ndarray) -> np.ndarray:
        ink = np.abs(np.asarray(img[..., :3], dtype=float) - bg).sum(axis=2) > 40
        return np.flatnonzero(ink.any(axis=1))

    seen = drawn_rows(window.scene.screenshot(None))
    assert seen[0] > 2  # the window shows the top end of the surface
    out = tmp_path / "family.png"
    _wait(qtbot, window.exports.picture(str(out)))
    written = np.asarray(Image.open(out).convert("RGB"))
    assert written.shape[:2] == (1080, 1920)
    rows = drawn_rows(written)
    assert rows[0] > 2, "the top end of the surface is cut off"
    # the surface spans about the same fraction of the height as in the window
    assert abs((rows[-1] - rows[0]) / 1080 - (seen[-1] - seen[0]) / h) < 0.2


def test_a_picture_exported_after_a_long_session_is_not_black(make_window, qtbot, tmp_path):
    # windows opened and closed, each with every teaching view drawn, then an export: in
    # one process off-screen pictures were seen to come out black after hundreds of
    # windows (they come from EGL windows now, apart from the views' GLX contexts)
    for _ in range(3):
        w = make_window()
        w.views_dock.show()
        for view in ("gauss", "domain", "bianchi", "cube"):
            w.views_panel.set_view(view)
            qtbot.waitUntil(lambda: not w.views_panel.busy, timeout=120000)
        w.close()
    window = make_window()
    out = tmp_path / "late.png"
    _wait(qtbot, window.exports.picture(str(out), size=(480, 320)))
    img = np.asarray(Image.open(out).convert("RGB")).astype(int)
    centre = img[80:240, 120:360]
    assert centre.max() > 100 and centre.std() > 10  # the surface, not a black frame


def test_the_window_prompter_shows_the_real_export_dialog(make_window, qtbot):
    """Without the tests' answers: File > Export > Picture opens the dialog itself
    (modal); Cancel writes nothing, Save hands its values over."""
    from PySide6.QtCore import QTimer

    from kviewer.app.export_dialogs import PictureDialog

    w = make_window(real_questions=True)
    dialog = PictureDialog(w)
    QTimer.singleShot(300, dialog.reject)
    assert w.prompter.fill(dialog) is None
    dialog = PictureDialog(w)
    QTimer.singleShot(300, dialog.accept)
    values = w.prompter.fill(dialog)
    assert values == dialog.values() and values["path"].endswith(".png")
