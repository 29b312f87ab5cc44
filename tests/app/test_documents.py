"""Work is never lost: the modified marker, Save / Discard / Cancel before anything
replaces the document, presets as new untitled documents, files opened off the GUI thread,
and the recovery file offered after a crash. Questions are answered by the ``answers``
fixture (tests/app/conftest.py) instead of modal boxes."""

import json
import os
import signal
import subprocess
import sys
import time

from PySide6.QtCore import Qt, QTimer
from PySide6.QtWidgets import QMessageBox

from kviewer.core.session import Session


def wait_current(qtbot, w):
    qtbot.waitUntil(w.is_current, timeout=60000)


def activate(qtbot, w):
    w.activateWindow()
    qtbot.waitUntil(w.isActiveWindow, timeout=5000)


def key(qtbot, w, k, mods=Qt.ControlModifier):
    qtbot.keyClick(w, k, mods)


def test_the_title_marks_unsaved_edits(window, qtbot, tmp_path, answers):
    activate(qtbot, window)
    assert window.windowTitle() == "kviewer - untitled (generic)[*]"
    assert not window.isWindowModified()
    window.controls.show_axes.click()
    assert window.isWindowModified()
    key(qtbot, window, Qt.Key_Z)  # undo back to the saved state
    assert not window.isWindowModified()
    window.controls.show_axes.click()
    path = tmp_path / "s.json"
    answers.queue("save-path", str(path))
    key(qtbot, window, Qt.Key_S)  # untitled: Save asks for a name
    assert answers.kinds() == ["save-path"]
    assert window.windowTitle() == "kviewer - s.json[*]" and not window.isWindowModified()
    assert Session.load(path) == window.model.session


def test_a_preset_starts_an_untitled_document_and_ctrl_s_does_not_overwrite(
    window, qtbot, tmp_path, answers
):
    activate(qtbot, window)
    path = tmp_path / "s.json"
    assert window.save_as(str(path))
    saved = path.read_bytes()
    window.controls.show_axes.click()  # an unsaved edit
    answers.queue("save-changes", QMessageBox.Cancel)
    assert not window.load_preset("breather")
    assert window.model.session.preset == "generic" and window.path == str(path)
    answers.queue("save-changes", QMessageBox.Discard)
    window.load_preset("breather")  # what Presets > Breather does
    assert window.model.session.preset == "breather"
    assert window.path is None and not window.isWindowModified()
    assert window.windowTitle() == "kviewer - untitled (breather)[*]"
    assert window.model.undo_stack.count() == 0  # a document of its own
    key(qtbot, window, Qt.Key_S)
    assert answers.kinds() == ["save-changes", "save-changes", "save-path"]
    assert path.read_bytes() == saved  # s.json untouched
    wait_current(qtbot, window)


def test_quit_asks_before_losing_edits(make_window, qtbot, tmp_path, answers):
    w = make_window()
    activate(qtbot, w)
    w.model.apply("edit", lam=1.7)
    answers.queue("save-changes", QMessageBox.Cancel)
    key(qtbot, w, Qt.Key_Q)
    assert w.isVisible() and w.isWindowModified()  # Cancel: nothing happened
    wait_current(qtbot, w)  # (closing with a frame in flight is the controller's test)
    path = tmp_path / "q.json"
    answers.queue("save-changes", QMessageBox.Save)
    answers.queue("save-path", str(path))
    key(qtbot, w, Qt.Key_Q)
    assert not w.isVisible()
    assert Session.load(path).lam == 1.7
    assert answers.kinds() == ["save-changes", "save-changes", "save-path"]


def test_new_and_open_ask_first(window, qtbot, tmp_path, answers):
    activate(qtbot, window)
    other = tmp_path / "o.json"
    Session.from_preset("dini").save(other)
    window.model.apply("edit", lam=1.3)
    answers.queue("open-path", str(other), str(other))
    answers.queue("save-changes", QMessageBox.Cancel, QMessageBox.Discard)
    key(qtbot, window, Qt.Key_O)
    assert window.model.session.lam == 1.3  # cancelled
    key(qtbot, window, Qt.Key_O)
    qtbot.waitUntil(lambda: window.model.session.preset == "dini", timeout=10000)
    assert window.path == str(other) and not window.isWindowModified()
    assert window.windowTitle() == "kviewer - o.json[*]"
    window.model.apply("edit", lam=1.3)
    answers.queue("save-changes", QMessageBox.Discard)
    key(qtbot, window, Qt.Key_N)  # File > New: the default scene, untitled
    assert window.model.session == Session.from_preset("generic")
    assert window.path is None and not window.isWindowModified()
    assert answers.kinds() == ["open-path", "save-changes", "open-path", "save-changes"] + [
        "save-changes"
    ]
    wait_current(qtbot, window)


def test_opening_a_slow_file_does_not_block_the_window(
    window, qtbot, tmp_path, answers, monkeypatch
):
    """The file is on a slow drive (reading it takes 0.6 s): reading it on the GUI thread
    would freeze the window that long."""
    activate(qtbot, window)
    good = Session.from_preset("breather")
    path = tmp_path / "slow.json"
    good.save(path)
    load = Session.load

    def slow_load(p):
        time.sleep(0.6)
        return load(p)

    monkeypatch.setattr(Session, "load", staticmethod(slow_load))
    ticks, loaded = [], []
    timer = QTimer()
    timer.timeout.connect(lambda: ticks.append(time.perf_counter()))
    timer.start(5)
    window.model.changed.connect(lambda *_: loaded.append(time.perf_counter()))
    answers.queue("open-path", str(path))
    t0 = time.perf_counter()
    key(qtbot, window, Qt.Key_O)  # File > Open, the file dialog answered
    assert not loaded  # File > Open returned before the file was read
    qtbot.waitUntil(lambda: bool(loaded), timeout=10000)
    timer.stop()
    assert loaded[0] - t0 > 0.5  # the file really was slow
    # the event loop ran all along: the 5 ms timer ticked through the read (a read on the
    # GUI thread ticks at most once)
    during = [t for t in ticks if t0 < t < loaded[0]]
    assert len(during) >= 10, len(during)
    assert window.model.session == good and window.path == str(path)
    wait_current(qtbot, window)


def recovery_files(w):
    return sorted(f for f in os.listdir(w.document.recovery_dir) if f.endswith(".json"))


def test_the_recovery_file_follows_unsaved_work(window, qtbot, tmp_path):
    doc = window.document
    doc.timer.setInterval(50)
    window.model.apply("edit", lam=1.4)
    qtbot.waitUntil(lambda: os.path.exists(doc.recovery_path), timeout=5000)
    with open(doc.recovery_path) as fh:
        data = json.load(fh)
    assert Session.from_dict(data["session"]) == window.model.session
    assert os.path.exists(doc.recovery_path + ".lock")
    window.model.apply("edit", lam=1.5)  # rewritten while modified
    qtbot.waitUntil(
        lambda: json.load(open(doc.recovery_path))["session"]["lam"] == 1.5, timeout=5000
    )
    assert window.save_as(str(tmp_path / "r.json"))
    assert not os.path.exists(doc.recovery_path)  # saved: nothing to recover
    window.model.apply("edit", lam=1.6)
    qtbot.waitUntil(lambda: os.path.exists(doc.recovery_path), timeout=5000)
    window.close()  # Discard (the fixture's default answer): a clean close
    assert not os.path.exists(doc.recovery_path)
    assert not os.path.exists(doc.recovery_path + ".lock")


CRASHING_WINDOW = """
import os, sys
from PySide6.QtCore import QTimer
from PySide6.QtWidgets import QApplication
app = QApplication([])
from kviewer.app.document import Document
Document.RECOVERY_INTERVAL_MS = 100
from kviewer.app.window import MainWindow
w = MainWindow()
w.show()
w.model.apply("edit", lam=1.7, chain=((1.3, 0.5),))
def check():
    if os.path.exists(w.document.recovery_path):
        print("written", flush=True)
        t.stop()
t = QTimer()
t.timeout.connect(check)
t.start(50)
QTimer.singleShot(60000, lambda: (print("not written", flush=True), app.exit(1)))
app.exec()
"""


def test_work_is_recovered_after_a_crash(make_window, qtbot, tmp_path, answers):
    env = dict(os.environ, XDG_CONFIG_HOME=str(tmp_path / "settings"))  # conftest's folder
    proc = subprocess.Popen(
        [sys.executable, "-c", CRASHING_WINDOW], stdout=subprocess.PIPE, text=True, env=env
    )
    try:
        assert proc.stdout.readline().strip() == "written"
    finally:
        proc.send_signal(signal.SIGKILL)  # a crash: no close, no cleanup
        proc.wait(30)
    answers.queue("recover", QMessageBox.Yes)
    w = make_window()
    qtbot.waitUntil(lambda: "recover" in answers.kinds(), timeout=10000)
    ((_, text),) = answers.asked
    assert text.startswith("Recover unsaved work from 20") and text.endswith("?")
    s = w.model.session
    assert s.lam == 1.7 and s.chain == ((1.3, 0.5),)
    assert w.isWindowModified()  # recovered work is unsaved work
    assert [f for f in recovery_files(w) if f != os.path.basename(w.document.recovery_path)] == []
    w.model.undo_stack.undo()  # the recovery is one undoable step
    assert w.model.session == Session.from_preset("generic")
    wait_current(qtbot, w)


def test_a_discarded_recovery_is_removed(make_window, qtbot, tmp_path, answers):
    folder = tmp_path / "settings" / "kviewer" / "recovery"
    folder.mkdir(parents=True)
    left = folder / "recovery-crashed.json"
    session = Session.from_preset("dini").replace(lam=2.0)
    left.write_text(
        json.dumps(
            {
                "format": "kviewer-recovery",
                "saved": time.time(),
                "path": None,
                "session": session.to_dict(),
            }
        )
    )
    w = make_window()  # answers "recover" with the default, Discard
    assert "recover" in answers.kinds()
    assert not left.exists()
    assert w.model.session == Session.from_preset("generic") and not w.isWindowModified()


def test_the_recovery_question_never_blocks_the_window_or_a_quit(
    make_window, qtbot, tmp_path, monkeypatch, answers
):
    folder = tmp_path / "settings" / "kviewer" / "recovery"
    folder.mkdir(parents=True)
    left = folder / "recovery-crashed.json"
    session = Session.from_preset("dini")
    left.write_text(
        json.dumps(
            {
                "format": "kviewer-recovery",
                "saved": 0.0,
                "path": None,
                "session": session.to_dict(),
            }
        )
    )
    w = make_window(real_questions=True)  # it becomes current with the box open
    box = w.prompter.recovery_box
    assert box.isVisible() and "Recover unsaved work from 1970-01-01" in box.text()
    assert box.close()  # app.quit() closes every window: the box must let it
    assert left.exists()  # no answer: offered again at the next start
    w.prompter = answers  # its close: Discard, no question
    w2 = make_window(real_questions=True)
    assert w2.prompter.recovery_box.isVisible()
    recover = next(b for b in w2.prompter.recovery_box.buttons() if b.text() == "Recover")
    qtbot.mouseClick(recover, Qt.LeftButton)
    assert w2.model.session == session and w2.isWindowModified()
    assert not left.exists()
    w2.prompter = answers  # the closing window: Discard
