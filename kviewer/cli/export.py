"""``kviewer export``: the net, the smooth surface or the asymptotic polylines as a mesh."""

from __future__ import annotations

import argparse

from .common import Parser, headless, load_session, session_args, session_overrides

__all__ = ["parser", "run"]


def parser() -> argparse.ArgumentParser:
    p = Parser(
        prog="kviewer export",
        description="Write the net (or the smooth surface, or the asymptotic polylines) as a mesh.",
    )
    session_args(p)
    p.add_argument("--out", required=True, metavar="MESH.(vtp|vts|ply|obj|stl|gltf)")
    what = p.add_mutually_exclusive_group()
    what.add_argument(
        "--smooth", action="store_true", help="the smooth surface at the net's vertices"
    )
    what.add_argument(
        "--lines", action="store_true", help="the two families of asymptotic polylines"
    )
    p.add_argument(
        "--stage", type=int, help="stage of the Baecklund chain (default: the session's)"
    )
    session_overrides(p)
    return p


def run(argv: list[str]) -> int:
    args = parser().parse_args(argv)
    s = load_session(args)
    if args.stage is not None:
        s = s.replace(stage=args.stage)
    headless()
    from ..scene.export import export_session_mesh

    what = "smooth" if args.smooth else "lines" if args.lines else "net"
    mesh = export_session_mesh(s, args.out, what)
    print(f"wrote {args.out} ({mesh.n_points} points)")
    return 0
