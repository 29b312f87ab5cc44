"""Benchmark of the core: ``python -m kviewer.bench``.

Prints the start-up of the command (issue 17: ``kviewer render`` of the generic preset
and ``kviewer --help`` in fresh processes, wall and CPU seconds, each against its goal),
the commands that must keep to a budget against a process that only solves their nets
(``kviewer render`` of an n = 4096 net, the Fig. 3 sweep: ratio and peak memory against
the goals, :data:`BUDGET_ROWS`), then milliseconds per operation for n = 64 ... 2048
(best of a few runs), the net on other domains against the square [0, r]^2 of the same
vertex count (a box around the origin, solved outward into four quadrants; a lattice
with eps_x != eps_y), and the peak resident memory. Not a test: the numbers depend on
the machine (and on its load: the CPU seconds, user + sys of the child, say what the
work cost when the wall time is shared).
"""

from __future__ import annotations

import argparse
import os
import resource
import subprocess
import sys
import tempfile
import time

import numpy as np

from .core import get_preset, solve_net, solve_smooth
from .core.warm import warm

STARTUP_GOALS = {"render": 2.5, "help": None, "render --help": None}
"""Seconds of wall time each start-up row must stay under (issue 17); None: no figure,
only that it imports no pyvista, VTK, numba or scipy (a test checks that)."""


def run_child(cmd: list[str], cwd: str | None = None) -> tuple[float, float, float]:
    """Wall and CPU seconds (user + sys) of one run of ``cmd`` in a fresh process, and
    its peak resident memory in MiB."""
    t = time.perf_counter()
    child = subprocess.Popen(cmd, cwd=cwd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    err = child.stderr.read()
    _, status, usage = os.wait4(child.pid, 0)
    wall = time.perf_counter() - t
    child.returncode = os.waitstatus_to_exitcode(status)
    if child.returncode != 0:
        raise RuntimeError(f"{' '.join(cmd)} failed: {err.decode(errors='replace')[-2000:]}")
    return wall, usage.ru_utime + usage.ru_stime, usage.ru_maxrss / 1024


def best_of(cmd: list[str], repeat: int = 3, cwd: str | None = None) -> tuple[float, ...]:
    """The least wall and the least CPU seconds of ``repeat`` runs, after one run that
    fills numba's cache and the system's file cache (warm start), and the largest peak
    resident memory (MiB)."""
    run_child(cmd, cwd)
    runs = [run_child(cmd, cwd) for _ in range(repeat)]
    return tuple(f(r[i] for r in runs) for i, f in enumerate((min, min, max)))


BUDGET_ROWS = (
    (
        "kviewer render --preset generic --n 4096",
        ["render", "--preset", "generic", "--n", "4096", "--yes", "--out", "{out}"],
        "solve the n = 4096 net",
        "from kviewer.core import get_preset, solve_net\n"
        "p = get_preset('generic')\n"
        "solve_net(p.a0, p.b0, p.r, 4096).surface()",
        3.0,
    ),
    (
        "kviewer convergence --preset generic --r 1 4 --k 5 11 --sampling vertex",
        ["convergence", "--preset", "generic", "--r", "1", "4", "--k", "5", "11"]
        + ["--sampling", "vertex", "--out", "{out}"],
        "solve four n = 4096 nets",
        "from kviewer.core import get_preset, solve_net\n"
        "p = get_preset('generic')\n"
        "for _ in range(4):\n"
        "    solve_net(p.a0, p.b0, p.r, 4096, sampling='vertex').surface()",
        2.0,
    ),
)
"""Commands that must keep to a budget (issue 17): (command, its arguments, what the
baseline does, the baseline: a process that imports kviewer and only solves, the goal
for command / baseline). The sweep's finest net (r = 4, eps = 2^-11: 8192 cells a side)
has as many vertices as four nets of n = 4096."""

MEMORY_GOAL_MIB = 2048
"""Peak resident memory each budget row's command must stay under (issue 17)."""


def budgets(repeat: int = 2) -> None:
    """Each command of :data:`BUDGET_ROWS` against its baseline, run alternately in fresh
    processes (warm), with the ratio of their wall times and the command's peak memory."""
    load = os.getloadavg()[0]
    print(f"commands against a process that only solves, best of {repeat} (load {load:.1f})")
    print(f"{'':74} {'wall s':>7} {'base s':>7} {'ratio':>6} {'goal':>5} {'MiB':>6}")
    kviewer = [sys.executable, "-m", "kviewer"]
    for label, argv, what, code, goal in BUDGET_ROWS:
        with tempfile.TemporaryDirectory() as folder:
            out = os.path.join(folder, "x.png" if argv[0] == "render" else "c.csv")
            cmd = kviewer + [a.format(out=out) for a in argv]
            base = [sys.executable, "-c", code]
            for warm_up in (cmd, base):  # numba's and the system's file caches filled
                run_child(warm_up)
            runs = [(run_child(cmd), run_child(base)) for _ in range(repeat)]
        wall = min(c[0] for c, _ in runs)
        base_wall = min(b[0] for _, b in runs)
        peak = max(c[2] for c, _ in runs)
        ratio = wall / base_wall
        over = ratio > goal or peak > MEMORY_GOAL_MIB
        print(
            f"{label:74} {wall:7.2f} {base_wall:7.2f} {ratio:6.2f} {goal:5.1f} {peak:6.0f}"
            + ("  (over the goal)" if over else "")
        )
        print(f"  base: a process that imports kviewer and does only this: {what}")


def startup(repeat: int = 3, before: str | None = None) -> None:
    """The start-up rows of issue 17; with ``before`` (a folder holding another
    checkout's ``kviewer`` package, e.g. ``git archive HEAD``) the same rows of that code
    beside them, run alternately in this one run, and the ratios before / after."""
    kviewer = [sys.executable, "-m", "kviewer"]  # -m: the package of the working folder
    load = os.getloadavg()[0]
    print(f"start-up, fresh processes, warm, best of {repeat} (load average {load:.1f})")
    head = f"{'':46} {'wall s':>7} {'CPU s':>7} {'goal s':>7}"
    print(
        head + (f" {'before wall':>12} {'CPU':>6} {'ratio wall':>11} {'CPU':>6}" if before else "")
    )
    with tempfile.TemporaryDirectory() as folder:
        out = os.path.join(folder, "x.png")
        rows = (
            (
                "kviewer render --preset generic --out x.png",
                "render",
                ["render", "--preset", "generic", "--out", out],
            ),
            ("kviewer --help", "help", ["--help"]),
            ("kviewer render --help", "render --help", ["render", "--help"]),
        )
        for label, key, argv in rows:
            old = best_of(kviewer + argv, repeat, cwd=before) if before else None
            wall, cpu, _ = best_of(kviewer + argv, repeat)
            goal = STARTUP_GOALS[key]
            line = f"{label:46} {wall:7.2f} {cpu:7.2f} "
            line += f"{'-':>7}" if goal is None else f"{goal:7.1f}"
            if old is not None:
                line += f" {old[0]:12.2f} {old[1]:6.2f} {old[0] / wall:11.2f} {old[1] / cpu:6.2f}"
            if goal is not None and wall > goal:
                line += "  (over the goal)"
            print(line)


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
    ap.add_argument("--startup", action="store_true", help="only the start-up rows")
    ap.add_argument(
        "--budgets", action="store_true", help="only the commands against their baselines"
    )
    ap.add_argument(
        "--before",
        metavar="FOLDER",
        help="a folder with an older kviewer package (git archive): its start-up beside",
    )
    args = ap.parse_args(argv)
    if not args.budgets:
        startup(before=args.before)
        if args.startup:
            return
        print()
    budgets()
    if args.budgets:
        return
    print()
    p = get_preset("generic")
    a0, b0, r = p.a0, p.b0, p.r
    warm()  # numba's kernels, as in a long session (a new process solves small nets in numpy)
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
