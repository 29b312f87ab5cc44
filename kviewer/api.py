"""The two functions other programs rely on. Both return float64 arrays of shape
(n + 1, n + 1, 3) with entry [i, j] the point at (x, y) = (i r/n, j r/n), both built from
the base frame Psi(0, 0) = 1 (so the seed surface has F[0, 0] = 0), so that the discrete
and the smooth surface of the same data compare point by point.

A Baecklund step moves the surface by the constant distance 2 lam alpha/(alpha^2 + lam^2)
(at lam = 1: 2 alpha/(1 + alpha^2) = sin(2 arctan alpha)); the transformed surface keeps
that offset, F~ = F + (F~ - F), rather than being moved back to the origin.

Bad arguments raise ValueError with the reason, before any large allocation: the grid,
lambda, the chain (any iterable, read once) and the curves on all of [0, r] are checked
first, the smooth reference's size is estimated against its budgets, and a surface that
comes out non-finite is refused rather than returned.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from .core.curves import CurveLike
from .core.net import check_backlund, check_grid, check_lam, solve_net
from .core.smooth import solve_smooth

__all__ = ["discrete_surface", "smooth_surface"]


def discrete_surface(
    a0: CurveLike,
    b0: CurveLike,
    r: float,
    n: int,
    *,
    lam: float = 1.0,
    backlund: Sequence[tuple[float, float]] = (),
    sampling: str = "midpoint",
) -> np.ndarray:
    """The discrete K-net of Goursat data (a0, b0) on [0, r]^2 with n cells a side.

    Parameters
    ----------
    a0, b0 : vectorised callables, numbers, formula strings or kviewer curves.
    r : side of the square domain; eps = r / n must be below 2.
    lam : spectral parameter of the associated family (lam > 0).
    backlund : Baecklund steps (alpha, theta0) applied in order.
    sampling : ``"midpoint"`` (default, O(eps^2)) or ``"vertex"`` (O(eps)).

    Returns
    -------
    F : float64 array (n + 1, n + 1, 3), the last surface of the chain.
    """
    lam = check_lam(lam)
    chain = check_backlund(backlund, None)  # a generator is read once, here
    return solve_net(a0, b0, r, n, backlund=chain, sampling=sampling).surface(lam)


def smooth_surface(
    a0: CurveLike,
    b0: CurveLike,
    r: float,
    n: int,
    *,
    lam: float = 1.0,
    backlund: Sequence[tuple[float, float]] = (),
) -> np.ndarray:
    """The smooth K-surface of the same data at the vertices of the n x n net.

    Same arguments and result as :func:`discrete_surface` (without sampling); accurate to
    about 1e-10 for r <= 4 (spectral elements, see :mod:`kviewer.core.smooth`).
    """
    check_grid(r, n, bytes_per_vertex=48)
    lam = check_lam(lam)
    chain = check_backlund(backlund, None)  # a generator is read once, here
    sol = solve_smooth(a0, b0, r, backlund=chain, lam_range=(lam,))
    return sol.surface(int(n), lam)
