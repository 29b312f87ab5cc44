"""The numpy kernels (a small net's first solve, without numba) against numba's: kernel by
kernel on random fields, and whole nets (a 20-step chain; n = 1024) through the solver,
equal to rounding; and a first picture that never imports numba."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from kviewer.core import _kernels as NB
from kviewer.core import _kernels_np as NP
from kviewer.core.net import solve_net

RNG = np.random.default_rng(7)


def unit(*shape):
    return np.exp(1j * RNG.uniform(-np.pi, np.pi, shape))


def same(a, b, tol=1e-13):
    a, b = np.asarray(a), np.asarray(b)
    assert a.shape == b.shape
    assert np.max(np.abs(a - b)) <= tol * max(1.0, float(np.max(np.abs(b))))


def run_both(name, *args, out):
    """Kernel ``name`` of each implementation on copies of args; the outputs (indices)."""
    results = []
    for K in (NP, NB):
        copies = [a.copy() if isinstance(a, np.ndarray) else a for a in args]
        ret = getattr(K, name)(*copies)
        results.append([copies[k] for k in out] + ([ret] if ret is not None else []))
    for a, b in zip(*results, strict=True):
        same(a, b)


def test_hirota_band_and_the_baecklund_kernels_agree():
    n, m = 37, 23
    A, B = np.empty((n, m + 1), complex), np.empty((n + 1, m), complex)
    run_both("hirota_band", unit(n), unit(m), 0.0123, A, B, out=[3, 4])
    run_both("backlund_row0", unit(n), unit(1)[0], 0.04, np.empty(n + 1, complex), out=[3])
    run_both(
        "backlund_band",
        unit(n + 1),
        unit(n + 1, m),
        -0.03,
        np.empty((n + 1, m + 1), complex),
        out=[3],
    )


def test_the_frame_kernels_agree_on_a_chain():
    n1, m, R = 30, 17, 3
    psi = np.empty((n1, 4), complex)
    run_both("frame_row0", unit(n1 - 1), 0.07, 1.3, psi, out=[3])
    NB.frame_row0(unit(n1 - 1), 0.07, 1.3, psi)
    stages = np.array([0, 2, 3], dtype=np.int64)
    F = np.empty((3, n1, m + 1, 3))
    alpha = np.array([0.8, 1.7, -0.6])
    run_both(
        "frame_band", psi, unit(n1, m), -0.05, 0.7, unit(R, n1, m + 1), alpha, stages, F, out=[0, 7]
    )


def test_the_elementwise_kernels_agree():
    N = 101
    psi = np.concatenate([unit(N, 2), 0.3 * unit(N, 2)], axis=1)
    run_both("sym_many", psi, 0.9, np.empty((N, 3)), out=[2])
    run_both(
        "apply_many", unit(N), unit(N), unit(N), unit(N), psi, np.empty((N, 4), complex), out=[5]
    )
    Z = unit(9, 40)
    rows = np.array([0, 3, 11, 12, 30, 39], dtype=np.int64)
    for j0 in (0, 12, 39):
        run_both("angle_sums", Z, RNG.normal(size=9), j0, rows, 2.5, out=[])


@pytest.fixture
def kernels(monkeypatch):
    """Force one implementation on every solve: kernels(NP) or kernels(NB)."""

    def force(K):
        monkeypatch.setattr(NP, "pick", lambda vertices=None: K)

    return force


def both(kernels, solve):
    out = []
    for K in (NP, NB):
        kernels(K)
        out.append(solve())
    return out


def test_a_twenty_step_chain_solves_the_same_either_way(kernels):
    chain = [(0.6 + 0.1 * k, 0.3 * np.sin(k)) for k in range(20)]

    def solve():
        net = solve_net("0.8 + 0.3*sin(2*x)", "0.5 + 0.2*y", 1.5, (96, 80), backlund=chain)
        F = net.surfaces(0.8, [0, 7, 20])
        return F, net.phi(20), net.phi_at(20, np.arange(0, 97, 5), np.arange(0, 81, 4))

    (F1, p1, q1), (F2, p2, q2) = both(kernels, solve)
    diameter = np.ptp(F2[0].reshape(-1, 3), axis=0).max()
    assert np.max(np.abs(F1 - F2)) < 1e-11 * diameter
    same(p1, p2, 1e-12)
    same(q1, q2, 1e-12)


def test_a_net_of_1024_cells_a_side_solves_the_same_either_way(kernels):
    def solve():
        return solve_net("1 + 0.5*cos(x)", "0.7 + 0.4*sin(3*y)", 2.0, 1024).surfaces(1.2)

    F1, F2 = both(kernels, solve)
    assert np.max(np.abs(F1 - F2)) < 1e-11 * np.ptp(F2.reshape(-1, 3), axis=0).max()


def test_pick_takes_numba_for_a_large_net_and_for_every_net_once_loaded(monkeypatch):
    monkeypatch.setattr(NP, "_numba", False)
    monkeypatch.setattr(NP, "_spent", 0.0)
    assert NP.pick(NP.SMALL + 1) is NB
    assert NP.pick(NP.SMALL) is NP and NP.pick() is NP
    with NP.numba_here():
        assert NP.pick(100) is NB
    assert NP.pick(100) is NP
    NP.numba_loaded()
    assert NP.pick(100) is NB and NP.pick() is NB


def test_a_process_solving_many_small_nets_moves_to_numba(monkeypatch):
    """The ski-rental rule: numpy's kernels until they have taken RENT_S (a notebook's
    loop of small nets then runs at numba's speed; the bench's n = 128 row had become
    10x slower)."""
    monkeypatch.setattr(NP, "_numba", False)
    monkeypatch.setattr(NP, "_spent", 0.0)
    while NP.pick(129 * 129) is NP:
        solve_net("0.8", "0.5 + 0.2*y", 1.0, 128).surfaces()
    assert NP.RENT_S <= NP._spent < NP.RENT_S + 0.2
    assert NP.pick() is NB


def test_the_first_picture_of_a_process_never_imports_numba(tmp_path):
    """``kviewer render`` of a preset (net and smooth surface) solves without numba: its
    import and first kernel load were 0.7 s of a 3.5 s command."""
    code = (
        "import sys\n"
        "from kviewer.core.session import Session\n"
        "from kviewer.scene.render import render_session\n"
        f"s = Session.from_preset('generic')\n"
        f"render_session(s, {str(tmp_path / 'x.png')!r}, size=(320, 240))\n"
        "print('numba' in sys.modules)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip().splitlines()[-1] == "False"
    assert (tmp_path / "x.png").stat().st_size > 1000
