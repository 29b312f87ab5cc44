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
def make_window(qtbot, answers):
    """``make_window(session)``: a window shown and current, asking ``answers``;
    ``real_questions=True``: asking with Qt's dialogs."""
    from kviewer.app.window import MainWindow

    windows = []

    def make(session=None, real_questions=False):
        w = MainWindow(session, prompter=None if real_questions else answers)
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
    """The window's prompter in tests (see :mod:`kviewer.app.prompter`): answers its
    questions (save changes?, recover?, which file?, an export dialog's values) instead
    of a modal dialog, with the replies a test queued for that kind of question,
    otherwise Discard / no / no file / cancelled. ``asked`` lists every (kind, text)."""

    def __init__(self):
        from PySide6.QtWidgets import QMessageBox

        self.asked: list[tuple[str, str]] = []
        self.replies: dict[str, list] = {}
        self.defaults = {
            "save-changes": QMessageBox.Discard,
            "recover": QMessageBox.No,
            "open-path": "",
            "save-path": "",
            "confirm": False,
        }

    def queue(self, kind: str, *replies) -> None:
        self.replies.setdefault(kind, []).extend(replies)

    def kinds(self) -> list[str]:
        return [k for k, _ in self.asked]

    def ask(self, kind: str, text: str, start: str = ""):
        self.asked.append((kind, text))
        queued = self.replies.get(kind)
        return queued.pop(0) if queued else self.defaults.get(kind)

    def recover(self, text: str, reply) -> None:
        reply(self.ask("recover", text))

    def fill(self, dialog):
        """The values queued for the dialog's kind put into the real dialog, which is
        then accepted, so that what it remembers and returns is what it does."""
        values = self.ask(dialog.KIND, dialog.windowTitle())
        if not values:
            return None
        dialog.set_values(**values)
        dialog.accept()
        return dialog.values()


@pytest.fixture
def answers():
    """No test ever waits on a modal question: see :class:`Answers`."""
    return Answers()


def open_file(qtbot, window, path) -> bool:
    """Open ``path`` in ``window`` as File > Open does; True once it is the document."""
    results = []

    def opened(_path, ok):
        results.append(ok)

    window.document.opened.connect(opened)
    try:
        if window.open_file(str(path)) is None:  # the user kept the document
            return False
        qtbot.waitUntil(lambda: bool(results), timeout=30000)
    finally:
        window.document.opened.disconnect(opened)
    return results[0]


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
