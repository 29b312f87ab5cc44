"""Convergence orders (the paper's Fig. 3 experiment) and the streamed study."""

import numpy as np
import pytest

from kviewer.core import convergence_study, get_preset, solve_net, solve_smooth

A0, B0 = "0.5 + 0.3*sin(2*x)", "1.2 + 0.3*cos(x)"


@pytest.fixture(scope="module")
def studies():
    return {
        s: convergence_study(A0, B0, 1.0, range(4, 9), sampling=s) for s in ("vertex", "midpoint")
    }


def test_vertex_sampling_is_first_order(studies):
    assert 0.95 < studies["vertex"].slope_smooth < 1.05


def test_midpoint_sampling_is_second_order_and_the_default(studies):
    assert 1.95 < studies["midpoint"].slope_smooth < 2.05
    assert np.all(studies["midpoint"].err_smooth < studies["vertex"].err_smooth)
    import inspect

    from kviewer import discrete_surface

    assert inspect.signature(discrete_surface).parameters["sampling"].default == "midpoint"


def test_amsler_converges_quadratically():
    p = get_preset("amsler")
    res = convergence_study(p.a0, p.b0, 4.0, range(3, 7), references=("smooth",))
    assert 1.9 < res.slope_smooth < 2.1


def test_streamed_errors_equal_direct_computation():
    ks = [3, 4, 5]
    res = convergence_study(A0, B0, 2.0, ks, sampling="vertex", band=5)
    sol = solve_smooth(A0, B0, 2.0)
    nets = [solve_net(A0, B0, 2.0, 2 * 2**k, sampling="vertex").surface() for k in ks]
    fine = nets[-1]
    for i, (k, F) in enumerate(zip(ks, nets)):
        n = 2 * 2**k
        direct = np.linalg.norm(F - sol.surface(n), axis=-1).max()
        assert res.err_smooth[i] == pytest.approx(direct, rel=1e-9)
        if i < len(ks) - 1:
            s = fine.shape[0] // F.shape[0] + 1
            s = (fine.shape[0] - 1) // n
            direct_f = np.linalg.norm(F - fine[::s, ::s], axis=-1).max()
            assert res.err_finest[i] == pytest.approx(direct_f, rel=1e-12)
    assert np.isnan(res.err_finest[-1])


def test_csv_table_lists_every_k(studies):
    lines = studies["vertex"].table().strip().splitlines()
    assert lines[0] == "k,eps,n,err_smooth,err_finest"
    assert [int(line.split(",")[0]) for line in lines[1:]] == [4, 5, 6, 7, 8]
