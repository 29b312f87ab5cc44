"""The teaching instruments: Gauss map, vertex inspector, singular set, Bianchi cube.

The frame normal is computed here by an independent numpy walk of the frame
(discrU, discrV, DBack as full 2x2 matrices), not by the kernels.
"""

import math

import numpy as np
import pytest

from kviewer.core import get_preset, solve_net, solve_smooth
from kviewer.core.consistency import (
    CUBE_EDGES,
    CUBE_FACES,
    CUBE_NAMES,
    baecklund_cube,
    bianchi_quadrilateral,
)
from kviewer.core.instruments import (
    frame_normals,
    gauss_map,
    singular_set,
    singular_squares,
    square_residuals,
    star_normals,
    surface_curve,
    vertex_star,
    zero_contours,
)

A0, B0 = "0.5 + 0.4*sin(1.3*x)", "1.1 + 0.3*cos(2*x)"
CHAIN = [(0.8, 0.3), (1.7, -1.0)]


def lax(A, B, eps_x, eps_y, lam):
    """discrU and discrV as full 2x2 matrices, from exp(i eps a/2) and exp(i b)."""
    cu = (1 + eps_x**2 * lam**2 / 4) ** -0.5
    cv = (1 + eps_y**2 / lam**2 / 4) ** -0.5
    U = np.empty(A.shape + (2, 2), complex)
    U[..., 0, 0], U[..., 1, 1] = A, A.conj()
    U[..., 0, 1] = U[..., 1, 0] = -0.5j * eps_x * lam
    V = np.empty(B.shape + (2, 2), complex)
    V[..., 0, 0] = V[..., 1, 1] = 1
    V[..., 0, 1], V[..., 1, 0] = 0.5j * eps_y / lam * B, 0.5j * eps_y / lam * B.conj()
    return cu * U, cv * V


def frame_walk(net, lam, stage):
    """Psi on every vertex: Psi = 1 at the origin's vertex (i0, j0), Psi(i + 1, j) =
    U Psi(i, j) along the x-axis row, Psi(i, j + 1) = V Psi(i, j) up and down every column
    (inverses U^H, V^H backwards), then the Baecklund matrices W (DBack) of the stages."""
    g = net.grid
    U, V = lax(net.A, net.B, g.eps_x, g.eps_y, lam)
    H = lambda M: np.swapaxes(M.conj(), -1, -2)  # noqa: E731  (SU(2): the inverse)
    nx, ny = net.A.shape[0], net.B.shape[1]
    Psi = np.empty((nx + 1, ny + 1, 2, 2), complex)
    Psi[g.i0, g.j0] = np.eye(2)
    for i in range(g.i0, nx):
        Psi[i + 1, g.j0] = U[i, g.j0] @ Psi[i, g.j0]
    for i in range(g.i0 - 1, -1, -1):
        Psi[i, g.j0] = H(U[i, g.j0]) @ Psi[i + 1, g.j0]
    for j in range(g.j0, ny):
        Psi[:, j + 1] = V[:, j] @ Psi[:, j]
    for j in range(g.j0 - 1, -1, -1):
        Psi[:, j] = H(V[:, j]) @ Psi[:, j + 1]
    for k in range(stage):
        alpha, T = net.chain[k][0], net.T[k]
        W = np.empty(T.shape + (2, 2), complex)
        W[..., 0, 0], W[..., 1, 1] = alpha * T, alpha * T.conj()
        W[..., 0, 1] = W[..., 1, 0] = -1j * lam
        Psi = (W / math.hypot(alpha, lam)) @ Psi
    return Psi


def su2_normal(Psi):
    """Psi^-1 (-i sigma_3) Psi as a vector, with X = -i (x . sigma) (the Sym formula's)."""
    M = np.swapaxes(Psi.conj(), -1, -2) @ np.diag([-1j, 1j]) @ Psi
    # X = -i [[x3, x1 - i x2], [x1 + i x2, -x3]]
    return np.stack([-M[..., 1, 0].imag, M[..., 1, 0].real, -M[..., 0, 0].imag], axis=-1)


def star_edges(F):
    """The four edges (+x, +y, -x, -y) of the interior vertex stars: (4, nx-1, ny-1, 3)."""
    c = F[1:-1, 1:-1]
    return np.stack([F[2:, 1:-1] - c, F[1:-1, 2:] - c, F[:-2, 1:-1] - c, F[1:-1, :-2] - c])


# --- Gauss map ------------------------------------------------------------------------


@pytest.fixture(scope="module")
def net():
    return solve_net(A0, B0, 3.0, 32, backlund=CHAIN)


def test_gauss_map_is_unit(net):
    G = gauss_map(A0, B0, 3.0, 32, backlund=CHAIN, lam=0.7)
    S = gauss_map(A0, B0, 3.0, 32, backlund=CHAIN, lam=0.7, smooth=True)
    assert G.shape == S.shape == (33, 33, 3)
    assert np.abs(np.linalg.norm(G, axis=-1) - 1).max() < 1e-14
    assert np.abs(np.linalg.norm(S, axis=-1) - 1).max() < 1e-14


@pytest.mark.parametrize("stage", [0, 1, 2])
@pytest.mark.parametrize("lam", [0.6, 1.0, 1.9])
def test_star_normal_is_orthogonal_to_the_star_which_is_planar(net, stage, lam):
    F, phi = net.surface(lam, stage), net.phi(stage)
    N = star_normals(F, phi)
    e = star_edges(F)
    cos = np.abs(np.einsum("kijc,ijc->kij", e, N[1:-1, 1:-1])) / np.linalg.norm(e, axis=-1)
    assert cos.max() < 1e-12
    # boundary stars: their three (or two) edges
    for sl, nb in (((0, slice(None)), (1, slice(None))), ((slice(None), -1), (slice(None), -2))):
        d = F[nb] - F[sl]
        assert (np.abs((d * N[sl]).sum(-1)) / np.linalg.norm(d, axis=-1)).max() < 1e-12
    # planarity measured without N: the smallest singular value of the centred 5 points
    pts = np.concatenate([F[1:-1, 1:-1][None], F[1:-1, 1:-1][None] + e])
    pts = np.moveaxis(pts, 0, 2) - pts.mean(axis=0)[:, :, None]
    sv = np.linalg.svd(pts, compute_uv=False)
    assert (sv[..., 2] / sv[..., 0]).max() < 1e-12
    assert (sv[..., 1] / sv[..., 0]).min() > 1e-3  # a genuine plane, not a line


@pytest.mark.parametrize("scale", [1e-300, 1e250])
def test_a_stars_normal_does_not_depend_on_its_size(net, scale):
    """Before: on a net of size 1e-300 (a session with r = 1e-300) the products of the
    edges underflowed to 0 and every normal was NaN."""
    F, phi = net.surface(), net.phi(2)
    with np.errstate(all="raise"):
        N = star_normals(scale * F, phi)
    np.testing.assert_allclose(N, star_normals(F, phi), atol=1e-14)


def test_a_non_k_net_is_not_planar_and_its_normal_is_not_orthogonal(net):
    F, phi = net.surface(), net.phi(2)
    rng = np.random.default_rng(1)
    F = F + 1e-3 * net.eps_x * rng.standard_normal(F.shape)
    N = star_normals(F, phi)
    e = star_edges(F)
    cos = np.abs(np.einsum("kijc,ijc->kij", e, N[1:-1, 1:-1])) / np.linalg.norm(e, axis=-1)
    assert cos.max() > 1e-4


@pytest.mark.parametrize(
    "box, n, lam, stage",
    [
        (3.0, 16, 1.0, 0),
        (3.0, 16, 0.6, 2),
        (((-1.0, 2.0), (-1.5, 1.0)), (12, 20), 1.4, 1),  # around the origin, eps_x != eps_y
    ],
)
def test_gauss_map_is_the_frame_normal(box, n, lam, stage):
    """Convention: N = Psi^-1 (-i sigma_3) Psi, read in R^3 as the Sym formula reads F."""
    chain = CHAIN[:stage]
    net = solve_net(A0, B0, box, n, backlund=chain)
    N = su2_normal(frame_walk(net, lam, stage))
    assert np.abs(np.linalg.norm(N, axis=-1) - 1).max() < 1e-12
    G = gauss_map(A0, B0, box, n, lam=lam, backlund=chain)
    assert np.abs(G - N).max() < 1e-11
    if stage == 0:
        g = net.grid
        assert np.allclose(G[g.i0, g.j0], [0, 0, 1], atol=1e-14)  # Psi = 1: N = e3
    # the kernels' storage (first column p, q) gives the same vector
    Psi = frame_walk(net, lam, stage)
    assert np.abs(frame_normals(Psi[..., :, 0]) - N).max() < 1e-12
    # and the opposite orientation, or another identification, would fail
    assert np.abs(G + N).max() > 1.9


def test_smooth_normal_convention_fx_cross_fy_is_minus_sin_phi_n():
    """F_x x F_y = -sin(phi) N: phi turns clockwise about N (lambda = 1)."""
    r, n = 2.5, 200
    sol = solve_smooth(A0, B0, r)
    F = sol.surface(n)
    phi = sol.on_grid(sol.b[0], n)
    N = gauss_map(A0, B0, r, n, smooth=True)
    h = r / n
    Fx = (F[2:, 1:-1] - F[:-2, 1:-1]) / (2 * h)
    Fy = (F[1:-1, 2:] - F[1:-1, :-2]) / (2 * h)
    lhs = np.cross(Fx, Fy)
    rhs = -np.sin(phi[1:-1, 1:-1])[..., None] * N[1:-1, 1:-1]
    assert np.abs(lhs - rhs).max() < 1e-3
    assert np.abs(lhs + rhs).max() > 0.5  # the sign matters: sin phi is not small here


@pytest.mark.parametrize("sampling, slope", [("midpoint", 2.0), ("vertex", 1.0)])
def test_discrete_gauss_map_converges_to_the_smooth_one(sampling, slope):
    pr = get_preset("generic")
    ns = np.array([16, 32, 64, 128])
    err = []
    for n in ns:
        G = gauss_map(pr.a0, pr.b0, pr.r, n, backlund=pr.chain, sampling=sampling)
        S = gauss_map(pr.a0, pr.b0, pr.r, n, backlund=pr.chain, smooth=True)
        err.append(np.linalg.norm(G - S, axis=-1).max())
    fit = -np.polyfit(np.log(ns), np.log(err), 1)[0]
    assert abs(fit - slope) < 0.1, (err, fit)
    assert err[-1] < 0.05


def test_gauss_map_does_not_flip_across_the_singular_curves():
    """The two-soliton folds (sin phi changes sign); the Gauss map stays continuous."""
    pr = get_preset("two-soliton")
    net = solve_net(pr.a0, pr.b0, pr.r, 128, backlund=pr.chain)
    assert singular_squares(net.phi(net.stages - 1)).sum() > 100
    G = gauss_map(pr.a0, pr.b0, pr.r, 128, backlund=pr.chain)
    step = max(np.linalg.norm(np.diff(G, axis=a), axis=-1).max() for a in (0, 1))
    assert step < 0.2


def test_a_star_on_a_line_has_no_normal():
    G = gauss_map(0.0, 0.0, 2.0, 8)  # the vacuum: the seed net is a straight line
    assert np.isnan(G).all()


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(n=0), "n must be at least 1"),
        (dict(n=2.5), "n must be an integer"),
        (dict(r=-1.0), "r must be positive"),
        (dict(lam=0.0), "lambda must be positive"),
        (dict(sampling="edge"), "sampling must be one of"),
        (dict(sampling="edge", smooth=True), "sampling must be one of"),
        (dict(backlund=[(1.0,)]), "must be a pair"),
        (dict(backlund=[(-1.0, 0.0)]), "must be positive"),
        (dict(smooth="yes"), "smooth must be True or False"),
        (dict(n=1, r=3.0), "must be below 2"),
    ],
)
def test_gauss_map_refuses_bad_arguments(kwargs, match):
    args = dict(r=3.0, n=16) | kwargs
    r, n = args.pop("r"), args.pop("n")
    with pytest.raises(ValueError, match=match):
        gauss_map(A0, B0, r, n, **args)


# --- vertex inspector -----------------------------------------------------------------


@pytest.mark.parametrize("lam, stage", [(1.0, 0), (0.7, 2)])
def test_vertex_star_numbers(net, lam, stage):
    F, phi = net.surface(lam, stage), net.phi(stage)
    e = net.eps_x
    vs = vertex_star(F, phi, 10, 21, net=net, lam=lam, stage=stage)
    assert vs.phi == phi[10, 21]
    assert np.array_equal(vs.point, F[10, 21])
    assert np.array_equal(vs.edges[0], F[11, 21] - F[10, 21])
    assert np.array_equal(vs.edges[3], F[10, 20] - F[10, 21])
    # discrU, discrV: all x-edges have one length, all y-edges another
    lx = e * lam / (1 + e**2 * lam**2 / 4)
    ly = (e / lam) / (1 + e**2 / (4 * lam**2))
    assert np.allclose(vs.lengths, [lx, ly, lx, ly], rtol=1e-12, atol=0)
    # the paper's angles from phi (after discrSym)
    assert np.allclose(vs.angles, vs.angles_phi, atol=1e-12)
    assert vs.planarity < 1e-12
    assert np.allclose(vs.normal, star_normals(F, phi)[10, 21], atol=1e-15)
    assert [(s.i, s.j) for s in vs.squares] == [(9, 20), (9, 21), (10, 20), (10, 21)]
    for s in vs.squares:
        assert s.hirota < 1e-14 and s.hirota_b < 1e-13 and s.zero_curvature < 1e-14


def test_vertex_star_on_the_boundary(net):
    F, phi = net.surface(), net.phi(2)
    nx, ny = F.shape[0] - 1, F.shape[1] - 1
    corner = vertex_star(F, phi, nx, 0, net=net)
    assert corner.edges[0] is None and corner.edges[3] is None
    assert corner.lengths[1] is not None and corner.lengths[2] is not None
    assert corner.angles == (None, corner.angles[1], None, None)
    assert [(s.i, s.j) for s in corner.squares] == [(nx - 1, 0)]
    side = vertex_star(F, phi, 5, ny)
    assert side.edges[1] is None and side.squares == ()
    assert sum(a is not None for a in side.angles) == 2
    assert np.allclose(side.normal, star_normals(F, phi)[5, ny])


def test_vertex_star_sees_a_broken_square(net):
    broken = solve_net(A0, B0, 3.0, 32, backlund=CHAIN)
    broken.A[7, 12] *= np.exp(1e-5j)  # one horizontal edge off Hirota's equation
    F, phi = broken.surface(1.0, 0), broken.phi(0)
    vs = vertex_star(F, phi, 7, 12, net=broken, stage=0)
    bad = {(s.i, s.j): s for s in vs.squares}
    for key in [(7, 11), (7, 12)]:  # the two squares that share the edge
        assert bad[key].hirota > 1e-8 and bad[key].zero_curvature > 1e-8
    assert bad[(6, 11)].hirota < 1e-14


def test_square_residuals_of_every_stage(net):
    for stage in range(net.stages):
        res = square_residuals(net, lam=1.3, stage=stage)
        assert res.hirota.shape == (32, 32)
        assert res.hirota.max() < 1e-14
        assert res.hirota_b.max() < 1e-12
        assert res.zero_curvature.max() < 1e-13
    block = square_residuals(net, squares=(3, 5, 10, 13))
    assert block.hirota.shape == (2, 3) and (block.i0, block.j0) == (3, 10)


def test_square_residuals_of_a_box_around_the_origin():
    net = solve_net(A0, B0, ((-1.0, 2.0), (-1.5, 1.0)), (12, 20), backlund=CHAIN[:1])
    res = square_residuals(net, lam=0.8)
    assert res.hirota.shape == (12, 20)
    assert max(res.hirota.max(), res.zero_curvature.max()) < 1e-13


@pytest.mark.parametrize(
    "args, match",
    [
        ((-1, 3), "outside the net"),
        ((33, 3), "outside the net"),
        ((3, 1.5), "j must be an integer"),
        (("a", 3), "i must be an integer"),
    ],
)
def test_vertex_star_refuses_bad_vertices(net, args, match):
    F, phi = net.surface(), net.phi(2)
    with pytest.raises(ValueError, match=match):
        vertex_star(F, phi, *args)


def test_vertex_star_refuses_mismatched_arrays(net):
    F, phi = net.surface(), net.phi(2)
    with pytest.raises(ValueError, match="phi"):
        vertex_star(F, phi[:-1], 1, 1)
    with pytest.raises(ValueError, match="squares"):
        vertex_star(F[:-1], phi[:-1], 1, 1, net=net)
    with pytest.raises(ValueError, match="stage 5 is out of range"):
        vertex_star(F, phi, 1, 1, net=net, stage=5)
    with pytest.raises(ValueError, match="squares"):
        square_residuals(net, squares=(0, 40, 0, 1))


# --- singular set ---------------------------------------------------------------------


def test_zero_contours_of_a_circle():
    x = np.linspace(-1, 1, 81)
    X, Y = np.meshgrid(x, x, indexing="ij")
    curves = zero_contours(X**2 + Y**2 - 0.5, x, x)
    assert len(curves) == 1
    c = curves[0]
    assert np.array_equal(c[0], c[-1]) and len(c) > 50  # closed
    assert np.abs(np.hypot(c[:, 0], c[:, 1]) - np.sqrt(0.5)).max() < 1e-3
    assert zero_contours(X**2 + Y**2 + 1, x, x) == []


def test_zero_contours_of_a_saddle_and_of_lines():
    x = np.linspace(-1, 1, 41)
    X, Y = np.meshgrid(x, x, indexing="ij")
    curves = zero_contours((X - 0.013) * (Y + 0.021), x, x)  # two lines crossing
    # the saddle cell joins the four half-lines in two pairs: two curves, each from the
    # boundary to the boundary, turning at the saddle
    assert len(curves) == 2
    pts = np.concatenate(curves)
    # v is linear along every grid edge, so each point lies exactly on one of the lines
    assert np.minimum(np.abs(pts[:, 0] - 0.013), np.abs(pts[:, 1] + 0.021)).max() < 1e-12
    ends = np.concatenate([c[[0, -1]] for c in curves])
    assert np.isclose(np.abs(ends), 1).any(axis=1).all()
    assert len(pts) == 2 * 41  # each line crosses every grid line across it once


def test_zero_contours_skip_nan_and_refuse_bad_grids():
    x = np.linspace(0, 1, 11)
    v = x[:, None] - 0.55 + 0 * x[None, :]
    v[:, 5] = np.nan
    curves = zero_contours(v, x, x)
    assert len(curves) == 2 and all(np.allclose(c[:, 0], 0.55) for c in curves)
    with pytest.raises(ValueError, match="increasing"):
        zero_contours(v, x[::-1], x)
    with pytest.raises(ValueError, match="coordinates"):
        zero_contours(v, x[:-1], x)


def test_surface_curve_is_exact_on_a_bilinear_map():
    x, y = np.linspace(0, 2, 9), np.linspace(-1, 1, 5)
    X, Y = np.meshgrid(x, y, indexing="ij")
    F = np.stack([X + 2 * Y, X * Y, 3 - Y], axis=-1)
    P = np.array([[0.3, -0.7], [2.0, 1.0], [1.11, 0.05]])
    Q = surface_curve(F, x, y, P)
    assert np.allclose(Q, np.stack([P[:, 0] + 2 * P[:, 1], P[:, 0] * P[:, 1], 3 - P[:, 1]], -1))
    with pytest.raises(ValueError, match="inside the grid"):
        surface_curve(F, x, y, [[2.5, 0.0]])


def test_singular_squares_mark_a_sign_change():
    phi = np.zeros((3, 4)) + 1.0
    phi[2, 3] = -1.0
    s = singular_squares(phi)
    assert s.shape == (2, 3) and s.sum() == 1 and s[1, 2]
    assert not singular_squares(np.full((3, 4), 1.0)).any()
    phi[0, 0] = 0.0  # sin phi = 0 at a corner counts
    assert singular_squares(phi)[0, 0]


@pytest.mark.parametrize("smooth", [False, True])
def test_the_rim_of_the_pseudosphere(smooth):
    """phi = 4 arctan exp(x + y + c) folds on the line x + y = -c; on the surface that is
    the rim of the pseudosphere, a circle of radius 1 at height -c on its axis."""
    c = -2.01  # the line x + y = 2.01 misses the vertices
    ss = singular_set(0.0, 0.0, 4.0, 128, backlund=[(1.0, 2 * np.arctan(np.exp(c)))], smooth=smooth)
    assert len(ss.curves) == 1
    p, img = ss.curves[0], ss.images[0]
    assert np.abs(p.sum(axis=1) + c).max() < 2e-3
    assert np.ptp(p[:, 0]) > 2.0  # from (0, 2.01) to (2.01, 0)
    assert np.abs(img[:, 0] + c).max() < 2e-3
    assert np.abs(np.hypot(img[:, 1], img[:, 2]) - 1).max() < 2e-3
    # the marked squares are those the line crosses
    X, Y = np.meshgrid(ss.x, ss.y, indexing="ij")
    u = X + Y + c
    corners = np.stack([u[:-1, :-1], u[1:, :-1], u[1:, 1:], u[:-1, 1:]])
    crossed = (corners.min(axis=0) < 0) & (corners.max(axis=0) > 0)
    assert (ss.squares != crossed).sum() <= 4


# --- Bianchi quadrilateral and consistency cube ---------------------------------------


@pytest.mark.parametrize("lam", [1.0, 0.8])
def test_bianchi_quadrilateral_closes(lam):
    q = bianchi_quadrilateral(A0, B0, 3.0, 32, (0.6, 0.5), (1.5, -0.7), lam=lam)
    assert q.closing < 1e-12
    cube = q.cube(10, 20)
    assert cube.closing < 1e-13
    assert cube.points.shape == (8, 3)
    assert np.array_equal(cube.points[3], q.F12[10, 20])
    assert np.array_equal(cube.points[4], q.F[11, 20])
    for d, alpha in ((cube.d1, 0.6), (cube.d2, 1.5)):  # DBack: constant distances
        assert np.abs(d - 2 * lam * alpha / (alpha**2 + lam**2)).max() < 1e-12


def test_a_wrong_theta12_leaves_the_quadrilateral_open():
    good = bianchi_quadrilateral(A0, B0, 3.0, 32, (0.6, 0.5), (1.5, -0.7))
    bad = bianchi_quadrilateral(
        A0, B0, 3.0, 32, (0.6, 0.5), (1.5, -0.7), theta12=good.theta12 + 0.1
    )
    assert bad.closing > 1e-2
    assert bad.cube(0, 0).closing > 1e-3
    assert good.cube(0, 0).closing < 1e-14


def test_bianchi_on_a_transformed_seed_and_along_y():
    q = bianchi_quadrilateral(A0, B0, 3.0, 16, (0.6, 0.5), (1.5, -0.7), backlund=CHAIN[:1])
    seed = solve_net(A0, B0, 3.0, 16, backlund=CHAIN[:1]).surface()
    assert np.abs(q.F - seed).max() < 1e-14
    assert q.closing < 1e-11  # |F| ~ 3 after three steps
    assert q.cube(3, 15, "y").closing < 1e-12


@pytest.mark.parametrize(
    "call, match",
    [
        (lambda: bianchi_quadrilateral(A0, B0, 3.0, 16, (0.6, 0.5), (0.6, 0.5)), "degenerate"),
        (lambda: bianchi_quadrilateral(A0, B0, 3.0, 16, (0.6,), (1.5, 0.0)), "step1"),
        (lambda: bianchi_quadrilateral(A0, B0, 3.0, 16, (0.6, 0.5), (-1, 0.0)), "step2"),
        (
            lambda: bianchi_quadrilateral(A0, B0, 3.0, 16, (0.6, 0.5), (1, 0), theta12=np.inf),
            "theta12 must be finite",
        ),
    ],
)
def test_bianchi_refuses_bad_arguments(call, match):
    with pytest.raises(ValueError, match=match):
        call()


def test_cube_refuses_bad_vertices():
    q = bianchi_quadrilateral(A0, B0, 3.0, 8, (0.6, 0.5), (1.5, -0.7))
    with pytest.raises(ValueError, match="neighbour"):
        q.cube(8, 0)
    with pytest.raises(ValueError, match="neighbour"):
        q.cube(0, 8, "y")
    with pytest.raises(ValueError, match="direction"):
        q.cube(0, 0, "z")


# --- the cube of three Baecklund directions ---------------------------------------------

STEPS3 = ((0.6, 0.5), (1.5, -0.7), (2.4, 2.0))


@pytest.mark.parametrize("lam", [1.0, 0.8])
def test_the_baecklund_cube_closes_by_all_three_routes(lam):
    """3D consistency: F123 from the faces at F1, F2 and F3 (chains 1-2-3, 2-3-1, 3-1-2,
    three nets solved on their own) is one point, at the vertex and over the net."""
    c = baecklund_cube(A0, B0, 3.0, 32, STEPS3, vertex=(10, 20), lam=lam)
    assert (c.i, c.j) == (10, 20)
    assert c.routes.shape == (3, 3)
    spread = max(np.linalg.norm(c.routes[p] - c.routes[q]) for p, q in ((0, 1), (0, 2), (1, 2)))
    assert c.closing == pytest.approx(spread) and c.closing < 1e-12
    assert c.closing_net < 1e-12
    assert np.linalg.norm(c.routes[0] - c.routes[1]) > 0  # three computations, not one


def test_the_cubes_faces_are_the_bianchi_quadrilaterals_of_its_steps():
    """Each face at F is the Bianchi quadrilateral of two of the steps, computed on its
    own; every edge of direction k has DBack's length 2 lam alpha_k / (alpha_k^2 + lam^2)."""
    lam = 0.9
    c = baecklund_cube(A0, B0, 3.0, 32, STEPS3, vertex=(7, 25), lam=lam)
    for p, q in ((1, 2), (1, 3), (2, 3)):
        quad = bianchi_quadrilateral(A0, B0, 3.0, 32, STEPS3[p - 1], STEPS3[q - 1], lam=lam)
        np.testing.assert_allclose(c.points[f"F{p}"], quad.F1[7, 25], atol=1e-13)
        np.testing.assert_allclose(c.points[f"F{q}"], quad.F2[7, 25], atol=1e-13)
        np.testing.assert_allclose(c.points[f"F{p}{q}"], quad.F12[7, 25], atol=1e-12)
    assert len(CUBE_EDGES) == 12 and len(CUBE_FACES) == 6
    for a, b, d in CUBE_EDGES:
        alpha = STEPS3[d - 1][0]
        assert np.linalg.norm(c.edge(a, b)) == pytest.approx(
            2 * lam * alpha / (alpha**2 + lam**2), abs=1e-12
        )
    assert c.edge_error < 1e-12
    joined = {frozenset((a, b)) for a, b, _ in CUBE_EDGES}
    for face in CUBE_FACES:  # a face spans two directions, its sides are edges
        sets = [set(corner[1:]) for corner in face]
        assert len(set.union(*sets) - set.intersection(*sets)) == 2
        assert all(frozenset((face[k], face[k - 1])) in joined for k in range(4))


def test_the_three_transforms_lie_in_the_tangent_plane_of_the_seed():
    """F1 - F, F2 - F, F3 - F are orthogonal to the normal of F's vertex star."""
    c = baecklund_cube(A0, B0, 3.0, 32, STEPS3, vertex=(12, 9))
    net = solve_net(A0, B0, 3.0, 32)
    N = star_normals(net.surface(1.0), net.phi(0))[12, 9]
    for k in "123":
        e = c.edge("F", f"F{k}")
        assert abs(e @ N) < 1e-12 * np.linalg.norm(e)


def test_a_cube_with_a_wrong_last_angle_does_not_close():
    """The closing is not automatic: a third step off by 0.1 in theta(0, 0) misses F123."""
    from kviewer.core.backlund import bianchi_theta0

    (a1, t1), (a2, t2), (a3, t3) = STEPS3
    t12 = bianchi_theta0(a1, t1, a2, t2)[0]
    t13 = bianchi_theta0(a1, t1, a3, t3)[0]
    t123 = bianchi_theta0(a2, t12, a3, t13)[0]
    c = baecklund_cube(A0, B0, 3.0, 32, STEPS3, vertex=(10, 20))
    for dt, close in ((0.0, True), (0.1, False)):
        chain = [(a1, t1), (a2, t12), (a3, t123 + dt)]
        F123 = solve_net(A0, B0, 3.0, 32, backlund=chain).surfaces(1.0, [3])[0, 10, 20]
        assert (np.linalg.norm(F123 - c.points["F123"]) < 1e-12) == close


def test_the_default_vertex_is_one_of_the_net_and_bad_requests_say_why():
    c = baecklund_cube(A0, B0, 3.0, 32, STEPS3)
    assert 0 <= c.i <= 32 and 0 <= c.j <= 32 and set(c.points) == set(CUBE_NAMES)
    with pytest.raises(ValueError, match="three steps"):
        baecklund_cube(A0, B0, 3.0, 32, STEPS3[:2])
    with pytest.raises(ValueError, match=r"outside the net 0..32 x 0..32"):
        baecklund_cube(A0, B0, 3.0, 32, STEPS3, vertex=(33, 0))
    with pytest.raises(ValueError, match="alpha"):
        baecklund_cube(A0, B0, 3.0, 32, ((0.6, 0.5), (-1.0, 0.0), (2.0, 1.0)))
