"""Each preset's closed form is a solution, and the presets are what they say."""

import numpy as np
import pytest

from kviewer.core import PRESETS, bianchi_theta0, get_preset, solve_net, solve_smooth
from kviewer.core.presets import breather_data
from kviewer.core.session import Session

from .closed_forms import kabsch_distance


def nodes(sol):
    return np.meshgrid(sol.x.flat, sol.y.flat, indexing="ij")


def test_two_soliton_data_solve_sine_gordon_and_equal_the_bianchi_chain():
    p = get_preset("two-soliton")
    a1, a2, c1, c2 = (p.params[k] for k in ("alpha1", "alpha2", "c1", "c2"))
    sol = solve_smooth(p.a0, p.b0, p.r)
    X, Y = nodes(sol)
    u1, u2 = a1 * X + Y / a1 + c1, a2 * X + Y / a2 + c2
    K = (a1 + a2) / (a2 - a1)
    phi = 4 * np.arctan(K * np.sinh((u1 - u2) / 2) / np.cosh((u1 + u2) / 2))
    np.testing.assert_allclose(sol.b[0], phi, atol=1e-10)
    # the same surface as two Baecklund steps of the vacuum closed by Bianchi's angle
    t1, t2 = 2 * np.arctan(np.exp(c1)), 2 * np.arctan(np.exp(c2))
    t12, _ = bianchi_theta0(a1, t1, a2, t2)
    F = solve_smooth(p.a0, p.b0, p.r).surface(24)
    G = solve_smooth(0.0, 0.0, p.r, backlund=[(a1, t1), (a2, t12)]).surface(24)
    assert kabsch_distance(F, G) < 1e-8


def test_breather_data_solve_sine_gordon_on_the_centred_box():
    p = get_preset("breather")
    w = p.params["w"]
    v = np.sqrt(1 - w * w)
    sol = solve_smooth(p.a0, p.b0, p.r)
    X, Y = nodes(sol)
    assert X.min() < -3 and X.max() > 3 and Y.min() < -3  # all four quadrants
    phi = 4 * np.arctan(v / w * np.sin(w * (X - Y)) / np.cosh(v * (X + Y)))
    np.testing.assert_allclose(sol.b[0], phi, atol=1e-10)


def test_the_old_breather_on_0_r_is_the_shifted_formula():
    # breather_data(w, r): X = x + y - r, the breather centred on [0, r]^2 as before
    w, r = 0.6, 4.0
    v = np.sqrt(1 - w * w)
    sol = solve_smooth(*breather_data(w, r), r)
    X, Y = nodes(sol)
    phi = 4 * np.arctan(v / w * np.sin(w * (X - Y)) / np.cosh(v * (X + Y - r)))
    np.testing.assert_allclose(sol.b[0], phi, atol=1e-10)


def test_breather_window_shows_two_periods():
    # along the anti-diagonal x = -y (the breather's core, X = 0) phi = 4 arctan(k sin 2wx)
    # changes sign every half period: two periods are at least four sign changes
    p = get_preset("breather")
    net = solve_net(p.a0, p.b0, p.r, p.n)
    g = net.grid
    assert g.nx == g.ny and g.i0 == g.j0
    i = np.arange(g.nx + 1)
    core = net.phi()[i, g.ny - i]
    assert np.count_nonzero(np.diff(np.sign(core[np.abs(core) > 1e-3]))) >= 4


@pytest.mark.parametrize("name", ["pseudosphere", "dini"])
def test_solitons_are_centred_with_their_cusp_through_the_origin(name):
    p = get_preset(name)
    alpha, c = p.params["alpha"], p.params["c"]
    box = Session.from_preset(name).box
    assert box.x0 == -box.x1 and box.y0 == -box.y1
    sol = solve_smooth(p.a0, p.b0, p.r)
    X, Y = nodes(sol)
    np.testing.assert_allclose(
        sol.b[0], 4 * np.arctan(np.exp(alpha * X + Y / alpha + c)), atol=1e-11
    )
    net = solve_net(p.a0, p.b0, p.r, p.n)
    g = net.grid
    # the singular curve phi = pi (the cuspidal edge) passes through the origin's vertex
    assert net.phi()[g.i0, g.j0] == pytest.approx(np.pi, abs=1e-3)


def test_pseudosphere_turns_almost_once_without_overlapping():
    # the tractroid turns by v = x - y about its axis: on [-1.5, 1.5]^2 by 6 < 2 pi
    box = Session.from_preset("pseudosphere").box
    turn = (box.x1 - box.y0) - (box.x0 - box.y1)
    assert 5.5 < turn < 2 * np.pi


def _straight(line: np.ndarray) -> float:
    """Largest distance of the points of ``line`` (m, 3) from the line through its ends."""
    d = line - line[0]
    u = d[-1] / np.linalg.norm(d[-1])
    return float(np.abs(d - np.outer(d @ u, u)).max())


def test_full_amsler_surface_contains_two_straight_lines_through_four_quadrants():
    p = get_preset("amsler")
    s = Session.from_preset("amsler")
    box = s.box
    assert (box.x0, box.x1, box.y0, box.y1) == (-4, 4, -4, 4)
    for F, (i0, j0) in (
        (solve_net(p.a0, p.b0, p.r, 64).surface(), (32, 32)),
        (solve_smooth(p.a0, p.b0, p.r).surface(64), (32, 32)),
    ):
        assert np.abs(F[i0, j0]).max() < 1e-12  # F = 0 at the origin's vertex
        for line in (F[:, j0], F[i0, :]):  # y = 0 and x = 0, from one side to the other
            assert _straight(line) < 1e-10
            # through the origin, with as much of the line on either side of it
            d = np.linalg.norm(line, axis=1)
            assert d[0] > 2 and d[-1] > 2 and abs(d[0] - d[-1]) < 1e-9
        # the boundary rows are not straight: the lines are the axes, not the box's sides
        assert _straight(F[:, 0]) > 0.1 and _straight(F[0, :]) > 0.1
        # and it is not a plane: the rest bends away
        assert np.abs(F[-1, -1] - F[i0, j0]).max() > 0.5
        e1, e2 = F[i0 + 1, j0] - F[i0, j0], F[i0, j0 + 1] - F[i0, j0]
        angle = np.arccos(e1 @ e2 / np.linalg.norm(e1) / np.linalg.norm(e2))
        assert angle == pytest.approx(p.params["angle"], abs=1e-2)
        # phi depends on x y only: the surface has the symmetry (x, y) -> (-x, -y)
        # (a half turn about the normal at the origin), so |F| is even
        assert (
            np.abs(np.linalg.norm(F, axis=-1) - np.linalg.norm(F[::-1, ::-1], axis=-1)).max() < 1e-8
        )


def test_presets_keep_the_step_and_the_default_scenes_small():
    for name in PRESETS:
        g = Session.from_preset(name).grid
        assert max(g.nx, g.ny) <= 256, name
        assert g.eps_x == pytest.approx(1 / 32) and g.eps_y == pytest.approx(1 / 32), name


def test_vacuum_preset_is_the_pseudosphere_after_one_step():
    v, ps = get_preset("vacuum"), get_preset("pseudosphere")
    assert Session.from_preset("vacuum").box == Session.from_preset("pseudosphere").box
    F = solve_net(v.a0, v.b0, v.r, 64, backlund=v.chain).surface()
    G = solve_net(ps.a0, ps.b0, ps.r, 64).surface()
    assert kabsch_distance(F, G) < 5e-3  # same smooth limit; the nets differ at O(eps^2)
    line = solve_net(v.a0, v.b0, v.r, 16, backlund=v.chain).surface(stage=0)
    assert np.abs(line[..., 1:]).max() < 1e-14  # stage 0 is a straight line


@pytest.mark.parametrize("name", list(PRESETS))
def test_every_preset_solves(name):
    p = get_preset(name)
    F = solve_net(p.a0, p.b0, p.r, 32, backlund=p.chain).surface()
    assert np.all(np.isfinite(F)) and np.ptp(F[..., 0]) > 0.1


def test_unknown_preset_lists_the_names():
    with pytest.raises(ValueError, match="amsler"):
        get_preset("klein-bottle")


@pytest.mark.parametrize("frames", [2, 5, 6, 7, 48])
@pytest.mark.parametrize("mode", ["loop", "ping-pong"])
def test_animation_sweeps_never_repeat_a_frame_and_stay_in_range(frames, mode):
    from kviewer.core.animation import family_lambdas, sweep

    t = sweep(frames, mode)
    assert len(t) == frames and np.all(np.diff(t) != 0)
    assert t.min() >= 0 and t.max() <= 1
    lam = family_lambdas(3.0, frames, mode)
    assert np.all((lam >= 1 / 3 - 1e-12) & (lam <= 3 + 1e-12))
