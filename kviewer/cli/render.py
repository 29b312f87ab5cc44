"""``kviewer render``: a PNG, SVG or PDF of the 3D view, off-screen (the PNG carries the
session: ``kviewer render picture.png --out ...`` renders the scene it shows again)."""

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
    yes_option,
)

__all__ = ["parser", "run"]


def parser() -> argparse.ArgumentParser:
    p = Parser(
        prog="kviewer render",
        description="Render the 3D view to a PNG (carrying its session), or to an SVG or "
        "PDF with the lines as vector paths, off-screen. The session may be a PNG that "
        "kviewer wrote.",
    )
    session_args(p)
    p.add_argument("--out", required=True, metavar="PICTURE.png|.svg|.pdf")
    p.add_argument("--size", nargs=2, type=int, default=(1200, 900), metavar=("W", "H"))
    p.add_argument(
        "--scale", type=int, default=1, help="multiply the size (print); at most 16384 px a side"
    )
    p.add_argument("--transparent", action="store_true", help="transparent background")
    p.add_argument(
        "--background",
        metavar="COLOUR",
        help="background colour: #rgb, #rrggbb or a name (white, lightgrey, tab:blue)",
    )
    # each view of the registry is a choice, named by its light catalog: --help imports
    # no pyvista
    from ..scene.catalog import VIEW_NAMES

    p.add_argument(
        "--view",
        choices=tuple(v.name for v in VIEW_NAMES),
        default="surface",
        help="; ".join(f"{v.name}: {v.summary}" for v in VIEW_NAMES)
        + " (all but surface: PNG only)",
    )
    session_overrides(p)
    yes_option(p)
    return p


def run(argv: list[str]) -> int:
    args = parser().parse_args(argv)
    if not args.out.lower().endswith((".png", ".svg", ".pdf")):
        raise UserError(f"--out {args.out}: must be a .png, .svg or .pdf file")
    from ..core.budget import picture_estimate
    from ..core.files import check_output
    from ..core.pipeline import estimate_frame, estimate_picture

    if args.view != "surface" and (
        not args.out.lower().endswith(".png") or args.scale != 1 or args.transparent
    ):
        raise UserError(f"--view {args.view} writes a PNG, without --scale or --transparent")
    picture_estimate(tuple(args.size), args.scale).check(args.yes)  # before any work
    check_output(args.out)
    session = load_session(args)
    # the whole job before any work: the picture, its net (streamed at the picture's
    # display budget; the teaching views hold the full net) and the smooth surface
    if args.view == "surface":
        fmt = args.out.lower().rsplit(".", 1)[-1]
        est = estimate_picture(session, tuple(args.size), args.scale, fmt)
    else:
        est = picture_estimate(tuple(args.size)) + estimate_frame(session)
    announce(est.check(args.yes))
    headless()
    if args.view != "surface":
        from ..scene.views import render_view

        render_view(session, args.view, args.out, size=tuple(args.size), background=args.background)
        print(f"wrote {args.out}")
        return 0
    from ..scene.render import render_session

    render_session(
        session,
        args.out,
        size=tuple(args.size),
        scale=args.scale,
        transparent=args.transparent,
        background=args.background,
        yes=args.yes,
    )
    print(f"wrote {args.out}")
    return 0
