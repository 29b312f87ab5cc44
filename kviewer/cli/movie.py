"""``kviewer movie``: an MP4 or GIF of an animation, rendered off-screen frame by frame."""

from __future__ import annotations

import argparse
import sys

from .common import (
    Parser,
    Progress,
    headless,
    load_session,
    session_args,
    session_overrides,
    yes_option,
)

__all__ = ["parser", "run", "settings_of"]


def parser() -> argparse.ArgumentParser:
    p = Parser(prog="kviewer movie", description="Write an MP4 or GIF of an animation.")
    session_args(p)
    p.add_argument(
        "--animate",
        required=True,
        choices=("family", "backlund", "convergence", "build"),
        help="build: the net filled in diagonal by diagonal from the two axes (Hirota), "
        "then each Baecklund step along the x-axis and the columns",
    )
    p.add_argument("--out", required=True, metavar="FILE.mp4|.gif")
    p.add_argument("--fps", type=float, default=24.0, help="frames a second, 1 to 120")
    p.add_argument(
        "--seconds", type=float, default=4.0, help="length; fps x seconds is at most 10000 frames"
    )
    p.add_argument(
        "--size",
        nargs=2,
        type=int,
        default=(960, 720),
        metavar=("W", "H"),
        help="frame size, 16 x 16 to 7680 x 4320 (MP4: rounded to multiples of 16)",
    )
    p.add_argument("--L", type=float, default=3.0, help="family: lambda over [1/L, L]")
    p.add_argument("--mode", choices=("loop", "ping-pong"), help="sweep once or there and back")
    p.add_argument(
        "--framing",
        choices=("follow", "fixed"),
        help="camera: follow each frame (smoothly) or fit all frames at once "
        "(default: follow for family, fixed for backlund and convergence)",
    )
    p.add_argument(
        "--k",
        nargs=2,
        type=int,
        default=(3, 7),
        metavar=("K1", "K2"),
        help="convergence: eps = 2^-k for k = K1..K2",
    )
    session_overrides(p)
    yes_option(p)
    return p


def settings_of(args: argparse.Namespace):
    """The AnimationSettings of the command line (validated)."""
    from ..core.animation import AnimationSettings

    if args.k[0] > args.k[1]:
        raise ValueError("--k K1 K2 needs K1 <= K2")
    return AnimationSettings(
        kind=args.animate,
        fps=args.fps,
        seconds=args.seconds,
        L=args.L,
        mode=args.mode,
        framing=args.framing,
        ks=tuple(range(args.k[0], args.k[1] + 1)),
    ).validate()


def run(argv: list[str]) -> int:
    args = parser().parse_args(argv)
    build = args.animate == "build"
    settings = None if build else settings_of(args)
    s = load_session(args)
    headless()
    from ..scene.movie import check_movie, write_build_movie, write_movie

    size = tuple(args.size)
    if build:

        def write(progress):
            return write_build_movie(
                s, args.out, size=size, fps=args.fps, seconds=args.seconds,
                progress=progress, yes=args.yes,
            )  # fmt: skip
    else:
        _, est = check_movie(s, settings, args.out, size, yes=args.yes)
        if est.over:
            print(f"kviewer: going ahead (--yes): {est}", file=sys.stderr)

        def write(progress):
            return write_movie(s, settings, args.out, size=size, progress=progress, yes=args.yes)

    bar = Progress(f"movie {args.out}")
    try:
        frames = write(lambda i, n: bar(i, n, f"frame {i} of {n}"))
    finally:
        bar.end()
    print(f"wrote {args.out} ({frames} frames)")
    return 0
