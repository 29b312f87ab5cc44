"""Each preset's closed form is a solution, and the presets are what they say."""

import numpy as np
import pytest

from kviewer.core import PRESETS, bianchi_theta0, get_preset, solve_net, solve_smooth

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


def test_breather_data_solve_sine_gordon():
    p = get_preset("breather")
    w, r = p.params["w"], p.r
    v = np.sqrt(1 - w * w)
    sol = solve_smooth(p.a0, p.b0, r)
    X, Y = nodes(sol)
    phi = 4 * np.arctan(v / w * np.sin(w * (X - Y)) / np.cosh(v * (X + Y - r)))
    np.testing.assert_allclose(sol.b[0], phi, atol=1e-10)


def test_amsler_surface_contains_two_straight_lines():
    p = get_preset("amsler")
    for F in (solve_net(p.a0, p.b0, p.r, 64).surface(), solve_smooth(p.a0, p.b0, p.r).surface(64)):
        for line in (F[:, 0], F[0, :]):
            d = line - line[0]
            u = d[-1] / np.linalg.norm(d[-1])
            assert np.abs(d - np.outer(d @ u, u)).max() < 1e-10
        # and it is not a plane: the rest bends away
        assert np.abs(F[-1, -1] - F[0, 0]).max() > 0.5
        angle = np.arccos(
            np.dot(F[1, 0] - F[0, 0], F[0, 1] - F[0, 0])
            / np.linalg.norm(F[1, 0] - F[0, 0])
            / np.linalg.norm(F[0, 1] - F[0, 0])
        )
        assert angle == pytest.approx(p.params["angle"], abs=1e-2)


def test_vacuum_preset_is_the_pseudosphere_after_one_step():
    v, ps = get_preset("vacuum"), get_preset("pseudosphere")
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
