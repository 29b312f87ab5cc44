"""What the window shows is what the session (or a paused animation frame) asks for, and
computing it never stalls the window: large n, cancelling, closing, drags with the smooth
overlay on."""

import time

import numpy as np
from PySide6.QtCore import QEvent, QObject, QPoint, Qt, QTimer

from kviewer.core.net import solve_net
from kviewer.core.pipeline import DISPLAY_MAX
from kviewer.core.smooth import solve_smooth

from .conftest import reveal


class StallMeter:
    """The longest gap between ticks of a 10 ms timer on the GUI thread."""

    def __init__(self) -> None:
        self.last = time.perf_counter()
        self.longest = 0.0
        self.timer = QTimer()
        self.timer.timeout.connect(self._tick)
        self.timer.start(10)

    def _tick(self) -> None:
        now = time.perf_counter()
        self.longest = max(self.longest, now - self.last)
        self.last = now

    def stop(self) -> float:
        self.timer.stop()
        return self.longest


def drag_up(qtbot, window, pixels: int, each=None, pause: int = 60) -> QPoint:
    """Press a0's knot 4 and move it up ``pixels`` in steps of 4 px, ``pause`` ms apart
    (``each()`` after each step), as a hand does; returns where the mouse is, to release
    it there."""
    graph = window.editor_a.graph
    at = graph.knot_pos(4).toPoint()
    qtbot.mousePress(graph.viewport(), Qt.LeftButton, pos=at)
    for dy in range(1, pixels + 1, 4):
        qtbot.mouseMove(graph.viewport(), QPoint(at.x(), at.y() - dy))
        qtbot.wait(pause)
        if each is not None:
            each()
    return QPoint(at.x(), at.y() - pixels)


def release(qtbot, window, at: QPoint) -> None:
    qtbot.mouseRelease(window.editor_a.graph.viewport(), Qt.LeftButton, pos=at)


def test_a_large_net_is_shown_within_a_display_budget_with_its_full_distance(window, qtbot):
    window.model.apply("n", n=1024)
    qtbot.waitUntil(window.is_current, timeout=120000)
    s = window.model.session
    shown = DISPLAY_MAX + 1
    assert window.scene.meshes["net"].n_points == shown**2
    assert (
        "n = 1024" in window.status_grid.text()
        and f"shown {DISPLAY_MAX} x {DISPLAY_MAX}" in window.status_grid.text()
    )
    # the distance readout is measured over all 1025 x 1025 vertices, not the shown ones
    F = solve_net(s.a0, s.b0, s.r, 1024).surface()
    G = solve_smooth(s.a0, s.b0, s.r).surface(1024)
    d = np.linalg.norm(F - G, axis=-1)
    assert abs(window.max_distance() - d.max()) < 1e-12
    k = 1024 // DISPLAY_MAX
    np.testing.assert_allclose(window.net_frame.F, F[::k, ::k], atol=1e-12)


def test_n_4096_keeps_the_window_answering_and_can_be_left_at_once(window, qtbot):
    """Issue 7, case 10: n = 4096 froze the window for 100 s; going back to 128 took 50 s."""
    meter = StallMeter()
    window.controls.n.setValue(4096)
    window.controls.n.editingFinished.emit()
    qtbot.waitUntil(lambda: window.busy_clock.isVisible(), timeout=5000)  # says it is busy
    qtbot.wait(1000)
    assert window.model.session.n == 4096 and not window.is_current()
    t = time.perf_counter()
    window.model.apply("n", n=128)  # changed her mind: the big solve is cancelled
    qtbot.waitUntil(window.is_current, timeout=60000)
    back = time.perf_counter() - t
    stall = meter.stop()
    assert window.net_frame.n == 128 and window.scene.meshes["net"].n_points == 129**2
    # coarse bounds (the issue measured 50 s and 100 s): a numba kernel cannot be
    # interrupted, so n = 128 starts when the n = 4096 solve reaches its next check
    assert back < 10.0, f"back to n = 128 took {back:.1f} s"
    assert stall < 1.0, f"the GUI thread stalled for {stall * 1e3:.0f} ms"
    qtbot.waitUntil(lambda: not window.busy_clock.isVisible(), timeout=60000)


class Paints(QObject):
    """Counts the paint events of a widget."""

    def __init__(self, widget) -> None:
        super().__init__()
        self.count = 0
        widget.installEventFilter(self)

    def eventFilter(self, obj, event) -> bool:
        self.count += event.type() == QEvent.Paint
        return False


def test_saying_it_is_busy_leaves_the_cpu_to_the_computation(window, qtbot, monkeypatch):
    """An animated busy bar repainted itself some 40 times a second while a job
    ran; with software OpenGL each repaint composed the whole window, and the smooth
    surface of the Amsler preset took 3-4 s in the window against 0.3 s in the API. The
    status bar now repaints once a second while busy (all of it, once), and says for how
    long each stage has taken."""
    import kviewer.core.pipeline as pipeline

    solve = pipeline.solve_net

    def slow(*args, **kwargs):  # the net's stage lasts long enough to be watched
        time.sleep(3.0)
        return solve(*args, **kwargs)

    monkeypatch.setattr(pipeline, "solve_net", slow)
    window.controls.n.setValue(4096)
    window.controls.n.editingFinished.emit()
    qtbot.waitUntil(lambda: window.busy_clock.isVisible(), timeout=5000)
    qtbot.wait(400)  # the repaints of the edit itself are over
    paints = Paints(window.busy_clock)
    qtbot.wait(2000)
    assert window.status_busy.text() == "solving the net, n = 4096"
    assert paints.count <= 3, f"the busy indicator was painted {paints.count} times in 2 s"
    assert window.busy_clock.text() in ("2 s", "3 s")  # since the edit
    # the next stage counts from 0 (it read as if the smooth surface took the net's time)
    qtbot.waitUntil(
        lambda: window.status_busy.text() == "computing the smooth surface", timeout=60000
    )
    assert window.busy_clock.text() in ("0 s", "1 s")
    window.model.apply("n", n=128)
    qtbot.waitUntil(window.is_current, timeout=60000)
    qtbot.waitUntil(lambda: not window.busy_clock.isVisible(), timeout=60000)


def test_the_window_takes_its_notices_without_holding_every_event():
    """A Python override of the main window's event() is called for every event and
    holds the GIL through the window's native repaint (20-30 ms in software GL): the
    drag's net job, 6 ms of CPU, took 23 ms of wall time beside it, 7-10 ms without.
    The window takes its Notice events in customEvent, which Qt calls for user types."""
    from kviewer.app.window import MainWindow

    assert "event" not in vars(MainWindow)
    assert "customEvent" in vars(MainWindow)


def test_cancel_undoes_the_edit_that_asked_for_a_long_solve(window, qtbot):
    window.controls.n.setValue(4096)
    window.controls.n.editingFinished.emit()
    qtbot.waitUntil(lambda: window.cancel_button.isVisible(), timeout=5000)
    qtbot.mouseClick(window.cancel_button, Qt.LeftButton)
    assert window.model.session.n == 128  # undone: what is shown is what the session says
    qtbot.waitUntil(window.is_current, timeout=60000)
    assert window.net_frame.n == 128 and window.model.undo_stack.canRedo()


def test_closing_with_a_solve_running_returns_at_once(make_window, qtbot):
    w = make_window()
    w.model.apply("n", n=4096)
    qtbot.wait(300)
    (job,) = w.controller.running_jobs()
    w.close()
    # close did not wait for the solve: it returned with the job still in its kernel,
    # asked to stop, and the job ends later on its own
    assert job.running and job.cancel_requested
    qtbot.waitUntil(lambda: not job.running, timeout=120000)
    assert job.state == "cancelled"


def test_the_smooth_overlay_follows_a_drag_and_is_exact_after_it(window, qtbot):
    shown = []
    window.controller.frameReady.connect(
        lambda: shown.append((window.net_frame, window.smooth_frame))
    )
    end = drag_up(qtbot, window, 40)
    during = [(n, s) for n, s in shown if s is not None and s.preview]
    assert during, "no smooth frame was shown during the drag"
    # during the drag, every picture pairs a net with the smooth frame of the same data
    assert all(n.key == s.key for n, s in during)
    assert window.scene.is_visible("smooth")
    release(qtbot, window, end)
    qtbot.waitUntil(window.is_current, timeout=60000)
    assert not window.smooth_frame.preview
    # the preview was within 1e-4 of the full-degree smooth surface at the vertices
    net, preview = during[-1]
    s = window.model.session
    a0 = net.key.data[0]
    G = solve_smooth(a0, s.b0, s.r).surface(net.n)
    assert np.abs(preview.F - G).max() < 1e-4


def test_a_drags_smooth_preview_comes_with_its_net_from_one_job(window, qtbot, monkeypatch):
    """During a drag with the overlay on, each net job computes its smooth preview too
    (no smooth job to wait for), and the view draws translucency without VTK's
    order-independent pass (Scene.set_quick) until the drag ends."""
    import kviewer.app.controller as controller

    started, oit = [], []
    start = controller.jobs.start
    monkeypatch.setattr(
        controller.jobs,
        "start",
        lambda fn, *a, name, **k: started.append(name) or start(fn, *a, name=name, **k),
    )
    window.controller.frameReady.connect(lambda: oit.append(window.plotter.renderer.GetUseOIT()))
    end = drag_up(qtbot, window, 24)
    qtbot.waitUntil(lambda: window.smooth_frame is not None and window.smooth_frame.preview)
    assert "net" in started and "smooth" not in started, started
    release(qtbot, window, end)
    qtbot.waitUntil(window.is_current, timeout=60000)
    assert "smooth" in started  # the exact surface after the release, from its own job
    assert window.plotter.renderer.GetUseOIT()
    assert False in oit[:-1]  # drawn quick during the drag


def test_a_failed_drag_preview_shows_the_net_alone_and_why(window, qtbot, monkeypatch):
    pipe = window.controller._pipes["preview"]

    def fails(*args, **kwargs):
        raise ValueError("the smooth preview is not finite")

    monkeypatch.setattr(pipe, "smooth_frame", fails)
    graph = window.editor_a.graph
    at = graph.knot_pos(4).toPoint()
    before = window.model.session.a0
    qtbot.mousePress(graph.viewport(), Qt.LeftButton, pos=at)
    qtbot.mouseMove(graph.viewport(), QPoint(at.x(), at.y() - 12))
    qtbot.waitUntil(lambda: window.model.session.a0 != before)  # the drag's first edit
    key = window.controller.wanted()
    qtbot.waitUntil(lambda: window.net_frame is not None and window.net_frame.key == key)
    assert window.controller.smooth_state() == "failed: the smooth preview is not finite"
    assert not window.scene.is_visible("smooth")
    qtbot.mouseRelease(graph.viewport(), Qt.LeftButton, pos=QPoint(at.x(), at.y() - 12))
    qtbot.waitUntil(window.is_current, timeout=60000)  # the exact surface after it
    assert window.scene.is_visible("smooth")


def test_a_very_large_n_is_asked_for_first(window, qtbot, monkeypatch):
    questions = []
    monkeypatch.setattr(
        window.prompter, "ask", lambda kind, text, start="": questions.append(text) or False
    )
    window.controls.n.setValue(8192)
    window.controls.n.editingFinished.emit()
    assert questions and "n = 8192" in questions[0] and "GiB" in questions[0]
    assert window.model.session.n == 128 and window.controls.n.value() == 128  # declined
    assert not window.controller.running_jobs()


def test_a_frame_that_arrives_after_closing_is_not_drawn(make_window, qtbot):
    """An edit and Ctrl+Q at once: the late frame was drawn on the closed plotter."""
    w = make_window()
    w.model.apply("n", n=256)
    job = w.controller.running_jobs()[0]
    w.close()
    with qtbot.waitSignal(job.finished, timeout=60000):
        pass
    qtbot.wait(100)
    assert w.net_frame.n == 128  # nothing new was shown, and nothing raised


def test_the_chain_together_from_the_panel(make_window, qtbot):
    from kviewer.core.session import Session

    w = make_window(Session.from_preset("vacuum").replace(chain=((1.0, 0.5), (1.5, 1.0))))
    reveal(qtbot, w, w.backlund.together)  # on the "Chain & animation" tab
    qtbot.mouseClick(w.backlund.together, Qt.LeftButton)
    qtbot.waitUntil(w.is_current, timeout=60000)
    assert w.model.session.display.show_chain and w.model.undo_stack.count() == 1
    assert w.net_frame.F_stages is not None and len(w.net_frame.F_stages) == 3
    ghosts = [name for name in w.scene.actors if name.startswith("ghost")]
    assert ghosts and any(w.scene.is_visible(g) for g in ghosts)


def test_the_smooth_solution_is_solved_beside_the_net_once(window, qtbot, monkeypatch):
    """Choosing a preset: the smooth solution needs no net, so it is solved on a worker
    while the net is, not only after the net was drawn (in software GL the net's render
    alone takes 100-150 ms); the smooth frame after the net finds it, and it is solved
    once."""
    import threading

    import kviewer.core.pipeline as pipeline
    from kviewer.core.session import Session

    pipeline.SMOOTH_STORE.forget()
    events = []
    solve = pipeline.solve_smooth

    def recorded(*args, **kwargs):
        events.append(("smooth solve", threading.current_thread().name))
        return solve(*args, **kwargs)

    monkeypatch.setattr(pipeline, "solve_smooth", recorded)
    window.controller.frameReady.connect(lambda: events.append(("frame", window.net_frame.key)))
    window.load_preset("amsler")
    qtbot.waitUntil(window.is_current, timeout=60000)
    assert window.model.session.a0 == Session.from_preset("amsler").a0
    assert events[0][0] == "smooth solve", events  # before the first frame was drawn
    assert [e[0] for e in events].count("smooth solve") == 1
    assert window.smooth_frame.max_distance is not None


def test_the_smooth_solution_is_prepared_once_while_a_slow_net_is_solved(
    window, qtbot, monkeypatch
):
    """The prepare job's end asks the controller again; while the net was still being
    solved that started another prepare job at once, and another: hundreds a second,
    each taking the CPU the net needed, for the whole of a large solve."""
    import kviewer.app.jobs as jobs_module
    import kviewer.core.pipeline as pipeline

    solve = pipeline.solve_net

    def slow(*args, **kwargs):
        time.sleep(1.5)
        return solve(*args, **kwargs)

    started = []
    start = jobs_module.start

    def counted(fn, *args, name="", **kwargs):
        started.append(name)
        return start(fn, *args, name=name, **kwargs)

    monkeypatch.setattr(pipeline, "solve_net", slow)
    monkeypatch.setattr(jobs_module, "start", counted)
    window.model.apply("r", r=3.0)  # new data: a new net and a new smooth solution
    qtbot.waitUntil(window.is_current, timeout=60000)
    assert started.count("net") == 1 and started.count("prepare") == 1, started


def test_the_distance_readout_says_preview_and_then_computing_until_the_exact_one(
    window, qtbot, monkeypatch
):
    """After a drag the readout kept the preview's max |F^eps - F| while the exact smooth
    surface was computed, and then showed the same digits: a stale number could not be
    told from a fresh one (a usability trial). During the drag it says preview; after
    the release it says computing until the exact surface's number comes."""
    import kviewer.core.pipeline as pipeline

    readout = window.status_error_dist
    end = drag_up(qtbot, window, 24)
    qtbot.waitUntil(lambda: window.smooth_frame is not None and window.smooth_frame.preview)
    qtbot.waitUntil(lambda: "(preview)" in readout.text())
    assert readout.text().startswith("max |F^eps - F| ≈ ")
    solve = pipeline.solve_smooth

    def slow(*args, **kwargs):  # the exact surface takes a while
        time.sleep(1.0)
        return solve(*args, **kwargs)

    monkeypatch.setattr(pipeline, "solve_smooth", slow)
    release(qtbot, window, end)
    assert readout.text() == "smooth surface: computing..."
    qtbot.waitUntil(window.is_current, timeout=60000)
    d = window.smooth_frame.max_distance
    assert readout.text() == f"max |F^eps - F| = {d:.3e}"


def test_the_readouts_keep_their_places_during_a_drag(window, qtbot):
    """The frame rate appearing mid-drag and the readout's longer preview text moved the
    status bar's labels, and one was drawn cut ("solve 19.4 m 5 fps", a usability
    trial): each is as wide as its longest text, so none moves."""
    labels = (window.status_time, window.status_fps, window.status_error_dist)
    places, texts = [], []

    def record():
        places.append(tuple(label.geometry().getRect() for label in labels))
        texts.append(tuple(label.text() for label in labels))

    record()
    release(qtbot, window, drag_up(qtbot, window, 48, each=record, pause=80))
    qtbot.waitUntil(window.is_current, timeout=60000)
    qtbot.wait(50)
    record()
    assert any("fps" in t[1] for t in texts) and any("preview" in t[2] for t in texts)
    assert len(set(places)) == 1, places
    for label in labels:
        assert label.width() >= label.fontMetrics().horizontalAdvance(label.text())
