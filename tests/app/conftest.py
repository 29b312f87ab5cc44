"""GUI test fixtures: a fresh settings folder per test and windows that are closed after
each test (as pyvistaqt's own conftest closes plotters), so nothing leaks between tests."""

import os

import pytest

pytest.importorskip("pytestqt")

if not os.environ.get("DISPLAY"):
    pytest.skip(
        "GUI tests need an X server (run them under xvfb-run, as `make test` does)",
        allow_module_level=True,
    )


@pytest.fixture(autouse=True)
def _settings(tmp_path, qapp):
    from PySide6.QtCore import QSettings

    QSettings.setPath(QSettings.NativeFormat, QSettings.UserScope, str(tmp_path / "settings"))
    QSettings.setPath(QSettings.IniFormat, QSettings.UserScope, str(tmp_path / "settings"))
    yield


@pytest.fixture
def make_window(qtbot):
    from kviewer.app.window import MainWindow

    windows = []

    def make(session=None):
        w = MainWindow(session)
        qtbot.addWidget(w)
        w.show()
        qtbot.waitUntil(w.is_current, timeout=60000)
        windows.append(w)
        return w

    yield make
    for w in windows:
        w.close()


@pytest.fixture
def window(make_window):
    return make_window()


class Answers:
    """Answers the document's questions (save changes?, recover?, which file?) instead of
    a modal dialog: with the replies a test queued for that kind of question, otherwise
    Discard / no file. ``asked`` lists every (kind, text) asked."""

    def __init__(self):
        from PySide6.QtWidgets import QMessageBox

        self.asked: list[tuple[str, str]] = []
        self.replies: dict[str, list] = {}
        self.defaults = {
            "save-changes": QMessageBox.Discard,
            "recover": QMessageBox.No,
            "open-path": "",
            "save-path": "",
        }

    def queue(self, kind: str, *replies) -> None:
        self.replies.setdefault(kind, []).extend(replies)

    def kinds(self) -> list[str]:
        return [k for k, _ in self.asked]

    def __call__(self, kind: str, text: str):
        self.asked.append((kind, text))
        queued = self.replies.get(kind)
        return queued.pop(0) if queued else self.defaults[kind]


@pytest.fixture(autouse=True)
def answers(monkeypatch):
    """No test ever waits on a modal question: see :class:`Answers`."""
    from kviewer.app import document

    rec = Answers()
    monkeypatch.setattr(document, "answer", rec)
    return rec


def reveal(qtbot, window, widget) -> None:
    """Click the side panel's tab that holds ``widget``, as a person does before using a
    control that is on another tab."""
    from PySide6.QtCore import Qt

    tabs = window.layout_fit.tabs
    for i in range(tabs.count()):
        if tabs.widget(i).isAncestorOf(widget):
            bar = tabs.tabBar()
            qtbot.mouseClick(bar, Qt.LeftButton, pos=bar.tabRect(i).center())
            qtbot.waitUntil(lambda: tabs.currentIndex() == i, timeout=5000)
            return
