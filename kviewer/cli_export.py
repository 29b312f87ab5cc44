"""Headless subcommands: movie, export, convergence (render lives in cli.py).

They need no X server: pyvista renders off-screen through EGL.
"""

from __future__ import annotations

import argparse
import sys
import time

from .cli import UserError, _headless, _session_args, load_session, session_overrides

__all__ = ["COMMANDS"]


class _Progress:
    """One self-overwriting line on stderr."""

    def __init__(self, what: str) -> None:
        self.what, self.t0, self.last, self.finished = what, time.perf_counter(), 0.0, False

    def __call__(self, done: float, total: float = 1.0, note: str = "") -> None:
        now = time.perf_counter()
        if self.finished or (now - self.last < 0.2 and done < total):
            return
        self.last = now
        frac = done / total if total else 1.0
        sys.stderr.write(
            f"\r{self.what}: {100 * frac:5.1f}%  {now - self.t0:6.1f} s  {note[:60]:60}"
        )
        sys.stderr.flush()
        if done >= total:
            self.finished = True
            sys.stderr.write("\n")


def movie_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="kviewer movie", description="Write an MP4 or GIF of an animation."
    )
    _session_args(p)
    p.add_argument("--animate", required=True, choices=("family", "backlund", "convergence"))
    p.add_argument("--out", required=True, metavar="FILE.mp4|.gif")
    p.add_argument("--fps", type=float, default=24.0)
    p.add_argument("--seconds", type=float, default=4.0)
    p.add_argument("--size", nargs=2, type=int, default=(960, 720), metavar=("W", "H"))
    p.add_argument("--L", type=float, default=3.0, help="family: lambda over [1/L, L]")
    p.add_argument("--mode", choices=("loop", "ping-pong"), help="sweep once or there and back")
    p.add_argument(
        "--k",
        nargs=2,
        type=int,
        default=(3, 7),
        metavar=("K1", "K2"),
        help="convergence: eps = 2^-k for k = K1..K2",
    )
    session_overrides(p)
    return p


def run_movie(argv: list[str]) -> int:
    args = movie_parser().parse_args(argv)
    s = load_session(args)
    if args.animate == "backlund" and not s.chain:
        raise UserError("the session has no Baecklund step to animate")
    if args.k[0] > args.k[1]:
        raise UserError("--k K1 K2 needs K1 <= K2")
    _headless()
    from .scene.movie import write_movie

    bar = _Progress(f"movie {args.out}")
    try:
        frames = write_movie(
            s,
            args.animate,
            args.out,
            fps=args.fps,
            seconds=args.seconds,
            size=tuple(args.size),
            L=args.L,
            mode=args.mode,
            ks=tuple(range(args.k[0], args.k[1] + 1)),
            progress=lambda i, n: bar(i, n, f"frame {i} of {n}"),
        )
    except (ValueError, OSError) as exc:
        raise UserError(str(exc)) from None
    print(f"wrote {args.out} ({frames} frames)")
    return 0


def export_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="kviewer export",
        description="Write the net (or the smooth surface, or the asymptotic polylines) as a mesh.",
    )
    _session_args(p)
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


def run_export(argv: list[str]) -> int:
    args = export_parser().parse_args(argv)
    s = load_session(args)
    try:
        if args.stage is not None:
            s = s.replace(stage=args.stage)
        from .scene.export import export_session_mesh

        what = "smooth" if args.smooth else "lines" if args.lines else "net"
        mesh = export_session_mesh(s, args.out, what)
    except (ValueError, OSError) as exc:
        raise UserError(str(exc)) from None
    print(f"wrote {args.out} ({mesh.n_points} points)")
    return 0


def convergence_parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="kviewer convergence",
        description="The paper's Fig. 3: max |F^eps - F| against eps = 2^-k, against the smooth "
        "surface and against the finest net; writes PREFIX.csv and PREFIX.png.",
    )
    _session_args(p)
    p.add_argument("--out", required=True, metavar="PREFIX")
    p.add_argument(
        "--r",
        type=float,
        nargs="+",
        help="one or more domains (default: the session's); the paper uses 1 and 4",
    )
    p.add_argument("--k", nargs=2, type=int, default=(5, 9), metavar=("K1", "K2"))
    p.add_argument("--sampling", choices=("midpoint", "vertex"))
    p.add_argument("--lam", type=float)
    return p


def run_convergence(argv: list[str]) -> int:
    args = convergence_parser().parse_args(argv)
    rs = args.r
    args.r = None
    s = load_session(args)
    if args.k[0] > args.k[1]:
        raise UserError("--k K1 K2 needs K1 <= K2")
    from .core.convergence import convergence_study
    from .scene.export import write_convergence

    for r in rs or [s.r]:
        prefix = args.out if not rs or len(rs) == 1 else f"{args.out}-r{r:g}"
        bar = _Progress(f"convergence r = {r:g}")
        try:
            res = convergence_study(
                s.a0,
                s.b0,
                r,
                range(args.k[0], args.k[1] + 1),
                sampling=s.sampling,
                lam=s.lam,
                backlund=s.chain,
                progress=lambda f, m: bar(f, 1.0, m),
            )
            csv, png = write_convergence(res, prefix)
        except (ValueError, OSError) as exc:
            raise UserError(str(exc)) from None
        print(
            f"r = {r:g}: slope {res.slope_smooth:.3f} against the smooth surface, "
            f"{res.slope_finest:.3f} against the finest net ({res.seconds:.1f} s); "
            f"wrote {csv}, {png}"
        )
    return 0


COMMANDS = {"movie": run_movie, "export": run_export, "convergence": run_convergence}
