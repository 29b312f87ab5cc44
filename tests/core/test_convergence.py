"""Convergence orders (the paper's Fig. 3 experiment) and the streamed study."""

import re

import numpy as np
import pytest

from kviewer.core import convergence_study, fit_slope, get_preset, solve_net, solve_smooth
from kviewer.core.animation import animation_frames
from kviewer.core.convergence import ConvergenceResult, convergence_grids
from kviewer.core.grid import check_box
from kviewer.core.session import Session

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


def test_the_table_leaves_a_cell_with_no_error_empty_and_never_writes_nan(studies):
    """Before: the finest net's err_finest was written "nan" (issue 15)."""
    lines = studies["vertex"].table().strip().splitlines()
    assert "nan" not in studies["vertex"].table().lower()
    assert lines[-1].endswith(",")  # the finest net: no error against itself
    assert all(re.fullmatch(r".*,\d\.\d{6}e-\d\d", line) for line in lines[1:-1])
    blown = ConvergenceResult(
        r=1.0,
        ks=np.array([3, 4, 5]),
        sampling="vertex",
        err_smooth=np.array([1e-2, np.nan, np.inf]),
        err_finest=np.array([np.nan, 1e-3, np.nan]),
    )
    assert "nan" not in blown.table().lower() and "inf" not in blown.table().lower()
    assert [line.split(",")[3:] for line in blown.table().splitlines()[1:]] == [
        ["1.000000e-02", ""],
        ["", "1.000000e-03"],
        ["", ""],
    ]
    assert blown.not_finite == [3, 4, 5]


def test_a_missing_slope_says_why_instead_of_nan():
    two = convergence_study(A0, B0, 1.0, [3, 4], sampling="vertex")
    assert re.fullmatch(r"slope \d\.\d{3} against the smooth surface", two.slope_text("smooth"))
    assert two.slope_text("finest") == (
        "no slope against the finest net (a rate needs two nets coarser than the finest, "
        "i.e. three values of k)"
    )
    one = convergence_study(A0, B0, 1.0, [3], sampling="vertex")
    assert one.slope_text("smooth") == (
        "no slope against the smooth surface (a rate needs two nets, i.e. two values of k)"
    )
    assert "nan" not in one.slope_text("finest") and "nan" not in one.table()


# --- boxes around the origin (issue 10) ------------------------------------------------
BOX = ((-1.0, 1.0), (-1.0, 1.0))


@pytest.fixture(scope="module")
def box_studies():
    return {
        s: convergence_study(A0, B0, BOX, range(4, 9), sampling=s) for s in ("vertex", "midpoint")
    }


def test_on_a_box_vertex_sampling_is_first_order_and_midpoint_second(box_studies):
    v, m = box_studies["vertex"], box_studies["midpoint"]
    assert v.box == check_box(BOX) and list(v.n) == [32, 64, 128, 256, 512]
    assert 0.95 < v.slope_smooth < 1.05
    assert 1.95 < m.slope_smooth < 2.05
    assert np.all(m.err_smooth < v.err_smooth)
    # against the finest net (the paper's way) an error C eps^p reads C (eps^p - eps_f^p)
    eps, f = v.eps[:-1], v.eps[-1]
    assert 0.95 < fit_slope(eps - f, v.err_finest[:-1]) < 1.05
    assert 0.95 < fit_slope(eps**2 - f**2, m.err_finest[:-1]) < 1.05
    assert v.slope_finest > 1.1 and m.slope_finest > 2.05  # plain slopes: steeper


def box_errors_from_whole_nets(box, ks, sampling, backlund):
    """max |F^eps - F| from whole nets and the whole smooth surface on their lattices."""
    sol = solve_smooth(A0, B0, box, backlund=backlund)
    grids = convergence_grids(box, ks)
    nets = [
        solve_net(A0, B0, box, (g.nx, g.ny), sampling=sampling, backlund=backlund).surface()
        for g in grids
    ]
    fine = nets[-1]
    smooth, finest = [], []
    for g, F in zip(grids, nets):
        smooth.append(np.linalg.norm(F - sol.surface((g.nx, g.ny)), axis=-1).max())
        s = grids[-1].nx // g.nx
        assert s * g.i0 == grids[-1].i0 and s * g.j0 == grids[-1].j0  # the grids nest
        finest.append(np.linalg.norm(F - fine[::s, ::s], axis=-1).max())
    return np.array(smooth), np.array(finest[:-1])


@pytest.mark.parametrize("band", [3, 64])
@pytest.mark.parametrize(
    "box,backlund",
    [
        (((-1.0, 0.5), (-0.25, 1.0)), ()),  # off-centre, nx != ny, rows below and above
        (((-0.5, 0.5), (-1.0, 0.0)), [(1.2, 0.5)]),  # only rows below, one Baecklund step
    ],
)
def test_streamed_errors_on_a_box_equal_those_of_whole_nets(box, backlund, band):
    """The coarse nets are matched to the finest band by band while all of them are
    streamed up from the x-axis row and then down (iter_surface_rows' order), and the
    smooth reference is interpolated once at the finest vertices: the errors must be
    those of whole arrays."""
    ks = [2, 3, 4, 5]
    res = convergence_study(A0, B0, box, ks, sampling="vertex", backlund=backlund, band=band)
    smooth, finest = box_errors_from_whole_nets(box, ks, "vertex", backlund)
    np.testing.assert_allclose(res.err_smooth, smooth, rtol=1e-12)
    np.testing.assert_allclose(res.err_finest[:-1], finest, rtol=1e-12)
    assert np.isnan(res.err_finest[-1])
    g = convergence_grids(box, ks)
    assert list(zip(res.nx, res.ny)) == [(q.nx, q.ny) for q in g]
    lines = res.table().splitlines()
    if g[0].nx != g[0].ny:
        assert res.n.shape == (len(ks), 2)
        assert lines[0] == "k,eps,nx,ny,err_smooth,err_finest"
        assert lines[1].startswith(f"2,0.25,{g[0].nx},{g[0].ny},")
    else:
        assert lines[0] == "k,eps,n,err_smooth,err_finest"
        assert lines[1].startswith(f"2,0.25,{g[0].nx},")


@pytest.mark.parametrize(
    "box,ks,message",
    [
        (((-0.3, 1.0), (-1.0, 1.0)), range(2, 5), "x0 = -0.3 is not a multiple of eps = 0.25"),
        (((-1.0, 0.375), (-1.0, 1.0)), range(2, 5), "2^-2: x1 = 0.375"),  # nests from k = 3
        (((-1.0, 1.0), (-0.25, 0.75)), [1, 3], "2^-1: y0 = -0.25"),
        ((1.5, 1.0), [0, 2], "2^-0: x1 = 1.5"),
        (1.0, [], "at least one k"),
        (((0.5, 1.0), (-1.0, 1.0)), [3], "must contain 0"),
    ],
)
def test_a_box_that_does_not_nest_is_refused_with_its_reason(box, ks, message, monkeypatch):
    def no_work(*args, **kwargs):
        raise AssertionError("work started before the refusal")

    monkeypatch.setattr("kviewer.core.convergence.solve_smooth", no_work)
    monkeypatch.setattr("kviewer.core.convergence.iter_surface_rows", no_work)
    with pytest.raises(ValueError, match=re.escape(message)):
        convergence_study(A0, B0, box, ks)


def test_the_convergence_animation_walks_the_lattices_of_a_box():
    s = Session.from_preset("generic").replace(r=((-1.0, 1.0), (-0.25, 1.0)), n=(16, 10))
    frames = animation_frames(s, "convergence", 3, ks=(2, 3, 4))
    assert [f.n for f in frames] == [(8, 5), (16, 10), (32, 20)]
    with pytest.raises(ValueError, match=re.escape("y0 = -0.25 is not a multiple of eps = 2^-1")):
        animation_frames(s, "convergence", 3, ks=(1, 2))


def test_every_coarse_row_is_compared_with_its_own_fine_vertex(monkeypatch):
    """A kick of the same size at one point in every net that has it as a vertex
    leaves the errors against the finest net as they were (matched at the right vertex)
    and shows in the errors against the smooth surface (the row was compared at all),
    for every row of a coarse net that comes in several bands, above and below the
    x-axis."""
    import kviewer.core.convergence as conv

    box, ks, kick = ((-1.0, 0.5), (-0.25, 1.0)), [2, 3, 4, 5], np.array([0.0, 0.0, 10.0])
    real = conv.iter_surface_rows
    base = convergence_study(A0, B0, box, ks, sampling="vertex", band=3)
    grids = convergence_grids(box, ks)
    for jc in range(grids[2].ny + 1):  # every row of the net of eps = 2^-4
        I, J = 2 * ((3 * jc) % (grids[2].nx + 1)), 2 * jc  # a vertex of it, on the finest
        steps = {g.nx: grids[-1].nx // g.nx for g in grids}
        has = np.array([I % steps[g.nx] == 0 and J % steps[g.nx] == 0 for g in grids])

        def kicked(*args, **kwargs):
            t = steps[args[3][0]]
            i, j = (I // t, J // t) if I % t == 0 and J % t == 0 else (-1, -1)
            for j0, F in real(*args, **kwargs):
                F = F.copy()
                if j0 <= j < j0 + F.shape[1]:
                    F[i, j - j0] += kick
                yield j0, F

        monkeypatch.setattr(conv, "iter_surface_rows", kicked)
        res = convergence_study(A0, B0, box, ks, sampling="vertex", band=3)
        np.testing.assert_allclose(res.err_finest, base.err_finest, rtol=1e-12)
        assert np.all((res.err_smooth > 9) == has) and np.all(res.err_smooth < 11)
        np.testing.assert_array_equal(res.err_smooth[~has], base.err_smooth[~has])


def test_a_cancelled_study_stops_its_band_thread():
    """The finest net is solved a band ahead in a thread of its own; a progress callback
    that raises (the app's cancel) ends the study and that thread."""
    import threading

    class Cancel(Exception):
        pass

    calls = []

    def progress(fraction, message):
        calls.append(fraction)
        if len(calls) == 3:
            raise Cancel

    with pytest.raises(Cancel):
        convergence_study(A0, B0, BOX, range(4, 10), progress=progress, band=4)
    alive = [t for t in threading.enumerate() if t.name == "kviewer-convergence-bands"]
    assert alive == [] and 0 < calls[-1] < 0.1


@pytest.mark.parametrize("r", [4.0, 1.5, ((-1.5, 1.5), (-4.0, 4.0)), (0.75, 3.0), 0.25])
def test_k_range_is_exactly_the_k_whose_lattices_exist(r):
    """k_range(r): every k in it gives the study's lattice, the k just outside do not
    (what the command line's "--k K1 K2: ... k may be at most ..." is made of)."""
    from kviewer.core.convergence import check_ks, k_range

    ks = k_range(r)
    assert len(ks) > 3
    for k in (ks.start, ks.stop - 1):
        convergence_grids(r, [k])
        check_ks(r, [k])
    for k in (ks.start - 1, ks.stop):
        with pytest.raises(ValueError):
            convergence_grids(r, [k])
        with pytest.raises(ValueError, match=f"the (coarsest|finest) k is {k}, k m"):
            check_ks(r, [k])
