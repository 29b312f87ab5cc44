"""From a session to the arrays a view shows, with caches keyed by what each step reads.

The steps and what invalidates them:

* the discrete net (Hirota + Baecklund angles): curves, r, n, sampling, chain;
* its surfaces F_lambda: additionally lambda (cheap: frame + Sym only);
* the smooth solution: curves, r, chain (not n, not lambda);
* the smooth surface at the net's vertices: additionally n, lambda and the stage; these
  frames are kept, most recent first, within a byte budget, so that an animation that
  loops finds them again.

One :class:`Pipeline` belongs to one thread (the app gives each worker its own).
"""

from __future__ import annotations

import threading
import time
from collections import OrderedDict
from dataclasses import dataclass

import numpy as np

from .net import KNet, solve_net
from .session import Session
from .smooth import SmoothSolution, solve_smooth

__all__ = ["NetFrame", "Pipeline", "SmoothFrame"]


@dataclass
class NetFrame:
    """What the view shows of the discrete net.

    F : float (n + 1, n + 1, 3), the shown stage; F_prev: the stage before it or None;
    phi : float (n + 1, n + 1), the angle of the shown stage on vertices.
    """

    n: int
    lam: float
    stage: int
    F: np.ndarray
    F_prev: np.ndarray | None
    phi: np.ndarray
    solve_ms: float
    data: tuple = ()
    sampling: str = ""

    def matches(self, other: NetFrame | SmoothFrame | None) -> bool:
        """Whether ``other`` shows the same data, grid, lambda and stage."""
        return other is not None and (self.data, self.n, self.lam, self.stage) == (
            other.data,
            other.n,
            other.lam,
            other.stage,
        )


@dataclass
class SmoothFrame(NetFrame):
    """The smooth surface of the same data at the vertices of the n x n net."""


def _net_key(s: Session, n: int):
    return (s.a0, s.b0, s.r, n, s.sampling, s.chain)


def _smooth_key(s: Session):
    return (s.a0, s.b0, s.r, s.chain)


def data_key(s: Session) -> tuple:
    """What both the net and the smooth surface are computed from."""
    return _smooth_key(s)


class Pipeline:
    """Caching evaluator of sessions (see the module docstring)."""

    def __init__(self) -> None:
        self._net: tuple[object, KNet] | None = None
        self._smooth: tuple[object, SmoothSolution, tuple] | None = None
        # smooth frames by (data, n, lambda, stage), most recent last: an animation that
        # loops finds its frames here after the first pass
        self._smooth_frames: OrderedDict[tuple, SmoothFrame] = OrderedDict()
        self.smooth_cache_bytes = 256 * 2**20
        self._lock = threading.Lock()  # the kept frames may be looked up from another thread

    def net(self, s: Session, n: int | None = None) -> KNet:
        n = s.n if n is None else n
        key = _net_key(s, n)
        if self._net is None or self._net[0] != key:
            self._net = (key, solve_net(s.a0, s.b0, s.r, n, backlund=s.chain, sampling=s.sampling))
        return self._net[1]

    def net_frame(
        self, s: Session, n: int | None = None, lam: float | None = None, morph: float | None = None
    ) -> NetFrame:
        """The shown stage of the net (n defaults to the session's, lam likewise).

        morph : a stage parameter u in [0, R]; the frame then blends stages floor(u) and
        floor(u) + 1 vertex by vertex (the Baecklund animation), F_prev is stage floor(u).
        """
        t = time.perf_counter()
        net = self.net(s, n)
        lam = s.lam if lam is None else lam
        if morph is None:
            stage = s.shown_stage
            stages = [stage - 1, stage] if stage > 0 else [stage]
            F = net.surfaces(lam, stages)
            F_now, F_prev, phi = F[-1], (F[0] if stage > 0 else None), net.phi(stage)
        else:
            stage = float(morph)
            k, w = _blend(stage, len(s.chain))
            F = net.surfaces(lam, [k, k + 1])
            F_now, F_prev = (1 - w) * F[0] + w * F[1], F[0]
            phi = (1 - w) * net.phi(k) + w * net.phi(k + 1)
        return NetFrame(
            n=net.n,
            lam=lam,
            stage=stage,
            F=F_now,
            F_prev=F_prev,
            phi=phi,
            solve_ms=(time.perf_counter() - t) * 1e3,
            data=data_key(s),
            sampling=s.sampling,
        )

    def smooth(self, s: Session, lam_range=(1.0,)) -> SmoothSolution:
        """The smooth solution (cached). Its elements are sized for ``lam_range``; a
        solution sized for other lambdas is kept as long as its frames converge."""
        key = _smooth_key(s)
        if self._smooth is None or self._smooth[0] != key:
            self._smooth = (
                key,
                solve_smooth(s.a0, s.b0, s.r, backlund=s.chain, lam_range=lam_range),
                tuple(lam_range),
            )
        return self._smooth[1]

    def _smooth_nodes(
        self, s: Session, lam: float, stages: list[int]
    ) -> tuple[SmoothSolution, list[np.ndarray]]:
        """F_lambda of ``stages`` (ascending) at the nodes, one frame march for all."""
        sol = self.smooth(s, lam_range=(lam, 1.0))
        try:
            return sol, sol.surfaces_nodes(lam, stages)
        except RuntimeError:
            if lam in self._smooth[2]:
                raise
            # elements too long for this lambda: re-solve with elements sized for it
            self._smooth = None
            sol = self.smooth(s, lam_range=(lam, 1.0))
            return sol, sol.surfaces_nodes(lam, stages)

    def smooth_frame(
        self, s: Session, n: int | None = None, lam: float | None = None, morph: float | None = None
    ) -> SmoothFrame:
        """The smooth surface of the shown stage (or of the blend ``morph``, as in
        :meth:`net_frame`) at the vertices of the n x n net."""
        t = time.perf_counter()
        n = s.n if n is None else n
        lam = s.lam if lam is None else lam
        stage = s.shown_stage if morph is None else float(morph)
        key = (_smooth_key(s), n, lam, stage)
        cached = self.kept_smooth_frame(s, n, lam, morph)
        if cached is not None:
            return cached

        if morph is None:
            stages, weights = ([stage - 1, stage], (0.0, 1.0)) if stage > 0 else ([stage], (1.0,))
        else:
            k, w = _blend(stage, len(s.chain))
            stages, weights = [k, k + 1], (1 - w, w)
        sol, nodes = self._smooth_nodes(s, lam, stages)
        grids = [sol.on_grid(v, n) for v in nodes]
        F = sum(w * g for w, g in zip(weights, grids))
        Fp = grids[0] if len(grids) > 1 else None
        b = sum(w * sol.b[k] for w, k in zip(weights, stages))
        phi = sol.on_grid(b, n)  # the smooth b is phi itself
        ms = (time.perf_counter() - t) * 1e3
        frame = SmoothFrame(n, lam, stage, F, Fp, phi, ms, data_key(s))
        self._remember(key, frame)
        return frame

    def kept_smooth_frame(
        self, s: Session, n: int | None = None, lam: float | None = None, morph: float | None = None
    ) -> SmoothFrame | None:
        """A smooth frame computed before (same arguments as :meth:`smooth_frame`), or
        None; never computes. Safe to call from another thread."""
        n = s.n if n is None else n
        lam = s.lam if lam is None else lam
        stage = s.shown_stage if morph is None else float(morph)
        key = (_smooth_key(s), n, lam, stage)
        with self._lock:
            frame = self._smooth_frames.get(key)
            if frame is not None:
                self._smooth_frames.move_to_end(key)
            return frame

    def _remember(self, key: tuple, frame: SmoothFrame) -> None:
        """Keep the frame; forget the oldest beyond the byte budget and other data."""

        def size(f: SmoothFrame) -> int:
            return f.F.nbytes * (2 if f.F_prev is not None else 1) + f.phi.nbytes

        with self._lock:
            frames = self._smooth_frames
            for k in [k for k in frames if k[0] != key[0]]:  # frames of other data are dead
                del frames[k]
            frames[key] = frame
            while len(frames) > 1 and sum(map(size, frames.values())) > self.smooth_cache_bytes:
                frames.popitem(last=False)


def _blend(u: float, steps: int) -> tuple[int, float]:
    """Stage floor(u) and the weight of the next one, for u in [0, steps]."""
    if steps < 1:
        raise ValueError("the Baecklund animation needs a chain of at least one step")
    u = min(max(u, 0.0), float(steps))
    k = min(int(u), steps - 1)
    return k, u - k
