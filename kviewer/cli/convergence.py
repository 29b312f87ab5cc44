"""``kviewer convergence``: the paper's Fig. 3 (CSV table and log-log plot)."""

from __future__ import annotations

import argparse
import sys

from .common import (
    Parser,
    Progress,
    UserError,
    announce,
    domain_options,
    load_session,
    session_args,
    yes_option,
)

__all__ = ["parser", "run"]


def parser() -> argparse.ArgumentParser:
    p = Parser(
        prog="kviewer convergence",
        description="The paper's Fig. 3: max |F^eps - F| against eps = 2^-k, against the smooth "
        "surface and against the finest net; writes PREFIX.csv and PREFIX.png. The time and "
        "memory are estimated first (and said when over 10 s); a study over the budget needs "
        "--yes.",
    )
    session_args(p)
    p.add_argument("--out", required=True, metavar="PREFIX", help="writes PREFIX.csv, PREFIX.png")
    p.add_argument(
        "--r",
        type=float,
        nargs="+",
        help="one or more squares [0, R]^2 (default: the session's domain); the paper uses 1 and 4",
    )
    domain_options(p, n=False)  # --box X0 X1 Y0 Y1: every side a multiple of 2^-K1
    p.add_argument(
        "--k",
        nargs=2,
        type=int,
        default=(5, 9),
        metavar=("K1", "K2"),
        help="the nets of eps = 2^-k for k = K1 ... K2 (default 5 9)",
    )
    p.add_argument("--sampling", choices=("midpoint", "vertex"), help="default: the session's")
    p.add_argument("--lam", type=float, help="the spectral parameter (default: the session's)")
    yes_option(p)
    return p


def _is_domain(r) -> bool:
    from ..core.grid import check_box

    try:
        check_box(r)
    except ValueError:
        return False
    return True


def run(argv: list[str]) -> int:
    args = parser().parse_args(argv)
    rs, box = args.r, getattr(args, "box", None)
    if rs and box is not None:
        raise UserError("--box and --r both give the domain: use one of them")
    args.r = args.box = None  # the study picks its own lattices, not the session's n
    k1, k2 = args.k
    if k1 > k2:
        raise UserError(f"--k {k1} {k2}: needs K1 <= K2 (the coarsest k first: --k {k2} {k1})")
    from ..core.budget import convergence_estimate
    from ..core.convergence import check_ks, convergence_grids
    from ..core.files import check_output
    from ..core.grid import check_box

    s = load_session(args)
    ks = range(args.k[0], args.k[1] + 1)
    if box is not None:
        domains = [((box[0], box[1]), (box[2], box[3]))]
    else:
        domains = rs or [s.r]
    jobs = []
    for r in domains:  # every domain checked before any work
        try:  # the lattices first (--yes cannot make them), on a domain (else below)
            if _is_domain(r):
                check_ks(r, ks)
        except ValueError as exc:
            where = f" on --r {r:g}" if len(domains) > 1 else ""
            raise UserError(f"--k {k1} {k2}{where}: {exc}") from None
        est = convergence_estimate(r, ks).check(args.yes)
        convergence_grids(r, ks)  # ValueError: which k does not nest, and why
        announce(est)
        prefix = args.out if len(domains) == 1 else f"{args.out}-r{r:g}"
        check_output(prefix + ".csv")
        check_output(prefix + ".png")
        b = check_box(r)
        jobs.append((r, prefix, f"r = {b.x1:g}" if isinstance(r, (int, float)) else str(b)))

    from ..core.convergence import convergence_study

    results = []
    for r, prefix, where in jobs:
        bar = Progress(f"convergence {where}")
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
        results.append((res, prefix, where))

    # the plots need the scene layer (VTK's libraries, some 150 MB): loaded after the
    # studies, so that the peak memory is the larger of the two, not their sum
    from ..scene.export import write_convergence

    for res, prefix, where in results:
        csv, png = write_convergence(res, prefix)
        print(
            f"{where} ({res.seconds:.1f} s): {res.slope_text('smooth')}, "
            f"{res.slope_text('finest')}; wrote {csv}, {png}"
        )
        if res.not_finite:
            ks = ", ".join(str(k) for k in res.not_finite)
            print(
                f"kviewer: {where}: the net of k = {ks} is not finite (it blew up): its "
                "errors are left empty in the table",
                file=sys.stderr,
            )
    return 0
