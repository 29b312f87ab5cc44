"""Benchmark of the core: ``python -m kviewer.bench``.

Prints milliseconds per operation for n = 64 ... 2048 (best of a few runs) and the
peak resident memory. Not a test: the numbers depend on the machine.
"""

from __future__ import annotations

import argparse
import resource
import time

import numpy as np

from .core import get_preset, solve_net, solve_smooth


def _best(fn, repeat: int) -> float:
    best = np.inf
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        best = min(best, time.perf_counter() - t)
    return best * 1e3


def main(argv: list[str] | None = None) -> None:
    ap = argparse.ArgumentParser(prog="python -m kviewer.bench", description=__doc__)
    ap.add_argument("--sizes", type=int, nargs="*", default=[64, 128, 256, 512, 1024, 2048])
    ap.add_argument("--repeat", type=int, default=5)
    args = ap.parse_args(argv)
    p = get_preset("generic")
    a0, b0, r = p.a0, p.b0, p.r
    solve_net(a0, b0, r, 8, backlund=[(1.2, 0.5)]).surface()  # compile / load the kernels
    print(f"kviewer core benchmark: generic preset, r = {r:g}; best of {args.repeat} (ms)")
    head = ("n", "discrete_surface", "ns/vertex", "F_lambda only", "+1 Baecklund", "smooth ref")
    print("{:>6} {:>17} {:>10} {:>14} {:>13} {:>11}".format(*head))
    t_smooth_solve = _best(lambda: solve_smooth(a0, b0, r), max(1, args.repeat // 2))
    sol = solve_smooth(a0, b0, r)
    Fn = sol.surface_nodes()
    for n in args.sizes:
        rep = args.repeat if n <= 1024 else max(2, args.repeat // 2)
        t_full = _best(lambda: solve_net(a0, b0, r, n).surface(1.0), rep)
        net = solve_net(a0, b0, r, n)
        t_lam = _best(lambda: net.surface(1.3), rep)
        t_bt = _best(lambda: solve_net(a0, b0, r, n, backlund=[(1.2, 0.5)]).surface(), rep)
        t_bt -= t_full  # the extra cost of one Baecklund step
        t_ref = (
            t_smooth_solve
            + _best(lambda: sol.surface_nodes(), 2)
            + _best(lambda: sol.on_grid(Fn, n), 2)
        )
        ns = t_full * 1e6 / (n + 1) ** 2
        print(f"{n:>6} {t_full:>17.2f} {ns:>10.1f} {t_lam:>14.2f} {t_bt:>13.2f} {t_ref:>11.1f}")
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(f"peak resident memory: {peak:.0f} MiB")


if __name__ == "__main__":
    main()
