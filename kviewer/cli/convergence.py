"""``kviewer convergence``: the paper's Fig. 3 (CSV table and log-log plot)."""

from __future__ import annotations

import argparse
import sys

from .common import Progress, UserError, load_session, session_args, yes_option

__all__ = ["parser", "run"]


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(
        prog="kviewer convergence",
        description="The paper's Fig. 3: max |F^eps - F| against eps = 2^-k, against the smooth "
        "surface and against the finest net; writes PREFIX.csv and PREFIX.png. The time and "
        "memory are estimated first; a study over the budget needs --yes.",
    )
    session_args(p)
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
    yes_option(p)
    return p


def run(argv: list[str]) -> int:
    args = parser().parse_args(argv)
    rs = args.r
    args.r = None
    if args.k[0] > args.k[1]:
        raise UserError("--k K1 K2 needs K1 <= K2")
    from ..core.budget import convergence_estimate
    from ..core.files import check_output

    s = load_session(args)
    ks = range(args.k[0], args.k[1] + 1)
    jobs = []
    for r in rs or [s.r]:
        prefix = args.out if not rs or len(rs) == 1 else f"{args.out}-r{r:g}"
        est = convergence_estimate(r, ks).check(args.yes)  # every r before any work
        if est.over:
            print(f"kviewer: going ahead (--yes): {est}", file=sys.stderr)
        check_output(prefix + ".csv")
        check_output(prefix + ".png")
        jobs.append((r, prefix))

    from ..core.convergence import convergence_study
    from ..scene.export import write_convergence

    for r, prefix in jobs:
        bar = Progress(f"convergence r = {r:g}")
        try:
            res = convergence_study(
                s.a0,
                s.b0,
                r,
                ks,
                sampling=s.sampling,
                lam=s.lam,
                backlund=s.chain,
                progress=lambda f, m: bar(f, 1.0, m),
            )
        finally:
            bar.end()
        csv, png = write_convergence(res, prefix)
        print(
            f"r = {r:g}: slope {res.slope_smooth:.3f} against the smooth surface, "
            f"{res.slope_finest:.3f} against the finest net ({res.seconds:.1f} s); "
            f"wrote {csv}, {png}"
        )
    return 0
