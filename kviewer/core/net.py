"""The discrete K-net: Hirota's equation, its Lax frame, Sym formula and Baecklund chains.

The lattice (:class:`~kviewer.core.grid.Grid`) covers a box [x0, x1] x [y0, y1] around
the origin with steps eps_x, eps_y; vertex (i, j) is the point ((i - i0) eps_x,
(j - j0) eps_y), the origin is vertex (i0, j0) (on the old square [0, r]^2, i0 = j0 = 0).

* ``a[i, j]`` lives on the horizontal edge (i, j) -> (i + 1, j): array (nx, ny + 1);
* ``b[i, j]`` lives on the vertical edge (i, j) -> (i, j + 1): array (nx + 1, ny);
* ``theta[k, i, j]`` (Baecklund angle of step k) and ``phi[i, j]`` live on vertices.

The Goursat data give a on the edges of the x-axis and b on the edges of the y-axis; the
net is solved outward from the two axes into the four quadrants. Every elementary square
satisfies the same equations (dABeqnHirota, with the coupling eps_x eps_y / 4); in a
quadrant with x < 0 or y < 0 they are solved for the corner away from the origin. That
solve is the forward one after a symmetry of sine-Gordon, exactly (a negation or
conjugation of unit complex numbers): with B = exp(i b),

* x < 0: the square mirrored in x, B -> -conj(B)   (phi(x, y) -> pi - phi(-x, y)),
* y < 0: the square mirrored in y, B -> -B         (phi(x, y) -> pi + phi(x, -y)),
* both:  B -> conj(B)                              (phi(x, y) -> -phi(-x, -y)),

and the Baecklund recurrences dBTx, dBTy and the frame steps run backward by their exact
inverses (``A -> conj(A), p -> -p``; ``s -> -s``; ``U^-1``, ``V^-1``), see
:mod:`kviewer.core._kernels`.

:func:`solve_net` solves the lambda-independent part (Hirota + Baecklund angles) once;
:meth:`KNet.surfaces` then evaluates the frame (discrU, discrV, discFrame) with its exact
lambda-derivative and the Sym formula (discrSym) for any real lambda > 0, which is what
the associated-family animation needs. :func:`iter_surface_rows` does the same in bands
of rows, for grids too large to hold (the convergence study).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass, field

import numpy as np

from .curves import Curve, CurveLike, _short, as_curve, check_curve, real_number
from .grid import (
    MAX_N,
    NET_MEMORY_FRACTION,
    Box,
    Grid,
    check_box,
    check_grid,
    check_integer,
    check_memory,
)

__all__ = [
    "LAMBDA_RANGE",
    "MAX_CHAIN",
    "MAX_N",
    "NET_MEMORY_FRACTION",
    "SAMPLINGS",
    "KNet",
    "check_backlund",
    "check_goursat",
    "check_grid",
    "check_integer",
    "check_lam",
    "check_memory",
    "iter_net_rows",
    "iter_surface_rows",
    "net_bytes_per_vertex",
    "sample_goursat",
    "sample_points",
    "solve_net",
]

SAMPLINGS = ("vertex", "midpoint")
BacklundChain = Sequence[tuple[float, float]]

MAX_CHAIN = 20
"""Most Baecklund steps. Each step costs as much as the seed net and moves the surface by
less than 1, so twenty steps already show everything a chain shows; a chain read from a
file is cut off here rather than run for minutes."""

LAMBDA_RANGE = (1e-6, 1e6)
"""The spectral parameter lambda must lie in this range. F_lambda shrinks like lambda
(or 1 / lambda): at 1e-6 the surface is 1e-6 across, and near 1e-154 the frame's
entries overflow and the net turns NaN. (The family animation uses [1e-3, 1e3].)"""


def check_lam(lam: float) -> float:
    """lambda as a float if it lies in :data:`LAMBDA_RANGE`; ValueError otherwise."""
    lam = real_number(lam, "lambda")
    lo, hi = LAMBDA_RANGE
    if not (math.isfinite(lam) and lam > 0):
        raise ValueError(f"lambda must be positive and finite, got {lam!r}")
    if not lo <= lam <= hi:
        raise ValueError(f"lambda = {lam:g} is outside [{lo:g}, {hi:g}]")
    return lam


def check_backlund(
    backlund: BacklundChain, eps: float | tuple[float, float] | None
) -> list[tuple[float, float]]:
    """Validate a chain of Baecklund steps (alpha, theta0); return it as a list of floats.

    Any iterable is read once (a generator works), and at most :data:`MAX_CHAIN` steps.
    ``eps`` is one step or the pair (eps_x, eps_y): dBTx needs eps_x alpha / 2 < 1 and
    dBTy needs eps_y / (2 alpha) < 1 (None: the steps are not checked against a lattice).
    """
    if isinstance(backlund, (str, bytes, dict)) or not isinstance(backlund, Iterable):
        raise ValueError("the Baecklund chain must be a sequence of pairs (alpha, theta0)")
    steps = list(itertools.islice(backlund, MAX_CHAIN + 1))
    if len(steps) > MAX_CHAIN:
        raise ValueError(f"a Baecklund chain may have at most {MAX_CHAIN} steps")
    eps_x, eps_y = (eps, eps) if eps is None or np.isscalar(eps) else eps
    x, y = ("", "") if eps_x == eps_y else ("_x", "_y")
    chain = []
    for k, step in enumerate(steps):
        if isinstance(step, (str, bytes, dict)) or not isinstance(step, Iterable):
            raise ValueError(f"Baecklund step {k + 1} must be a pair (alpha, theta0)")
        pair = list(itertools.islice(step, 3))
        if len(pair) != 2:
            raise ValueError(f"Baecklund step {k + 1} must be a pair (alpha, theta0)")
        alpha = real_number(pair[0], f"Baecklund step {k + 1}: alpha")
        theta0 = real_number(pair[1], f"Baecklund step {k + 1}: theta0")
        if not (math.isfinite(alpha) and math.isfinite(theta0)):
            raise ValueError(f"Baecklund step {k + 1}: alpha and theta0 must be finite")
        if alpha <= 0:
            raise ValueError(f"Baecklund step {k + 1}: alpha = {alpha:g} must be positive")
        if eps_x is not None and eps_x * alpha / 2 >= 1:
            raise ValueError(
                f"Baecklund step {k + 1}: eps{x}*alpha/2 = {eps_x * alpha / 2:.3g} must be "
                f"below 1 (alpha < {2 / eps_x:.3g} at eps{x} = {eps_x:.3g})"
            )
        if eps_y is not None and eps_y / (2 * alpha) >= 1:
            raise ValueError(
                f"Baecklund step {k + 1}: eps{y}/(2 alpha) = {eps_y / (2 * alpha):.3g} must "
                f"be below 1 (alpha > {eps_y / 2:.3g} at eps{y} = {eps_y:.3g})"
            )
        chain.append((alpha, theta0))
    return chain


def check_goursat(a0: CurveLike, b0: CurveLike, r) -> tuple[Curve, Curve, float, float]:
    """The Goursat data as curves, judged on all of the box's sides (:func:`check_curve`):
    a0 on [x0, x1], b0 on [y0, y1]. The one check that the net, the smooth reference, the
    session and the API go through; ``r`` is any domain form or a Box.

    Returns (a0, b0, max |a0|, max |b0|); ValueError names the curve and where it fails.
    """
    box = r if isinstance(r, Box) else check_box(r)
    a0, b0 = as_curve(a0), as_curve(b0)
    amax = check_curve(a0, box.x0, box.x1, "a0")
    bmax = check_curve(b0, box.y0, box.y1, "b0", var="y")
    return a0, b0, amax, bmax


def _edge_points(count: int, k: int, eps: float, sampling: str) -> np.ndarray:
    """Sample points of the ``count`` edges of one axis, the origin at vertex k."""
    i = np.arange(count)
    if sampling == "midpoint":
        return (i - k + 0.5) * eps
    return (i - k + (i < k)) * eps  # the end nearer the origin


def sample_points(grid: Grid, sampling: str = "midpoint") -> tuple[np.ndarray, np.ndarray]:
    """Where the net samples a0 (on the x-axis edges) and b0 (on the y-axis edges):
    each edge's midpoint, or its end nearer the origin (``"vertex"``; on [0, r] the left
    end, as in Theorem Kapprox). Returns (x (nx,), y (ny,))."""
    if sampling not in SAMPLINGS:
        raise ValueError(f"sampling must be one of {SAMPLINGS}, got {_short(sampling)}")
    return (
        _edge_points(grid.nx, grid.i0, grid.eps_x, sampling),
        _edge_points(grid.ny, grid.j0, grid.eps_y, sampling),
    )


def sample_goursat(
    a0: CurveLike, b0: CurveLike, grid: Grid, sampling: str = "midpoint"
) -> tuple[np.ndarray, np.ndarray]:
    """Discrete Goursat data: a on the x-axis edges and b on the y-axis edges at the
    points of :func:`sample_points`. Returns a_row (nx,), b_col (ny,)."""
    tx, ty = sample_points(grid, sampling)
    out = []
    for name, c, t in (("a0", a0, tx), ("b0", b0, ty)):
        v = np.asarray(as_curve(c)(t), dtype=float)
        if v.shape != t.shape:
            raise ValueError(f"{name} must give one value per sample point")
        if not np.all(np.isfinite(v)):
            raise ValueError(f"{name} is not finite at {t[~np.isfinite(v)][0]:g}")
        out.append(v)
    return out[0], out[1]


def _outward(start, steps: np.ndarray, k: int, axis: int) -> np.ndarray:
    """Values v along ``axis`` with v[k] = start and v[l + 1] - v[l] = steps[l], summed
    outward from k (so rounding grows away from the axis, not from a corner). ``start``
    has the shape of ``steps`` without ``axis`` (or broadcasts to it)."""
    steps = np.moveaxis(steps, axis, 0)
    start = np.asarray(start)
    v = np.empty((steps.shape[0] + 1,) + np.broadcast_shapes(start.shape, steps.shape[1:]))
    v[k] = start
    v[k + 1 :] = start + np.cumsum(steps[k:], axis=0)
    if k:
        v[k - 1 :: -1] = start - np.cumsum(steps[k - 1 :: -1], axis=0)
    return np.moveaxis(v, 0, axis)


def _unit(z: np.ndarray) -> np.ndarray:
    """Products of unit complex numbers pulled back onto the circle, in place (the
    kernels' ``_unit``: without it a chain's stages drift off the circle, n-fold each)."""
    z *= 1.5 - 0.5 * (z.real * z.real + z.imag * z.imag)
    return z


def _stage_fields(A_row: np.ndarray, T: np.ndarray) -> np.ndarray:
    """Horizontal edge field of the next stage, exp(i eps a~/2), from dBTfin."""
    return _unit(A_row * T[1:] * T[:-1].conj())


@dataclass
class KNet:
    """A solved discrete K-net and its Baecklund chain (lambda-independent data).

    Attributes
    ----------
    grid : the lattice (box, nx, ny, the origin's vertex (i0, j0), eps_x, eps_y).
    A : complex array (nx, ny + 1), exp(i eps_x a / 2) on horizontal edges (seed).
    B : complex array (nx + 1, ny), exp(i b) on vertical edges (seed).
    T : complex array (R, nx + 1, ny + 1), exp(i theta_k) on vertices, step k = 1..R.
    chain : the R steps (alpha, theta0).
    a_row, b_col : the real Goursat samples of the seed, arrays (nx,) and (ny,).
    """

    grid: Grid
    A: np.ndarray
    B: np.ndarray
    T: np.ndarray
    chain: list[tuple[float, float]]
    a_row: np.ndarray
    b_col: np.ndarray
    _phi: dict = field(default_factory=dict, repr=False, compare=False)

    @property
    def box(self) -> Box:
        return self.grid.box

    @property
    def shape(self) -> tuple[int, int]:
        """Vertices along x and y, (nx + 1, ny + 1)."""
        return self.grid.shape

    @property
    def eps_x(self) -> float:
        return self.grid.eps_x

    @property
    def eps_y(self) -> float:
        return self.grid.eps_y

    @property
    def stages(self) -> int:
        """Number of surfaces in the chain, seed included (R + 1)."""
        return len(self.chain) + 1

    def _stage(self, stage: int) -> int:
        return _stage_index(stage, len(self.chain))

    def axis_frame(self, lam: float) -> np.ndarray:
        """The frame along the x-axis row j0 (discrU from Psi(0, 0) = 1, both ways):
        complex (nx + 1, 4), first column and lambda-derivative."""
        return _axis_frame(self.A[:, self.grid.j0], self.grid, lam)

    def surfaces(self, lam: float = 1.0, stages: Sequence[int] | None = None) -> np.ndarray:
        """Immersions F_lambda of the requested stages (default: all).

        Returns
        -------
        float array of shape (S, nx + 1, ny + 1, 3); F[s, i, j] is the point at vertex
        (i, j) of stage ``stages[s]`` (0 = seed, k = after k Baecklund steps).
        """
        K = _kernels(self.grid)
        lam = check_lam(lam)
        st = list(range(self.stages)) if stages is None else [self._stage(s) for s in stages]
        order = np.argsort(st, kind="stable")
        g = self.grid
        F = np.empty((len(st),) + g.shape + (3,))
        alpha = np.array([s[0] for s in self.chain], dtype=float)
        st_sorted = np.asarray(st, dtype=np.int64)[order]
        psi = self.axis_frame(lam)
        j0 = g.j0
        if j0:  # downward first: the upward sweep may then advance psi itself
            K.frame_band(
                psi.copy(), self.B[:, j0 - 1 :: -1], -g.eps_y, lam, self.T[:, :, j0::-1],
                alpha, st_sorted, F[:, :, j0::-1],
            )  # fmt: skip
        K.frame_band(
            psi, self.B[:, j0:], g.eps_y, lam, self.T[:, :, j0:], alpha, st_sorted, F[:, :, j0:]
        )
        if np.any(order != np.arange(len(st))):
            F[order] = F.copy()
        if not math.isfinite(float(np.sum(F))):  # one pass: NaN and inf survive a sum
            raise ValueError(
                f"the discrete surface is not finite at lambda = {lam:g} "
                f"(eps = {g.eps_x:g}, {g.eps_y:g}"
                + (f", alphas {', '.join(f'{a:g}' for a, _ in self.chain)}" if self.chain else "")
                + "): try a lambda nearer 1"
            )
        return F

    def surface(self, lam: float = 1.0, stage: int = -1) -> np.ndarray:
        """F_lambda of one stage (default: the last): float array (nx + 1, ny + 1, 3)."""
        return self.surfaces(lam, [stage])[0]

    # --- real fields -------------------------------------------------------------------
    def a(self, stage: int = 0) -> np.ndarray:
        """a = delta_x phi on horizontal edges of a stage: float array (nx, ny + 1)."""
        stage = self._stage(stage)
        g = self.grid
        # up and down the columns from the real samples on the x-axis: the increments are
        # O(eps^2) angles, so no unwrapping ambiguity
        steps = np.angle(self.A[:, 1:] * self.A[:, :-1].conj()) * (2.0 / g.eps_x)
        a = _outward(self.a_row, steps, g.j0, axis=1)
        for k in range(stage):
            a = a + 2.0 * np.angle(self.T[k, 1:, :] * self.T[k, :-1, :].conj()) / g.eps_x
        return a

    def b(self, stage: int = 0) -> np.ndarray:
        """b = (phi(x, y) + phi(x, y + eps_y)) / 2 on vertical edges: float (nx + 1, ny)."""
        stage = self._stage(stage)
        a0 = self.a(0)
        b = _outward(self.b_col, 0.5 * self.grid.eps_x * (a0[:, :-1] + a0[:, 1:]), self.grid.i0, 0)
        for k in range(stage):
            th = self.theta(k + 1)
            b = b + th[:, :-1] + th[:, 1:]
        return b

    def theta(self, step: int) -> np.ndarray:
        """Real Baecklund angle of step ``step`` (1..R) on vertices: float (nx + 1, ny + 1)."""
        if not 1 <= step <= len(self.chain):
            raise IndexError(f"Baecklund step {step} out of range 1..{len(self.chain)}")
        T = self.T[step - 1]
        g = self.grid
        axis = T[:, g.j0]
        row = _outward(self.chain[step - 1][1], np.angle(axis[1:] * axis[:-1].conj()), g.i0, 0)
        return _outward(row, np.angle(T[:, 1:] * T[:, :-1].conj()), g.j0, axis=1)

    def phi(self, stage: int = 0) -> np.ndarray:
        """The angle phi on vertices, float array (nx + 1, ny + 1).

        phi is defined from (a, b) by dAB up to a mode c (-1)^j; the choice made here
        removes that mode to second order so that phi is a smooth function of y: at the
        origin phi = (b_below + b_above) / 2 of the two y-axis edges there, or
        (3 b_0 - b_1) / 2 from the two edges on the one side the box has. The edge angles
        of the net do not depend on it.
        """
        stage = self._stage(stage)
        if stage in self._phi:  # lambda-independent: an animation asks again and again
            return self._phi[stage]
        g = self.grid
        if stage > 0:
            phi = self.phi(stage - 1) + 2 * self.theta(stage)
        else:
            phi = _outward(_phi_axis(self.b_col, g), g.eps_x * self.a(0), g.i0, 0)
        self._phi[stage] = phi
        return phi

    def phi_at(self, stage: int, ix: np.ndarray, iy: np.ndarray) -> np.ndarray:
        """:meth:`phi` at the vertices ``np.ix_(ix, iy)`` only (``iy`` ascending; the same
        sums in the same order, equal to rounding), without the full arrays: a net too
        large to keep is shown with every k-th vertex, and phi of all of them took longer
        than its solve (1.9 s against 0.3 s at n = 4096)."""
        K = _kernels(self.grid)
        stage = self._stage(stage)
        g, rows = self.grid, np.ascontiguousarray(iy, dtype=np.int64)
        a = K.angle_sums(self.A, self.a_row, g.j0, rows, 2.0 / g.eps_x)
        phi = _outward(_phi_axis(self.b_col, g)[rows], g.eps_x * a, g.i0, 0)
        for step in range(1, stage + 1):
            T = self.T[step - 1]
            axis = T[:, g.j0]
            row = _outward(self.chain[step - 1][1], np.angle(axis[1:] * axis[:-1].conj()), g.i0, 0)
            phi = phi + 2 * K.angle_sums(T, row, g.j0, rows, 1.0)
        return phi[np.asarray(ix)]


def _stage_index(stage: int, steps: int) -> int:
    """Stage ``stage`` (negative: from the end) of a chain of ``steps`` steps, 0..steps."""
    stage = stage if stage >= 0 else steps + 1 + stage
    if not 0 <= stage <= steps:
        raise IndexError(f"stage {stage} out of range 0..{steps}")
    return stage


def _phi_axis(b_col: np.ndarray, grid: Grid) -> np.ndarray:
    """phi of the seed on the y-axis column i0, float (ny + 1,) (see :meth:`KNet.phi`)."""
    b0, j0, ny = b_col, grid.j0, grid.ny
    if ny == 1:
        phi00 = b0[0]
    elif j0 == 0:
        phi00 = (3 * b0[0] - b0[1]) / 2
    elif j0 == ny:
        phi00 = (3 * b0[-1] - b0[-2]) / 2
    else:
        phi00 = (b0[j0 - 1] + b0[j0]) / 2
    # phi(0, j + 1) = 2 b(0, j) - phi(0, j): (-1)^(j - j0) phi(0, j) is a running sum
    sign = (-1.0) ** (np.arange(ny + 1) - j0)
    return sign * _outward(phi00, 2 * sign[1:] * b0, j0, 0)


# --- solving ---------------------------------------------------------------------------
def _mirror(B: np.ndarray, sx: int, sy: int) -> np.ndarray:
    """The symmetry that turns the squares of quadrant (sx, sy) into forward squares,
    applied in place to vertical edge fields B (an involution)."""
    if sx < 0 and sy < 0:
        np.conjugate(B, out=B)
    elif sx < 0:
        np.conjugate(B, out=B)
        np.negative(B, out=B)
    elif sy < 0:
        np.negative(B, out=B)
    return B


def _x_halves(i0: int):
    """(direction, slice of horizontal edges, slice of vertex columns) for x >= 0 and,
    if the box has them, x <= 0, each ordered outward from the y-axis."""
    yield 1, slice(i0, None), slice(i0, None)
    if i0:
        yield -1, slice(i0 - 1, None, -1), slice(i0, None, -1)


def _kernels(grid: Grid):
    """The inner loops for a net on ``grid``: numpy's for a small one while numba is not
    loaded (a first picture, a window's first surface), numba's otherwise."""
    from ._kernels_np import pick

    return pick((grid.nx + 1) * (grid.ny + 1))


def _start(a_row: np.ndarray, b_col: np.ndarray, grid: Grid, chain):
    """The x-axis row: edge fields A, the y-axis edges B, and the angles T of every step
    along the row from theta(0, 0) (dBTx, backward by its inverse for x < 0)."""
    K = _kernels(grid)
    A_row = np.exp(0.5j * grid.eps_x * a_row)
    B_col = np.exp(1j * b_col)
    T_rows = np.empty((len(chain), grid.nx + 1), dtype=np.complex128)
    A_stage = A_row
    for k, (alpha, theta0) in enumerate(chain):
        p, T0 = grid.eps_x * alpha / 2, np.exp(1j * theta0)
        for sx, edges, verts in _x_halves(grid.i0):
            A_half = A_stage[edges] if sx > 0 else A_stage[edges].conj()
            K.backlund_row0(A_half, T0, sx * p, T_rows[k, verts])
        A_stage = _stage_fields(A_stage, T_rows[k])
    return A_row, B_col, T_rows


def _solve_rows(A_row, B_edges, T_rows, grid: Grid, chain, sy: int, A, B, T) -> None:
    """Hirota and the Baecklund angles on rows outward (up for sy = 1, down for -1) from
    one row, into the outward-ordered arrays (views) A (nx, m + 1), B (nx + 1, m),
    T (R, nx + 1, m + 1); column 0 of A and T is the row given, B_edges (m,) the edges
    on the y-axis (column i0)."""
    K = _kernels(grid)
    q = grid.eps_x * grid.eps_y / 4
    for sx, edges, verts in _x_halves(grid.i0):
        B_half = B[verts]
        K.hirota_band(A_row[edges], _mirror(B_edges.copy(), sx, sy), q, A[edges], B_half)
        _mirror(B_half, sx, sy)
    B_stage = B
    for k, (alpha, _) in enumerate(chain):
        K.backlund_band(T_rows[k], B_stage, sy * grid.eps_y / (2 * alpha), T[k])
        if k + 1 < len(chain):
            B_stage = _unit(B_stage * T[k, :, :-1] * T[k, :, 1:])


def _axis_frame(A_row: np.ndarray, grid: Grid, lam: float) -> np.ndarray:
    """Frame along the x-axis row from Psi(0, 0) = 1: U to the right, U^-1 to the left."""
    K = _kernels(grid)
    psi = np.empty((grid.nx + 1, 4), dtype=np.complex128)
    for sx, edges, verts in _x_halves(grid.i0):
        A_half = A_row[edges] if sx > 0 else A_row[edges].conj()
        K.frame_row0(A_half, sx * grid.eps_x, lam, psi[verts])
    return psi


def net_bytes_per_vertex(R: int) -> int:
    """Bytes a solved net of a chain of R steps holds per vertex: A, B, T (16 B each) and
    F for every stage (24 B), transients included."""
    return 32 + 16 * R + 24 * (R + 1)


def _prepare(a0, b0, r, n, backlund, sampling, bytes_per_vertex=None):
    """Every check before a solve, cheapest first, nothing allocated before the budget.
    ``bytes_per_vertex(R)`` sizes the arrays of a chain of R steps (None: streamed)."""
    chain = check_backlund(backlund, None)
    bpv = 0.0 if bytes_per_vertex is None else bytes_per_vertex(len(chain))
    grid = check_grid(r, n, bytes_per_vertex=bpv)
    chain = check_backlund(chain, grid.eps)
    if sampling not in SAMPLINGS:
        raise ValueError(f"sampling must be one of {SAMPLINGS}, got {_short(sampling)}")
    a0, b0, _, _ = check_goursat(a0, b0, grid.box)
    a_row, b_col = sample_goursat(a0, b0, grid, sampling)
    return grid, chain, a_row, b_col


def solve_net(
    a0: CurveLike,
    b0: CurveLike,
    r,
    n,
    *,
    backlund: BacklundChain = (),
    sampling: str = "midpoint",
) -> KNet:
    """Solve Hirota's equation and a Baecklund chain on a lattice around the origin.

    Parameters
    ----------
    a0, b0 : curves (or numbers, formula strings, vectorised callables) on the box's
        x- and y-interval.
    r : the domain: a number R ([0, R]^2), a pair (Rx, Ry) or a box ((x0, x1), (y0, y1)).
    n : cells a side, or a pair (nx, ny); the origin must be a vertex.
    backlund : sequence of (alpha, theta0): step k has parameter alpha_k > 0 and
        theta_k(0, 0) = theta0_k, applied to the surface of step k - 1.
    sampling : ``"midpoint"`` (default, second order) or ``"vertex"`` (Theorem Kapprox).
    """
    grid, chain, a_row, b_col = _prepare(
        a0, b0, r, n, backlund, sampling, bytes_per_vertex=net_bytes_per_vertex
    )
    A_row, B_col, T_rows = _start(a_row, b_col, grid, chain)
    nx, ny, j0 = grid.nx, grid.ny, grid.j0
    A = np.empty((nx, ny + 1), dtype=np.complex128)
    B = np.empty((nx + 1, ny), dtype=np.complex128)
    T = np.empty((len(chain), nx + 1, ny + 1), dtype=np.complex128)
    _solve_rows(A_row, B_col[j0:], T_rows, grid, chain, 1, A[:, j0:], B[:, j0:], T[:, :, j0:])
    if j0:
        _solve_rows(
            A_row, B_col[j0 - 1 :: -1], T_rows, grid, chain, -1,
            A[:, j0::-1], B[:, j0 - 1 :: -1], T[:, :, j0::-1],
        )  # fmt: skip
    return KNet(grid=grid, A=A, B=B, T=T, chain=chain, a_row=a_row, b_col=b_col)


def iter_surface_rows(
    a0: CurveLike,
    b0: CurveLike,
    r,
    n,
    *,
    lam: float = 1.0,
    backlund: BacklundChain = (),
    sampling: str = "midpoint",
    band: int = 64,
) -> Iterator[tuple[int, np.ndarray]]:
    """The last surface of the chain, in bands of rows, in O(nx * band) memory.

    Yields
    ------
    (j, F) with F float (nx + 1, m, 3): the vertices (i, j + l), l < m. The bands cover
    the rows 0..ny exactly once: first upward from the x-axis row j0, then downward
    below it; within a band the rows ascend.
    """
    lam = check_lam(lam)
    grid, chain, a_row, b_col = _prepare(a0, b0, r, n, backlund, sampling)
    for j, F, _ in _net_rows(grid, chain, a_row, b_col, lam, [-1], False, band):
        yield j, F[0]


def iter_net_rows(
    a0: CurveLike,
    b0: CurveLike,
    r,
    n,
    *,
    lam: float = 1.0,
    stages: Sequence[int] = (-1,),
    backlund: BacklundChain = (),
    sampling: str = "midpoint",
    band: int = 64,
) -> Iterator[tuple[int, np.ndarray, np.ndarray]]:
    """Surfaces F_lambda and angles phi of the chain's ``stages`` (0 the seed, -1 the
    last), in bands of rows, in O(nx * band) memory: what :meth:`KNet.surfaces` and
    :meth:`KNet.phi` give, for a net too large to hold (pictures of it keep every k-th
    row of the bands).

    Yields
    ------
    (j, F, phi) with F float (S, nx + 1, m, 3) and phi float (S, nx + 1, m): the
    stages at the vertices (i, j + l), l < m, in the order of ``stages``; the bands in
    the order of :func:`iter_surface_rows`. phi is summed outward along the columns
    from the x-axis row, band after band, as :meth:`KNet.a` and :meth:`KNet.theta` sum
    it over the whole net (the same up to rounding).
    """
    lam = check_lam(lam)
    grid, chain, a_row, b_col = _prepare(a0, b0, r, n, backlund, sampling)
    yield from _net_rows(grid, chain, a_row, b_col, lam, stages, True, band)


def _net_rows(grid: Grid, chain, a_row, b_col, lam: float, stages, phi: bool, band: int):
    """The bands of :func:`iter_net_rows` (without phi unless ``phi``)."""
    st = [_stage_index(int(s), len(chain)) for s in stages]
    order = sorted(set(st))
    pick = [order.index(s) for s in st]
    A_row, B_col, T_rows = _start(a_row, b_col, grid, chain)
    psi = _axis_frame(A_row, grid, lam)
    j0, ny = grid.j0, grid.ny
    phi_y = _phi_axis(b_col, grid) if phi else None
    theta_row = [  # the angles of the steps phi needs on the x-axis row (KNet.theta)
        _outward(chain[k][1], np.angle(T_rows[k][1:] * T_rows[k][:-1].conj()), grid.i0, 0)
        for k in range(max(order) if phi else 0)
    ]
    halves = [(1, B_col[j0:], psi.copy())] + ([(-1, B_col[j0 - 1 :: -1], psi)] if j0 else [])
    for sy, edges, p in halves:
        carry = [a_row] + theta_row  # a, then theta_k, on the row before the band's first
        bands = _bands(A_row, edges, T_rows, p, grid, chain, lam, sy, band, order)
        for start, F, A, T in bands:
            m = F.shape[2] - 1
            P = None
            if phi:
                rows = j0 + sy * (start + np.arange(m + 1))
                carry[0] = a = _walk(carry[0], A, sy, 2.0 / grid.eps_x)
                P = np.empty(F.shape[:3])
                now = _outward(phi_y[rows], grid.eps_x * a, grid.i0, 0)
                for k in range(max(order) + 1):  # phi of stage k + 1 = of k + 2 theta_k+1
                    if k in order:
                        P[order.index(k)] = now
                    if k < max(order):
                        carry[k + 1] = theta = _walk(carry[k + 1], T[k], sy, 1.0)
                        now = now + 2 * theta
                carry = [c[:, -1] for c in carry]
            if pick != list(range(len(order))):
                F, P = F[pick], None if P is None else P[pick]
            if sy > 0:  # rows start..start + m - 1 and, in the last band, the top row
                keep = slice(None) if j0 + start + m == ny else slice(0, m)
                yield j0 + start, F[:, :, keep], None if P is None else P[:, :, keep]
            else:  # the band's row 0 is the row before it (the x-axis row at first)
                yield (
                    j0 - start - m,
                    np.ascontiguousarray(F[:, :, :0:-1]),
                    None if P is None else np.ascontiguousarray(P[:, :, :0:-1]),
                )


def _walk(start: np.ndarray, Z: np.ndarray, sy: int, scale: float) -> np.ndarray:
    """Values v (rows, m + 1) on the band's rows of unit numbers Z (rows, m + 1), outward
    ordered, from v[:, 0] = start: v steps by scale x the angle of Z from row to row, as
    :func:`_outward` sums it over a whole net (up: angle(Z[l + 1] conj Z[l]); down, the
    same angle taken the other way round and subtracted)."""
    v = np.empty(Z.shape)
    v[:, 0] = start
    if sy > 0:
        v[:, 1:] = start[:, None] + np.cumsum(np.angle(Z[:, 1:] * Z[:, :-1].conj()) * scale, 1)
    else:
        v[:, 1:] = start[:, None] - np.cumsum(np.angle(Z[:, :-1] * Z[:, 1:].conj()) * scale, 1)
    return v


def _bands(A_row, edges, T_rows, psi, grid, chain, lam, sy, band, stages):
    """Bands of rows outward from a row: yields (start, F (S, nx + 1, m + 1, 3), A, T)
    with F the ascending ``stages`` and A (nx, m + 1), T (R, nx + 1, m + 1) the band's
    fields, outward ordered; column 0 the band's first row, ``start`` rows from the first
    band's row 0."""
    K = _kernels(grid)
    alpha = np.array([s[0] for s in chain], dtype=float)
    stage = np.array(stages, dtype=np.int64)
    nx = grid.nx
    start = 0
    while True:
        m = min(band, len(edges) - start)
        A = np.empty((nx, m + 1), dtype=np.complex128)
        B = np.empty((nx + 1, m), dtype=np.complex128)
        T = np.empty((len(chain), nx + 1, m + 1), dtype=np.complex128)
        _solve_rows(A_row, edges[start : start + m], T_rows, grid, chain, sy, A, B, T)
        F = np.empty((len(stage), nx + 1, m + 1, 3))
        # psi advances to the band's last row; the next band recomputes that row through
        # frame_band's j = 0 branch, which does not advance psi
        K.frame_band(psi, B, sy * grid.eps_y, lam, T, alpha, stage, F)
        yield start, F, A, T
        start += m
        if start >= len(edges):
            return
        A_row, T_rows = A[:, -1].copy(), T[:, :, -1].copy()
