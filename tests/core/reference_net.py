"""An independent discrete K-net with its Baecklund chain, for the tests to compare against.

Nothing is shared with :mod:`kviewer.core.net` but the Goursat samples. The solver there
works with unit complex numbers and explicit forward and inverse steps; this one works with
real angles and solves every lattice equation for whichever corner is unknown with a
bracketing root finder, in the half-angle form of the paper's equations:

* Hirota (dABeqnHirota) on a square with bottom a_b, top a_t, left b_l, right b_r:
  ``b_r - b_l = eps_x (a_b + a_t) / 2`` and
  ``sin(eps_x (a_t - a_b) / 4) = (eps_x eps_y / 4) sin((b_l + b_r) / 2)``;
* dBTx on a horizontal edge with a: ``sin((theta_1 - theta + eps_x a) / 2)
  = (eps_x alpha / 2) sin((theta + theta_1) / 2)``;
* dBTy on a vertical edge with b: ``sin((theta_2 - theta) / 2)
  = (eps_y / (2 alpha)) sin(b + (theta + theta_2) / 2)``;
* dBTfin: ``a~ = a + 2 (theta_1 - theta) / eps_x``, ``b~ = b + theta + theta_2``.

(Each is the paper's logarithmic form multiplied through by a half-angle phase.) Frames
are products of explicit 2x2 matrices (discrU, discrV, and DBack divided by
sqrt(alpha^2 + lambda^2)); backward steps use the matrix inverse; the Sym formula takes
dPsi/dlambda by a fourth-order central difference. It is slow (a Python call per edge) and
meant for lattices of a few thousand vertices.
"""

import math

import numpy as np
from scipy.optimize import brentq

from kviewer.core.grid import check_grid
from kviewer.core.net import sample_goursat

_MARGIN = 1e-6


def _solve(f, centre: float, half_width: float) -> float:
    """The root of f in centre +- half_width (+ a margin), to rounding."""
    w = half_width + _MARGIN
    return brentq(f, centre - w, centre + w, xtol=1e-15, rtol=8.9e-16, maxiter=200)


def _hirota(ex, ey, known_a, known_b, a_is_bottom, b_is_left):
    """The square's unknown horizontal edge a and vertical edge b."""
    q = ex * ey / 4
    s = 1 if b_is_left else -1  # b_other = known_b + s ex (a_b + a_t) / 2

    def parts(a_other):
        a_b, a_t = (known_a, a_other) if a_is_bottom else (a_other, known_a)
        b_other = known_b + s * ex * (a_b + a_t) / 2
        return a_b, a_t, b_other

    def f(a_other):
        a_b, a_t, b_other = parts(a_other)
        return math.sin(ex * (a_t - a_b) / 4) - q * math.sin((known_b + b_other) / 2)

    # |sin(ex (a_t - a_b) / 4)| <= q brackets the root near a_other = known_a
    a_other = _solve(f, known_a, 4 * math.asin(q) / ex)
    return a_other, parts(a_other)[2]


def _dbtx(ex, alpha, a, theta, forward):
    """theta at the other end of a horizontal edge with a (forward: the right end)."""
    p = ex * alpha / 2

    def f(other):
        t0, t1 = (theta, other) if forward else (other, theta)
        return math.sin((t1 - t0 + ex * a) / 2) - p * math.sin((t0 + t1) / 2)

    return _solve(f, theta - ex * a if forward else theta + ex * a, 2 * math.asin(p))


def _dbty(ey, alpha, b, theta, forward):
    """theta at the other end of a vertical edge with b (forward: the upper end)."""
    s = ey / (2 * alpha)

    def f(other):
        t0, t2 = (theta, other) if forward else (other, theta)
        return math.sin((t2 - t0) / 2) - s * math.sin(b + (t0 + t2) / 2)

    return _solve(f, theta, 2 * math.asin(s))


def _outward(k: int, count: int):
    """Indices k, k + 1, ..., count - 1, then k - 1, ..., 0, each with its direction."""
    return [(i, 1) for i in range(k, count)] + [(i, -1) for i in range(k - 1, -1, -1)]


class ReferenceNet:
    """The fields of every stage: a[k] (nx, ny + 1), b[k] (nx + 1, ny), theta[k] (nx + 1,
    ny + 1) for steps k = 1..R (theta[0] unused)."""

    def __init__(self, a0, b0, r, n, chain, sampling="midpoint"):
        self.grid = g = check_grid(r, n)
        self.chain = list(chain)
        a_row, b_col = sample_goursat(a0, b0, g, sampling)
        ex, ey, i0, j0 = g.eps_x, g.eps_y, g.i0, g.j0
        a = np.full((g.nx, g.ny + 1), np.nan)
        b = np.full((g.nx + 1, g.ny), np.nan)
        a[:, j0], b[i0, :] = a_row, b_col
        for j, sy in _outward(j0, g.ny):  # the row of squares between vertex rows j, j + 1
            for i, sx in _outward(i0, g.nx):
                # known: the edges nearer the axes (bottom if sy > 0, left if sx > 0)
                ka = a[i, j] if sy > 0 else a[i, j + 1]
                kb = b[i, j] if sx > 0 else b[i + 1, j]
                na, nb = _hirota(ex, ey, ka, kb, sy > 0, sx > 0)
                a[i, j + 1 if sy > 0 else j] = na
                b[i + 1 if sx > 0 else i, j] = nb
        self.a, self.b, self.theta = [a], [b], [None]
        for alpha, theta0 in self.chain:
            a, b = self.a[-1], self.b[-1]
            th = np.full((g.nx + 1, g.ny + 1), np.nan)
            th[i0, j0] = theta0
            for i, sx in _outward(i0, g.nx):  # along the x-axis: edge i joins i and i + 1
                if sx > 0:
                    th[i + 1, j0] = _dbtx(ex, alpha, a[i, j0], th[i, j0], True)
                else:
                    th[i, j0] = _dbtx(ex, alpha, a[i, j0], th[i + 1, j0], False)
            for i in range(g.nx + 1):
                for j, sy in _outward(j0, g.ny):
                    if sy > 0:
                        th[i, j + 1] = _dbty(ey, alpha, b[i, j], th[i, j], True)
                    else:
                        th[i, j] = _dbty(ey, alpha, b[i, j], th[i, j + 1], False)
            self.theta.append(th)
            self.a.append(a + 2 * (th[1:] - th[:-1]) / ex)
            self.b.append(b + th[:, :-1] + th[:, 1:])

    def _frames(self, lam: float) -> list[np.ndarray]:
        """Psi of every stage, complex (R + 1, nx + 1, ny + 1, 2, 2), Psi(origin) = 1."""
        g = self.grid
        ex, ey, i0, j0 = g.eps_x, g.eps_y, g.i0, g.j0
        a, b = self.a[0], self.b[0]

        def U(a_):
            e = np.exp(0.5j * ex * a_)
            m = np.array([[e, -0.5j * ex * lam], [-0.5j * ex * lam, 1 / e]])
            return m / math.sqrt(1 + ex**2 * lam**2 / 4)

        def V(b_):
            e = np.exp(1j * b_)
            m = np.array([[1, 0.5j * ey / lam * e], [0.5j * ey / lam / e, 1]])
            return m / math.sqrt(1 + ey**2 / lam**2 / 4)

        psi = np.zeros((g.nx + 1, g.ny + 1, 2, 2), complex)
        psi[i0, j0] = np.eye(2)
        for i, sx in _outward(i0, g.nx):
            if sx > 0:
                psi[i + 1, j0] = U(a[i, j0]) @ psi[i, j0]
            else:
                psi[i, j0] = np.linalg.inv(U(a[i, j0])) @ psi[i + 1, j0]
        for i in range(g.nx + 1):
            for j, sy in _outward(j0, g.ny):
                if sy > 0:
                    psi[i, j + 1] = V(b[i, j]) @ psi[i, j]
                else:
                    psi[i, j] = np.linalg.inv(V(b[i, j])) @ psi[i, j + 1]
        frames = [psi]
        for k, (alpha, _) in enumerate(self.chain):
            e = np.exp(1j * self.theta[k + 1])
            W = np.empty(e.shape + (2, 2), complex)
            W[..., 0, 0], W[..., 1, 1] = alpha * e, alpha / e
            W[..., 0, 1] = W[..., 1, 0] = -1j * lam
            frames.append(W @ frames[-1] / math.sqrt(alpha**2 + lam**2))
        return frames

    def surfaces(self, lam: float = 1.0) -> np.ndarray:
        """F_lambda of every stage, float (R + 1, nx + 1, ny + 1, 3), by the Sym formula
        F = 2 lam Psi^-1 dPsi/dlam read in R^3 through X = -i (x . sigma)."""
        h = 1e-3 * lam
        fs = [np.array(self._frames(lam + k * h)) for k in (-2, -1, 1, 2)]
        dpsi = (fs[0] - 8 * fs[1] + 8 * fs[2] - fs[3]) / (12 * h)
        M = 2 * lam * np.linalg.inv(np.array(self._frames(lam))) @ dpsi
        # X = -i [[x3, x1 - i x2], [x1 + i x2, -x3]]
        return np.stack([-M[..., 1, 0].imag, M[..., 1, 0].real, -M[..., 0, 0].imag], -1)
