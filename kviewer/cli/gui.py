"""``kviewer [SESSION.json] [--preset NAME] [--screenshot PATH.png]``: the window."""

from __future__ import annotations

import argparse
import os
import sys
import time

from .common import Parser, UserError, load_session, session_args

__all__ = ["parser", "run"]


def parser() -> argparse.ArgumentParser:
    from . import SUBCOMMANDS

    p = Parser(
        prog="kviewer",
        description="Interactive viewer for smooth and discrete K-surfaces. "
        f"Headless subcommands: {', '.join(SUBCOMMANDS)} (kviewer SUBCOMMAND --help). "
        "--debug (anywhere) prints the traceback of a failure.",
    )
    session_args(p, required=False)
    p.add_argument(
        "--screenshot",
        metavar="PATH.png",
        help="save a picture of the whole window once the surface is shown, then exit",
    )
    p.add_argument("--size", nargs=2, type=int, metavar=("W", "H"), help="window size")
    p.add_argument("--timeout", type=float, default=120.0, help=argparse.SUPPRESS)
    # the app bench: print "shown TIME CPU" (time.time(), the process's CPU seconds) once
    # the surface is first shown, then quit
    p.add_argument("--report-shown", action="store_true", help=argparse.SUPPRESS)
    return p


def run(argv: list[str]) -> int:
    args = parser().parse_args(argv)
    session = load_session(args)
    if args.size and not (200 <= min(args.size) and max(args.size) <= 16384):
        w, h = args.size
        raise UserError(f"--size {w} {h}: W and H must be between 200 and 16384")
    if args.screenshot:
        from ..core.files import check_output

        if not args.screenshot.lower().endswith(".png"):
            raise UserError("--screenshot must be a .png file")
        check_output(args.screenshot)
    if (
        not os.environ.get("DISPLAY")
        and not os.environ.get("WAYLAND_DISPLAY")
        and os.environ.get("QT_QPA_PLATFORM", "") not in ("xcb", "offscreen", "minimal")
    ):
        raise UserError(
            "no display: run under xvfb-run (as `make run` does) or use `kviewer render`"
        )
    from PySide6.QtCore import QTimer
    from PySide6.QtWidgets import QApplication

    from ..app.window import MainWindow

    app = QApplication.instance() or QApplication(sys.argv[:1])
    app.setApplicationName("kviewer")
    app.setOrganizationName("kviewer")
    win = MainWindow(session)
    from ..core.provenance import is_picture

    if args.session and not is_picture(args.session):  # a picture opens untitled
        win.path = os.path.abspath(args.session)
        win._add_recent(win.path)
        win._refresh_widgets(session)
    if args.size:
        win.resize(*args.size)
    win.show()
    status = {"code": 0}
    if args.report_shown:

        def report() -> None:
            print(f"shown {time.time():.6f} {time.process_time():.6f}", flush=True)
            app.quit()

        win.surfaceShown.connect(report)
    if args.screenshot:
        out = args.screenshot

        def shoot() -> None:
            from ..core.files import atomic_path

            try:
                with atomic_path(out) as tmp:
                    if not win.save_window_screenshot(tmp):
                        raise OSError(f"cannot write {out}")
            except (OSError, ValueError) as exc:
                print(f"kviewer: {exc}", file=sys.stderr)
                status["code"] = 2
            app.quit()

        win.surfaceShown.connect(lambda: QTimer.singleShot(400, shoot))

        def give_up() -> None:
            print("kviewer: the surface was not shown in time", file=sys.stderr)
            status["code"] = 1
            app.quit()

        QTimer.singleShot(int(args.timeout * 1000), give_up)
    app.exec()
    win.close()
    return status["code"]
