"""The smooth reference against closed forms, and its own accuracy."""

import numpy as np
import pytest

from kviewer import smooth_surface
from kviewer.core import Spline, get_preset, solve_net, solve_smooth

from .closed_forms import grid, kabsch_distance, tractroid, vacuum_soliton


def test_pseudosphere_is_the_tractroid():
    theta0 = 2 * np.arctan(np.exp(-4.0))
    F = smooth_surface(0.0, 0.0, 4.0, 64, backlund=[(1.0, theta0)])
    T = tractroid(*grid(4.0, 64), -4.0)
    # exactly the tractroid (profile sech u, axis e1), moved along its axis by -c = 4
    assert np.abs(F - T - [4.0, 0, 0]).max() < 1e-9


@pytest.mark.parametrize("name", ["pseudosphere", "dini"])
def test_soliton_goursat_data_give_the_closed_form_surface(name):
    p = get_preset(name)
    alpha, c = p.params["alpha"], p.params["c"]
    F = smooth_surface(p.a0, p.b0, p.r, 40)
    # the same surface as the vacuum transform, up to the rigid motion of the base frame
    G = vacuum_soliton(*grid(p.r, 40), alpha, 2 * np.arctan(np.exp(c)))
    assert kabsch_distance(F, G) < 1e-8
    # and phi = b is the closed-form angle on the nodes
    sol = solve_smooth(p.a0, p.b0, p.r)
    X, Y = np.meshgrid(sol.x.flat, sol.y.flat, indexing="ij")
    np.testing.assert_allclose(
        sol.b[0], 4 * np.arctan(np.exp(alpha * X + Y / alpha + c)), atol=1e-11
    )


def test_smooth_reference_on_spline_data_is_converged():
    # knots sit on element boundaries, so raising the degree changes nothing visible
    a0 = Spline((0, 0.7, 1.5, 2.2, 3.1, 4.0), (0.3, 0.9, 0.1, -0.4, 0.5, 0.2))
    b0 = Spline((0, 1.2, 2.0, 4.0), (1.0, 1.8, 0.6, 1.1))
    F1 = solve_smooth(a0, b0, 4.0).surface(32)
    F2 = solve_smooth(a0, b0, 4.0, degree=30, h_max=0.2).surface(32)
    assert np.abs(F1 - F2).max() < 1e-9


def test_smooth_and_discrete_agree_to_second_order():
    p = get_preset("generic")
    F = smooth_surface(p.a0, p.b0, p.r, 32)
    errs = [
        np.abs(solve_net(p.a0, p.b0, p.r, 32 * m).surface()[::m, ::m] - F).max() for m in (1, 2, 4)
    ]
    ratios = np.array(errs[:-1]) / np.array(errs[1:])
    assert np.all((ratios > 3.8) & (ratios < 4.2)), ratios


def test_associated_family_edge_speeds():
    sol = solve_smooth("0.5 + 0.4*sin(x)", 1.0, 2.0, lam_range=(0.5,))
    F = sol.surface(400, 0.5)
    e = 2.0 / 400
    # |F_x| = lam, |F_y| = 1/lam along the associated family
    np.testing.assert_allclose(np.linalg.norm(np.diff(F, axis=0), axis=-1) / e, 0.5, rtol=1e-4)
    np.testing.assert_allclose(np.linalg.norm(np.diff(F, axis=1), axis=-1) / e, 2.0, rtol=1e-4)


def test_pipeline_resizes_the_smooth_elements_for_far_lambdas():
    from kviewer.core.pipeline import Pipeline, SmoothStore
    from kviewer.core.session import Session

    s = Session.from_preset("generic").replace(n=32)
    # a store of its own: the process's would keep the generic solution sized for the
    # far lambda (4x the elements), and every later test's frame march of it took longer
    pipe = Pipeline(SmoothStore())
    pipe.smooth_frame(s)  # elements sized for lambda = 1
    far = pipe.smooth_frame(s, lam=0.02)  # Picard on those elements would not converge
    direct = solve_smooth(s.a0, s.b0, s.r, lam_range=(0.02,)).surface(32, 0.02)
    assert np.abs(far.F - direct).max() < 1e-9


def test_a_far_lambda_keeps_the_solution_sized_for_lambda_one(monkeypatch):
    """The far lambda's solution (4x the elements) replaced the one sized for lambda = 1,
    and every later frame's march took 4x as long (an animation over the family)."""
    import kviewer.core.pipeline as P
    from kviewer.core.session import Session

    s = Session.from_preset("generic").replace(n=32)
    solves = []

    def counted(*args, **kwargs):
        solves.append(kwargs["lam_range"])
        return solve_smooth(*args, **kwargs)

    monkeypatch.setattr(P, "solve_smooth", counted)
    store = P.SmoothStore()
    pipe = P.Pipeline(store)
    near = pipe.smooth_frame(s).F
    coarse, _ = store.solution(s, (1.0,), P.SMOOTH_DEGREE)
    pipe.smooth_frame(s, lam=0.02)
    pipe.smooth_frame(s, lam=0.5)  # converges on the elements sized for lambda = 1
    assert store.solution(s, (1.0,), P.SMOOTH_DEGREE)[0] is coarse
    again = P.Pipeline(store)
    np.testing.assert_array_equal(again.smooth_frame(s).F, near)
    far = again.smooth_frame(s, lam=0.03)  # the far solution, not the coarse one tried
    assert solves == [(1.0, 1.0), (0.02, 1.0)]
    direct = solve_smooth(s.a0, s.b0, s.r, lam_range=(0.03,)).surface(32, 0.03)
    assert np.abs(far.F - direct).max() < 1e-9


def test_the_smooth_surface_has_gaussian_curvature_minus_one():
    # measured from the immersion alone (finite differences), not from the construction
    p = get_preset("generic")
    n, r = 400, 2.0
    F = smooth_surface(p.a0, p.b0, r, n)
    h = r / n
    Fx = (F[2:, 1:-1] - F[:-2, 1:-1]) / (2 * h)
    Fy = (F[1:-1, 2:] - F[1:-1, :-2]) / (2 * h)
    Fxx = (F[2:, 1:-1] - 2 * F[1:-1, 1:-1] + F[:-2, 1:-1]) / h**2
    Fyy = (F[1:-1, 2:] - 2 * F[1:-1, 1:-1] + F[1:-1, :-2]) / h**2
    Fxy = (F[2:, 2:] - F[2:, :-2] - F[:-2, 2:] + F[:-2, :-2]) / (4 * h * h)
    N = np.cross(Fx, Fy)
    area = np.linalg.norm(N, axis=-1)
    N /= area[..., None]
    E, Fm, G = (np.sum(u * v, -1) for u, v in ((Fx, Fx), (Fx, Fy), (Fy, Fy)))
    L, M, Nn = (np.sum(u * N, -1) for u in (Fxx, Fxy, Fyy))
    K = (L * Nn - M**2) / (E * G - Fm**2)
    ok = area > 0.3  # away from the singular curves, where sin(phi) -> 0
    assert ok.mean() > 0.5
    np.testing.assert_allclose(K[ok], -1.0, atol=1e-3)
    # asymptotic Chebyshev net: unit speed, and the second fundamental form has L = N = 0
    np.testing.assert_allclose(E, 1.0, atol=1e-4)
    np.testing.assert_allclose(G, 1.0, atol=1e-4)
    assert np.abs(L[ok]).max() < 1e-3 and np.abs(Nn[ok]).max() < 1e-3


@pytest.mark.parametrize("scale", [1e-300, 1e-8, 1e200])
def test_interpolation_on_an_axis_of_any_size_is_that_of_the_unit_axis(scale):
    """Before: on an axis of length 1e-300 the barycentric weights overflowed ("overflow
    encountered in divide") and every point was taken for a node."""
    from kviewer.core.smooth import ElementAxis

    breaks = np.array([-1.0, -0.25, 0.0, 0.5, 1.0])
    unit, small = ElementAxis(breaks, 12), ElementAxis(scale * breaks, 12)
    f = np.cos(3 * unit.flat) + unit.flat**3  # nodal values of a smooth function
    x = np.concatenate([np.linspace(-1, 1, 57), unit.flat[5:9]])  # nodes among them
    with np.errstate(over="raise", under="ignore"):
        got = small.interpolate(f, scale * x)
    np.testing.assert_allclose(got, unit.interpolate(f, x), rtol=0, atol=1e-12)
    np.testing.assert_allclose(unit.interpolate(f, x), np.cos(3 * x) + x**3, atol=1e-9)


def test_pipelines_share_the_smooth_solution_and_its_surfaces():
    """A second window (a second Pipeline) on the same data finds the frame march done:
    the same solution and the same read-only arrays, and the surface it shows equal to
    that of a pipeline with a store of its own."""
    from kviewer.core.pipeline import Pipeline, SmoothStore
    from kviewer.core.session import Session

    s = Session.from_preset("generic").replace(n=32)
    store = SmoothStore()
    one, two = Pipeline(store), Pipeline(store)
    F1 = one.smooth_frame(s).F
    assert two.smooth(s) is one.smooth(s)
    (nodes,) = store.surfaces_nodes(one.smooth(s), s.lam, [0])
    assert not nodes.flags.writeable
    with pytest.raises(ValueError):
        nodes[0, 0, 0] = 1.0
    np.testing.assert_array_equal(two.smooth_frame(s).F, F1)
    np.testing.assert_array_equal(Pipeline(SmoothStore()).smooth_frame(s).F, F1)
    other = s.replace(lam=1.3)  # another lambda: another surface of the same solution
    assert not np.array_equal(two.smooth_frame(other).F, F1)
    assert two.smooth(other) is one.smooth(s)
    first = one.smooth(s)
    for r in (1.0, 2.0, 3.0, 5.0):  # four other data: the store keeps the last four
        Pipeline(store).smooth(s.replace(r=r))
    assert one.smooth(s) is not first


def test_a_smooth_solution_asked_for_by_two_threads_at_once_is_solved_once(monkeypatch):
    """The window solves the smooth surface beside the net (Pipeline.prepare_smooth on
    one worker) while the smooth frame after the net asks for it on another: the second
    waits for the first's solve and its frame march instead of doing them again, and its
    frame equals that of a pipeline that did everything itself. A failed solve is not
    waited for forever: the next caller solves (and fails) on its own."""
    import threading
    import time

    import kviewer.core.pipeline as pipeline
    from kviewer.core.pipeline import Pipeline, SmoothStore
    from kviewer.core.session import Session
    from kviewer.core.smooth import SmoothSolution

    s = Session.from_preset("generic").replace(n=32)
    solves, marches = [], []
    solve, march = pipeline.solve_smooth, SmoothSolution.surfaces_nodes

    def slow_solve(*args, **kwargs):
        solves.append(threading.current_thread().name)
        time.sleep(0.3)  # long enough for the second thread to ask meanwhile
        return solve(*args, **kwargs)

    def counted_march(self, *args, **kwargs):
        marches.append(threading.current_thread().name)
        return march(self, *args, **kwargs)

    monkeypatch.setattr(pipeline, "solve_smooth", slow_solve)
    monkeypatch.setattr(SmoothSolution, "surfaces_nodes", counted_march)
    store = SmoothStore()
    prepare = threading.Thread(target=Pipeline(store).prepare_smooth, args=(s,), name="prepare")
    prepare.start()
    time.sleep(0.05)
    frame = Pipeline(store).smooth_frame(s)  # asks while the solve is running
    prepare.join()
    assert solves == ["prepare"] and marches == ["prepare"]
    np.testing.assert_array_equal(frame.F, Pipeline(SmoothStore()).smooth_frame(s).F)

    def failing(*args, **kwargs):
        solves.append("failed")
        time.sleep(0.2)
        raise ValueError("the smooth solve failed")

    monkeypatch.setattr(pipeline, "solve_smooth", failing)
    solves.clear()
    other = s.replace(r=2.0)
    errors = []

    def ask():
        try:
            Pipeline(store).smooth_frame(other)
        except ValueError as exc:
            errors.append(str(exc))

    threads = [threading.Thread(target=ask) for _ in range(2)]
    for t in threads:
        t.start()
        time.sleep(0.05)
    for t in threads:
        t.join(timeout=10)
    assert not any(t.is_alive() for t in threads)
    assert errors == ["the smooth solve failed"] * 2 and solves == ["failed"] * 2
