"""Closed forms the tests compare against, written independently of the solver."""

import numpy as np


def vacuum_soliton(x, y, alpha, theta0, lam=1.0):
    """The 1-soliton surface as the Baecklund transform of the vacuum a = b = 0.

    theta = 2 arctan exp(alpha x + y/alpha + c) solves BT for the vacuum; the vacuum frame
    is exp(-i (lam x - y/lam) sigma1 / 2), so in R^3 (X = -i x.sigma)
    F = (lam x + y/lam + s cos theta, s sin theta cos beta, -s sin theta sin beta),
    s = 2 lam alpha / (alpha^2 + lam^2), beta = lam x - y/lam. At alpha = lam = 1 this is the
    tractroid (u - tanh u, sech u cos v, -sech u sin v), u = x + y + c, v = x - y,
    moved by -c along its axis.
    """
    c = np.log(np.tan(theta0 / 2))
    th = 2 * np.arctan(np.exp(alpha * x + y / alpha + c))
    s = 2 * lam * alpha / (alpha**2 + lam**2)
    beta = lam * x - y / lam
    return np.stack(
        [
            lam * x + y / lam + s * np.cos(th),
            s * np.sin(th) * np.cos(beta),
            -s * np.sin(th) * np.sin(beta),
        ],
        -1,
    )


def tractroid(x, y, c):
    u, v = x + y + c, x - y
    return np.stack([u - np.tanh(u), np.cos(v) / np.cosh(u), -np.sin(v) / np.cosh(u)], -1)


def kabsch_distance(P, Q):
    """max |R P + t - Q| over the best rigid motion (R proper rotation)."""
    P, Q = P.reshape(-1, 3), Q.reshape(-1, 3)
    cp, cq = P.mean(0), Q.mean(0)
    H = (P - cp).T @ (Q - cq)
    U, _, Vt = np.linalg.svd(H)
    d = np.sign(np.linalg.det(Vt.T @ U.T))
    R = Vt.T @ np.diag([1, 1, d]) @ U.T
    return float(np.max(np.linalg.norm((P - cp) @ R.T + cq - Q, axis=1)))


def grid(r, n):
    """X, Y of the lattice's vertices (any domain form of the API)."""
    from kviewer.core.grid import check_grid

    g = check_grid(r, n)
    return np.meshgrid(g.xs, g.ys, indexing="ij")
