"""A net streamed in bands of rows gives what the held net gives: every stage's surface
and angle phi band by band (iter_net_rows), and the frames a picture shows of it
(Pipeline.net_frame(full=False)) at the shown vertices, without the full net."""

import numpy as np
import pytest

import kviewer.core.pipeline as pipeline
from kviewer.core.net import iter_net_rows, solve_net
from kviewer.core.session import Session

A0, B0 = "0.8 + 0.2*sin(x)", "0.6 + 0.1*x"
BOX = ((-2.0, 2.0), (-1.0, 3.0))
CHAIN = [(1.3, 0.2), (0.8, -0.4)]


@pytest.mark.parametrize("band", [1, 5, 64])
@pytest.mark.parametrize(
    "r,n,chain,stages",
    [
        (BOX, (40, 36), CHAIN, [2, 0, 1]),  # all four quadrants, stages in any order
        (2.0, 30, [], [-1]),  # the square [0, 2]^2: only upward bands
        (((-2.0, 0.0), (-2.0, 0.0)), 24, CHAIN[:1], [1, 0]),  # only downward bands
    ],
)
def test_the_bands_are_the_held_nets_surfaces_and_angles(r, n, chain, stages, band):
    net = solve_net(A0, B0, r, n, backlund=chain)
    F = net.surfaces(0.7, stages)
    phi = np.stack([net.phi(s) for s in stages])
    seen = np.zeros(net.shape[1], int)
    for j, Fb, Pb in iter_net_rows(A0, B0, r, n, lam=0.7, stages=stages, backlund=chain, band=band):
        m = Fb.shape[2]
        seen[j : j + m] += 1
        assert Fb.shape == (len(stages), net.shape[0], m, 3) and Pb.shape == Fb.shape[:3]
        # phi is summed band after band instead of over whole columns: rounding apart
        assert np.abs(Fb - F[:, :, j : j + m]).max() < 1e-12
        assert np.abs(Pb - phi[:, :, j : j + m]).max() < 1e-12
    assert (seen == 1).all()  # every row exactly once


@pytest.mark.parametrize("morph", [None, 0.6, 2.0])
@pytest.mark.parametrize("stages", [False, True])
def test_a_streamed_frame_is_the_held_frame_at_the_shown_vertices(monkeypatch, morph, stages):
    s = Session.from_preset("generic").replace(r=BOX, n=(96, 72), chain=tuple(CHAIN))
    s = s.replace(stage=1) if morph is None else s
    held = pipeline.Pipeline().net_frame(s, morph=morph, most=40, stages=stages)
    monkeypatch.setattr(pipeline, "KEEP_NET_VERTICES", 100)  # this net counts as large

    def no_solve(*a, **k):
        raise AssertionError("the full net was solved")

    monkeypatch.setattr(pipeline, "solve_net", no_solve)
    pipe = pipeline.Pipeline()
    streamed = pipe.net_frame(s, morph=morph, most=40, stages=stages, full=False)
    assert streamed.F_full is None and streamed.net is None and streamed.phi_full is None
    assert all(np.array_equal(a, b) for a, b in zip(held.shown, streamed.shown))
    assert streamed.F.shape == held.F.shape == (len(held.shown[0]), len(held.shown[1]), 3)
    assert len(held.shown[0]) <= 41 and len(held.shown[1]) <= 41
    pairs = [(held.F, streamed.F), (held.phi, streamed.phi), (held.F_prev, streamed.F_prev)]
    pairs += list(zip(held.axes, streamed.axes))
    pairs += list(zip(held.F_stages or (), streamed.F_stages or ()))
    assert (held.F_stages is None) == (streamed.F_stages is None) == (not stages)
    for a, b in pairs:
        assert a.shape == b.shape and np.abs(a - b).max() < 1e-10
    # the distance to the smooth surface at the shown vertices, measured without the net
    if morph is None:
        d_held = pipeline.Pipeline().smooth_frame(s, net=held, most=40).distance
        smooth = pipe.smooth_frame(s, net=streamed, most=40)
        assert smooth.max_distance is None  # not measured over vertices it never held
        assert np.abs(smooth.distance - d_held).max() < 1e-9


def test_a_streamed_frame_costs_the_shown_arrays_not_the_net():
    s = Session.from_preset("generic")
    held = pipeline.estimate_frame(s, 16384)
    streamed = pipeline.estimate_frame(s, 16384, most=64, full=False)
    assert held.memory > 20 * 2**30  # 268 million vertices held
    assert streamed.memory < 2**30


@pytest.mark.parametrize(
    "r,n,chain",
    [
        (BOX, (40, 36), CHAIN),  # rows on both sides of the origin's row
        (2.0, 30, []),  # the square [0, 2]^2: every row above j0 = 0
        (((-2.0, 0.0), (-2.0, 0.0)), 24, CHAIN[:1]),  # every row below j0 = ny
    ],
)
def test_phi_at_some_vertices_is_phi_there(r, n, chain):
    """KNet.phi_at (the sums up to the shown rows only) against KNet.phi (every vertex)."""
    net = solve_net(A0, B0, r, n, backlund=chain)
    rng = np.random.default_rng(5)
    nx, ny = net.grid.nx, net.grid.ny
    for ix, iy in (
        (np.arange(nx + 1), np.arange(ny + 1)),
        (np.arange(0, nx + 1, 7), np.arange(0, ny + 1, 5)),
        (np.sort(rng.choice(nx + 1, 9, replace=False)), np.sort(rng.choice(ny + 1, 6, False))),
        (np.array([net.grid.i0]), np.array([net.grid.j0])),
    ):
        for stage in range(len(chain) + 1):
            at = net.phi_at(stage, ix, iy)
            assert at.shape == (len(ix), len(iy))
            assert np.abs(at - net.phi(stage)[np.ix_(ix, iy)]).max() < 1e-12


def test_phi_of_a_twenty_step_chain_at_the_shown_vertices_of_a_large_net(monkeypatch):
    """A frame of a net too large to keep computes phi at its shown vertices only (every
    stage of a 20-step chain, a box around the origin): what the full arrays give there."""
    chain = tuple((1.1 + 0.05 * k, 0.3 * (-1) ** k) for k in range(20))
    s = Session.from_preset("generic").replace(r=BOX, n=(128, 96), chain=chain)
    monkeypatch.setattr(pipeline, "KEEP_NET_VERTICES", 100)  # this net counts as large
    frame = pipeline.Pipeline().net_frame(s, most=40)
    assert frame.phi_full is None
    net = solve_net(s.a0, s.b0, s.r, s.n, backlund=chain)
    full = net.phi(20)[np.ix_(*frame.shown)]
    assert np.abs(frame.phi - full).max() < 1e-11
    assert np.ptp(full) > 1.0  # phi varies: the comparison means something
