"""``kviewer movie``: an MP4 or GIF of an animation, rendered off-screen frame by frame."""

from __future__ import annotations

import argparse
import json

from .common import (
    Parser,
    Progress,
    UserError,
    announce,
    headless,
    load_session,
    one_line,
    session_args,
    session_overrides,
    yes_option,
)

__all__ = ["KINDS", "parser", "run", "settings_of"]

KINDS = {
    "family": "family",
    "baecklund": "backlund",
    "convergence": "convergence",
    "build": "build",
}
"""--animate's values as shown (the proper name Baecklund, without the umlaut) and the
animation kinds of :mod:`kviewer.core.animation` they stand for."""


def parser() -> argparse.ArgumentParser:
    p = Parser(prog="kviewer movie", description="Write an MP4 or GIF of an animation.")
    session_args(p)
    p.add_argument(
        "--animate",
        type=_animation,
        metavar="{" + ",".join(KINDS) + "}",
        help="family: the associated family, lambda over [1/L, L]; baecklund: the "
        "Baecklund chain F0 -> F1 -> ..., blended vertex by vertex; convergence: eps = 2^-k "
        "for k = K1..K2; build: the net filled in diagonal by diagonal from the two axes "
        "(Hirota), then each Baecklund step along the x-axis and the columns",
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
        "(default: follow for family and baecklund, fixed for convergence)",
    )
    p.add_argument(
        "--k",
        nargs=2,
        type=int,
        default=(3, 7),
        metavar=("K1", "K2"),
        help="convergence: eps = 2^-k for k = K1..K2",
    )
    p.add_argument(
        "--settings",
        metavar="FILE.json",
        help="the animation as the window writes it (AnimationSettings.to_dict: kind, fps, "
        "seconds, L, mode, ks, framing), instead of --animate, --fps, --seconds, --L, "
        "--mode, --framing and --k",
    )
    session_overrides(p)
    yes_option(p)
    return p


def _animation(text: str) -> str:
    """--animate's value: the animation's kind in the core's name ("backlund"), from the
    name shown (baecklund) or the core's own (what the window passes)."""
    name = text.strip().lower().replace("ä", "ae")  # Bäcklund
    kind = KINDS.get(name, name)
    if kind not in KINDS.values():
        raise argparse.ArgumentTypeError(
            f"{text!r} is no animation; choose {', '.join(list(KINDS)[:-1])} or {list(KINDS)[-1]}"
        )
    return kind


def settings_of(args: argparse.Namespace, s=None):
    """The AnimationSettings of the command line (validated); with the session ``s``,
    the convergence animation's k are checked against its domain first."""
    from ..core.animation import AnimationSettings

    k1, k2 = args.k
    if k1 > k2:
        raise UserError(f"--k {k1} {k2}: needs K1 <= K2 (the coarsest k first: --k {k2} {k1})")
    if s is not None and args.animate == "convergence":
        _check_ks(s, range(k1, k2 + 1), f"--k {k1} {k2}")
    return AnimationSettings(
        kind=args.animate,
        fps=args.fps,
        seconds=args.seconds,
        L=args.L,
        mode=args.mode,
        framing=args.framing,
        ks=tuple(range(args.k[0], args.k[1] + 1)),
    ).validate()


def _check_ks(s, ks, given: str) -> None:
    """The convergence animation's k checked against the session's domain."""
    from ..core.animation import MAX_K
    from ..core.convergence import check_ks

    try:
        check_ks(s.r, ks, MAX_K)
    except ValueError as exc:
        raise UserError(f"{given}: {exc}") from None


def _settings_file(path: str):
    """The AnimationSettings in the JSON file ``path`` (see ``--settings``)."""
    from ..core.animation import AnimationSettings

    try:
        with open(path, encoding="utf-8") as fh:
            data = json.loads(fh.read(1 << 16))
        return AnimationSettings.from_dict(data)
    except (OSError, ValueError, TypeError) as exc:
        raise UserError(f"--settings {path}: {one_line(exc)}") from None


def run(argv: list[str]) -> int:
    args = parser().parse_args(argv)
    if (args.animate is None) == (args.settings is None):
        raise UserError("give the animation: --animate KIND, or --settings FILE.json (not both)")
    s = load_session(args)
    if args.settings is not None:
        settings = _settings_file(args.settings)
        if settings.kind == "convergence":
            _check_ks(s, settings.ks, f"--settings {args.settings}")
        args.animate = settings.kind
    else:
        settings = None if args.animate == "build" else settings_of(args, s)
    build = args.animate == "build"
    if args.animate == "backlund" and not s.chain:
        raise UserError(
            "--animate baecklund: the session has no Baecklund step to animate (add steps "
            "with --backlund ALPHA THETA0, or take --preset vacuum)"
        )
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
        announce(est)

        def write(progress):
            return write_movie(s, settings, args.out, size=size, progress=progress, yes=args.yes)

    bar = Progress(f"movie {args.out}")
    try:
        frames = write(lambda i, n: bar(i, n, f"frame {i} of {n}"))
    finally:
        bar.end()
    print(f"wrote {args.out} ({frames} frames)")
    return 0
