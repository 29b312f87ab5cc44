"""A scene process: one browser's trame server, started by :mod:`kviewer.web.front`.

``python -m kviewer.web.child`` reads the session's JSON from the first line of its
standard input, solves the first frames (so that the browser's first edit is answered at
once), serves the page on a free port of 127.0.0.1 and writes ``kviewer-child PORT`` on
its standard output. It ends when its standard input closes (the front server ended,
however it ended), on SIGTERM or SIGINT.
"""

from __future__ import annotations

import os
import sys
import threading

__all__ = ["READY", "main"]

READY = "kviewer-child"


def _orphan_watch() -> None:
    """End the process when the front server's end of stdin closes. It reads the file
    descriptor, not sys.stdin: a thread blocked in sys.stdin's buffered reader holds its
    lock, and an exit by a signal then printed "Fatal Python error: _enter_buffered_busy"
    (the teacher's Ctrl+C)."""
    while os.read(0, 4096):
        pass
    os._exit(0)


def main() -> int:
    first = sys.stdin.buffer.readline()
    from ..deferred import defer_pyplot

    defer_pyplot()  # before pyvista: each student's scene process starts 0.35-0.65 s sooner
    from ..core.text import debug_enabled
    from ..scene.offscreen import headless

    headless(vtk_warnings=debug_enabled())
    from trame.app import get_server

    from ..core.session import Session
    from .page import WebScene

    session = Session.from_json(first)
    sys.argv = sys.argv[:1]  # trame reads its own options from argv: none are given
    server = get_server("kviewer", client_type="vue3")
    scene = WebScene(server, session)
    scene.warm_up()

    def ready(**_) -> None:
        print(f"{READY} {server.port}", flush=True)

    server.controller.on_server_ready.add(ready)
    threading.Thread(target=_orphan_watch, daemon=True).start()
    server.start(
        port=0,
        host="127.0.0.1",
        open_browser=False,
        show_connection_info=False,
        disable_logging=True,
        timeout=0,  # the front server ends idle scenes
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
