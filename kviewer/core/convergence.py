"""The paper's Fig. 3 experiment: max |F^eps - F| against eps = 2^-k, streamed.

Two references, as in the paper and beyond it:

* ``"smooth"``: the smooth K-surface of the same data (:mod:`kviewer.core.smooth`),
  evaluated at each net's vertices;
* ``"finest"``: the net of the finest eps (the paper's choice), compared at the vertices
  the nets share.

All nets are streamed in lock-step, band by band, so memory stays O(n) per net even at
eps = 2^-11 on [0, 4]^2 (67 million vertices).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from .curves import CurveLike, as_curve
from .net import BacklundChain, check_backlund, check_grid, iter_surface_rows
from .smooth import solve_smooth

__all__ = ["ConvergenceResult", "convergence_study", "fit_slope"]

Progress = Callable[[float, str], None]


def fit_slope(eps: np.ndarray, err: np.ndarray) -> float:
    """Least-squares slope of log(err) against log(eps) over the finite, positive pairs."""
    eps, err = np.asarray(eps, float), np.asarray(err, float)
    ok = np.isfinite(err) & (err > 0)
    if ok.sum() < 2:
        return float("nan")
    return float(np.polyfit(np.log(eps[ok]), np.log(err[ok]), 1)[0])


@dataclass
class ConvergenceResult:
    """Errors per mesh size. err_finest[-1] is nan (the finest net is the reference)."""

    r: float
    ks: np.ndarray
    sampling: str
    err_smooth: np.ndarray | None
    err_finest: np.ndarray | None
    seconds: float = 0.0
    lam: float = 1.0
    chain: list = field(default_factory=list)

    @property
    def eps(self) -> np.ndarray:
        return 2.0 ** -self.ks.astype(float)

    @property
    def n(self) -> np.ndarray:
        return np.rint(self.r / self.eps).astype(int)

    @property
    def slope_smooth(self) -> float:
        return fit_slope(self.eps, self.err_smooth) if self.err_smooth is not None else np.nan

    @property
    def slope_finest(self) -> float:
        return fit_slope(self.eps, self.err_finest) if self.err_finest is not None else np.nan

    def table(self) -> str:
        """CSV text: k, eps, n, err_smooth, err_finest."""
        lines = ["k,eps,n,err_smooth,err_finest"]
        for i, k in enumerate(self.ks):
            es = "" if self.err_smooth is None else f"{self.err_smooth[i]:.6e}"
            ef = "" if self.err_finest is None else f"{self.err_finest[i]:.6e}"
            lines.append(f"{k},{self.eps[i]:.10g},{self.n[i]},{es},{ef}")
        return "\n".join(lines) + "\n"


def convergence_study(
    a0: CurveLike,
    b0: CurveLike,
    r: float,
    ks: Sequence[int],
    *,
    sampling: str = "midpoint",
    lam: float = 1.0,
    backlund: BacklundChain = (),
    references: Sequence[str] = ("smooth", "finest"),
    progress: Progress | None = None,
    band: int = 32,
) -> ConvergenceResult:
    """Measure max |F^eps - F| for eps = 2^-k, k in ``ks``, on [0, r]^2.

    r * 2^k must be an integer for every k (the grids must nest). Returns a
    :class:`ConvergenceResult`; ``progress(fraction, message)`` is called as work proceeds.
    """
    t_start = time.perf_counter()
    ks = np.array(sorted(set(int(k) for k in ks)))
    if len(ks) < 1:
        raise ValueError("give at least one k")
    bad = [name for name in references if name not in ("smooth", "finest")]
    if bad:
        raise ValueError(f"unknown reference {bad[0]!r}: use 'smooth' and/or 'finest'")
    ns = []
    for k in ks:
        n = r * 2.0**k
        if abs(n - round(n)) > 1e-9 or round(n) < 1:
            raise ValueError(f"r * 2^k must be a positive integer; r = {r:g}, k = {k}")
        ns.append(int(round(n)))
        check_grid(r, ns[-1])
        check_backlund(backlund, r / ns[-1])
    a0, b0 = as_curve(a0), as_curve(b0)
    report = progress or (lambda f, m: None)
    use_smooth = "smooth" in references
    use_finest = "finest" in references and len(ks) > 1

    rows_ref = []
    if use_smooth:
        report(0.0, "smooth reference")
        sol = solve_smooth(a0, b0, r, backlund=backlund, lam_range=(lam,))
        Fn = sol.surface_nodes(lam)
        rows_ref = [sol.grid_rows(Fn, n) for n in ns]
    err_s = np.zeros(len(ks))
    err_f = np.full(len(ks), np.nan)
    if use_finest:
        err_f[:-1] = 0.0
    gens = [
        iter_surface_rows(
            a0,
            b0,
            r,
            n,
            lam=lam,
            backlund=backlund,
            sampling=sampling,
            band=max(1, band * n // ns[-1]) if use_finest else band,
        )
        for n in ns
    ]
    # coarse rows wait in a buffer until the finest net reaches them
    pending: list[dict[int, np.ndarray]] = [dict() for _ in ns]
    pulled = [0] * len(ns)  # first row of each coarse net not yet computed
    work = sum((n + 1) ** 2 for n in ns)
    done = 0

    def consume(i: int, j0: int, F: np.ndarray) -> None:
        nonlocal done
        if use_smooth:
            err_s[i] = max(
                err_s[i], float(np.max(np.linalg.norm(F - rows_ref[i](j0, F.shape[1]), axis=-1)))
            )
        done += F.shape[0] * F.shape[1]

    finest = len(ns) - 1
    for j0, F in gens[finest]:
        consume(finest, j0, F)
        if use_finest:
            j1 = j0 + F.shape[1]
            for i in range(finest):
                s = ns[-1] // ns[i]
                while pulled[i] * s <= j1 - 1:
                    cj0, CF = next(gens[i])
                    consume(i, cj0, CF)
                    pulled[i] = cj0 + CF.shape[1]
                    for l in range(CF.shape[1]):
                        pending[i][cj0 + l] = CF[:, l]
                for jc in [j for j in pending[i] if j0 <= j * s < j1]:
                    d = np.linalg.norm(F[::s, jc * s - j0] - pending[i].pop(jc), axis=-1)
                    err_f[i] = max(err_f[i], float(d.max()))
        report(done / work, f"eps = 2^-{ks[finest]}: row {j0 + F.shape[1]} of {ns[-1] + 1}")
    if not use_finest:  # the coarse nets have not been run yet
        for i in range(finest):
            for j0, F in gens[i]:
                consume(i, j0, F)
            report(done / work, f"eps = 2^-{ks[i]} done")
    report(1.0, "done")
    return ConvergenceResult(
        r=float(r),
        ks=ks,
        sampling=sampling,
        err_smooth=err_s if use_smooth else None,
        err_finest=err_f if use_finest else None,
        seconds=time.perf_counter() - t_start,
        lam=float(lam),
        chain=check_backlund(backlund, None),
    )
