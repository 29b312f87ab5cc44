"""The smooth reference on a box [x0, x1] x [y0, y1] around the origin: the symmetries of
sine-Gordon, the closed-form 1-soliton, rectangular lattices, bad boxes, the full Amsler
surface.

The symmetries used (phi_xy = sin phi; a = phi_x, b = phi as in the solver): if phi is a
solution, so are pi - phi(-x, y), phi(-x, -y), pi - phi(x, -y), -phi(-x, -y) and
pi + phi(x, -y) (psi_xy = +-phi_xy and sin psi = +-sin phi with the same sign). Their
surfaces are F(-x, y), F(-x, -y), F(x, -y) moved by a rotation, never a mirror: the first
fundamental form dx^2 + 2 cos(psi) dx dy + dy^2 matches, and det(F_x, F_y, F_xy), which is
c sin(phi)^2 with c fixed by the Sym formula, is unchanged by x -> -x or y -> -y. Swapping
x and y changes its sign: that is a mirror (the Amsler test below).
"""

import numpy as np
import pytest

from kviewer.core import Spline, bianchi_theta0, solve_smooth
from kviewer.core.presets import one_soliton_data, two_soliton_data
from kviewer.core.smooth import estimate_smooth

from .closed_forms import kabsch_distance, vacuum_soliton

BOX = ((-2.0, 1.5), (-1.0, 2.0))
N = (14, 12)  # eps_x = eps_y = 0.25, origin vertex (8, 4)
KX = (-2.0, -1.2, -0.5, 0.3, 0.9, 1.5)
KA = (0.4, -0.3, 0.8, 0.5, -0.2, 0.6)
KY = (-1.0, -0.4, 0.5, 1.1, 2.0)
KB = (0.9, 1.4, 0.7, 1.2, 0.8)


def spline(x, y, sx=1.0, sy=1.0, shift=0.0):
    """The spline through the knots of shift + sy f(sx t), for sx, sy = +-1."""
    x, y = sx * np.asarray(x), shift + sy * np.asarray(y)
    order = np.argsort(x)
    return Spline(tuple(x[order]), tuple(y[order]))


def orthogonal_fit(P, Q):
    """The orthogonal R (proper or not) that best maps P to Q (both (..., 3), no
    translation: both are 0 at the origin's vertex): (max |P R^T - Q|, det R)."""
    P, Q = P.reshape(-1, 3), Q.reshape(-1, 3)
    U, _, Vt = np.linalg.svd(P.T @ Q)
    R = Vt.T @ U.T
    return float(np.abs(P @ R.T - Q).max()), float(np.linalg.det(R))


def nodes(sol):
    return np.meshgrid(sol.x.flat, sol.y.flat, indexing="ij")


@pytest.fixture(scope="module")
def seed():
    return solve_smooth(spline(KX, KA), spline(KY, KB), BOX)


def flipped(box, fx, fy):
    (x0, x1), (y0, y1) = box
    return ((-x1, -x0) if fx else (x0, x1)), ((-y1, -y0) if fy else (y0, y1))


# (name, a0 as (sx, sy), b0 as (sy, sign, shift), flip x, flip y, a sign, b sign, b shift)
SYMMETRIES = [
    ("pi - phi(-x, y)", (-1, 1), (1, -1, np.pi), True, False, 1, -1, np.pi),
    ("phi(-x, -y)", (-1, -1), (-1, 1, 0.0), True, True, -1, 1, 0.0),
    ("pi - phi(x, -y)", (1, -1), (-1, -1, np.pi), False, True, -1, -1, np.pi),
    ("-phi(-x, -y)", (-1, 1), (-1, -1, 0.0), True, True, 1, -1, 0.0),
    ("pi + phi(x, -y)", (1, 1), (-1, 1, np.pi), False, True, 1, 1, np.pi),
]


@pytest.mark.parametrize("sym", SYMMETRIES, ids=[s[0] for s in SYMMETRIES])
def test_symmetries_of_sine_gordon_hold_on_the_box(seed, sym):
    _, (ax, ay), (by, bs, bshift), fx, fy, sa, sb, shift = sym
    a0 = spline(KX, KA, ax, ay)
    b0 = spline(KY, KB, by, bs, bshift)
    sol = solve_smooth(a0, b0, flipped(BOX, fx, fy))
    sl = (slice(None, None, -1 if fx else 1), slice(None, None, -1 if fy else 1))
    # vertex (i, j) of the mirrored lattice is vertex (nx - i, j) (or (i, ny - j)) here
    a, b = seed.on_grid(seed.a[0], N)[sl], seed.on_grid(seed.b[0], N)[sl]
    np.testing.assert_allclose(sol.on_grid(sol.a[0], N), sa * a, atol=1e-10)
    np.testing.assert_allclose(sol.on_grid(sol.b[0], N), shift + sb * b, atol=1e-10)
    # the surfaces: congruent by a rotation about the origin's point
    dist, det = orthogonal_fit(seed.surface(N)[sl], sol.surface(N))
    assert dist < 1e-10 and det == pytest.approx(1.0)


def test_each_quadrant_is_the_goursat_solution_of_its_own_box(seed):
    # the Goursat problem is solved on each quadrant by its data alone (uniqueness), so a
    # box's solution restricted to a quadrant is that quadrant's solution
    a0, b0 = spline(KX, KA), spline(KY, KB)
    for box, (i, j) in ((((-2, 0), (-1, 0)), (0, 0)), (((0, 1.5), (-1, 0)), (8, 0))):
        part = solve_smooth(a0, b0, box)
        (x0, x1), (y0, y1) = box
        n = (round((x1 - x0) / 0.25), round((y1 - y0) / 0.25))
        whole = seed.surface(N)[i : i + n[0] + 1, j : j + n[1] + 1]
        np.testing.assert_allclose(part.surface(n), whole, atol=1e-10)
        np.testing.assert_allclose(
            part.on_grid(part.b[0], n),
            seed.on_grid(seed.b[0], N)[i : i + n[0] + 1, j : j + n[1] + 1],
            atol=1e-10,
        )


SOLITON_BOX = ((-2.0, 2.0), (-1.5, 2.5))
ALPHA, C = 1.3, 0.4


@pytest.mark.parametrize("lam", [1.0, 0.8])
def test_one_soliton_on_a_box_around_the_origin(lam):
    a0, b0 = one_soliton_data(ALPHA, C)
    theta0 = 2 * np.arctan(np.exp(C))
    sol = solve_smooth(a0, b0, SOLITON_BOX, lam_range=(lam,))
    X, Y = nodes(sol)
    u = ALPHA * X + Y / ALPHA + C
    np.testing.assert_allclose(sol.b[0], 4 * np.arctan(np.exp(u)), atol=1e-11)
    np.testing.assert_allclose(sol.a[0], 2 * ALPHA / np.cosh(u), atol=1e-11)

    n = (16, 16)  # eps 0.25, origin vertex (8, 6)
    xs = np.arange(17) * 0.25 - 2.0
    ys = np.arange(17) * 0.25 - 1.5
    Xv, Yv = np.meshgrid(xs, ys, indexing="ij")
    closed = vacuum_soliton(Xv, Yv, ALPHA, theta0, lam)
    F = sol.surface(n, lam)
    assert np.abs(F[8, 6]).max() == 0.0  # built from Psi(0, 0) = 1
    assert kabsch_distance(F, closed) < 1e-9

    # the Baecklund transform of the vacuum on the same box is the closed form itself
    vac = solve_smooth(0.0, 0.0, SOLITON_BOX, backlund=[(ALPHA, theta0)], lam_range=(lam,))
    assert np.abs(vac.surface(n, lam) - closed).max() < 1e-10
    X, Y = nodes(vac)
    u = ALPHA * X + Y / ALPHA + C
    np.testing.assert_allclose(vac.b[1], 4 * np.arctan(np.exp(u)), atol=1e-11)
    np.testing.assert_allclose(vac.theta[0], 2 * np.arctan(np.exp(u)), atol=1e-11)


def test_a_step_on_a_soliton_seed_gives_the_closed_form_two_soliton_on_the_box():
    # the second step transforms a seed with a != 0, so its theta march along y = 0 reads
    # the seed's a there, in both directions
    a1, a2, c1, c2 = 0.8, 1.25, 0.3, -0.5
    t1, t2 = 2 * np.arctan(np.exp(c1)), 2 * np.arctan(np.exp(c2))
    t12, _ = bianchi_theta0(a1, t1, a2, t2)
    sol = solve_smooth(0.0, 0.0, SOLITON_BOX, backlund=[(a1, t1), (a2, t12)])
    X, Y = nodes(sol)
    u1, u2 = a1 * X + Y / a1 + c1, a2 * X + Y / a2 + c2
    K = (a1 + a2) / (a2 - a1)
    phi = 4 * np.arctan(K * np.sinh((u1 - u2) / 2) / np.cosh((u1 + u2) / 2))
    np.testing.assert_allclose(sol.b[2], phi, atol=1e-10)
    # and the same surface as the 2-soliton's own Goursat data on the box
    F = solve_smooth(*two_soliton_data(a1, a2, c1, c2), SOLITON_BOX).surface(16)
    assert kabsch_distance(F, sol.surface(16)) < 1e-9


def test_a_rectangular_lattice_gives_its_own_points():
    box = ((-1.0, 2.0), (-0.5, 1.5))
    theta0 = 2 * np.arctan(np.exp(C))
    sol = solve_smooth(0.0, 0.0, box, backlund=[(ALPHA, theta0)])
    n = (6, 16)  # eps_x = 0.5, eps_y = 0.125, origin vertex (2, 4)
    F = sol.surface(n)
    assert F.shape == (7, 17, 3)
    xs, ys = (np.arange(7) - 2) * 0.5, (np.arange(17) - 4) * 0.125
    closed = vacuum_soliton(*np.meshgrid(xs, ys, indexing="ij"), ALPHA, theta0)
    assert np.abs(F - closed).max() < 1e-10
    # the same points of a finer square-celled lattice (eps_x = 1/16, eps_y = 1/24)
    np.testing.assert_allclose(F, sol.surface(48)[::8, ::3], atol=1e-13)
    # rows streamed and a slice of rows are the same vertices
    Fn = sol.surface_nodes()
    np.testing.assert_allclose(sol.grid_rows(Fn, n)(5, 4), F[:, 5:9], atol=1e-15)
    np.testing.assert_allclose(sol.on_grid(Fn, n, slice(3, 10, 2)), F[:, 3:10:2], atol=1e-15)
    # the Goursat-data solution is 0 at the origin's vertex of any lattice
    G = solve_smooth(*one_soliton_data(ALPHA, C), box).surface(n)
    assert np.abs(G[2, 4]).max() == 0.0 and np.abs(G).max() > 0.5


class Counting:
    """A curve that counts its evaluations."""

    def __init__(self):
        self.calls = 0

    def __call__(self, x):
        self.calls += 1
        return 0.3 + 0 * x


@pytest.mark.parametrize(
    "box,match",
    [
        (((0.5, 2.0), (-1.0, 1.0)), "x-interval .* must contain 0"),
        (((-1.0, 1.0), (-2.0, -0.5)), "y-interval .* must contain 0"),
        (((1.0, -1.0), (-1.0, 1.0)), "empty or reversed"),
        (((0.0, 0.0), (-1.0, 1.0)), "empty or reversed"),
        (((-1.0, np.inf), (-1.0, 1.0)), "finite"),
        (((-1.0, 1.0), (np.nan, 1.0)), "finite"),
        (((-1.0, 1.0), 2.0), "number R, a pair"),
        ((-1.0, 1.0), "Rx, Ry > 0"),
        (-2.0, "positive"),
        ("big", "real number"),
    ],
)
def test_bad_boxes_are_refused_before_any_work(box, match):
    for fn in (solve_smooth, estimate_smooth):
        a0 = Counting()
        with pytest.raises(ValueError, match=match):
            fn(a0, 1.0, box)
        assert a0.calls == 0  # refused before a0 was evaluated once


def test_lattices_that_miss_the_origin_or_a_square_r_are_refused(seed):
    with pytest.raises(ValueError, match="origin is not a vertex"):
        seed.surface((5, 12))  # eps_x = 0.7: -2 / 0.7 is no whole number
    with pytest.raises(ValueError, match="must be at least 1"):
        seed.on_grid(seed.b[0], (14, 0))
    with pytest.raises(ValueError, match="not on a square"):
        seed.r  # noqa: B018 - the old attribute on a box that is no square [0, r]^2
    assert solve_smooth(0.3, 1.0, 2.0).r == 2.0


def test_the_estimate_counts_the_elements_of_the_whole_box():
    a0, b0 = spline(KX, KA), spline(KY, KB)
    est = estimate_smooth(a0, b0, BOX)
    sol = solve_smooth(a0, b0, BOX)
    assert (est.elements_x, est.elements_y) == (sol.x.nodes.shape[0], sol.y.nodes.shape[0])
    assert est.nodes == sol.x.flat.size * sol.y.flat.size
    # every knot and the origin are element boundaries
    assert set(KX) | {0.0} <= set(sol.x.breaks) and set(KY) | {0.0} <= set(sol.y.breaks)
    # the bound grows with the farthest corner: [-20, 20]^2 is refused as [0, 20]^2 is
    for box in (((-20, 20), (-20, 20)), 20.0):
        with pytest.raises(ValueError, match="the smooth reference needs"):
            estimate_smooth(0.3, 1.0, box).check()


AMSLER_ANGLE = 1.2


@pytest.fixture(scope="module")
def amsler():
    r, n = 3.0, 48  # eps 1/8, origin vertex (24, 24)
    return solve_smooth(0.0, AMSLER_ANGLE, ((-r, r), (-r, r))).surface(n)


def test_the_full_amsler_surface_contains_both_axes_as_straight_lines(amsler):
    F, o = amsler, 24
    dirs = []
    for line in (F[:, o], F[o, :]):  # F(x, 0) and F(0, y) through all four quadrants
        d = line - line[o]
        u = d[-1] / np.linalg.norm(d[-1])
        assert np.abs(d - np.outer(d @ u, u)).max() < 1e-10
        # unit speed along the asymptotic line, both ways from the origin
        np.testing.assert_allclose(d @ u, (np.arange(49) - o) / 8, atol=1e-10)
        dirs.append(u)
    # meeting at the angle b0
    assert np.arccos(dirs[0] @ dirs[1]) == pytest.approx(AMSLER_ANGLE, abs=1e-10)
    # and the rest bends away from the plane of the two lines
    normal = np.cross(*dirs)
    assert np.abs(F @ normal).max() > 0.5


def test_the_full_amsler_surface_has_the_symmetries_of_its_data(amsler):
    F = amsler
    # phi(-x, -y) = phi(x, y) (the data are invariant): F(-x, -y) = R F(x, y), R a rotation
    dist, det = orthogonal_fit(F, F[::-1, ::-1])
    assert dist < 1e-10 and det == pytest.approx(1.0)
    # phi(y, x) = phi(x, y): swapping the asymptotic lines is a mirror
    dist, det = orthogonal_fit(F, F.transpose(1, 0, 2))
    assert dist < 1e-10 and det == pytest.approx(-1.0)
    # pi - phi(-x, y) is the Amsler surface of the angle pi - b0
    other = solve_smooth(0.0, np.pi - AMSLER_ANGLE, ((-3.0, 3.0), (-3.0, 3.0))).surface(48)
    dist, det = orthogonal_fit(F[::-1], other)
    assert dist < 1e-10 and det == pytest.approx(1.0)
