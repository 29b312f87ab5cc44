"""The ``kviewer`` command: the GUI by default, headless subcommands for pictures, movies,
meshes and the convergence study.

    kviewer [SESSION.json] [--preset NAME] [--screenshot PATH.png]
    kviewer render (--preset NAME | SESSION.json) --out PICTURE.png [--size W H] [--lam L]
    kviewer movie | export | convergence ...   (see --help of each)

A user's mistake ends with a one-line reason on stderr and exit status 2.
"""

from __future__ import annotations

import argparse
import os
import sys

from .core.presets import PRESETS
from .core.session import Session

SUBCOMMANDS = ("render", "movie", "export", "convergence")


class UserError(Exception):
    """A mistake in the command line or its input: reported without a traceback."""


def _session_args(p: argparse.ArgumentParser, required: bool = True) -> None:
    g = p.add_mutually_exclusive_group(required=required)
    g.add_argument("session", nargs="?", help="a kviewer session file (.json)")
    g.add_argument("--preset", choices=list(PRESETS), help="a built-in scene")


def load_session(args: argparse.Namespace) -> Session:
    try:
        if getattr(args, "preset", None):
            s = Session.from_preset(args.preset)
        elif getattr(args, "session", None):
            s = Session.load(args.session)
        else:
            s = Session.from_preset("generic")
        changes = {
            k: getattr(args, k)
            for k in ("lam", "n", "r", "sampling")
            if getattr(args, k, None) is not None
        }
        return s.replace(**changes) if changes else s
    except ValueError as exc:
        raise UserError(str(exc)) from None


def gui_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="kviewer",
        description="Interactive viewer for smooth and discrete K-surfaces. "
        f"Headless subcommands: {', '.join(SUBCOMMANDS)} (kviewer SUBCOMMAND --help).",
    )
    _session_args(p, required=False)
    p.add_argument(
        "--screenshot",
        metavar="PATH.png",
        help="save a picture of the whole window once the surface is shown, then exit",
    )
    p.add_argument("--size", nargs=2, type=int, metavar=("W", "H"), help="window size")
    p.add_argument("--timeout", type=float, default=120.0, help=argparse.SUPPRESS)
    return p


def run_gui(argv: list[str]) -> int:
    args = gui_parser().parse_args(argv)
    session = load_session(args)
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

    from .app.window import MainWindow

    app = QApplication.instance() or QApplication(sys.argv[:1])
    app.setApplicationName("kviewer")
    app.setOrganizationName("kviewer")
    win = MainWindow(session)
    if args.session:
        win.path = os.path.abspath(args.session)
        win._add_recent(win.path)
        win._refresh_widgets(session)
    if args.size:
        win.resize(*args.size)
    win.show()
    status = {"code": 0}
    if args.screenshot:
        out = args.screenshot

        def shoot() -> None:
            if not win.save_window_screenshot(out):
                print(f"kviewer: cannot write {out}", file=sys.stderr)
                status["code"] = 1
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


def render_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="kviewer render", description="Render the 3D view to a PNG, off-screen."
    )
    _session_args(p)
    p.add_argument("--out", required=True, metavar="PICTURE.png")
    p.add_argument("--size", nargs=2, type=int, default=(1200, 900), metavar=("W", "H"))
    p.add_argument("--scale", type=int, default=1, help="multiply the size (for print)")
    p.add_argument("--transparent", action="store_true", help="transparent background")
    session_overrides(p)
    return p


def session_overrides(p: argparse.ArgumentParser) -> None:
    """Options that override the session's lambda, n, r and sampling."""
    p.add_argument("--lam", type=float, help="spectral parameter lambda")
    p.add_argument("--n", type=int, help="cells a side")
    p.add_argument("--r", type=float, help="domain [0, r]^2")
    p.add_argument("--sampling", choices=("midpoint", "vertex"))


def _headless() -> None:
    # VTK picks EGL without an X server; say so before it tries X and warns
    if not os.environ.get("DISPLAY"):
        os.environ.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")


def run_render(argv: list[str]) -> int:
    args = render_parser().parse_args(argv)
    session = load_session(args)
    if not args.out.lower().endswith(".png"):
        raise UserError("--out must be a .png file")
    if min(args.size) < 16 or args.scale < 1:
        raise UserError("--size must be at least 16 x 16 and --scale at least 1")
    _headless()
    from .core.files import atomic_path
    from .scene.render import render_session

    with atomic_path(args.out) as tmp:
        render_session(
            session, tmp, size=tuple(args.size), scale=args.scale, transparent=args.transparent
        )
    print(f"wrote {args.out}")
    return 0


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    commands = {"render": run_render}
    try:
        from . import cli_export

        commands.update(cli_export.COMMANDS)
    except ImportError:
        pass
    try:
        if argv and argv[0] in commands:
            return commands[argv[0]](argv[1:])
        return run_gui(argv)
    except UserError as exc:
        print(f"kviewer: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        return 130


if __name__ == "__main__":
    sys.exit(main())
