"""Latency of the app: ``python -m kviewer.app.bench`` (needs an X server; ``make bench``
runs it under Xvfb).

A knot of a0 is moved programmatically, as a drag moves it, and the times until the window
has drawn exactly that edit in its 3D view and until that picture is on the screen (the
window composed and swapped after it: the view is an OpenGL widget) are taken:

* during a drag with the smooth overlay off (the net at the preview resolution);
* during a drag with the smooth overlay on (the net and the smooth preview, extrapolated
  from the nets of n and 2n cells, shown together), and its ratio to the drag with the
  overlay off, on the screen (goal: 1.3);
* finished edits at n = 256 with the smooth overlay off;
* choosing the Amsler preset: seconds to its exact smooth surface shown, against the
  API's solve of that smooth surface (goal: 1.5x);
* n = 4096: time until the net is shown and until its smooth surface and full-n distance
  are, with the longest stall of the GUI thread meanwhile and the peak resident memory,
  against the bare API solve of the same net in the same process (goal: 2x).

The bench waits in the event loop, asleep between events as a person's window is; the
GUI thread's longest stall is the longest delay of a 10 ms timer's tick: everything the
window does between two looks at its event queue.

First of all, the start-up (issue 17): the seconds from launching ``kviewer`` (a fresh
process under the same X server) to the first surface shown in its window, warm and as
after a fresh install (``make env`` compiles numba's kernels: its cache filled by
``python -m kviewer.core.warm``) and with numba's cache empty (a plain ``pip install``),
wall and CPU, against the goals.
"""

from __future__ import annotations

import argparse
import os
import resource
import subprocess
import sys
import tempfile
import time

import numpy as np

FIRST_SURFACE_GOALS = {"warm": 3.0, "fresh install": 5.0}
TICK_MS = 10  # the ticker that wakes the bench's event loop and measures stalls
"""Seconds from launch to the window's first surface (issue 17)."""


def launch_to_surface(
    cwd: str | None = None, env: dict | None = None, screenshot: bool = False
) -> tuple[float, float]:
    """Wall seconds from launching ``kviewer`` to its first surface shown, and the CPU
    seconds of the process until then (user + sys).

    The window says when (its hidden ``--report-shown``); with ``screenshot`` (a kviewer
    older than that option) the time is the ``--screenshot`` picture's, less the 400 ms
    the window waits before taking it, and the CPU seconds are those of the whole process.
    """
    cmd = [sys.executable, "-m", "kviewer", "--preset", "generic"]
    env = {**os.environ, **(env or {})}
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    with tempfile.TemporaryDirectory() as folder:
        shot = os.path.join(folder, "w.png")
        cmd += ["--screenshot", shot] if screenshot else ["--report-shown"]
        t = time.time()
        done = subprocess.run(cmd, check=True, capture_output=True, text=True, cwd=cwd, env=env)
        if screenshot:
            after = resource.getrusage(resource.RUSAGE_CHILDREN)
            cpu = after.ru_utime - before.ru_utime + after.ru_stime - before.ru_stime
            return os.path.getmtime(shot) - 0.4 - t, cpu
    line = next(ln for ln in done.stdout.splitlines() if ln.startswith("shown "))
    shown, cpu = (float(v) for v in line.split()[1:])
    return shown - t, cpu


def first_surface(repeat: int = 3, before: str | None = None) -> None:
    """The rows of the window's start-up; with ``before`` (a folder with an older kviewer
    package) that code's beside, both timed by their screenshots."""
    load = os.getloadavg()[0]
    print(f"window start-up, launch to the first surface (load average {load:.1f})")
    launch_to_surface()  # numba's cache and the system's file cache filled
    runs = [launch_to_surface() for _ in range(repeat)]
    wall, cpu = min(w for w, _ in runs), min(c for _, c in runs)
    with tempfile.TemporaryDirectory() as cache:
        empty = launch_to_surface(env={"NUMBA_CACHE_DIR": cache})  # compiles its kernels
    with tempfile.TemporaryDirectory() as cache:  # a fresh install through make env
        env = {**os.environ, "NUMBA_CACHE_DIR": cache}
        subprocess.run([sys.executable, "-m", "kviewer.core.warm"], check=True, env=env)
        fresh = launch_to_surface(env={"NUMBA_CACHE_DIR": cache})
    rows = (
        (f"warm, best of {repeat}", (wall, cpu), "warm"),
        ("fresh install (make env)", fresh, "fresh install"),
        ("numba's cache empty", empty, "fresh install"),
    )
    for label, (w, c), goal in rows:
        goal = FIRST_SURFACE_GOALS[goal]
        over = "  (over the goal)" if w > goal else ""
        print(f"  {label:24} wall {w:6.2f} s  CPU {c:6.2f} s  goal {goal:.1f} s{over}")
    if before:
        launch_to_surface(cwd=before, screenshot=True)
        old = [launch_to_surface(cwd=before, screenshot=True) for _ in range(repeat)]
        new = [launch_to_surface(screenshot=True) for _ in range(repeat)]
        (ow, oc), (nw, nc) = ((min(w for w, _ in r), min(c for _, c in r)) for r in (old, new))
        print(
            f"  before / after, by the screenshot: wall {ow:.2f} / {nw:.2f} s = {ow / nw:.2f}, "
            f"CPU of the whole process {oc:.2f} / {nc:.2f} s = {oc / nc:.2f}"
        )


PARTS = ("startup", "smooth", "drag", "large", "movie")
"""The parts of the bench, in the order they run (``--only`` picks some)."""


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(prog="python -m kviewer.app.bench", description=__doc__)
    ap.add_argument("--edits", type=int, default=120)
    ap.add_argument("--size", nargs=2, type=int, default=(1600, 1000))
    ap.add_argument("--large", type=int, default=4096, help="n of the large-net run")
    ap.add_argument(
        "--only",
        nargs="+",
        choices=PARTS,
        default=PARTS,
        metavar="PART",
        help=f"run only these parts: {', '.join(PARTS)} (default: all)",
    )
    ap.add_argument(
        "--before",
        metavar="FOLDER",
        help="a folder with an older kviewer package (git archive): its start-up beside",
    )
    args = ap.parse_args(argv)
    if "startup" in args.only:
        first_surface(before=args.before)
        print()
    if set(args.only) == {"startup"}:
        return

    from PySide6.QtCore import QEventLoop, Qt, QTimer
    from PySide6.QtWidgets import QApplication, QMessageBox

    from .window import MainWindow

    class Discard:
        """The bench's edits are not work to keep: closing discards them, unasked."""

        def ask(self, kind, text, start=""):
            return QMessageBox.Discard if kind == "save-changes" else None

        def recover(self, text, reply):
            reply(None)

    app = QApplication.instance() or QApplication([])
    w = MainWindow(prompter=Discard())
    w.resize(*args.size)
    w.show()
    stall, last = [0.0], [time.perf_counter()]

    def tick() -> None:
        now = time.perf_counter()
        stall[0] = max(stall[0], now - last[0] - TICK_MS / 1e3)
        last[0] = now

    ticker = QTimer(interval=TICK_MS, timerType=Qt.PreciseTimer)
    ticker.timeout.connect(tick)
    ticker.start()

    def wait(pred, timeout=300.0) -> None:
        """Run the event loop until ``pred()``: asleep between events, as a person's
        window is (a polling loop took the GIL from the workers thousands of times a
        second), woken at least by the ticker."""
        t = last[0] = time.perf_counter()
        while not pred():
            app.processEvents(QEventLoop.WaitForMoreEvents)
            if time.perf_counter() - t > timeout:
                raise RuntimeError("the window did not show the frame in time")

    wait(w.is_current)
    view = w.plotter.interactor.size()
    print(f"kviewer app latency, 3D view {view.width()} x {view.height()} px")
    if "smooth" in args.only:
        smooth_in_window(w, wait)
    if "drag" in args.only:
        drags(w, wait, args.edits)
    if "large" in args.only:
        large_net(w, wait, stall, last, args.large)
    if "movie" in args.only:
        movie_cost(w, wait)
    w.close()


def drags(w, wait, edits: int) -> None:
    """Drag frames with the smooth overlay off and on, their ratio (goal 1.3), finished
    edits at n = 256 and one render of the view."""
    from ..core.grid import coarser
    from ..core.pipeline import FrameKey
    from .controller import PREVIEW_N

    w.load_preset("generic")
    wait(w.is_current)
    base = w.model.session.a0
    c = w.controller

    def shown(key: FrameKey, smooth: bool) -> bool:
        f = c.net_frame
        if f is None or f.key != key:
            return False
        return not smooth or (c.smooth_frame is not None and c.smooth_frame.key == key)

    # the view's pictures composed into the window and swapped to the screen, and their
    # count when the latest frame was drawn (frameReady: after the window's own slot)
    swaps, drawn = [0], [0]
    w.plotter.interactor.frameSwapped.connect(lambda: swaps.__setitem__(0, swaps[0] + 1))
    c.frameReady.connect(lambda: drawn.__setitem__(0, swaps[0]))

    def measure(edit, n, smooth=False, count=edits):
        """Milliseconds from each edit to its frame drawn in the view and to that picture
        on the screen (the window composed and swapped after it), solve and smooth
        milliseconds."""
        lat, solve, smooth_ms = [], [], []
        for k in range(count):
            t = time.perf_counter()
            edit(k)
            key = FrameKey.of(w.model.session, n)
            wait(lambda key=key: shown(key, smooth))
            t_drawn = time.perf_counter()
            wait(lambda: swaps[0] > drawn[0])
            lat.append(((t_drawn - t) * 1e3, (time.perf_counter() - t) * 1e3))
            solve.append(c.net_frame.solve_ms)
            if smooth:
                smooth_ms.append(c.smooth_frame.solve_ms)
        return lat, solve, smooth_ms

    def knot(k):
        return base.with_knot(4, base.x[4], float(base.y[4] + 0.2 * np.sin(0.3 * k)))

    def drag(smooth_on: bool, offset: int, count: int):
        w.model.apply("bench", show_smooth=smooth_on)
        wait(w.is_current)
        w.model.begin_drag()
        preview = coarser(w.model.session.grid, PREVIEW_N)  # the controller's
        res = measure(lambda k: w.model.preview(a0=knot(k + offset)), preview, smooth_on, count)
        w.model.end_drag("bench")
        wait(w.is_current)
        return preview, res

    # off and on alternately, in rounds: the machine's speed drifts (1.5x within an hour
    # here), and one block of each drifted the ratio by 20 % between runs
    lat_p, solve_p, lat_s, solve_s, smooth_s = [], [], [], [], []
    rounds = 4
    for r in range(rounds):
        edits_r = max(1, edits // rounds)
        preview, (lat, sol, _) = drag(False, r * edits_r, edits_r)
        lat_p += lat
        solve_p += sol
        _, (lat, sol, sm) = drag(True, 500 + r * edits_r, edits_r)
        lat_s += lat
        solve_s += sol
        smooth_s += sm
    w.model.apply("n", n=256, show_smooth=False)
    wait(w.is_current)
    lat_f, solve_f, _ = measure(lambda k: w.model.apply("bench", a0=knot(k + 1000)), 256)
    t = time.perf_counter()
    for _ in range(10):
        w.plotter.render()
    render = (time.perf_counter() - t) / 10 * 1e3
    print(f"{edits} edits, ms{'':21} {'drawn':>8} {'on screen':>10} {'p90':>7}   solve")
    rows = (
        (f"drag, smooth off (n = {preview})", lat_p, solve_p),
        (f"drag, smooth preview on (n = {preview})", lat_s, solve_s),
        ("finished edit (n = 256), smooth off", lat_f, solve_f),
    )
    for label, lat, sol in rows:
        lat = np.asarray(lat)
        print(
            f"{label:40} {np.median(lat[:, 0]):8.1f} {np.median(lat[:, 1]):10.1f}"
            f" {np.percentile(lat[:, 1], 90):7.1f}   {np.median(sol):5.1f}"
        )
    alone = np.median(smooth_s)
    print(f"smooth preview alone during the drag (in the net job): median {alone:.1f} ms")
    (drawn_p, screen_p), (drawn_s, screen_s) = np.median(lat_p, 0), np.median(lat_s, 0)
    ratio = screen_s / screen_p
    print(
        f"drag with the overlay on / off, on the screen: {ratio:.2f}  (goal 1.30)"
        f"{_over(ratio, 1.3)}; drawn in the view: {drawn_s / drawn_p:.2f}"
    )
    print(f"one render of the view: {render:.1f} ms")


def large_net(w, wait, stall: list, last: list, large: int) -> None:
    """n = ``large`` with the smooth overlay on: seconds to the net, to its smooth surface
    and full-n distance, the longest GUI-thread stall, back to n = 128, peak memory;
    against the bare API solve of the same net in the same process (goal 2x). Twice,
    alternately: the first large arrays of a process cost more (fresh pages), whoever
    allocates them, so the ratio of the goal is the second round's."""
    from .. import discrete_surface
    from ..core.pipeline import FrameKey

    c = w.controller
    w.load_preset("generic")
    wait(w.is_current)
    w.model.apply("n", n=128, show_smooth=True)
    wait(w.is_current)
    s = w.model.session
    for round in ("first", "second"):
        stall[0], last[0] = 0.0, time.perf_counter()
        t = time.perf_counter()
        w.model.apply("n", n=large)
        key = FrameKey.of(w.model.session)
        wait(lambda: c.net_frame is not None and c.net_frame.key == key)
        t_net = time.perf_counter() - t
        wait(w.is_current)
        t_all = time.perf_counter() - t
        big_stall = stall[0] * 1e3
        t = time.perf_counter()
        w.model.apply("n", n=128)
        wait(w.is_current)
        t_back = time.perf_counter() - t
        t = time.perf_counter()
        discrete_surface(s.a0, s.b0, s.r, large, lam=s.lam, sampling=s.sampling, backlund=s.chain)
        t_api = time.perf_counter() - t
        peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
        print(
            f"n = {large}, {round} round: net shown after {t_net:.1f} s, smooth surface and "
            f"full-n distance after {t_all:.1f} s; longest GUI-thread stall {big_stall:.0f} ms;"
            f" back to n = 128 in {t_back:.2f} s; peak resident memory so far {peak:.0f} MiB"
        )
        ratio = t_net / t_api
        goal = "  (goal 2.00)" + _over(ratio, 2.0) if round == "second" else ""
        print(
            f"n = {large}, {round} round: net shown / the API's solve ({t_api:.2f} s): "
            f"{ratio:.2f}{goal}"
        )


def smooth_in_window(w, wait, preset: str = "amsler", repeat: int = 3) -> None:
    """Seconds from choosing ``preset`` (from the generic one, no smooth solution kept)
    to its exact smooth surface shown, against the API's solve of that smooth surface
    (``kviewer.smooth_surface``, the same data and n), alternately, medians; goal 1.5."""
    from .. import smooth_surface
    from ..core.pipeline import SMOOTH_STORE
    from ..core.session import Session

    s = Session.from_preset(preset)
    window, api = [], []
    for _ in range(repeat):
        w.load_preset("generic")
        wait(w.is_current)
        SMOOTH_STORE.forget()
        t = time.perf_counter()
        w.load_preset(preset)
        wait(lambda: w.model.session.a0 == s.a0 and w.is_current())
        window.append(time.perf_counter() - t)
        SMOOTH_STORE.forget()
        t = time.perf_counter()
        smooth_surface(s.a0, s.b0, s.box.spec(), s.n, lam=s.lam, backlund=s.chain)
        api.append(time.perf_counter() - t)
    tw, ta = np.median(window), np.median(api)
    print(
        f"{preset} preset chosen -> its exact smooth surface shown: {tw:.2f} s, the API's "
        f"smooth_surface {ta:.2f} s: {tw / ta:.2f}  (goal 1.50){_over(tw / ta, 1.5)}"
    )


def _over(value: float, goal: float) -> str:
    return "  (over the goal)" if value > goal else ""


def movie_cost(w, wait, fps: float = 12.0, seconds: float = 4.0, size=(960, 720)) -> None:
    """Cost per frame of the same movie (the default family of the window's session, MP4)
    written by the headless ``kviewer movie`` and by the window's File > Export > Movie
    (a background job, the event loop running), each from start to the file in place;
    printed with their ratio."""
    import os
    import subprocess
    import sys
    import tempfile

    from ..core.animation import AnimationSettings

    settings = AnimationSettings(kind="family", fps=fps, seconds=seconds)
    frames = settings.count
    with tempfile.TemporaryDirectory() as folder:
        session = os.path.join(folder, "s.json")
        w.model.session.save(session)
        cmd = [sys.executable, "-m", "kviewer", "movie", session, "--animate", "family"]
        cmd += ["--fps", repr(fps), "--seconds", repr(seconds), "--yes"]
        cmd += ["--size", str(size[0]), str(size[1]), "--out", os.path.join(folder, "h.mp4")]
        t = time.perf_counter()
        subprocess.run(cmd, check=True, capture_output=True)
        headless = (time.perf_counter() - t) / frames
        t = time.perf_counter()
        job = w.exports.movie(os.path.join(folder, "g.mp4"), settings, size)
        wait(lambda: job.state != "running", timeout=600.0)
        gui = (time.perf_counter() - t) / frames
        if job.state != "done":
            raise RuntimeError(f"the GUI movie export failed: {job.error}")
    print(
        f"movie, {frames} frames {size[0]} x {size[1]} (family, MP4): headless kviewer movie "
        f"{1000 * headless:.0f} ms a frame, GUI export {1000 * gui:.0f} ms a frame "
        f"(ratio {gui / headless:.2f}, budget 1.2)"
    )


if __name__ == "__main__":
    main()
