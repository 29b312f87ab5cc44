"""The window's question before a large net (issue 15): what cannot fit in the memory the
machine has is refused with its reason and no question; what can is asked for once; No
(or a refusal) leaves every widget on the last good session, and nothing later is judged
against the refused values. Driven with keys, as a person would."""

from PySide6.QtCore import Qt
from PySide6.QtGui import QAction
from PySide6.QtWidgets import QMessageBox

from kviewer.app import window as window_module
from kviewer.app.feedback import invalid_reason, is_invalid
from kviewer.core.presets import PRESETS
from kviewer.core.session import Session

GiB = 2**30


def wait_current(qtbot, w):
    qtbot.waitUntil(w.is_current, timeout=60000)


def activate(qtbot, w):
    w.activateWindow()
    qtbot.waitUntil(w.isActiveWindow, timeout=5000)


def type_into_spinbox(qtbot, box, text):
    box.setFocus()
    box.selectAll()
    qtbot.keyClicks(box, text)
    qtbot.keyClick(box, Qt.Key_Return)


class Dialog:
    """Answers the large-net question as its modal dialog would be answered: the dialog
    takes the keyboard focus from the field (which then hands its value over again on
    leaving), and the person clicks ``reply``."""

    def __init__(self, w, reply: bool) -> None:
        self.w, self.reply = w, reply
        self.asked: list[str] = []

    def __call__(self, kind: str, text: str, start: str = ""):
        if kind == "save-changes":
            return QMessageBox.Discard
        assert kind == "confirm", kind
        self.asked.append(text)
        self.w.plotter.interactor.setFocus()  # the dialog has the focus now
        return self.reply


def test_a_net_beyond_the_memory_the_machine_has_is_refused_without_a_question(
    window, qtbot, monkeypatch
):
    """n = 16384 asked "22.0 GiB ... Solve it?" although only 18 GiB could be had."""
    monkeypatch.setattr(window_module, "available_memory", lambda: 18 * GiB)
    dialog = Dialog(window, reply=False)
    monkeypatch.setattr(window.prompter, "ask", dialog)
    activate(qtbot, window)
    wait_current(qtbot, window)
    good, c = window.model.session, window.controls
    type_into_spinbox(qtbot, c.n, "16384")
    assert not dialog.asked
    reason = window.status_message.text()
    assert reason == (
        "A net of n = 16384 (268,468,225 vertices) needs about 22.0 GiB, more than the "
        "18.0 GiB of memory this machine has available: refused (choose a smaller n)"
    )
    assert is_invalid(c.n) and invalid_reason(c.n) == reason
    assert window.model.session == good and c.n.value() == 128
    assert not window.controller.running_jobs() and window.model.undo_stack.count() == 0
    # what fits is asked for, once
    type_into_spinbox(qtbot, c.n, "8192")
    assert len(dialog.asked) == 1 and "n = 8192" in dialog.asked[0] and "5.5 GiB" in dialog.asked[0]
    assert window.model.session == good and c.n.value() == 128
    assert window.status_message.text() == (
        "A net of n = 8192 not solved (answered No): the net stays n = 128"
    )
    # a good edit clears the mark and the message
    type_into_spinbox(qtbot, c.n, "192")
    assert window.model.session.n == 192 and not is_invalid(c.n)
    assert window.status_message.text() == ""
    wait_current(qtbot, window)


def test_no_to_the_large_net_question_is_asked_once_and_leaves_the_last_good_values(
    make_window, qtbot, monkeypatch
):
    """On a box, No left the spin boxes at 16383 x 16384 while the net was 16383 x 80, the
    question came back on the next preset, and later edits were judged against the
    refused values."""
    w = make_window(
        Session.from_preset("generic").replace(r=((0.0, 4.0), (0.0, 1.0)), n=(4096, 64))
    )
    monkeypatch.setattr(window_module, "available_memory", lambda: 64 * GiB)
    dialog = Dialog(w, reply=False)
    monkeypatch.setattr(w.prompter, "ask", dialog)
    activate(qtbot, w)
    good, c = w.model.session, w.controls
    assert not c.same_n.isChecked() and (c.n.value(), c.ny.value()) == (4096, 64)
    type_into_spinbox(qtbot, c.ny, "16384")  # 67 million vertices: asked
    assert len(dialog.asked) == 1, dialog.asked
    assert "4096 x 16384 cells" in dialog.asked[0]
    assert w.model.session == good and w.model.undo_stack.count() == 0
    assert (c.n.value(), c.ny.value()) == (4096, 64)  # what the session and the net have
    assert c.eps.text() == "eps_x = 0.0009766, eps_y = 0.01562"
    assert w.net_frame.n == (4096, 64) and not w.controller.running_jobs()
    # the next edit starts from the session's values: Up on ny is 64 + 16, not asked
    c.ny.setFocus()
    qtbot.keyClick(c.ny, Qt.Key_Up)
    assert w.model.session.n == (4096, 80) and len(dialog.asked) == 1
    assert not is_invalid(c.ny)
    # the next preset comes without a question
    amsler = next(a for a in w.findChildren(QAction) if a.text() == PRESETS["amsler"].title)
    amsler.trigger()  # Presets > Amsler surface (Discard the unsaved edit)
    assert w.model.session.preset == "amsler" and len(dialog.asked) == 1
    assert c.n.value() == w.model.session.cells[0]
    wait_current(qtbot, w)
