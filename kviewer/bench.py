"""Benchmark of the core: ``python -m kviewer.bench``.

Prints milliseconds per operation for n = 64 ... 2048 (best of a few runs), then the
net on other domains against the square [0, r]^2 of the same vertex count (a box
around the origin, solved outward into four quadrants; a lattice with eps_x != eps_y),
and the peak resident memory. Not a test: the numbers depend on the machine.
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
    _domains(a0, b0, r, args)
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(f"peak resident memory: {peak:.0f} MiB")


def _domains(a0, b0, r: float, args) -> None:
    """ns per vertex of solve_net(...).surface() on [0, r]^2, on the box [-r/2, r/2]^2
    and on [-r/2, r/2] x [-r/4, r/4] (eps_x = 2 eps_y), all with n x n cells."""
    h = r / 2
    domains = (
        ("square [0, r]^2", r),
        (f"box [-{h:g}, {h:g}]^2", ((-h, h), (-h, h))),
        ("eps_x = 2 eps_y", ((-h, h), (-h / 2, h / 2))),
    )
    print("\nns per vertex of discrete_surface on other domains, n x n cells (same vertices)")
    print(f"{'n':>6} " + " ".join(f"{name:>19}" for name, _ in domains))
    for n in [v for v in args.sizes if v >= 256]:
        rep = args.repeat if n <= 1024 else max(2, args.repeat // 2)
        ns = [
            _best(lambda: solve_net(a0, b0, dom, n).surface(), rep) * 1e6 / (n + 1) ** 2
            for _, dom in domains
        ]
        print(f"{n:>6} " + " ".join(f"{v:>19.1f}" for v in ns))


if __name__ == "__main__":
    main()
