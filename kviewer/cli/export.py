"""``kviewer export``: the net, the smooth surface or the asymptotic polylines as a mesh,
or the 3D view as a self-contained HTML page (``--out scene.html``)."""

from __future__ import annotations

import argparse

from .common import (
    Parser,
    UserError,
    announce,
    headless,
    load_session,
    session_args,
    session_overrides,
    stage_of,
    yes_option,
)

__all__ = ["parser", "run"]


def parser() -> argparse.ArgumentParser:
    p = Parser(
        prog="kviewer export",
        description="Write the net (or the smooth surface, or the asymptotic polylines) as a mesh, "
        "or the 3D view as a self-contained HTML page.",
    )
    session_args(p)
    p.add_argument(
        "--out",
        required=True,
        metavar="MESH.(vtp|vts|ply|obj|stl|gltf) | SCENE.html",
        help="a mesh file, or an HTML page of the 3D view (one self-contained file to rotate "
        "in any browser, offline, with the session inside)",
    )
    what = p.add_mutually_exclusive_group()
    what.add_argument(
        "--smooth", action="store_true", help="the smooth surface at the net's vertices"
    )
    what.add_argument(
        "--lines", action="store_true", help="the two families of asymptotic polylines"
    )
    p.add_argument(
        "--stage",
        type=int,
        help="stage of the Baecklund chain: 0 the seed, k after k steps, -1 the last "
        "(default: the session's)",
    )
    session_overrides(p)
    yes_option(p)
    return p


def run(argv: list[str]) -> int:
    args = parser().parse_args(argv)
    s = load_session(args)
    s = stage_of(s, args.stage)
    headless()
    from ..scene.html import export_html, is_html_path

    if is_html_path(args.out):
        if args.smooth or args.lines:
            raise UserError(
                "an HTML scene shows the session's view: --smooth and --lines are for meshes"
            )
        size = export_html(s, args.out)
        print(f"wrote {args.out} ({size / 2**20:.1f} MiB)")
        return 0
    from ..scene.export import check_mesh_export, export_session_mesh

    what = "smooth" if args.smooth else "lines" if args.lines else "net"
    est = check_mesh_export(s, args.out, what, yes=args.yes)  # before the solve
    announce(est)
    mesh = export_session_mesh(s, args.out, what, yes=args.yes)
    print(f"wrote {args.out} ({mesh.n_points} points)")
    return 0
