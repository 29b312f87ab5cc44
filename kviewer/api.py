"""The functions other programs rely on: the discrete and the smooth surface, and the
Gauss map of either (:func:`kviewer.core.instruments.gauss_map`, the same arguments).

Both take the domain ``r`` as a number R (the square [0, R]^2), a pair (Rx, Ry) (the
rectangle [0, Rx] x [0, Ry]) or a box ((x0, x1), (y0, y1)) around the origin
(x0 <= 0 <= x1, y0 <= 0 <= y1), and ``n`` as an int (cells a side) or a pair (nx, ny);
eps_x = (x1 - x0) / nx, eps_y = (y1 - y0) / ny, and the origin must be a vertex. Both
return float64 arrays of shape (nx + 1, ny + 1, 3) with entry [i, j] the point at
(x0 + i eps_x, y0 + j eps_y), both built from the base frame Psi(0, 0) = 1 (so the seed
surface is 0 at the origin's vertex), so that the discrete and the smooth surface of the
same data compare point by point. On [0, R]^2 with an int n the arrays are exactly those
the square-only solver gave.

A Baecklund step moves the surface by the constant distance 2 lam alpha/(alpha^2 + lam^2)
(at lam = 1: 2 alpha/(1 + alpha^2) = sin(2 arctan alpha)); the transformed surface keeps
that offset, F~ = F + (F~ - F), rather than being moved back to the origin.

Bad arguments raise ValueError with the reason, before any large allocation: the domain
and lattice, lambda, the chain (any iterable, read once) and the curves on the whole box
are checked first, the smooth reference's size is estimated against its budgets, and a
surface that comes out non-finite is refused rather than returned.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from .core.curves import CurveLike
from .core.instruments import gauss_map
from .core.net import check_backlund, check_grid, check_lam, solve_net
from .core.smooth import solve_smooth

__all__ = ["discrete_surface", "gauss_map", "smooth_surface"]

Domain = float | tuple[float, float] | tuple[tuple[float, float], tuple[float, float]]
Cells = int | tuple[int, int]


def discrete_surface(
    a0: CurveLike,
    b0: CurveLike,
    r: Domain,
    n: Cells,
    *,
    lam: float = 1.0,
    backlund: Sequence[tuple[float, float]] = (),
    sampling: str = "midpoint",
) -> np.ndarray:
    """The discrete K-net of Goursat data (a0, b0) on a box around the origin.

    Parameters
    ----------
    a0, b0 : vectorised callables, numbers, formula strings or kviewer curves, on the
        box's x- and y-interval.
    r : the domain: R, (Rx, Ry) or ((x0, x1), (y0, y1)); eps_x and eps_y must be below 2.
    n : cells a side, or (nx, ny).
    lam : spectral parameter of the associated family (lam > 0).
    backlund : Baecklund steps (alpha, theta0) applied in order; theta0 = theta(0, 0).
    sampling : ``"midpoint"`` (default, O(eps^2)) or ``"vertex"`` (O(eps): each edge
        sampled at its end nearer the origin).

    Returns
    -------
    F : float64 array (nx + 1, ny + 1, 3), the last surface of the chain.

    Example
    -------
    >>> F = discrete_surface(0.0, 0.8, ((-2, 2), (-2, 2)), 64)  # the full Amsler surface
    >>> F.shape, float(abs(F[32, 32]).max())
    ((65, 65, 3), 0.0)
    """
    lam = check_lam(lam)
    chain = check_backlund(backlund, None)  # a generator is read once, here
    return solve_net(a0, b0, r, n, backlund=chain, sampling=sampling).surface(lam)


def smooth_surface(
    a0: CurveLike,
    b0: CurveLike,
    r: Domain,
    n: Cells,
    *,
    lam: float = 1.0,
    backlund: Sequence[tuple[float, float]] = (),
) -> np.ndarray:
    """The smooth K-surface of the same data at the vertices of the net.

    Same arguments and result as :func:`discrete_surface` (without sampling); accurate to
    about 1e-10 for boxes within 4 of the origin (spectral elements, see
    :mod:`kviewer.core.smooth`).
    """
    grid = check_grid(r, n, bytes_per_vertex=48)
    lam = check_lam(lam)
    chain = check_backlund(backlund, None)  # a generator is read once, here
    sol = solve_smooth(a0, b0, grid.box.spec(), backlund=chain, lam_range=(lam,))
    return sol.surface((grid.nx, grid.ny), lam)
