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
