"""Twenty-step Baecklund chains (the longest a session may hold) are as accurate as one step.

Against an independent solver (real angles, root finding, explicit matrices:
:mod:`tests.core.reference_net`), and through the invariants of every stage: the constant
Baecklund distance 2 lam alpha / (alpha^2 + lam^2), Hirota's equation and the zero-curvature
condition on every square, edge fields on the unit circle. Before the kernels pulled their
products back onto the unit circle, a stage's fields left it n times further than the last
stage's: on 64 cells the 10th stage was off by 1e1 and the 12th was NaN.
"""

import numpy as np
import pytest

from kviewer.core import solve_net
from kviewer.core.instruments import square_residuals
from kviewer.core.net import MAX_CHAIN

from .reference_net import ReferenceNet

GENERIC = ("0.5 + 0.4*sin(1.3*x)", "1.1 + 0.3*cos(2*x)")
CONSTANT = (0.3, 0.7)


def chain(seed: int, steps: int = MAX_CHAIN) -> list[tuple[float, float]]:
    rng = np.random.default_rng(seed)
    alphas, thetas = rng.uniform(0.4, 2.2, steps), rng.uniform(0, 3, steps)
    return [(float(a), float(t)) for a, t in zip(alphas, thetas)]


@pytest.mark.parametrize(
    "data, r, n",
    [
        (CONSTANT, 2.0, 16),
        (GENERIC, 2.0, 16),
        (GENERIC, ((-1.0, 1.0), (-1.5, 1.0)), (16, 20)),
        (CONSTANT, ((-2.0, 0.0), (-1.0, 1.0)), (12, 24)),
    ],
    ids=["constant-square", "generic-square", "generic-box", "constant-rectangular-lattice"],
)
def test_every_stage_of_a_twenty_step_chain_matches_an_independent_solver(data, r, n):
    steps = chain(len(str(r)))
    ref = ReferenceNet(*data, r, n, steps)
    net = solve_net(*data, r, n, backlund=steps)
    for lam in (1.0, 0.7):
        F, F_ref = net.surfaces(lam), ref.surfaces(lam)
        err = np.abs(F - F_ref).max(axis=(1, 2, 3))
        assert err.max() < 1e-9, err  # the reference's finite difference in lambda: 1e-11
    for k in range(1, len(steps) + 1):
        assert np.abs(net.phi(k) - net.phi(k - 1) - 2 * ref.theta[k]).max() < 1e-9


@pytest.mark.parametrize(
    "data, r, n",
    [
        (CONSTANT, ((0.0, 4.0), (0.0, 0.25)), (4096, 8)),
        (GENERIC, ((-2.0, 2.0), (-0.25, 0.25)), (4096, 16)),
        (GENERIC, 2.0, 128),
    ],
    ids=["constant-long-rows", "generic-box-long-rows", "generic-square"],
)
def test_every_stage_of_a_twenty_step_chain_keeps_its_invariants(data, r, n):
    steps = chain(7)
    net = solve_net(*data, r, n, backlund=steps)
    for field in (net.A, net.B, net.T):
        assert np.abs(np.abs(field) - 1).max() < 1e-14
    for lam in (1.0, 2.5):
        F = net.surfaces(lam)
        for k, (alpha, _) in enumerate(steps):
            d = np.linalg.norm(F[k + 1] - F[k], axis=-1)
            assert np.abs(d - 2 * lam * alpha / (alpha**2 + lam**2)).max() < 1e-12, k + 1
    for stage in range(len(steps) + 1):
        res = square_residuals(net, stage=stage, lam=0.8)
        assert res.hirota.max() < 1e-13, stage
        assert res.hirota_b.max() < 1e-13, stage
        assert res.zero_curvature.max() < 1e-13, stage
