"""Domains and lattices: a box [x0, x1] x [y0, y1] around the origin, steps eps_x, eps_y.

The Goursat data live on the two axes, so every box contains the origin, and the origin is
a vertex of every lattice: vertex (i, j) is the point ((i - i0) eps_x, (j - j0) eps_y),
with (i0, j0) the origin's vertex. On the old domain [0, r]^2, i0 = j0 = 0 and the points
are (i r/n, j r/n) exactly as before.

A domain is given as a number R (the square [0, R]^2), a pair (Rx, Ry) (the rectangle
[0, Rx] x [0, Ry]) or a box ((x0, x1), (y0, y1)); a lattice as an int n (n cells a side)
or a pair (nx, ny). :func:`check_box` and :func:`check_grid` read these forms, refuse what
is not a domain or a lattice with a one-line reason, and return a :class:`Box` or a
:class:`Grid`.
"""

from __future__ import annotations

import itertools
import math
import numbers
import os
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np

from .budget import available_memory
from .curves import _short, real_number

__all__ = [
    "MAX_N",
    "NET_MEMORY_FRACTION",
    "Box",
    "Grid",
    "check_box",
    "coarser",
    "check_cells",
    "check_grid",
    "check_integer",
    "check_memory",
    "K_MAX",
    "K_MIN",
    "k_of",
    "k_of_grid",
    "origin_cells",
]

MAX_N = 2**16
"""Most cells along a side. A net of 65536^2 vertices takes about two minutes even
streamed (some 25 ns a vertex); beyond it a request is a typo, and ``n = 10**400`` must
be refused before any float conversion overflows."""

NET_MEMORY_FRACTION = 0.8
"""A net held in memory may take at most this fraction of the memory free now: the arrays
are allocated at once, and a request beyond it would swap or be killed."""

K_MIN, K_MAX = -4, 13
"""The steps eps = 2^-k named by their k: from 16 (k = -4) to 2^-13."""

_ORIGIN_TOL = 1e-9  # x0 / eps_x may miss a whole number by this (relative) much


def _available_bytes() -> int:
    """:func:`kviewer.core.budget.available_memory` (the free memory and the process's
    limits), or the free pages where that is not known."""
    return available_memory() or os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_AVPHYS_PAGES")


def check_memory(need: float, what: str, hint: str) -> None:
    """ValueError if ``need`` bytes exceed :data:`NET_MEMORY_FRACTION` of the free memory."""
    free = _available_bytes()
    if need > NET_MEMORY_FRACTION * free:
        raise ValueError(
            f"{what} needs about {need / 2**30:.3g} GiB, more than the "
            f"{NET_MEMORY_FRACTION * free / 2**30:.3g} GiB allowed "
            f"({NET_MEMORY_FRACTION:.0%} of the {free / 2**30:.1f} GiB free); {hint}"
        )


def check_integer(value, what: str) -> int:
    """``value`` as an int if it is an integer (an int, or a float with an integer value;
    not a bool); ValueError otherwise."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, numbers.Real):
        raise ValueError(f"{what} must be an integer, got {_short(value)}")
    if isinstance(value, numbers.Integral):
        return int(value)
    v = float(value)
    if not (math.isfinite(v) and v.is_integer()):
        raise ValueError(f"{what} must be an integer, got {_short(value)}")
    return int(v)


def _pair(value, what: str) -> list | None:
    """``value`` as a list of two items if it is a pair (not a string), else None."""
    if isinstance(value, (str, bytes, dict)) or not isinstance(value, Iterable):
        return None
    items = list(itertools.islice(value, 3))
    if len(items) != 2:
        raise ValueError(f"{what} must be a number or a pair, got {_short(value)}")
    return items


def _finite(value, what: str) -> float:
    v = real_number(value, what)
    if not math.isfinite(v):
        raise ValueError(f"{what} must be finite, got {v!r}")
    return v


@dataclass(frozen=True)
class Box:
    """The domain [x0, x1] x [y0, y1], x0 <= 0 <= x1 and y0 <= 0 <= y1."""

    x0: float
    x1: float
    y0: float
    y1: float

    @property
    def is_quadrant(self) -> bool:
        """True for the old domains [0, Rx] x [0, Ry]."""
        return self.x0 == 0.0 and self.y0 == 0.0

    @property
    def extent(self) -> float:
        """The largest distance of a side from the origin (what the Picard bounds need)."""
        return max(-self.x0, self.x1, -self.y0, self.y1)

    @property
    def width(self) -> float:
        return self.x1 - self.x0

    @property
    def height(self) -> float:
        return self.y1 - self.y0

    @property
    def ranges(self) -> tuple[tuple[float, float], tuple[float, float]]:
        return (self.x0, self.x1), (self.y0, self.y1)

    def spec(self):
        """The shortest of the accepted forms that gives this box back (R, (Rx, Ry) or
        the box itself): what a session file stores."""
        if self.is_quadrant:
            return self.x1 if self.x1 == self.y1 else (self.x1, self.y1)
        return self.ranges

    def __str__(self) -> str:
        if self.is_quadrant and self.x1 == self.y1:
            return f"[0, {self.x1:g}]^2"
        if self.x0 == -self.x1 == self.y0 == -self.y1:
            return f"[-{self.x1:g}, {self.x1:g}]^2"
        return f"[{self.x0:g}, {self.x1:g}] x [{self.y0:g}, {self.y1:g}]"


def check_box(r) -> Box:
    """The domain of ``r`` (a number R, a pair (Rx, Ry), or a box ((x0, x1), (y0, y1)));
    ValueError with the reason for anything else."""
    pair = _pair(r, "r")
    if pair is None:
        R = _finite(r, "r")
        if R <= 0:
            raise ValueError(f"r must be positive and finite, got {R!r}")
        return Box(0.0, R, 0.0, R)
    inner = [_pair(v, "a side of the box") for v in pair]
    if all(v is None for v in inner):
        Rx, Ry = (_finite(v, name) for v, name in zip(pair, ("Rx", "Ry")))
        if not (Rx > 0 and Ry > 0):
            raise ValueError(
                f"the rectangle [0, Rx] x [0, Ry] needs Rx, Ry > 0, got {Rx:g}, {Ry:g}"
            )
        return Box(0.0, Rx, 0.0, Ry)
    if any(v is None for v in inner):
        raise ValueError("r must be a number R, a pair (Rx, Ry) or a box ((x0, x1), (y0, y1))")
    (x0, x1), (y0, y1) = (
        [_finite(v, f"{ax}{k}") for k, v in enumerate(side)] for ax, side in zip("xy", inner)
    )
    for ax, lo, hi in (("x", x0, x1), ("y", y0, y1)):
        if not lo < hi:
            raise ValueError(f"the {ax}-interval [{lo:g}, {hi:g}] is empty or reversed")
        if not lo <= 0.0 <= hi:
            raise ValueError(
                f"the {ax}-interval [{lo:g}, {hi:g}] must contain 0 "
                "(the Goursat data live on the axes)"
            )
    return Box(x0 + 0.0, x1 + 0.0, y0 + 0.0, y1 + 0.0)  # + 0.0: no -0.0


def _check_count(value, what: str) -> int:
    n = check_integer(value, what)
    if n < 1:
        raise ValueError(f"{what} must be at least 1, got {n}")
    if n > MAX_N:
        raise ValueError(f"{what} = {_short(n)} is too large (at most {MAX_N})")
    return n


def check_cells(n) -> tuple[int, int]:
    """(nx, ny) from an int n or a pair (nx, ny); ValueError otherwise."""
    pair = _pair(n, "n")
    if pair is None:
        n = _check_count(n, "n")
        return n, n
    return _check_count(pair[0], "nx"), _check_count(pair[1], "ny")


@dataclass(frozen=True)
class Grid:
    """A lattice on a box: nx x ny cells, the origin a vertex.

    Vertex (i, j), 0 <= i <= nx, 0 <= j <= ny, is the point ((i - i0) eps_x, (j - j0) eps_y).
    """

    box: Box
    nx: int
    ny: int
    i0: int
    j0: int

    @property
    def eps_x(self) -> float:
        return self.box.width / self.nx

    @property
    def eps_y(self) -> float:
        return self.box.height / self.ny

    @property
    def eps(self) -> tuple[float, float]:
        return self.eps_x, self.eps_y

    @property
    def shape(self) -> tuple[int, int]:
        """Vertices along x and y: (nx + 1, ny + 1)."""
        return self.nx + 1, self.ny + 1

    @property
    def vertices(self) -> int:
        return (self.nx + 1) * (self.ny + 1)

    @property
    def xs(self) -> np.ndarray:
        """x of the vertex columns, exactly 0 at i0: float (nx + 1,)."""
        return (np.arange(self.nx + 1) - self.i0) * self.eps_x

    @property
    def ys(self) -> np.ndarray:
        return (np.arange(self.ny + 1) - self.j0) * self.eps_y

    def __str__(self) -> str:
        cells = f"{self.nx}" if self.nx == self.ny else f"{self.nx} x {self.ny}"
        return f"{cells} cells on {self.box}"


def check_grid(r, n, *, bytes_per_vertex: float = 0.0) -> Grid:
    """The lattice of ``n`` cells on the domain ``r`` (forms in the module docstring).

    Raises ValueError for a domain that is not one, n or a part of it < 1 or > :data:`MAX_N`,
    the origin not a vertex, eps_x or eps_y >= 2 (Hirota needs eps_x eps_y / 4 < 1 and the
    frames eps < 2), and for a grid whose arrays (``bytes_per_vertex`` each vertex) exceed
    the memory allowed (:func:`kviewer.core.net.check_memory`); all before any allocation.
    """
    box = check_box(r)
    nx, ny = check_cells(n)
    index = []
    for ax, lo, width, m in (("x", box.x0, box.width, nx), ("y", box.y0, box.height, ny)):
        eps = width / m
        if not eps < 2.0:
            if box.is_quadrant and box.width == box.height and nx == ny:
                raise ValueError(f"eps = r/n = {eps:g} must be below 2 (Hirota needs eps^2/4 < 1)")
            raise ValueError(
                f"eps_{ax} = {eps:g} must be below 2 (Hirota needs eps_x eps_y / 4 < 1): "
                f"use more cells along {ax}"
            )
        k = -lo / eps
        if abs(k - round(k)) > _ORIGIN_TOL * max(1.0, k):
            raise ValueError(
                f"the origin is not a vertex: {ax}0 / eps_{ax} = {-k:.6g} is not a whole number "
                f"(choose n{ax} so that {width:g} / n{ax} divides {-lo:g})"
            )
        index.append(int(round(k)))
    grid = Grid(box, nx, ny, index[0], index[1])
    need = bytes_per_vertex * grid.vertices
    if need > 2**26:  # below 64 MiB, not worth reading meminfo
        check_memory(
            need,
            f"a grid of {nx + 1} x {ny + 1} vertices",
            "use a smaller n (the convergence study streams large grids)",
        )
    return grid


def coarser(grid: Grid, most: int) -> int | tuple[int, int]:
    """Cells of a lattice like ``grid`` with at most ``most`` a side, for previews: nx and
    ny divided by the smallest d that keeps the origin a vertex (d divides nx, ny, i0 and
    j0). The grid's own cells when it is small enough or no such d exists."""
    nx, ny = grid.nx, grid.ny
    d = max(1, -(-max(nx, ny) // most))
    while d <= max(nx, ny) and any(v % d for v in (nx, ny, grid.i0, grid.j0)):
        d += 1
    if d > max(nx, ny) or d == 1:
        return nx if nx == ny else (nx, ny)
    return nx // d if nx == ny else (nx // d, ny // d)


def k_of(r: float, n: int) -> int | None:
    """The k with n = r 2^k (eps = r / n = 2^-k), or None if n is not of that form."""
    k = round(math.log2(n / r))
    return k if K_MIN <= k <= K_MAX and math.isclose(n, r * 2.0**k, rel_tol=1e-9) else None


def k_of_grid(grid: Grid) -> int | None:
    """The k with eps_x = eps_y = 2^-k, or None if the steps differ or are not 2^-k."""
    kx, ky = k_of(grid.box.width, grid.nx), k_of(grid.box.height, grid.ny)
    return kx if kx == ky else None


def origin_cells(intervals, n: int) -> int | None:
    """The number of cells nearest ``n`` (of two as near, the larger) with which the origin
    is a vertex of every interval (lo, hi) of ``intervals`` (lo / eps whole, eps =
    (hi - lo) / cells) and eps < 2; None if no count up to MAX_N does it."""
    m = np.arange(1, MAX_N + 1)
    ok = np.ones(m.shape, bool)
    for lo, hi in intervals:
        k = -lo * m / (hi - lo)
        ok &= np.abs(k - np.round(k)) <= 1e-9 * np.maximum(1.0, k)
        ok &= (hi - lo) / m < 2.0
    if not ok.any():
        return None
    cand = m[ok]
    return int(cand[np.argmin(2 * np.abs(cand - n) - (cand > n))])
