"""Compile every numba kernel into numba's on-disk cache ahead of the first use:
``python -m kviewer.core.warm`` (``make env`` runs it after installing).

A kernel is compiled on its first call and cached beside its module, so the first window
after a fresh install spent some 4 s compiling before its first surface (the start-up
rows of ``python -m kviewer.app.bench``). This runs the real code paths once on small
inputs, so every kernel is compiled for the argument types the app gives it; a later
process only loads them.
"""

from __future__ import annotations

import sys
import threading
import time

__all__ = ["dispatchers", "warm"]


def dispatchers() -> list:
    """Every numba kernel of kviewer (the dispatchers of its modules). After :func:`warm`
    in a process with an empty cache each has been compiled (tests/core check it); the
    helpers the kernels inline are not compiled again when those load from the cache."""
    import numba

    from . import _kernels, convergence

    return [
        f
        for module in (_kernels, convergence)
        for f in vars(module).values()
        if isinstance(f, numba.core.registry.CPUDispatcher)
    ]


def warm() -> float:
    """Run each path that calls a kernel once, on a few cells, with numba's kernels
    (compiled, or loaded from numba's cache); from then on every net of the process
    uses them (:mod:`kviewer.core._kernels_np`). Returns the seconds."""
    from ._kernels_np import numba_here, numba_loaded

    t = time.perf_counter()
    with numba_here():
        _paths()
    numba_loaded()
    return time.perf_counter() - t


_started = threading.Lock()


def warm_in_background() -> None:
    """:func:`warm` once in this process, on a daemon thread (the window after its
    first surface, solved without numba: its import and kernel loads were 0.7 s of a
    3.5 s start-up; the surfaces solved meanwhile use numpy's kernels)."""
    if _started.acquire(blocking=False):
        threading.Thread(target=warm, name="kviewer-numba", daemon=True).start()


def _paths() -> None:
    import numpy as np

    from .convergence import convergence_study
    from .net import iter_net_rows, solve_net
    from .smooth import solve_smooth

    a0, b0 = "0.8 + 0.2*sin(x)", "0.6 + 0.1*x"
    box, chain = ((-1.0, 1.0), (-1.0, 1.0)), [(1.3, 0.2), (0.8, -0.4)]
    for sampling in ("midpoint", "vertex"):
        net = solve_net(a0, b0, box, (8, 6), backlund=chain, sampling=sampling)
        net.surfaces(0.9, [0, 1, 2])
        net.phi_at(2, np.arange(0, 9, 2), np.arange(0, 7, 3))
    for _ in iter_net_rows(a0, b0, box, 8, lam=1.1, stages=[0, 2], backlund=chain, band=3):
        pass
    solve_smooth(a0, b0, 1.0, backlund=chain, degree=8).surface(4)
    convergence_study(a0, b0, 1.0, [2, 3, 4])


def main() -> int:
    seconds = warm()
    print(f"kviewer: {len(dispatchers())} numba kernels compiled or loaded in {seconds:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
