"""Discrete and smooth Baecklund transforms: Hirota for the new fields, the distance,
tangency, Bianchi permutability and the 1-soliton."""

import numpy as np
import pytest

from kviewer.core import bianchi_fourth, bianchi_theta0, fit_slope, solve_net, solve_smooth

from .closed_forms import grid, vacuum_soliton

A0, B0 = "0.5 + 0.4*sin(1.3*x)", "1.1 + 0.3*cos(2*x)"
CHAIN = [(1.4, 0.6), (0.7, 2.2)]


@pytest.fixture(scope="module")
def net():
    return solve_net(A0, B0, 3.0, 48, backlund=CHAIN)


def stage_fields(net, k):
    A, B = net.A, net.B
    for s in range(k):
        T = net.T[s]
        A, B = A * T[1:] * T[:-1].conj(), B * T[:, :-1] * T[:, 1:]  # dBTfin
    return A, B


@pytest.mark.parametrize("k", [1, 2])
def test_transformed_fields_solve_hirota(net, k):
    A, B = stage_fields(net, k)
    q = net.eps_x**2 / 4
    A2 = (A[:, :-1] - q * B[:-1].conj()) / (1 - q * A[:, :-1] * B[:-1])
    assert np.abs(A2 - A[:, 1:]).max() < 1e-12
    assert np.abs(B[:-1] * A[:, :-1] * A[:, 1:] - B[1:]).max() < 1e-12


def test_dbtx_holds_on_every_row_by_consistency(net):
    # theta was propagated along x on row 0 only; on the other rows dBTx must hold too
    e = net.eps_x
    A, _ = stage_fields(net, 0)
    th = net.theta(1)
    a = net.a(0)
    alpha = CHAIN[0][0]
    p = e * alpha / 2
    z = th[:-1] - e * a / 2
    rhs = -a + 2 / e * np.arctan2(p * np.sin(z), 1 - p * np.cos(z))
    np.testing.assert_allclose((th[1:] - th[:-1]) / e, rhs, atol=1e-10)


@pytest.mark.parametrize("lam", [1.0, 0.6, 2.5])
def test_distance_is_constant_and_equals_2_alpha_over_1_plus_alpha2(net, lam):
    F = net.surfaces(lam)
    for k, (alpha, _) in enumerate(CHAIN):
        d = np.linalg.norm(F[k + 1] - F[k], axis=-1)
        expected = 2 * lam * alpha / (alpha**2 + lam**2)
        np.testing.assert_allclose(d, expected, rtol=1e-12)
        # the paper's 'length alpha' is not what the formulas give (alpha != 1 here)
        assert abs(d.mean() - alpha) > 0.1


def test_displacement_lies_in_both_tangent_planes(net):
    F = net.surfaces()
    for k in range(len(CHAIN)):
        for S in (F[k], F[k + 1]):
            c = S[1:-1, 1:-1]
            nrm = np.cross(S[2:, 1:-1] - S[:-2, 1:-1], S[1:-1, 2:] - S[1:-1, :-2])
            size = np.linalg.norm(nrm, axis=-1)
            ok = size > 0.1 * np.median(size)
            d = (F[k + 1] - F[k])[1:-1, 1:-1]
            off = np.abs(np.sum(nrm * d, -1))[ok] / size[ok] / np.linalg.norm(d, axis=-1)[ok]
            # the discrete tangent plane of the vertex star contains Delta F
            assert off.max() < 1e-10, off.max()
            del c


def test_bianchi_permutability_discrete():
    (a1, t1), (a2, t2) = (1.4, 0.6), (0.7, 2.2)
    t12, t21 = bianchi_theta0(a1, t1, a2, t2)
    F12 = solve_net(A0, B0, 3.0, 48, backlund=[(a1, t1), (a2, t12)]).surface()
    F21 = solve_net(A0, B0, 3.0, 48, backlund=[(a2, t2), (a1, t21)]).surface()
    assert np.abs(F12 - F21).max() < 1e-11
    algebraic = bianchi_fourth(
        solve_net(A0, B0, 3.0, 48, backlund=[(a1, t1)]),
        solve_net(A0, B0, 3.0, 48, backlund=[(a2, t2)]),
    )
    assert np.abs(algebraic.surface() - F12).max() < 1e-11
    # a wrong closing angle gives a different surface
    F_wrong = solve_net(A0, B0, 3.0, 48, backlund=[(a2, t2), (a1, t21 + 0.01)]).surface()
    assert np.abs(F_wrong - F12).max() > 1e-4


def test_bianchi_permutability_smooth():
    (a1, t1), (a2, t2) = (1.4, 0.6), (0.7, 2.2)
    t12, t21 = bianchi_theta0(a1, t1, a2, t2)
    F12 = solve_smooth(A0, B0, 2.0, backlund=[(a1, t1), (a2, t12)]).surface(16)
    F21 = solve_smooth(A0, B0, 2.0, backlund=[(a2, t2), (a1, t21)]).surface(16)
    assert np.abs(F12 - F21).max() < 1e-10


@pytest.mark.parametrize("alpha,theta0", [(1.0, 1.0), (1.6, 0.4)])
def test_vacuum_transform_converges_to_the_closed_form_soliton(alpha, theta0):
    r, errs, epss = 4.0, [], []
    for n in (32, 64, 128, 256):
        F = solve_net(0.0, 0.0, r, n, backlund=[(alpha, theta0)]).surface()
        errs.append(np.abs(F - vacuum_soliton(*grid(r, n), alpha, theta0)).max())
        epss.append(r / n)
    slope = fit_slope(np.array(epss), np.array(errs))
    assert 1.95 < slope < 2.05, slope
    assert errs[-1] < 1e-3


def test_smooth_transform_matches_the_closed_form_soliton():
    for alpha, theta0, lam in [(1.0, 1.0, 1.0), (1.6, 0.4, 1.0), (0.7, 2.0, 1.3)]:
        sol = solve_smooth(0.0, 0.0, 4.0, backlund=[(alpha, theta0)], lam_range=(lam,))
        F = sol.surface(32, lam)
        assert np.abs(F - vacuum_soliton(*grid(4.0, 32), alpha, theta0, lam)).max() < 1e-10
