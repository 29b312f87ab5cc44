"""Edit-to-rendered-frame latency of the app: ``python -m kviewer.app.bench`` (needs an X
server; ``make bench`` runs it under Xvfb).

A knot of a0 is moved programmatically, as a drag would move it, and the time until the
window has rendered the net of exactly that edit is taken; once during a drag (preview
resolution) and once for finished edits at n = 256 with the smooth overlay off (so the
smooth reference, otherwise computed in its own worker, is excluded). Prints median and
90th percentile in milliseconds, with the solve time alone and the time of one render.
"""

from __future__ import annotations

import argparse
import time

import numpy as np


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(prog="python -m kviewer.app.bench", description=__doc__)
    ap.add_argument("--edits", type=int, default=40)
    ap.add_argument("--size", nargs=2, type=int, default=(1600, 1000))
    args = ap.parse_args(argv)

    from PySide6.QtWidgets import QApplication

    from ..core.pipeline import data_key
    from .window import PREVIEW_N, MainWindow

    app = QApplication.instance() or QApplication([])
    w = MainWindow()
    w.resize(*args.size)
    w.show()

    def wait(pred, timeout=60.0) -> None:
        t = time.perf_counter()
        while not pred():
            app.processEvents()
            if time.perf_counter() - t > timeout:
                raise RuntimeError("the window did not show the frame in time")
            time.sleep(0.0002)

    wait(w.is_current)
    base = w.model.session.a0

    def shown(s, n) -> bool:
        f = w.net_frame
        return f is not None and f.data == data_key(s) and f.n == n

    def measure(edit, n) -> tuple[list[float], list[float]]:
        lat, solve = [], []
        for k in range(args.edits):
            t = time.perf_counter()
            edit(k)
            s = w.model.session
            wait(lambda s=s: shown(s, n))
            lat.append((time.perf_counter() - t) * 1e3)
            solve.append(w.net_frame.solve_ms)
        return lat, solve

    def knot(k):
        return base.with_knot(4, base.x[4], float(base.y[4] + 0.2 * np.sin(0.3 * k)))

    w.model.begin_drag()
    preview = min(w.model.session.n, PREVIEW_N)
    lat_p, solve_p = measure(lambda k: w.model.preview(a0=knot(k)), preview)
    w.model.end_drag("bench")
    wait(w.is_current)
    w.model.apply("n", n=256, show_smooth=False)  # the smooth reference excluded
    wait(w.is_current)
    lat_f, solve_f = measure(lambda k: w.model.apply("bench", a0=knot(k + 1000)), 256)
    t = time.perf_counter()
    for _ in range(10):
        w.plotter.render()
    render = (time.perf_counter() - t) / 10 * 1e3
    view = w.plotter.interactor.size()
    print(f"kviewer app latency, {args.edits} edits, 3D view {view.width()} x {view.height()} px")
    print(f"{'':28} {'median':>8} {'p90':>8}   solve median")
    for label, lat, sol in (
        (f"drag preview (n = {preview})", lat_p, solve_p),
        ("finished edit (n = 256)", lat_f, solve_f),
    ):
        print(
            f"{label:28} {np.median(lat):8.1f} {np.percentile(lat, 90):8.1f}"
            f"   {np.median(sol):8.1f}"
        )
    print(f"one render of the view: {render:.1f} ms")
    w.close()


if __name__ == "__main__":
    main()
