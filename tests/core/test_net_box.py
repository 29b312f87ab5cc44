"""The discrete net on boxes around the origin and on rectangular lattices (issue 10).

Measured: the symmetries of sine-Gordon, discrete; Hirota, Lax and Baecklund residuals on
every square of all four quadrants; each quadrant equals the solve of its own box; the
edge lengths of a rectangular lattice; the order of convergence to the smooth surface on
a box with eps_x != eps_y; closed-form solitons; the full Amsler surface's two lines.
"""

from __future__ import annotations

import numpy as np
import pytest

import kviewer
from kviewer.core.curves import as_curve
from kviewer.core.net import iter_surface_rows, solve_net
from kviewer.core.presets import one_soliton_data
from kviewer.core.smooth import solve_smooth

A0 = as_curve("0.5 + 0.4*sin(x) + 0.2*x")
B0 = as_curve("1 + 0.3*cos(2*x) - 0.1*x")
BOX = ((-1.5, 2.0), (-1.0, 2.5))
CHAIN = [(1.3, 0.4), (0.8, -1.1)]


def rigid_residual(P: np.ndarray, Q: np.ndarray) -> tuple[float, float]:
    """max |P M - Q| over the best orthogonal M (both through the origin) and det M."""
    P, Q = P.reshape(-1, 3), Q.reshape(-1, 3)
    U, _, Vt = np.linalg.svd(P.T @ Q)
    M = U @ Vt
    return float(np.abs(P @ M - Q).max()), float(np.linalg.det(M))


def mirrored(box, sx, sy):
    (x0, x1), (y0, y1) = box
    return ((-x1, -x0) if sx < 0 else (x0, x1)), ((-y1, -y0) if sy < 0 else (y0, y1))


@pytest.mark.parametrize(
    "sx, sy, a_t, b_t, phi_t, theta_t",
    [
        # phi(x, y) -> pi - phi(-x, y)
        (-1, 1, lambda a: (lambda x: a(-x)), lambda b: (lambda y: np.pi - b(y)),
         lambda p: np.pi - p, lambda t: np.pi - t),
        # phi(x, y) -> pi + phi(x, -y)
        (1, -1, lambda a: a, lambda b: (lambda y: np.pi + b(-y)),
         lambda p: np.pi + p, lambda t: t),
        # phi(x, y) -> -phi(-x, -y)
        (-1, -1, lambda a: (lambda x: a(-x)), lambda b: (lambda y: -b(-y)),
         lambda p: -p, lambda t: np.pi - t),
        # phi(x, y) -> phi(-x, -y)
        (-1, -1, lambda a: (lambda x: -a(-x)), lambda b: (lambda y: b(-y)),
         lambda p: p, lambda t: np.pi + t),
    ],
    ids=["pi - phi(-x, y)", "pi + phi(x, -y)", "-phi(-x, -y)", "phi(-x, -y)"],
)  # fmt: skip
def test_symmetries_of_sine_gordon_are_exact_on_the_net(sx, sy, a_t, b_t, phi_t, theta_t):
    """The mirrored data on the mirrored box give the mirrored phi (mod 2 pi, to rounding)
    and, through every Baecklund step with theta0 mirrored too, the same surfaces up to
    a rotation (a rigid motion fixing the origin's vertex)."""
    net = solve_net(A0, B0, BOX, (35, 35), backlund=CHAIN)
    chain_m = [(alpha, theta_t(theta0)) for alpha, theta0 in CHAIN]
    other = solve_net(a_t(A0), b_t(B0), mirrored(BOX, sx, sy), (35, 35), backlund=chain_m)
    flip = (slice(None, None, sx), slice(None, None, sy))
    for stage in range(3):
        d = other.phi(stage)[flip] - phi_t(net.phi(stage))
        d = (d + np.pi) % (2 * np.pi) - np.pi
        assert np.abs(d).max() < 1e-12
        res, det = rigid_residual(net.surface(0.8, stage), other.surface(0.8, stage)[flip])
        assert res < 1e-12 and det == pytest.approx(1.0)


def test_every_square_of_every_quadrant_solves_hirota_and_the_lax_pair():
    """dABeqnHirota with the coupling eps_x eps_y / 4, and V(b1) U(a) = U(a2) V(b)
    (discrU with eps_x, discrV with eps_y), on all squares, the backward ones included."""
    net = solve_net(A0, B0, BOX, (28, 70), backlund=CHAIN)
    ex, ey = net.grid.eps
    q = ex * ey / 4
    for k in range(3):
        A, B = net.A, net.B
        for step in range(k):  # the stage's fields from dBTfin
            T = net.T[step]
            A, B = A * T[1:] * T[:-1].conj(), B * T[:, :-1] * T[:, 1:]
        bottom, top, left, right = A[:, :-1], A[:, 1:], B[:-1], B[1:]
        assert np.abs(top - bottom - q * (right - left.conj())).max() < 1e-14
        assert np.abs(right - left * bottom * top).max() < 1e-13

    lam = 0.7

    def U(A):
        c = (1 + ex**2 * lam**2 / 4) ** -0.5
        k = -0.5j * ex * lam + 0 * A
        return c * np.array([[A, k], [k, A.conj()]])

    def V(B):
        c = (1 + ey**2 / (4 * lam**2)) ** -0.5
        k1 = 0.5j * ey / lam
        return c * np.array([[1 + 0 * B, k1 * B], [k1 * B.conj(), 1 + 0 * B]])

    def mul(X, Y):
        return np.einsum("ab...,bc...->ac...", X, Y)

    A, B = net.A, net.B
    lhs = mul(V(B[1:]), U(A[:, :-1]))
    rhs = mul(U(A[:, 1:]), V(B[:-1]))
    assert np.abs(lhs - rhs).max() < 1e-14
    assert np.abs(lhs - mul(V(B[1:] * np.exp(1e-3j)), U(A[:, :-1]))).max() > 1e-5


def test_backward_baecklund_steps_solve_dbtx_and_dbty():
    """theta on every edge of the box satisfies dBTx and dBTy (T = exp(i theta))."""
    net = solve_net(A0, B0, BOX, (35, 35), backlund=[(1.3, 0.4)])
    (alpha, _), T, A, B = net.chain[0], net.T[0], net.A, net.B
    p, s = net.eps_x * alpha / 2, net.eps_y / (2 * alpha)
    Tx = T[:-1] * A.conj() ** 2 * (1 - p * T[:-1].conj() * A) / (1 - p * T[:-1] * A.conj())
    Ty = T[:, :-1] * (1 - s * (B * T[:, :-1]).conj()) / (1 - s * B * T[:, :-1])
    assert np.abs(Tx - T[1:]).max() < 1e-13
    assert np.abs(Ty - T[:, 1:]).max() < 1e-13


def test_each_quadrant_is_the_solve_of_its_own_box():
    """The solve goes outward from the axes: the quadrant x, y >= 0 of a box is exactly
    the net on [0, x1] x [0, y1] (same bits); the old square calls are untouched."""
    net = solve_net(A0, B0, BOX, (35, 35), backlund=CHAIN)
    i0, j0 = net.grid.i0, net.grid.j0
    quad = solve_net(A0, B0, (2.0, 2.5), (20, 25), backlund=CHAIN)
    assert np.array_equal(quad.surfaces(0.8), net.surfaces(0.8)[:, i0:, j0:])
    square = solve_net(A0, B0, 2.0, 20, backlund=CHAIN)
    same = solve_net(A0, B0, ((0, 2.0), (0, 2.0)), (20, 20), backlund=CHAIN)
    assert np.array_equal(square.surfaces(0.8), same.surfaces(0.8))


def test_streamed_rows_of_a_box_equal_the_whole_net():
    whole = solve_net(A0, B0, BOX, (35, 70), backlund=CHAIN).surface(0.7)
    bands = list(iter_surface_rows(A0, B0, BOX, (35, 70), backlund=CHAIN, lam=0.7, band=9))
    rows = sorted(j + k for j, F in bands for k in range(F.shape[1]))
    assert rows == list(range(71))  # every row once
    for j, F in bands:
        assert np.array_equal(F, whole[:, j : j + F.shape[1]])


@pytest.mark.parametrize("lam", [1.0, 0.6])
def test_edges_of_a_rectangular_lattice_have_two_lengths(lam):
    """A discrete Chebyshev net on a rectangular lattice: every x-edge has the length
    eps_x lam / (1 + eps_x^2 lam^2 / 4), every y-edge eps_y / lam / (1 + eps_y^2 / (4 lam^2))
    (|F_x| = lam and |F_y| = 1 / lam in the limit)."""
    for n in [(35, 70), (70, 35)]:
        net = solve_net(A0, B0, BOX, n, backlund=CHAIN)
        ex, ey = net.grid.eps
        for F in net.surfaces(lam):
            lx = np.linalg.norm(np.diff(F, axis=0), axis=-1)
            ly = np.linalg.norm(np.diff(F, axis=1), axis=-1)
            assert np.allclose(lx, ex * lam / (1 + ex**2 * lam**2 / 4), rtol=1e-12, atol=0)
            assert np.allclose(ly, ey / lam / (1 + ey**2 / (4 * lam**2)), rtol=1e-12, atol=0)


@pytest.mark.parametrize("sampling, order", [("midpoint", 2.0), ("vertex", 1.0)])
def test_a_rectangular_lattice_on_a_box_converges(sampling, order):
    """max |F^eps - F| on [-1, 1] x [-1, 2] with eps_y = 2 eps_x falls at the order of the
    sampling as both steps halve (the smooth reference at the same vertices)."""
    box = ((-1.0, 1.0), (-1.0, 2.0))
    sol = solve_smooth(A0, B0, box, backlund=CHAIN[:1])
    errs = []
    for m in (16, 32, 64, 128):
        n = (2 * m, 3 * m // 2)  # eps_x = 1/m, eps_y = 2/m
        F = solve_net(A0, B0, box, n, backlund=CHAIN[:1], sampling=sampling).surface()
        errs.append(np.abs(F - sol.surface(n)).max())
    slope = np.polyfit(np.log([16, 32, 64, 128]), np.log(errs), 1)[0]
    assert -slope == pytest.approx(order, abs=0.15)


def test_the_one_soliton_on_a_box_around_the_origin():
    """Goursat data of phi = 4 arctan exp(alpha x + y / alpha + c) on [-2, 2] x [-1.5, 2.5]:
    the net's phi is the closed form to O(eps^2) in all four quadrants."""
    alpha, c = 1.3, 0.2
    a0, b0 = one_soliton_data(alpha, c)
    box = ((-2.0, 2.0), (-1.5, 2.5))
    errs = []
    for n in (40, 80, 160):
        net = solve_net(a0, b0, box, n)
        g = net.grid
        X, Y = np.meshgrid(g.xs, g.ys, indexing="ij")
        errs.append(np.abs(net.phi() - 4 * np.arctan(np.exp(alpha * X + Y / alpha + c))).max())
    assert errs[-1] < 2e-3
    assert np.log2(errs[0] / errs[1]) == pytest.approx(2.0, abs=0.2)
    assert np.log2(errs[1] / errs[2]) == pytest.approx(2.0, abs=0.2)


def test_the_full_amsler_surface_has_two_straight_lines_through_the_origin():
    """a0 = 0, b0 = 0.9 on [-3, 3]^2: the axes x = 0 and y = 0 are straight lines through
    F = 0 (both ways from the origin), at the angle 0.9 between them; phi is symmetric."""
    F = kviewer.discrete_surface(0.0, 0.9, ((-3, 3), (-3, 3)), 48)
    assert F.shape == (49, 49, 3) and np.abs(F[24, 24]).max() == 0.0
    for line in (F[:, 24], F[24, :]):
        d = line - line[0]
        u = d[-1] / np.linalg.norm(d[-1])
        assert np.abs(d - np.outer(d @ u, u)).max() < 1e-12  # collinear
        assert np.all(np.diff(d @ u) > 0)  # and it runs through, not back
    ux = F[-1, 24] / np.linalg.norm(F[-1, 24])
    uy = F[24, -1] / np.linalg.norm(F[24, -1])
    assert np.arccos(ux @ uy) == pytest.approx(0.9, abs=1e-9)
    net = solve_net(0.0, 0.9, ((-3, 3), (-3, 3)), 48)
    phi = net.phi()
    # phi(-x, -y) solves sine-Gordon with the data -a0(-x) = 0 and b0(-y) = 0.9: the same,
    # so phi is point-symmetric and the surface is turned into itself by a rotation
    assert np.abs(phi[::-1, ::-1] - phi).max() < 1e-12
    res, det = rigid_residual(F, F[::-1, ::-1])
    assert res < 1e-12 and det == pytest.approx(1.0)


def test_bianchi_permutability_holds_on_a_box():
    from kviewer.core.backlund import bianchi_theta0

    (a1, t1), (a2, t2) = (0.7, 0.5), (1.6, -0.4)
    t12, t21 = bianchi_theta0(a1, t1, a2, t2)
    F12 = solve_net(A0, B0, BOX, (35, 35), backlund=[(a1, t1), (a2, t12)]).surface()
    F21 = solve_net(A0, B0, BOX, (35, 35), backlund=[(a2, t2), (a1, t21)]).surface()
    assert np.abs(F12 - F21).max() < 1e-11


@pytest.mark.parametrize(
    "r, n, match",
    [
        (((0.5, 2.0), (-1.0, 1.0)), 10, "must contain 0"),
        (((1.0, -1.0), (-1.0, 1.0)), 10, "empty or reversed"),
        (((-1.0, 2.0), (-1.0, 1.0)), 7, "origin is not a vertex"),
        (((-1.0, 1.0), (-1.0, 1.0)), (0, 4), "nx must be at least 1"),
        (((-1.0, 1.0), (-1.0, 1.0)), (4, 1), "eps_y = 2 must be below 2"),
        (((-1.0, 1.0), (-1.0, 1.0)), (4, 2, 1), "pair"),
        (((-1.0, 1.0),), 4, "pair"),
        (((-1.0, np.nan), (-1.0, 1.0)), 4, "finite"),
        ((2.0, -1.0), 4, "Rx, Ry > 0"),
    ],
)
def test_bad_boxes_and_lattices_are_refused_before_any_work(r, n, match):
    calls = []

    def a0(x):
        calls.append(x)
        return 0 * x

    with pytest.raises(ValueError, match=match):
        kviewer.discrete_surface(a0, 1.0, r, n)
    assert not calls


def test_baecklund_bounds_use_the_step_of_each_direction():
    """dBTx needs eps_x alpha / 2 < 1, dBTy eps_y / (2 alpha) < 1."""
    box = ((-2.0, 2.0), (-2.0, 2.0))
    kviewer.discrete_surface(0.0, 1.0, box, (4, 64), backlund=[(0.9, 0.1)])  # eps_x = 1
    with pytest.raises(ValueError, match="eps_x\\*alpha/2"):
        kviewer.discrete_surface(0.0, 1.0, box, (4, 64), backlund=[(2.1, 0.1)])
    with pytest.raises(ValueError, match="eps_y/\\(2 alpha\\)"):
        kviewer.discrete_surface(0.0, 1.0, box, (64, 4), backlund=[(0.45, 0.1)])
