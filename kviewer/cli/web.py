"""``kviewer web [SESSION] [--preset P] [--host H] [--port N]``: the scene in the browser,
for a class (see :mod:`kviewer.web`). Prints its URL as the first line of its output and
runs until Ctrl+C or SIGTERM."""

from __future__ import annotations

import argparse

from .common import Parser, UserError, load_session, session_args

__all__ = ["parser", "run"]


def parser() -> argparse.ArgumentParser:
    p = Parser(
        prog="kviewer web",
        description="Serve the 3D view and its controls as a web page: every browser "
        "that opens it gets a scene of its own. Binds to 127.0.0.1 unless --host is "
        "given; --host 0.0.0.0 lets anyone on the network open it (there is no login).",
    )
    session_args(p, required=False)
    p.add_argument("--host", default="127.0.0.1", help="address to listen on (127.0.0.1)")
    p.add_argument("--port", type=int, default=8080, help="port (8080; 0 picks a free one)")
    p.add_argument(
        "--max-sessions",
        type=int,
        default=8,
        metavar="N",
        help="most browsers served at once; more are asked to come back later (8)",
    )
    p.add_argument(
        "--idle",
        type=float,
        default=600.0,
        metavar="SECONDS",
        help="end a browser's scene this long after its page was closed (600)",
    )
    return p


def run(argv: list[str]) -> int:
    args = parser().parse_args(argv)
    if not 0 <= args.port <= 65535:
        raise UserError(f"--port must be between 0 and 65535, got {args.port}")
    if args.max_sessions < 1:
        raise UserError(f"--max-sessions {args.max_sessions}: must be at least 1")
    if not args.idle > 0:
        raise UserError(f"--idle {args.idle:g}: must be a positive number of seconds")
    session = load_session(args)  # a bad file is refused here, before anything starts
    from ..web.rules import check_size

    try:
        check_size(session)
    except ValueError as exc:
        raise UserError(str(exc)) from None
    from ..web.front import serve

    return serve(session.to_json(), args.host, args.port, args.max_sessions, args.idle)
