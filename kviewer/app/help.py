"""The window's Help menu: the keyboard shortcuts, what each view shows, the paper, About.

Nothing here is a hand-kept list: the shortcuts are read from the window's actions when
the dialog opens (an action added later is listed), the notes from the views' registry
(:data:`kviewer.scene.views.VIEWS` and the build animation's note), the version from the
installed package's metadata. The :class:`~kviewer.app.window.MainWindow` builds it
last, after every other menu.
"""

from __future__ import annotations

import html
from importlib import metadata

from PySide6.QtGui import QAction, QKeySequence
from PySide6.QtWidgets import (
    QDialog,
    QDialogButtonBox,
    QHeaderView,
    QMenu,
    QTableWidget,
    QTableWidgetItem,
    QTextBrowser,
    QVBoxLayout,
    QWidget,
)

import kviewer

from ..scene import views

__all__ = ["PAPER", "HelpMenu", "shortcuts", "version"]

PAPER = {
    # \title and \author of bobenko-matthes-suris-k-surfaces.tex
    "authors": "A. I. Bobenko, D. Matthes, Yu. B. Suris",
    "title": "Nonlinear hyperbolic equations in surface theory: integrable discretizations "
    "and approximation results",
    "where": "Institut für Mathematik, Technische Universität Berlin",
}
"""The paper whose discrete K-surfaces kviewer draws (equation names such as
dABeqnHirota in the notes are its labels)."""


def version() -> str:
    """The installed kviewer's version (the package's own ``__version__`` when it runs
    from a source tree that is not installed)."""
    try:
        return metadata.version("kviewer")
    except metadata.PackageNotFoundError:
        return kviewer.__version__


def _menu_paths(window) -> dict[int, str]:
    """id(action) -> the menus it is in ("View", "File > Export"), from the menu bar."""
    paths: dict[int, str] = {}

    def walk(menu: QMenu, path: str) -> None:
        for act in menu.actions():
            if act.menu() is not None:
                walk(act.menu(), f"{path} > {act.text().replace('&', '')}")
            elif not act.isSeparator():
                paths.setdefault(id(act), path)

    for top in window.menuBar().actions():
        if top.menu() is not None:
            walk(top.menu(), top.text().replace("&", ""))
    return paths


def shortcuts(window) -> list[tuple[str, str, str]]:
    """Every action of ``window`` that has a shortcut, as (menu, action, keys), in the
    menus' order (actions in no menu last, under "Window"); each action once."""
    paths = _menu_paths(window)
    seen, rows = set(), []
    acts = [a for a in window.findChildren(QAction) if a.shortcuts()]
    for act in acts:
        if id(act) in seen:
            continue
        seen.add(id(act))
        keys = ", ".join(k.toString(QKeySequence.NativeText) for k in act.shortcuts())
        rows.append((paths.get(id(act), "Window"), act.text().replace("&", ""), keys))
    order = list(dict.fromkeys(paths.values()))
    rows.sort(key=lambda r: order.index(r[0]) if r[0] in order else len(order))
    return rows


def _dialog(parent: QWidget, title: str, body: QWidget) -> QDialog:
    dlg = QDialog(parent)
    dlg.setWindowTitle(title)
    lay = QVBoxLayout(dlg)
    lay.addWidget(body)
    buttons = QDialogButtonBox(QDialogButtonBox.Close)
    buttons.rejected.connect(dlg.close)
    lay.addWidget(buttons)
    dlg.resize(620, 480)
    return dlg


def _text(parent: QWidget, title: str, text: str) -> QDialog:
    browser = QTextBrowser()
    browser.setOpenExternalLinks(False)
    browser.setHtml(text)
    return _dialog(parent, title, browser)


def views_text() -> str:
    """What each view shows, for a student (HTML): the registry's notes."""
    parts = [
        f"<h3>{html.escape(v.title)}</h3><p>{html.escape(v.note)}</p>" for v in views.VIEWS.values()
    ]
    parts.append(f"<h3>Build the net (Animate menu)</h3><p>{html.escape(views.NOTES['build'])}</p>")
    return "".join(parts)


class HelpMenu:
    """The Help menu of ``window``; each ``show_*`` opens its dialog (non-modal, so the
    window stays usable) and returns it."""

    def __init__(self, window) -> None:
        self.window = window
        menu = window.menuBar().addMenu("&Help")
        for text, slot, key in (
            ("&Keyboard shortcuts", self.show_shortcuts, "Ctrl+/"),
            ("&What am I looking at?", self.show_views, QKeySequence.HelpContents),
            ("The &paper", self.show_paper, None),
            ("&About kviewer", self.show_about, None),
        ):
            act = QAction(text, window)
            if key is not None:
                act.setShortcut(QKeySequence(key))
            act.triggered.connect(slot)
            menu.addAction(act)
        self.menu = menu

    def _open(self, dlg: QDialog) -> QDialog:
        dlg.show()
        self.dialog = dlg  # kept: a dialog without a reference is collected
        return dlg

    def show_shortcuts(self) -> QDialog:
        rows = shortcuts(self.window)
        table = QTableWidget(len(rows), 3)
        table.setHorizontalHeaderLabels(["Menu", "Action", "Keys"])
        for r, row in enumerate(rows):
            for c, text in enumerate(row):
                table.setItem(r, c, QTableWidgetItem(text))
        table.verticalHeader().setVisible(False)
        table.setEditTriggers(QTableWidget.NoEditTriggers)
        table.horizontalHeader().setSectionResizeMode(1, QHeaderView.Stretch)
        table.resizeColumnsToContents()
        dlg = _dialog(self.window, "Keyboard shortcuts", table)
        dlg.table = table
        return self._open(dlg)

    def show_views(self) -> QDialog:
        return self._open(_text(self.window, "What am I looking at?", views_text()))

    def show_paper(self) -> QDialog:
        p = {k: html.escape(v) for k, v in PAPER.items()}
        text = (
            f"<p>kviewer draws the smooth and discrete K-surfaces of</p>"
            f"<p><b>{p['authors']}</b>,<br><i>{p['title']}</i>,<br>{p['where']}.</p>"
            "<p>The notes of the views name its equations by their labels "
            "(dABeqnHirota, dBTx, dBTy).</p>"
        )
        return self._open(_text(self.window, "The paper", text))

    def show_about(self) -> QDialog:
        text = (
            f"<h3>kviewer {html.escape(version())}</h3>"
            "<p>A visualizer for smooth and discrete K-surfaces (surfaces of constant "
            "negative Gaussian curvature), their Baecklund transformations and "
            "associated families.</p>"
            f"<p>After {html.escape(PAPER['authors'])}, "
            f"<i>{html.escape(PAPER['title'])}</i>.</p>"
        )
        return self._open(_text(self.window, "About kviewer", text))
