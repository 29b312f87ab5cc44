"""The ``kviewer`` command: the GUI by default, headless subcommands for pictures, movies,
meshes and the convergence study (one module each).

    kviewer [SESSION.json] [--preset NAME] [--screenshot PATH.png]
    kviewer render | movie | export | convergence ...   (see --help of each)
    kviewer web [SESSION.json] [--preset NAME] [--host H] [--port N]   (the browser page)

Every subcommand runs inside one error boundary (:func:`kviewer.cli.common.guarded`): a
user's mistake ends with a one-line reason on stderr and exit status 2, a bug in kviewer
with a short report and exit status 1 (``--debug`` or KVIEWER_DEBUG=1 print the
traceback). A Python warning is one line, ``kviewer: warning: MESSAGE``. Temporary files
are removed on SIGINT, SIGTERM and SIGHUP.
"""

from __future__ import annotations

import importlib
import sys

from .common import UserError, debug_enabled, guarded, one_line_warnings

__all__ = ["SUBCOMMANDS", "UserError", "main"]

SUBCOMMANDS = ("render", "movie", "export", "convergence", "web")


def main(argv: list[str] | None = None) -> int:
    """Run ``kviewer ARGV``; returns the exit status."""
    from ..core.files import install_cleanup
    from ..deferred import defer_pyplot

    defer_pyplot()  # kviewer's processes run matplotlib.pyplot only where it is used
    argv = sys.argv[1:] if argv is None else list(argv)
    debug = debug_enabled() or "--debug" in argv
    argv = [a for a in argv if a != "--debug"]
    install_cleanup()
    command = argv[0] if argv and argv[0] in SUBCOMMANDS else "gui"
    rest = argv[1:] if command != "gui" else argv
    with one_line_warnings(debug):  # "kviewer: warning: ...", no source lines
        # imported here, and never guarded: a subcommand that cannot be imported is a
        # bug reported as one, not a silent fall back to the GUI
        module = importlib.import_module(f"{__name__}.{command}")
        return guarded(command, module.run, rest, debug)
