"""Geometry of the discrete K-net: Lax pair, Hirota, edges, vertex stars, angles."""

import numpy as np
import pytest

from kviewer.core import iter_surface_rows, solve_net

A0, B0 = "0.5 + 0.4*sin(1.3*x)", "1.1 + 0.3*cos(2*x)"


@pytest.fixture(scope="module")
def net():
    return solve_net(A0, B0, 3.0, 48)


def lax(A, B, eps, lam):
    """discrU and discrV as full 2x2 matrices from exp(i eps a/2), exp(i b)."""
    cu = (1 + eps**2 * lam**2 / 4) ** -0.5
    cv = (1 + eps**2 / lam**2 / 4) ** -0.5
    U = np.empty(A.shape + (2, 2), complex)
    U[..., 0, 0], U[..., 1, 1] = A, A.conj()
    U[..., 0, 1] = U[..., 1, 0] = -0.5j * eps * lam
    V = np.empty(B.shape + (2, 2), complex)
    V[..., 0, 0] = V[..., 1, 1] = 1
    V[..., 0, 1], V[..., 1, 0] = 0.5j * eps / lam * B, 0.5j * eps / lam * B.conj()
    return cu * U, cv * V


@pytest.mark.parametrize("lam", [0.3, 1.0, 2.7])
def test_zero_curvature_residual_is_rounding(net, lam):
    U, V = lax(net.A, net.B, net.eps_x, lam)
    # dZCC: U(x, y + eps) V(x, y) = V(x + eps, y) U(x, y) on every quad
    res = U[:, 1:] @ V[:-1, :] - V[1:, :] @ U[:, :-1]
    assert np.abs(res).max() < 1e-13


def test_zero_curvature_detects_a_wrong_field(net):
    U, V = lax(net.A * np.exp(1e-6j), net.B, net.eps_x, 1.0)
    res = U[:, 1:] @ V[:-1, :] - V[1:, :] @ U[:, :-1]
    assert np.abs(res).max() > 1e-8


def test_hirota_in_phi_form(net):
    phi, e = net.phi(), net.eps_x
    p, p1, p2, p12 = phi[:-1, :-1], phi[1:, :-1], phi[:-1, 1:], phi[1:, 1:]
    lhs = np.sin((p12 - p1 - p2 + p) / 4)
    rhs = e**2 / 4 * np.sin((p12 + p1 + p2 + p) / 4)  # dSGHirota
    assert np.abs(lhs - rhs).max() < 1e-12
    assert np.abs(rhs).max() > 1e-4  # not trivially zero


def test_phi_is_smooth_in_y(net):
    phi = net.phi()
    # no (-1)^j mode: second differences along y are O(eps^2)
    assert np.abs(np.diff(phi[0], 2)).max() < 10 * net.eps_x**2


def test_all_edges_have_length_eps_l(net):
    F, e = net.surface(), net.eps_x
    ell = 1 / (1 + e**2 / 4)
    for axis in (0, 1):
        length = np.linalg.norm(np.diff(F, axis=axis), axis=-1)
        np.testing.assert_allclose(length, e * ell, rtol=1e-12)


@pytest.mark.parametrize("lam", [0.4, 1.7])
def test_edge_lengths_along_the_associated_family(net, lam):
    F, e = net.surface(lam), net.eps_x
    lx = np.linalg.norm(np.diff(F, axis=0), axis=-1)
    ly = np.linalg.norm(np.diff(F, axis=1), axis=-1)
    np.testing.assert_allclose(lx, e * lam / (1 + e**2 * lam**2 / 4), rtol=1e-12)
    np.testing.assert_allclose(ly, e / lam / (1 + e**2 / lam**2 / 4), rtol=1e-12)


def test_vertex_stars_are_planar(net):
    F = net.surface(1.3)
    c = F[1:-1, 1:-1]
    right, up = F[2:, 1:-1] - c, F[1:-1, 2:] - c
    left, down = F[:-2, 1:-1] - c, F[1:-1, :-2] - c
    cross = np.cross(right, up)
    sine = (
        np.linalg.norm(cross, axis=-1)
        / np.linalg.norm(right, axis=-1)
        / np.linalg.norm(up, axis=-1)
    )
    ok = sine > 0.05  # where right and up are not (nearly) parallel the plane is defined
    assert ok.mean() > 0.8
    normal = cross[ok] / np.linalg.norm(cross[ok], axis=-1, keepdims=True)
    for v in (left[ok], down[ok]):
        off = np.abs(np.sum(normal * v, -1)) / np.linalg.norm(v, axis=-1)
        assert off.max() < 1e-11
    # a generic second-neighbour point is off that plane: the test can see non-planarity
    far = (F[2:, 2:] - c)[ok]
    assert np.median(np.abs(np.sum(normal * far, -1)) / np.linalg.norm(far, axis=-1)) > 1e-3


def angle(u, v):
    cos = np.sum(u * v, -1) / np.linalg.norm(u, axis=-1) / np.linalg.norm(v, axis=-1)
    return np.arccos(np.clip(cos, -1, 1))


def test_edge_angles_are_those_of_the_paper(net):
    F, phi = net.surface(), net.phi()
    c = F[1:-1, 1:-1]
    right, up = F[2:, 1:-1] - c, F[1:-1, 2:] - c
    left, down = F[:-2, 1:-1] - c, F[1:-1, :-2] - c
    p = lambda di, dj: phi[1 + di : phi.shape[0] - 1 + di, 1 + dj : phi.shape[1] - 1 + dj]  # noqa: E731
    wrap = lambda t: np.arccos(np.cos(t))  # noqa: E731  angles mod 2 pi into [0, pi]
    np.testing.assert_allclose(angle(right, up), wrap((p(1, 0) + p(0, 1)) / 2), atol=1e-10)
    np.testing.assert_allclose(angle(up, left), wrap(np.pi - (p(0, 1) + p(-1, 0)) / 2), atol=1e-10)
    np.testing.assert_allclose(angle(left, down), wrap((p(-1, 0) + p(0, -1)) / 2), atol=1e-10)
    np.testing.assert_allclose(
        angle(down, right), wrap(np.pi - (p(0, -1) + p(1, 0)) / 2), atol=1e-10
    )


def test_base_point_and_layout(net):
    F, e = net.surface(), net.eps_x
    assert F.shape == (49, 49, 3) and F.dtype == np.float64
    assert np.abs(F[0, 0]).max() == 0
    # with Psi(0, 0) = 1 the first x-edge points along (cos(eps a/2), sin(eps a/2), 0) and
    # the first y-edge along (cos b, -sin b, 0): entry [i, j] is the point (i eps, j eps)
    ex = F[1, 0] / np.linalg.norm(F[1, 0])
    ey = F[0, 1] / np.linalg.norm(F[0, 1])
    a, b = net.a_row[0], net.b_col[0]
    np.testing.assert_allclose(ex, [np.cos(e * a / 2), np.sin(e * a / 2), 0], atol=1e-14)
    np.testing.assert_allclose(ey, [np.cos(b), -np.sin(b), 0], atol=1e-14)


def test_streamed_rows_equal_the_whole_net():
    chain = [(1.3, 0.4), (0.8, 2.0)]
    whole = solve_net(A0, B0, 2.0, 40, backlund=chain).surface(0.7)
    bands = list(iter_surface_rows(A0, B0, 2.0, 40, backlund=chain, lam=0.7, band=7))
    assert [j0 for j0, _ in bands] == list(range(0, 40, 7))
    np.testing.assert_array_equal(np.concatenate([F for _, F in bands], axis=1), whole)


def test_real_fields_match_the_complex_ones(net):
    a, b = net.a(), net.b()
    np.testing.assert_allclose(np.exp(0.5j * net.eps_x * a), net.A, atol=1e-12)
    np.testing.assert_allclose(np.exp(1j * b), net.B, atol=1e-12)
    np.testing.assert_allclose(b[1:] - b[:-1], net.eps_x * (a[:, 1:] + a[:, :-1]) / 2, atol=1e-12)
