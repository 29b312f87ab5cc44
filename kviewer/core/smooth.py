"""The smooth reference: the K-surface of the same Goursat data, to ~1e-10.

Method (spectral elements on characteristics). The box [x0, x1] x [y0, y1] around the
origin (:class:`kviewer.core.grid.Box`; [0, r]^2 is the old domain) is cut into a tensor
grid of elements whose boundaries include the axes x = 0, y = 0 and every breakpoint of
the data (spline knots), so that inside each element the solution is analytic even for
piecewise-cubic data; each element carries Chebyshev-Lobatto nodes of degree ``degree``.
On these nodes

* the Goursat problem a_y = sin b, b_x = a (contABeqn) is solved in its integral form
  a = a0(x) + int_0^y sin b, b = b0(y) + int_0^x a, in all four quadrants, by Picard
  iteration with exact polynomial quadrature; the iteration converges like
  (|x| |y|)^k / (k!)^2 for any data;
* the frame Phi_x = U Phi, Phi_y = V Phi (Frame) with its lambda-derivative, and the
  Baecklund angle theta_x = -a + alpha sin theta, theta_y = sin(b + theta) / alpha (BT),
  are marched element by element outward from the origin, first along y = 0 (both ways),
  then up and down every column, each element again by Picard iteration (collocation at
  the nodes, from the element's end nearer the origin);
* the Baecklund frame is W Phi with W from DBack normalised into SU(2), the new fields
  come from BTfin, and the immersion is the Sym formula (contSym).

Points off the nodes (the net's vertices) come from barycentric interpolation inside
each element. Errors decay geometrically with the degree; the defaults give about 1e-10
on the closed-form pseudosphere and Dini surfaces for r <= 4 in well under a second.
"""

from __future__ import annotations

import itertools
import math
import numbers
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.polynomial import chebyshev as C

from . import _kernels_np
from .curves import Curve, CurveLike, real_number
from .grid import (
    NET_MEMORY_FRACTION,
    Box,
    Grid,
    _available_bytes,
    check_box,
    check_grid,
    check_integer,
)
from .net import BacklundChain, check_backlund, check_goursat, check_lam
from .text import format_bytes

__all__ = [
    "MAX_DEGREE",
    "SMOOTH_MAX_BYTES",
    "SMOOTH_MAX_NODES",
    "SMOOTH_MAX_PICARD",
    "ElementAxis",
    "SmoothConvergenceError",
    "SmoothEstimate",
    "SmoothSolution",
    "estimate_smooth",
    "solve_smooth",
]

SMOOTH_MAX_NODES = 4_000_000
"""Most element nodes (Nx Ny) of a smooth solve: about 15 s and 1 to 2 GiB on a laptop
(some 4 us and 200 to 450 bytes a node, measured). The default scenes need 5e4; the
count grows like (r L)^2 with L from |a0|, lambda, the Baecklund alphas (see
:func:`estimate_smooth`), and with the square of the number of spline knots, so that
a0 = 300, lambda = 1e-3, alpha = 1e-3 or 1e3, r = 20 or 1000 knots all exceed it."""

SMOOTH_MAX_BYTES = 2 * 2**30
"""Most memory a smooth solve may take (and never more than the net's fraction of the
memory free now), estimated before anything is allocated."""

SMOOTH_MAX_PICARD = 2e8
"""Most node-iterations of the Goursat Picard iteration (about 60 ns each, so some 12 s):
the iteration count grows with r (the error falls like (r^2)^k / (k!)^2)."""

MAX_DEGREE = 64
"""Highest polynomial degree per element (the default is 20; the nodes' integration
matrix is dense, and beyond this the Chebyshev construction loses accuracy)."""

_STALL_TOL = 1e-9  # a Picard iteration stuck at rounding noise below this has converged


class SmoothConvergenceError(RuntimeError, ValueError):
    """A Picard iteration of the smooth solver did not converge. A ValueError (the data
    are beyond what the solver can do), and a RuntimeError for callers that retry."""


@dataclass
class ElementAxis:
    """Chebyshev-Lobatto nodes on the elements [breaks[e], breaks[e + 1]] of [x0, x1].

    Attributes
    ----------
    breaks : float (E + 1,), element boundaries, increasing; 0 is one of them.
    nodes : float (E, N + 1), nodes of each element, increasing (both ends included).
    S : float (N + 1, N + 1), S[k, m] = int_{-1}^{t_k} l_m(t) dt on the reference element.
    origin : the element whose left end is 0 (E if 0 is the right end of the axis).
    """

    breaks: np.ndarray
    degree: int
    nodes: np.ndarray = field(init=False)
    S: np.ndarray = field(init=False)

    def __post_init__(self) -> None:
        N = self.degree
        t = -np.cos(np.pi * np.arange(N + 1) / N)  # Lobatto nodes on [-1, 1], increasing
        V = C.chebvander(t, N)
        Vint = np.stack(
            [C.chebval(t, C.chebint(np.eye(N + 1)[j], lbnd=-1)) for j in range(N + 1)], 1
        )
        self.t = t
        self.S = Vint @ np.linalg.inv(V)
        self.S[0] = 0.0
        lo, hi = self.breaks[:-1], self.breaks[1:]
        self.h = hi - lo
        self.nodes = lo[:, None] + (t[None, :] + 1) * (self.h[:, None] / 2)
        w = np.ones(N + 1)  # barycentric weights of Lobatto points
        w[1::2] = -1
        w[[0, -1]] *= 0.5
        self.bary = w
        at = np.flatnonzero(self.breaks == 0.0)
        if len(at) != 1:
            raise ValueError("0 must be one of the element boundaries")
        self.origin = int(at[0])

    @property
    def origin_node(self) -> int:
        """Index of a node at 0 in :attr:`flat`."""
        E, N1 = self.nodes.shape
        return self.origin * N1 if self.origin < E else E * N1 - 1

    @property
    def flat(self) -> np.ndarray:
        """All nodes, element by element: float (E (N + 1),)."""
        return self.nodes.ravel()

    def integrate(self, f: np.ndarray) -> np.ndarray:
        """int_0^{node} f along axis 0 (nodes, ...), exact for piecewise polynomials of
        degree N (negative below 0): the element-local integrals plus the running sum of
        element totals from x0, less that sum at 0, in O(E N^2) per column rather than a
        dense (E N)^2 product."""
        E, N1 = self.nodes.shape
        fe = f.reshape((E, N1) + f.shape[1:])
        local = (
            np.einsum("km,em...->ek...", self.S, fe)
            * self.h.reshape((E, 1) + (1,) * (f.ndim - 1))
            / 2
        )
        offsets = np.cumsum(local[:, -1], axis=0)
        local[1:] += offsets[:-1, None]
        if self.origin > 0:
            local -= offsets[self.origin - 1]
        return local.reshape(f.shape)

    def interpolation_blocks(self, x: np.ndarray) -> list[tuple[int, np.ndarray, np.ndarray]]:
        """Barycentric interpolation to the points x, element by element.

        Returns a list of (e, idx, Wt): the points x[idx] lie in element e and the values
        there are Wt @ f[e-th block of N + 1 nodes]; Wt float (len(idx), N + 1).
        """
        x = np.asarray(x, dtype=float)
        E, N1 = self.nodes.shape
        elem = np.clip(np.searchsorted(self.breaks, x, side="right") - 1, 0, E - 1)
        extent = max(-self.breaks[0], self.breaks[-1])  # > 0: the axis is [x0, x1] around 0
        blocks = []
        for e in np.unique(elem):
            idx = np.nonzero(elem == e)[0]
            # in units of the element's length (the weights do not change): on a tiny
            # axis (r = 1e-300) 1 / d would overflow, and an absolute tolerance would
            # take every point for a node
            d = (x[idx, None] - self.nodes[e]) / self.h[e]
            exact = np.abs(d) <= 1e-14 * extent / self.h[e]
            with np.errstate(divide="ignore", invalid="ignore"):  # d = 0: exact below
                c = self.bary / d
                c /= c.sum(axis=1, keepdims=True)
            hit = exact.any(axis=1)
            c[hit] = exact[hit].astype(float)
            blocks.append((int(e), idx, c))
        return blocks

    def interpolate(self, values: np.ndarray, x: np.ndarray, axis: int = 0) -> np.ndarray:
        """Values at the nodes along ``axis`` (length E (N + 1)) -> values at points x."""
        v = np.moveaxis(values, axis, 0)
        N1 = self.nodes.shape[1]
        out = np.empty((len(x),) + v.shape[1:], dtype=v.dtype)
        for e, idx, W in self.interpolation_blocks(x):
            out[idx] = np.tensordot(W, v[e * N1 : (e + 1) * N1], axes=(1, 0))
        return np.moveaxis(out, 0, axis)


def _coarse(lo: float, hi: float, breakpoints: np.ndarray) -> np.ndarray:
    """[lo, the breakpoints inside (lo, hi), 0, hi], sorted, without repeats: the
    boundaries every element grid on [lo, hi] (lo <= 0 <= hi) keeps."""
    bp = np.asarray(breakpoints, dtype=float)
    tol = 1e-12 * max(-lo, hi)
    inside = (bp > lo * (1 - 1e-12)) & (bp < hi * (1 - 1e-12)) & (np.abs(bp) > tol)
    return np.unique(np.concatenate([[lo, 0.0, hi], bp[inside]]))


def _element_count(lo: float, hi: float, breakpoints: np.ndarray, h_max: float) -> float:
    """How many elements :func:`_axis` makes (a float: it may be astronomically many)."""
    d = np.diff(_coarse(lo, hi, breakpoints))
    return float(np.sum(np.maximum(1.0, np.ceil(d / h_max))))


def _axis(lo: float, hi: float, breakpoints: np.ndarray, h_max: float, degree: int):
    """The elements of [lo, hi]: each coarse interval cut into equal ones of size <= h_max."""
    coarse = _coarse(lo, hi, breakpoints)
    pieces = [
        np.linspace(u, v, max(1, int(np.ceil((v - u) / h_max))) + 1)[:-1]
        for u, v in zip(coarse[:-1], coarse[1:])
    ]
    return ElementAxis(np.concatenate(pieces + [[hi]]), degree)


def _march(axis: ElementAxis, y0: np.ndarray, rhs: Callable, tol: float = 1e-14) -> np.ndarray:
    """Solve y' = rhs(e, y) along ``axis`` from y0 at 0, element by element (Picard),
    outward: up from 0 through the elements right of it, down through those left of it.

    y0 : array (batch..., ); rhs(e, Y) gets Y of shape (N + 1, batch...) on element e.
    Returns Y on every node: array (E, N + 1, batch...).
    """
    E, N1 = axis.nodes.shape
    out = np.empty((E, N1) + y0.shape, dtype=y0.dtype)
    start = y0
    for e in range(axis.origin, E):  # from each element's left end
        out[e] = _picard_element(axis.S * (axis.h[e] / 2), start, e, rhs, tol)
        start = out[e, -1]
    start = y0
    back = axis.S - axis.S[-1]  # int_{1}^{t_k} l_m: from the element's right end
    for e in range(axis.origin - 1, -1, -1):
        out[e] = _picard_element(back * (axis.h[e] / 2), start, e, rhs, tol)
        start = out[e, 0]
    return out


def _picard_element(Sh: np.ndarray, start: np.ndarray, e: int, rhs: Callable, tol: float):
    """Y = start + Sh rhs(e, Y) on element e by Picard iteration: Y float or complex
    (N + 1, batch...), ``Sh`` the element's integration matrix from its starting end."""
    N1 = Sh.shape[0]
    real = np.float64
    Y = np.broadcast_to(start, (N1,) + start.shape).copy()
    for _ in range(200):
        f = np.ascontiguousarray(rhs(e, Y)).reshape(N1, -1)
        # a real matrix on the real view: one dgemm instead of a complex product
        Sf = Sh @ (f.view(real) if f.dtype == np.complex128 else f)
        Ynew = start + Sf.view(f.dtype).reshape(Y.shape)
        change = float(np.abs((Ynew - Y).view(real)).max())
        Y = Ynew
        if not math.isfinite(change):
            raise ValueError("the smooth frame is not finite (the fields are not)")
        # relative to the solution's size on the element (the lambda-derivative of the
        # frame grows like y / lam^2), so that rounding alone cannot stall the test
        if change <= tol * max(1.0, float(np.abs(Y.view(real)).max())):
            return Y
    raise SmoothConvergenceError(
        "smooth solver: the frame's Picard iteration did not converge on an element "
        "(elements too long for this lambda?)"
    )


def _su2_apply(P, Q, dP, dQ, psi: np.ndarray) -> np.ndarray:
    """The kernels' SU(2) product rule on arrays: psi (..., 4), P.. broadcast to psi[..., 0]."""
    shape = psi.shape
    flat = np.ascontiguousarray(psi.reshape(-1, 4))
    args = [
        np.ascontiguousarray(np.broadcast_to(v, shape[:-1]).ravel()).astype(np.complex128)
        for v in (P, Q, dP, dQ)
    ]
    out = np.empty_like(flat)
    _kernels_np.pick().apply_many(*args, flat, out)
    return out.reshape(shape)


def _sym(psi: np.ndarray, lam: float) -> np.ndarray:
    """Sym formula for frames psi (..., 4): float (..., 3), through the kernels' _sym."""
    flat = np.ascontiguousarray(psi.reshape(-1, 4))
    out = np.empty((flat.shape[0], 3))
    _kernels_np.pick().sym_many(flat, lam, out)
    return out.reshape(psi.shape[:-1] + (3,))


@dataclass
class SmoothSolution:
    """The smooth Goursat solution and Baecklund chain on the element nodes.

    Attributes
    ----------
    box : the domain [x0, x1] x [y0, y1].
    x, y : ElementAxis along x and y (Nx and Ny nodes in all).
    a, b : lists (one per stage) of float arrays (Nx, Ny), the fields at the nodes.
    theta : list (one per step) of float arrays (Nx, Ny).
    chain : the Baecklund steps (alpha, theta0).
    """

    box: Box
    x: ElementAxis
    y: ElementAxis
    a: list[np.ndarray]
    b: list[np.ndarray]
    theta: list[np.ndarray]
    chain: list[tuple[float, float]]

    @property
    def r(self) -> float:
        """R of the old domain [0, R]^2; ValueError on any other box (read :attr:`box`)."""
        b = self.box
        if not (b.is_quadrant and b.x1 == b.y1):
            raise ValueError(f"the smooth solution lives on {b}, not on a square [0, r]^2")
        return b.x1

    @property
    def stages(self) -> int:
        return len(self.chain) + 1

    def lattice(self, n: int | tuple[int, int]) -> Grid:
        """The lattice of ``n`` (an int or (nx, ny)) cells on the solution's box."""
        return check_grid(self.box.ranges, n)

    def frames(self, lam: float, stages: list[int]) -> list[np.ndarray]:
        """Frame first columns and lambda-derivatives at the nodes of each of ``stages``
        (ascending): complex arrays (Nx, Ny, 4). The seed frame is marched once."""
        lam = check_lam(lam)
        a, b = self.a[0], self.b[0]
        Ex, N1 = self.x.nodes.shape
        Ey = self.y.nodes.shape[0]
        a_axis = a[:, self.y.origin_node].reshape(Ex, N1)  # a0 on y = 0

        def along_x(e, Y):  # Phi_x = U Phi, U = (i/2)[[a, -lam], [-lam, -a]]
            ae = a_axis[e][:, None]
            p, q, dp, dq = Y[..., 0], Y[..., 1], Y[..., 2], Y[..., 3]
            up, uq = 0.5j * (ae * p - lam * q), 0.5j * (-lam * p - ae * q)
            return np.stack(
                [
                    up,
                    uq,
                    0.5j * (ae * dp - lam * dq) - 0.5j * q,
                    0.5j * (-lam * dp - ae * dq) - 0.5j * p,
                ],
                axis=-1,
            )

        start = np.array([[1.0 + 0j, 0, 0, 0]])
        bottom = _march(self.x, start, along_x).reshape(Ex * N1, 4)
        eb = np.exp(1j * b).reshape(Ex * N1, Ey, N1).transpose(1, 2, 0)  # (Ey, N1, Nx)

        def along_y(e, Y):  # Phi_y = V Phi, V = (i/2)[[0, e^{ib}/lam], [e^{-ib}/lam, 0]]
            g, gc = (0.5j / lam) * eb[e], (0.5j / lam) * eb[e].conj()
            p, q, dp, dq = Y[..., 0], Y[..., 1], Y[..., 2], Y[..., 3]
            out = np.empty_like(Y)
            out[..., 0] = g * q
            out[..., 1] = gc * p
            out[..., 2] = g * (dq - q / lam)
            out[..., 3] = gc * (dp - p / lam)
            return out

        psi = _march(self.y, bottom, along_y)  # (Ey, N1, Nx, 4)
        psi = psi.reshape(Ey * N1, Ex * N1, 4).transpose(1, 0, 2)
        out = [psi] if 0 in stages else []
        for k in range(max(stages)):  # W Phi with W from DBack, normalised into SU(2)
            alpha = self.chain[k][0]
            s2 = alpha**2 + lam**2
            t = np.exp(1j * self.theta[k])
            psi = _su2_apply(
                alpha * t / np.sqrt(s2),
                -1j * lam / np.sqrt(s2),
                -alpha * lam * t / s2**1.5,
                -1j * alpha**2 / s2**1.5,
                psi,
            )
            if k + 1 in stages:
                out.append(psi)
        return out

    def surfaces_nodes(self, lam: float, stages: list[int]) -> list[np.ndarray]:
        """F_lambda of each of ``stages`` (ascending) at the nodes: floats (Nx, Ny, 3).
        ValueError if a surface is not finite."""
        with np.errstate(all="ignore"):  # non-finite values are refused just below
            out = [_sym(psi, lam) for psi in self.frames(lam, stages)]
        for k, F in zip(stages, out):
            if not math.isfinite(float(np.sum(F))):
                raise ValueError(
                    f"the smooth surface of stage {k} is not finite at lambda = {lam:g}"
                )
        return out

    def surface_nodes(self, lam: float = 1.0, stage: int = -1) -> np.ndarray:
        """F_lambda at the nodes: float (Nx, Ny, 3)."""
        stage = stage if stage >= 0 else self.stages + stage
        return self.surfaces_nodes(lam, [stage])[0]

    def on_grid(
        self, values: np.ndarray, n: int | tuple[int, int], rows: slice | None = None
    ) -> np.ndarray:
        """Interpolate node values (Nx, Ny, ...) to the vertices of the lattice of ``n``
        cells (an int or (nx, ny)): vertex (i, j) at ((i - i0) eps_x, (j - j0) eps_y), on
        [0, r]^2 the point (i r/n, j r/n).

        rows : optional slice of j; returns float (nx + 1, number of rows, ...).
        """
        g = self.lattice(n)
        ys = g.ys if rows is None else g.ys[rows]
        return self.y.interpolate(self.x.interpolate(values, g.xs, 0), ys, 1)

    def grid_rows(
        self, values: np.ndarray, n: int | tuple[int, int]
    ) -> Callable[[int, int], np.ndarray]:
        """A function (j, m) -> values at the vertex rows j..j + m - 1 (0 <= j <= ny) of
        the lattice of ``n`` cells, float (nx + 1, m, ...), for streaming: the
        x-interpolation is done once, each call costs O(nx m (N + 1))."""
        g = self.lattice(n)
        G, ys = self.x.interpolate(values, g.xs, 0), g.ys
        return lambda j, m: self.y.interpolate(G, ys[j : j + m], 1)

    def surface(self, n: int | tuple[int, int], lam: float = 1.0, stage: int = -1) -> np.ndarray:
        """F_lambda at the vertices of the lattice of ``n`` cells (see :meth:`on_grid`):
        float (nx + 1, ny + 1, 3), F = 0 at the origin's vertex."""
        return self.on_grid(self.surface_nodes(lam, stage), n)


def _reach(box: Box) -> tuple[float, float]:
    """max |x| and max |y| on the box."""
    return max(-box.x0, box.x1), max(-box.y0, box.y1)


def _picard_iterations(box: Box) -> int:
    """Goursat Picard iterations until (X Y)^k / (k!)^2 < 1e-14, the a priori bound at
    the box's farthest corner (X = max |x|, Y = max |y|; on [0, r]^2, (r^2)^k / (k!)^2)."""
    X, Y = _reach(box)
    log_xy = math.log(max(X, 1e-300)) + math.log(max(Y, 1e-300))
    for k in range(1, 10_000):
        if k * log_xy - 2 * math.lgamma(k + 1) < math.log(1e-14):
            return k
    return 10_000  # pragma: no cover - a box beyond any budget


@dataclass(frozen=True)
class SmoothEstimate:
    """What a smooth solve will cost, known before anything is allocated.

    Attributes
    ----------
    h : element size; elements_x, elements_y : elements along each axis;
    nodes : Nx Ny, the number of element nodes; bytes : peak memory (estimate);
    picard : node-iterations of the Goursat iteration; seconds : rough time on a laptop;
    cause : what makes the elements small, in words.
    """

    h: float
    elements_x: float
    elements_y: float
    nodes: float
    bytes: float
    picard: float
    seconds: float
    cause: str

    def check(self) -> None:
        """ValueError with the estimate if the solve exceeds a budget
        (:data:`SMOOTH_MAX_NODES`, :data:`SMOOTH_MAX_BYTES`, :data:`SMOOTH_MAX_PICARD`)."""
        limit = min(SMOOTH_MAX_BYTES, NET_MEMORY_FRACTION * _available_bytes())
        size = (
            f"{self.elements_x:.3g} x {self.elements_y:.3g} elements of size {self.h:.3g}, "
            f"{self.nodes:.3g} nodes, about {format_bytes(self.bytes)}"
        )
        if self.nodes > SMOOTH_MAX_NODES or self.bytes > limit:
            raise ValueError(
                f"the smooth reference needs {size}; the limit is {SMOOTH_MAX_NODES:.3g} nodes "
                f"and {format_bytes(limit)} (the elements are small because of {self.cause})"
            )
        if self.picard > SMOOTH_MAX_PICARD:
            raise ValueError(
                f"the smooth reference needs about {self.picard:.3g} node-iterations "
                f"({size}); the limit is {SMOOTH_MAX_PICARD:.3g} (the box is large)"
            )


def estimate_smooth(
    a0: CurveLike,
    b0: CurveLike,
    r,
    *,
    backlund: BacklundChain = (),
    degree: int = 20,
    h_max: float | None = None,
    lam_range: Sequence[float] = (1.0,),
    _checked: tuple | None = None,
) -> SmoothEstimate:
    """The size of the smooth solve of :func:`solve_smooth` (same arguments), from the
    data's size, lambda, the alphas, the box and the knots, without solving (the elements
    over the whole box); ValueError for invalid arguments. ``.check()`` applies the
    budgets."""
    box, degree, h_max, lams, chain, a0, b0, amax = _checked or _arguments(
        a0, b0, r, backlund, degree, h_max, lam_range
    )
    alphas = np.array([c[0] for c in chain] or [1.0])
    # bound on |a| over the chain: |a| <= |a0| + max |y| for the seed (a = a0 + int_0^y
    # sin b), |a~| <= |a| + 2 alpha; Picard on an element of size h contracts like
    # (L h)^k / k!
    Y = _reach(box)[1]
    square = box.is_quadrant and box.x1 == box.y1
    terms = [
        (0.5 * amax, f"|a0| up to {amax:.3g}"),
        (0.5 * Y, f"r = {Y:g}" if square else f"|y| up to {Y:g} on {box}"),
        (0.5 * lams.max(), f"lambda = {lams.max():g}"),
        (0.5 / lams.min(), f"lambda = {lams.min():g}"),
    ]
    if chain:
        terms += [(alphas.max(), f"alpha = {alphas.max():g}")]
        terms += [(1 / alphas.min(), f"alpha = {alphas.min():g}")]
    if len(chain) > 1:
        terms += [(alphas.sum(), "the sum of the Baecklund alphas")]
    L = 0.5 * (amax + Y + 2 * alphas.sum() + lams.max()) + 0.5 / lams.min()
    L = max(L, alphas.max(), 1 / alphas.min())
    h = min(0.5, 2.0 / L) if h_max is None else h_max
    cause = max(terms)[1] if h_max is None else f"h_max = {h_max:g}"
    ex = _element_count(box.x0, box.x1, a0.breakpoints, h)
    ey = _element_count(box.y0, box.y1, b0.breakpoints, h)
    knots = max(len(a0.breakpoints), len(b0.breakpoints))
    if knots > max(box.width / h, box.height / h, 1.0):
        cause = f"{knots} spline knots (each is an element boundary)"
    nodes = ex * ey * (degree + 1) ** 2
    R = len(chain)
    # measured peak: about 210 B a node for the seed, 400 to 450 with a chain
    nbytes = nodes * (256.0 + (192.0 if R else 0.0) + 24.0 * R)
    picard = nodes * _picard_iterations(box)
    seconds = nodes * (2e-6 + 1e-6 * R) + picard * 6e-8
    return SmoothEstimate(h, ex, ey, nodes, nbytes, picard, seconds, cause)


def _arguments(a0, b0, r, backlund, degree, h_max, lam_range):
    """The checked arguments of a smooth solve (ValueError for any invalid one)."""
    box = r if isinstance(r, Box) else check_box(r)
    degree = check_integer(degree, "degree")
    if not 2 <= degree <= MAX_DEGREE:
        raise ValueError(f"degree must lie in 2..{MAX_DEGREE}, got {degree}")
    if h_max is not None:
        h_max = real_number(h_max, "h_max")
        if not (math.isfinite(h_max) and h_max > 0):
            raise ValueError(f"h_max must be positive and finite, got {h_max!r}")
    if isinstance(lam_range, numbers.Real):
        lam_range = (lam_range,)
    try:
        lams = [check_lam(v) for v in itertools.islice(lam_range, 16)]
    except TypeError:
        raise ValueError("lam_range must be a sequence of lambdas") from None
    if not lams:
        raise ValueError("lam_range must hold at least one lambda")
    chain = check_backlund(backlund, None)
    a0, b0, amax, _ = check_goursat(a0, b0, box)  # on the whole box, as the net
    return box, degree, h_max, np.asarray(lams), chain, a0, b0, amax


def solve_smooth(
    a0: CurveLike,
    b0: CurveLike,
    r,
    *,
    backlund: BacklundChain = (),
    degree: int = 20,
    h_max: float | None = None,
    lam_range: Sequence[float] = (1.0,),
) -> SmoothSolution:
    """Solve the smooth Goursat problem and Baecklund chain on a box around the origin.

    Parameters
    ----------
    r : the domain: a number R ([0, R]^2), a pair (Rx, Ry) ([0, Rx] x [0, Ry]) or a box
        ((x0, x1), (y0, y1)) with x0 <= 0 <= x1, y0 <= 0 <= y1
        (:func:`kviewer.core.grid.check_box`).
    degree : polynomial degree per element (2 .. :data:`MAX_DEGREE`).
    h_max : largest element size; by default chosen from bounds of the fields so that
        each element's Picard iteration contracts fast.
    lam_range : the lambdas the frames will be asked for (only used to size elements).

    The size of the solve is estimated first (:func:`estimate_smooth`) and refused with
    the estimate if it exceeds a budget; ValueError for invalid data, and
    :class:`SmoothConvergenceError` (a ValueError) if an iteration does not converge.
    """
    checked = _arguments(a0, b0, r, backlund, degree, h_max, lam_range)
    box, degree, h_max, lams, chain, a0, b0, _ = checked
    est = estimate_smooth(a0, b0, box, _checked=checked)
    est.check()
    ax = _axis(box.x0, box.x1, a0.breakpoints, est.h, degree)
    ay = _axis(box.y0, box.y1, b0.breakpoints, est.h, degree)
    a, b = _goursat(ax, ay, a0, b0, box)

    A, B, TH = [a], [b], []
    Ex, N1 = ax.nodes.shape
    Ey = ay.nodes.shape[0]
    for alpha, theta0 in chain:
        a_k, b_k = A[-1], B[-1]
        a_axis = a_k[:, ay.origin_node].reshape(Ex, N1)  # on y = 0
        th_x = _march(
            ax, np.array([theta0]), lambda e, T: -a_axis[e][:, None] + alpha * np.sin(T)
        ).reshape(-1)
        bk = b_k.reshape(Ex * N1, Ey, N1).transpose(1, 2, 0)
        th = _march(ay, th_x, lambda e, T: np.sin(bk[e] + T) / alpha)
        th = th.reshape(Ey * N1, Ex * N1).T
        TH.append(th)
        A.append(-a_k + 2 * alpha * np.sin(th))  # BTfin
        B.append(b_k + 2 * th)
    for k, (a_k, b_k) in enumerate(zip(A, B)):
        if not (np.isfinite(a_k).all() and np.isfinite(b_k).all()):  # pragma: no cover
            raise ValueError(f"the smooth fields of stage {k} are not finite")
    return SmoothSolution(box=box, x=ax, y=ay, a=A, b=B, theta=TH, chain=chain)


def _goursat(ax: ElementAxis, ay: ElementAxis, a0: Curve, b0: Curve, box: Box):
    """Picard on the integral equations of contABeqn: a, b on the nodes, floats (Nx, Ny).

    Converged when a step changes a by less than 1e-14 (relative); for larger boxes the
    rounding noise, amplified like the Picard bound, can keep the steps at a floor: an
    iteration that makes no progress for 8 steps past k = sqrt(X Y) (r on [0, r]^2; X, Y
    the largest |x|, |y|) has converged if that floor is below 1e-9 and fails otherwise.
    """
    Xm, Ym = _reach(box)
    reach = Xm if Xm == Ym else math.sqrt(Xm * Ym)
    X, Y = ax.flat, ay.flat
    a0X, b0Y = a0(X), b0(Y)
    a = np.repeat(a0X[:, None], len(Y), axis=1)
    b = b0Y[None, :] + ax.integrate(a)
    best, k_best = math.inf, 0
    for k in range(500):
        a_new = a0X[:, None] + ay.integrate(np.sin(b).T).T
        b = b0Y[None, :] + ax.integrate(a_new)
        change = float(np.max(np.abs(a_new - a)))
        a = a_new
        scale = max(1.0, float(np.max(np.abs(a))))
        if change <= 1e-14 * scale:
            return a, b
        if not math.isfinite(change):
            break
        if change < best:
            best, k_best = change, k
        elif k - k_best >= 8 and k > reach + 8:
            if best <= _STALL_TOL * scale:
                return a, b
            break
    raise SmoothConvergenceError(
        f"smooth solver: the Goursat iteration does not converge on {box} "
        f"(stuck at {best:.2g}; rounding grows like exp(2 sqrt(|x| |y|)): use a smaller box)"
    )
