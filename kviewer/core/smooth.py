"""The smooth reference: the K-surface of the same Goursat data, to ~1e-10.

Method (spectral elements on characteristics). The square [0, r]^2 is cut into a tensor
grid of elements whose boundaries include every breakpoint of the data (spline knots),
so that inside each element the solution is analytic even for piecewise-cubic data;
each element carries Chebyshev-Lobatto nodes of degree ``degree``. On these nodes

* the Goursat problem a_y = sin b, b_x = a (contABeqn) is solved in its integral form
  a = a0(x) + int_0^y sin b, b = b0(y) + int_0^x a by Picard iteration with exact
  polynomial quadrature; the iteration converges like (r^2)^k / (k!)^2 for any data;
* the frame Phi_x = U Phi, Phi_y = V Phi (Frame) with its lambda-derivative, and the
  Baecklund angle theta_x = -a + alpha sin theta, theta_y = sin(b + theta) / alpha (BT),
  are marched element by element, first along y = 0, then up every column, each element
  again by Picard iteration (collocation at the nodes);
* the Baecklund frame is W Phi with W from DBack normalised into SU(2), the new fields
  come from BTfin, and the immersion is the Sym formula (contSym).

Points off the nodes (the net's vertices) come from barycentric interpolation inside
each element. Errors decay geometrically with the degree; the defaults give about 1e-10
on the closed-form pseudosphere and Dini surfaces for r <= 4 in well under a second.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.polynomial import chebyshev as C

from . import _kernels as K
from .curves import CurveLike, as_curve
from .net import BacklundChain, check_backlund

__all__ = ["ElementAxis", "SmoothSolution", "solve_smooth"]


@dataclass
class ElementAxis:
    """Chebyshev-Lobatto nodes on the elements [breaks[e], breaks[e + 1]] of [0, r].

    Attributes
    ----------
    breaks : float (E + 1,), element boundaries.
    nodes : float (E, N + 1), nodes of each element, increasing (both ends included).
    S : float (N + 1, N + 1), S[k, m] = int_{-1}^{t_k} l_m(t) dt on the reference element.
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

    @property
    def flat(self) -> np.ndarray:
        """All nodes, element by element: float (E (N + 1),)."""
        return self.nodes.ravel()

    def integrate(self, f: np.ndarray) -> np.ndarray:
        """int_0^{node} f along axis 0 (nodes, ...), exact for piecewise polynomials of
        degree N: the element-local integrals plus the running sum of element totals, in
        O(E N^2) per column rather than a dense (E N)^2 product."""
        E, N1 = self.nodes.shape
        fe = f.reshape((E, N1) + f.shape[1:])
        local = (
            np.einsum("km,em...->ek...", self.S, fe)
            * self.h.reshape((E, 1) + (1,) * (f.ndim - 1))
            / 2
        )
        offsets = np.cumsum(local[:, -1], axis=0)
        local[1:] += offsets[:-1, None]
        return local.reshape(f.shape)

    def interpolation_blocks(self, x: np.ndarray) -> list[tuple[int, np.ndarray, np.ndarray]]:
        """Barycentric interpolation to the points x, element by element.

        Returns a list of (e, idx, Wt): the points x[idx] lie in element e and the values
        there are Wt @ f[e-th block of N + 1 nodes]; Wt float (len(idx), N + 1).
        """
        x = np.asarray(x, dtype=float)
        E, N1 = self.nodes.shape
        elem = np.clip(np.searchsorted(self.breaks, x, side="right") - 1, 0, E - 1)
        blocks = []
        for e in np.unique(elem):
            idx = np.nonzero(elem == e)[0]
            d = x[idx, None] - self.nodes[e]
            exact = np.abs(d) <= 1e-14 * max(1.0, self.breaks[-1])
            with np.errstate(divide="ignore", invalid="ignore"):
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


def _axis(r: float, breakpoints: np.ndarray, h_max: float, degree: int) -> ElementAxis:
    inner = np.unique(breakpoints[(breakpoints > 1e-12 * r) & (breakpoints < r * (1 - 1e-12))])
    coarse = np.concatenate([[0.0], inner, [r]])
    pieces = [
        np.linspace(lo, hi, max(1, int(np.ceil((hi - lo) / h_max))) + 1)[:-1]
        for lo, hi in zip(coarse[:-1], coarse[1:])
    ]
    return ElementAxis(np.concatenate(pieces + [[r]]), degree)


def _march(axis: ElementAxis, y0: np.ndarray, rhs: Callable, tol: float = 1e-14) -> np.ndarray:
    """Solve y' = rhs(e, y) along ``axis`` from y0, element by element (Picard).

    y0 : array (batch..., ); rhs(e, Y) gets Y of shape (N + 1, batch...) on element e.
    Returns Y on every node: array (E, N + 1, batch...).
    """
    E, N1 = axis.nodes.shape
    out = np.empty((E, N1) + y0.shape, dtype=y0.dtype)
    start = y0
    real = np.float64
    for e in range(E):
        Y = np.broadcast_to(start, (N1,) + start.shape).copy()
        Sh = axis.S * (axis.h[e] / 2)
        for _ in range(200):
            f = np.ascontiguousarray(rhs(e, Y)).reshape(N1, -1)
            # a real matrix on the real view: one dgemm instead of a complex product
            Sf = Sh @ (f.view(real) if f.dtype == np.complex128 else f)
            Ynew = start + Sf.view(f.dtype).reshape(Y.shape)
            change = float(np.abs((Ynew - Y).view(real)).max())
            Y = Ynew
            # relative to the solution's size on the element (the lambda-derivative of the
            # frame grows like y / lam^2), so that rounding alone cannot stall the test
            if change <= tol * max(1.0, float(np.abs(Y.view(real)).max())):
                break
        else:
            raise RuntimeError("smooth solver: Picard iteration did not converge on an element")
        out[e] = Y
        start = Y[-1]
    return out


def _su2_apply(P, Q, dP, dQ, psi: np.ndarray) -> np.ndarray:
    """The kernels' SU(2) product rule on arrays: psi (..., 4), P.. broadcast to psi[..., 0]."""
    shape = psi.shape
    flat = np.ascontiguousarray(psi.reshape(-1, 4))
    args = [
        np.ascontiguousarray(np.broadcast_to(v, shape[:-1]).ravel()).astype(np.complex128)
        for v in (P, Q, dP, dQ)
    ]
    out = np.empty_like(flat)
    K.apply_many(*args, flat, out)
    return out.reshape(shape)


def _sym(psi: np.ndarray, lam: float) -> np.ndarray:
    """Sym formula for frames psi (..., 4): float (..., 3), through the kernels' _sym."""
    flat = np.ascontiguousarray(psi.reshape(-1, 4))
    out = np.empty((flat.shape[0], 3))
    K.sym_many(flat, lam, out)
    return out.reshape(psi.shape[:-1] + (3,))


@dataclass
class SmoothSolution:
    """The smooth Goursat solution and Baecklund chain on the element nodes.

    Attributes
    ----------
    x, y : ElementAxis along x and y (Nx and Ny nodes in all).
    a, b : lists (one per stage) of float arrays (Nx, Ny), the fields at the nodes.
    theta : list (one per step) of float arrays (Nx, Ny).
    chain : the Baecklund steps (alpha, theta0).
    """

    r: float
    x: ElementAxis
    y: ElementAxis
    a: list[np.ndarray]
    b: list[np.ndarray]
    theta: list[np.ndarray]
    chain: list[tuple[float, float]]

    @property
    def stages(self) -> int:
        return len(self.chain) + 1

    def frames(self, lam: float, stages: list[int]) -> list[np.ndarray]:
        """Frame first columns and lambda-derivatives at the nodes of each of ``stages``
        (ascending): complex arrays (Nx, Ny, 4). The seed frame is marched once."""
        a, b = self.a[0], self.b[0]
        Ex, N1 = self.x.nodes.shape
        Ey = self.y.nodes.shape[0]
        a_axis = a[:, 0].reshape(Ex, N1)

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
        """F_lambda of each of ``stages`` (ascending) at the nodes: floats (Nx, Ny, 3)."""
        return [_sym(psi, lam) for psi in self.frames(lam, stages)]

    def surface_nodes(self, lam: float = 1.0, stage: int = -1) -> np.ndarray:
        """F_lambda at the nodes: float (Nx, Ny, 3)."""
        stage = stage if stage >= 0 else self.stages + stage
        return self.surfaces_nodes(lam, [stage])[0]

    def on_grid(self, values: np.ndarray, n: int, rows: slice | None = None) -> np.ndarray:
        """Interpolate node values (Nx, Ny, ...) to the vertices (i r/n, j r/n).

        rows : optional slice of j; returns float (n + 1, number of rows, ...).
        """
        t = np.arange(n + 1) * (self.r / n)
        return self.y.interpolate(self.x.interpolate(values, t, 0), t[rows or slice(None)], 1)

    def grid_rows(self, values: np.ndarray, n: int) -> Callable[[int, int], np.ndarray]:
        """A function (j0, m) -> values at the vertex rows j0..j0 + m - 1, for streaming:
        the x-interpolation is done once, each call costs O(n m (N + 1))."""
        t = np.arange(n + 1) * (self.r / n)
        G = self.x.interpolate(values, t, 0)
        return lambda j0, m: self.y.interpolate(G, t[j0 : j0 + m], 1)

    def surface(self, n: int, lam: float = 1.0, stage: int = -1) -> np.ndarray:
        """F_lambda at the vertices (i r/n, j r/n): float (n + 1, n + 1, 3)."""
        return self.on_grid(self.surface_nodes(lam, stage), n)


def solve_smooth(
    a0: CurveLike,
    b0: CurveLike,
    r: float,
    *,
    backlund: BacklundChain = (),
    degree: int = 20,
    h_max: float | None = None,
    lam_range: Sequence[float] = (1.0,),
) -> SmoothSolution:
    """Solve the smooth Goursat problem and Baecklund chain on [0, r]^2.

    Parameters
    ----------
    degree : polynomial degree per element.
    h_max : largest element size; by default chosen from bounds of the fields so that
        each element's Picard iteration contracts fast.
    lam_range : the lambdas the frames will be asked for (only used to size elements).
    """
    if not (np.isfinite(r) and r > 0):
        raise ValueError(f"r must be positive and finite, got {r!r}")
    chain = check_backlund(backlund, None)
    a0, b0 = as_curve(a0), as_curve(b0)
    probe = np.linspace(0.0, r, 257)
    amax = float(np.max(np.abs(a0(probe))))
    if not (np.all(np.isfinite(a0(probe))) and np.all(np.isfinite(b0(probe)))):
        raise ValueError("a0 and b0 must be finite on [0, r]")
    lams = np.asarray(lam_range, dtype=float)
    alphas = np.array([c[0] for c in chain] or [1.0])
    # bound on |a| over the chain: |a| <= |a0| + r for the seed, |a~| <= |a| + 2 alpha
    L = 0.5 * (amax + r + 2 * alphas.sum() + lams.max()) + 0.5 / lams.min()
    L = max(L, alphas.max(), 1 / alphas.min())
    # Picard on an element of size h contracts like (L h)^k / k!
    h = min(0.5, 2.0 / L) if h_max is None else float(h_max)
    ax = _axis(r, a0.breakpoints, h, degree)
    ay = _axis(r, b0.breakpoints, h, degree)
    X, Y = ax.flat, ay.flat
    a0X, b0Y = a0(X), b0(Y)
    a = np.repeat(a0X[:, None], len(Y), axis=1)
    b = b0Y[None, :] + ax.integrate(a)
    for _ in range(500):  # Picard on the integral equations of contABeqn
        a_new = a0X[:, None] + ay.integrate(np.sin(b).T).T
        b = b0Y[None, :] + ax.integrate(a_new)
        change = np.max(np.abs(a_new - a))
        a = a_new
        if change <= 1e-14 * max(1.0, np.max(np.abs(a))):
            break
    else:
        raise RuntimeError("smooth solver: the Goursat iteration did not converge")

    A, B, TH = [a], [b], []
    Ex, N1 = ax.nodes.shape
    Ey = ay.nodes.shape[0]
    for alpha, theta0 in chain:
        a_k, b_k = A[-1], B[-1]
        a_axis = a_k[:, 0].reshape(Ex, N1)
        th_x = _march(
            ax, np.array([theta0]), lambda e, T: -a_axis[e][:, None] + alpha * np.sin(T)
        ).reshape(-1)
        bk = b_k.reshape(Ex * N1, Ey, N1).transpose(1, 2, 0)
        th = _march(ay, th_x, lambda e, T: np.sin(bk[e] + T) / alpha)
        th = th.reshape(Ey * N1, Ex * N1).T
        TH.append(th)
        A.append(-a_k + 2 * alpha * np.sin(th))  # BTfin
        B.append(b_k + 2 * th)
    return SmoothSolution(r=float(r), x=ax, y=ay, a=A, b=B, theta=TH, chain=chain)
