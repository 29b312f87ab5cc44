"""The Help menu: shortcuts read from the window's actions, the views' notes from their
registry, the paper and the version."""

from PySide6.QtGui import QAction, QKeySequence

from kviewer.app.help import PAPER, version
from kviewer.scene import views


def _menu_titles(window):
    return [a.text().replace("&", "") for a in window.menuBar().actions()]


def test_the_help_menu_is_last_in_the_menu_bar(window):
    assert _menu_titles(window)[-1] == "Help"


def test_the_shortcuts_dialog_lists_every_action_with_a_shortcut(window):
    extra = QAction("A new thing", window)
    extra.setShortcut(QKeySequence("Ctrl+Alt+J"))
    window.addAction(extra)
    dlg = window.help.show_shortcuts()
    t = dlg.table
    rows = {(t.item(r, 1).text(), t.item(r, 2).text()) for r in range(t.rowCount())}
    wanted = {
        (
            a.text().replace("&", ""),
            ", ".join(k.toString(QKeySequence.NativeText) for k in a.shortcuts()),
        )
        for a in window.findChildren(QAction)
        if a.shortcuts()
    }
    assert rows == wanted
    texts = {name for name, _ in rows}
    for name in ("Presentation mode", "Teaching views", "Undo", "Play / Pause", "A new thing"):
        assert name in texts
    menus = {t.item(r, 1).text(): t.item(r, 0).text() for r in range(t.rowCount())}
    assert menus["Presentation mode"] == "View"
    assert menus["A new thing"] == "Window"


def test_what_am_i_looking_at_has_each_views_note(window):
    from PySide6.QtWidgets import QTextBrowser

    dlg = window.help.show_views()

    plain = dlg.findChild(QTextBrowser).toPlainText()
    for v in views.VIEWS.values():
        assert v.title in plain
        assert v.note[:60] in plain
    assert views.NOTES["build"][:60] in plain


def test_the_paper_and_about_say_the_title_authors_and_version(window):
    from PySide6.QtWidgets import QTextBrowser

    paper = window.help.show_paper().findChild(QTextBrowser).toPlainText()
    assert "Nonlinear hyperbolic equations in surface theory" in " ".join(paper.split())
    for name in ("Bobenko", "Matthes", "Suris"):
        assert name in paper
    assert "Nonlinear hyperbolic" in PAPER["title"]
    about = window.help.show_about().findChild(QTextBrowser).toPlainText()
    assert f"kviewer {version()}" in about
    assert version().count(".") >= 1
