"""From a session to the arrays a view shows, with caches keyed by what each step reads.

What a frame is, is said in one place: :class:`FrameKey` (data, n, lambda, stage or
Baecklund blend, sampling), built by :meth:`FrameKey.of`; whether the smooth surface is
needed, in one place: :func:`needs_smooth`.

The steps and what invalidates them:

* the discrete net (Hirota + Baecklund angles): curves, r, n, sampling, chain;
* its surfaces F_lambda: additionally lambda (cheap: frame + Sym only);
* the smooth solution: curves, r, chain (not n, not lambda) and the polynomial degree;
  while a knot is dragged, the smooth surface is previewed by extrapolating the nets of
  n and 2n cells (Richardson; :data:`PREVIEW_ORDER`), a large net at a low degree;
* the smooth surface at the net's vertices: additionally n, lambda and the stage; these
  frames are kept, most recent first, within a byte budget, so that an animation that
  loops finds them again.
* the smooth normals at the solution's nodes (the Gauss map's reference,
  :meth:`Pipeline.smooth_normals`): the solution, lambda and the stage.

A view asks for frames with ``most=DISPLAY_MAX``: the solve and the distance to the smooth
surface use the full n, the arrays it shows have at most ``most`` cells a side (every k-th
vertex). Exports ask for the full arrays (the default). Pictures and movies ask for
``most`` cells a side (one a pixel, :func:`~kviewer.core.budget.picture_cells`) with
``full=False``: a net too large to keep is then streamed in bands of rows and only its
shown vertices are kept (:func:`~kviewer.core.net.iter_net_rows`), so that a picture of
a net of 16384^2 cells needs the memory of the picture, not of the net;
:func:`estimate_frame` says what a frame costs before it is asked for.

Long steps call ``cancel()`` between phases (a job's cancellation check), so that a solve
overtaken by a newer edit stops early. One :class:`Pipeline` belongs to one thread at a
time; its kept smooth frames may be looked up from any thread.
"""

from __future__ import annotations

import math
import threading
import time
import weakref
from collections import OrderedDict
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field, replace

import numpy as np

from .budget import Estimate, picture_cells, picture_estimate
from .grid import Grid, check_cells, check_grid
from .instruments import frame_normals
from .net import KNet, iter_net_rows, net_bytes_per_vertex, solve_net
from .session import Session, cells_spec
from .smooth import SmoothSolution, estimate_smooth, solve_smooth

__all__ = [
    "DISPLAY_MAX",
    "PREVIEW_DEGREE",
    "FrameKey",
    "NetFrame",
    "Pipeline",
    "SmoothFrame",
    "check_finite",
    "display_indices",
    "shown_indices",
    "estimate_frame",
    "estimate_net",
    "estimate_picture",
    "estimate_smooth_frame",
    "needs_smooth",
]

# cells a side a view shows; beyond, every k-th vertex. One render of a 512 x 512 net with
# its translucent smooth surface costs 250-350 ms in software OpenGL (llvmpipe), 256 x 256
# about a quarter of that
DISPLAY_MAX = 256
# the smooth preview while dragging is extrapolated from the nets of n and 2n cells
# (Richardson), the net's error being c eps^p + O(eps^(p + 1)) with p = 2 for midpoint
# and p = 1 for vertex sampling (the slopes of Fig. 3). Measured at n = 128 on the
# presets, 1e-8 to 4e-5 of the surface's diameter from the exact smooth surface (vertex
# sampling: 1e-4), in 3-7 ms where the spectral preview took 55-115 ms
PREVIEW_ORDER = {"midpoint": 2, "vertex": 1}
# nets beyond this many cells a side (the finer one is 2n) are previewed spectrally, at
# a low polynomial degree: 3e-7 (Amsler) to 3e-9 (generic) from the full-degree surface
PREVIEW_EXTRAPOLATED = 512
PREVIEW_DEGREE = 8
SMOOTH_DEGREE = 20  # the exact smooth surface's (a frame that is not a preview)
# a frame keeps its solved net (for the vertex inspector's residuals) up to this many
# vertices: beyond, holding it beside the next solve would double the memory of a big net
KEEP_NET_VERTICES = 1025**2
# measured cost of a net frame (solve, one F_lambda, phi) on this project's 2-core machine
NET_NS_PER_VERTEX = 200.0
# measured: a streamed frame (the bands' solve, F and phi, the shown rows kept), generic
# preset at n = 4096, band 64: 330 ns a vertex with a parallel job beside it
STREAM_NS_PER_VERTEX = 400.0
STREAM_BAND_VERTICES = 2**18  # vertices a band of a streamed frame holds (about 100 MiB)


def _nothing() -> None:
    return None


@dataclass(frozen=True)
class FrameKey:
    """What one frame shows. ``stage`` is an int (a stage of the chain) or a float u
    (the blend of stages floor(u) and floor(u) + 1 of the Baecklund animation)."""

    data: tuple
    n: int | tuple[int, int]  # the session's form: n, or (nx, ny)
    lam: float
    stage: float
    sampling: str

    @classmethod
    def of(
        cls,
        s: Session,
        n: int | None = None,
        lam: float | None = None,
        morph: float | None = None,
    ) -> FrameKey:
        return cls(
            data=(s.a0, s.b0, s.r, s.chain),
            n=s.n if n is None else cells_spec(n),
            lam=s.lam if lam is None else float(lam),
            stage=s.shown_stage if morph is None else float(morph),
            sampling=s.sampling,
        )


def needs_smooth(s: Session) -> bool:
    """The smooth surface is computed only while it is shown or colours the net."""
    return s.display.show_smooth or s.display.color_by == "distance"


def display_indices(n: int, most: int | None = DISPLAY_MAX) -> np.ndarray:
    """Vertex indices 0..n a view shows: all of them for n <= most, else every k-th
    (k = ceil(n / most)) and the last one."""
    if most is None or n <= most:
        return np.arange(n + 1)
    k = -(-n // most)
    idx = np.arange(0, n + 1, k)
    return idx if idx[-1] == n else np.append(idx, n)


def shown_indices(n, most: int | None = DISPLAY_MAX) -> tuple[np.ndarray, np.ndarray]:
    """The vertex indices a view shows along x and along y (:func:`display_indices` of
    nx and of ny), for n or (nx, ny) cells."""
    nx, ny = check_cells(n)
    return display_indices(nx, most), display_indices(ny, most)


def estimate_frame(
    s: Session,
    n=None,
    *,
    most: int | None = None,
    full: bool = True,
    stages: bool = False,
) -> Estimate:
    """What :meth:`Pipeline.net_frame` (same arguments) costs: the net held (``full``, or
    a net small enough to keep), or streamed in bands, and the shown arrays; before any
    allocation (ValueError for cells that are none)."""
    nx, ny = check_cells(s.n if n is None else n)
    v = (nx + 1) * (ny + 1)
    R = len(s.chain)
    S = R + 1 if stages else 2  # the stages a frame evaluates
    mx, my = (len(i) for i in shown_indices((nx, ny), most))
    shown = (S + 3) * 32 * mx * my  # F and phi of each stage, the blend, its copies
    cells = f"n = {nx}" if nx == ny else f"{nx} x {ny} cells"
    if full or v <= KEEP_NET_VERTICES:
        seconds, memory = estimate_net((nx, ny), S)
        return Estimate(f"a net of {cells}", seconds, int(memory + shown * (mx * my < v)))
    band = _band(nx) + 1
    # per vertex of a band: A, B, T, F and phi of each stage, phi's sums and the copies
    memory = (96 + 16 * R + 64 * S) * (nx + 1) * band + shown + 48 * (nx + ny) * S
    seconds = STREAM_NS_PER_VERTEX * 1e-9 * v * (1 + 0.3 * R)
    return Estimate(f"a net of {cells} (streamed)", seconds, int(memory))


def estimate_picture(s: Session, size, scale: int = 1, fmt: str = "png") -> Estimate:
    """What a picture of the session's 3D view costs (``kviewer render``): the renderer
    and its buffers (:func:`~kviewer.core.budget.picture_estimate`), the net at the
    picture's display budget, streamed (:func:`estimate_frame`), and the smooth surface
    if it is shown; ValueError for a size that is none, before any work."""
    picture = picture_estimate(size, scale, fmt)
    net = estimate_frame(
        s, most=picture_cells(size, scale), full=False, stages=s.display.show_chain
    )
    est = picture + net
    if needs_smooth(s):
        est = est + estimate_smooth_frame(s)
    return replace(est, what=f"{picture.what} of {net.what}")


def estimate_smooth_frame(s: Session) -> Estimate:
    """The smooth solve of a session (:func:`~kviewer.core.smooth.estimate_smooth`) as an
    Estimate; ValueError for data it cannot solve."""
    sm = estimate_smooth(s.a0, s.b0, s.r, backlund=s.chain, lam_range=(s.lam, 1.0))
    return Estimate("the smooth surface", sm.seconds, int(sm.bytes))


def _band(nx: int) -> int:
    """Rows a band of a streamed frame of nx cells along x holds."""
    return max(8, min(1024, STREAM_BAND_VERTICES // (nx + 1)))


def estimate_net(n, stages: int = 1) -> tuple[float, float]:
    """Rough (seconds, bytes) of a net frame with n (or (nx, ny)) cells and ``stages``
    surfaces, for asking before a very large solve."""
    nx, ny = check_cells(n)
    v = (nx + 1) * (ny + 1)
    seconds = NET_NS_PER_VERTEX * 1e-9 * v * (1 + 0.3 * (stages - 1))
    return seconds, (net_bytes_per_vertex(stages - 1) + 32) * v  # + F_full and phi


class _Keyed:
    """n, lambda and stage of a frame, read from its key."""

    key: FrameKey

    @property
    def n(self) -> int | tuple[int, int]:
        return self.key.n

    @property
    def grid(self) -> Grid:
        """The lattice of the frame (the key's n on the session's box)."""
        return check_grid(self.key.data[2], self.key.n)

    @property
    def lam(self) -> float:
        return self.key.lam

    @property
    def stage(self) -> float:
        return self.key.stage


@dataclass
class NetFrame(_Keyed):
    """What a view shows of the discrete net.

    F : float (mx + 1, my + 1, 3), the shown stage at the shown vertices (every vertex
    unless the frame was asked for with a display budget: :func:`shown_indices`);
    F_prev: the stage before it or None; phi : float (mx + 1, my + 1), the angle of the
    shown stage; F_full : float (nx + 1, ny + 1, 3), the shown stage at every vertex (the
    same array as F when nothing is left out), None for a frame streamed without the
    full net (``net_frame(full=False)``); session : the session it was computed from;
    axes : the shown stage on the x-axis row j0 and the y-axis column i0 at every vertex,
    float (nx + 1, 3) and (ny + 1, 3).
    """

    key: FrameKey
    F: np.ndarray
    F_prev: np.ndarray | None
    phi: np.ndarray
    F_full: np.ndarray | None
    solve_ms: float
    session: Session | None = None
    # every stage 0..R of the chain at the shown vertices, when asked for (``stages``)
    F_stages: tuple[np.ndarray, ...] | None = None
    # the solved net and phi at every vertex, kept up to KEEP_NET_VERTICES (else None)
    net: KNet | None = None
    phi_full: np.ndarray | None = None
    # the full lattice's vertex indices (along x, along y) that F shows
    shown: tuple[np.ndarray, np.ndarray] | None = None
    axes: tuple[np.ndarray, np.ndarray] | None = None

    def matches(self, other: NetFrame | SmoothFrame | None) -> bool:
        """Whether ``other`` is a frame of the same key."""
        return other is not None and other.key == self.key


@dataclass
class SmoothFrame(_Keyed):
    """The smooth surface of a frame key at the shown vertices of its net.

    distance : float (mx + 1, my + 1), |F^eps - F| at the shown vertices, and
    max_distance its maximum over every vertex of the full net; both None when the frame
    was computed without its net, max_distance None with a streamed net (no full
    arrays). preview : a preview (extrapolated from nets, or at a low degree). phi : the
    smooth phi at the shown vertices; None in an extrapolated preview (a drag shows no
    smooth phi, and the fine net's phi costs as much as the rest of the preview).
    """

    key: FrameKey
    F: np.ndarray
    phi: np.ndarray | None
    solve_ms: float
    distance: np.ndarray | None = None
    max_distance: float | None = None
    preview: bool = False
    nbytes: int = field(default=0, repr=False)


class SmoothStore:
    """Smooth solutions and their surfaces at the nodes, shared by the pipelines of a
    process (:data:`SMOOTH_STORE`): a new window, a preset chosen again and the window's
    workers ask for the same arrays, and the frame march at a lambda takes about a
    second. Safe from any thread; the ``most`` solutions asked for last are kept, each
    with its ``surfaces`` most recent surfaces (read-only arrays). What one thread is
    computing, another thread asking for it waits for (the window solves the smooth
    surface beside the net, and the smooth frame after the net asks for it again)."""

    def __init__(self, most: int = 4, surfaces: int = 8) -> None:
        self.most, self.surfaces = most, surfaces
        self._lock = threading.Lock()
        # (data, degree, the lambdas its elements are sized for) -> (solution, those
        # lambdas, surfaces, lambdas its frames failed at); a far lambda's solution (finer
        # elements) is kept beside the one sized for lambda = 1, not instead of it
        self._items: OrderedDict[tuple, tuple[SmoothSolution, tuple, OrderedDict, list]] = (
            OrderedDict()
        )
        self._computing: dict[tuple, threading.Event] = {}

    def _once(self, key: tuple, lookup: Callable, compute: Callable):
        """``lookup()`` (under the lock; None: not kept), else ``compute()``, by one
        thread at a time for ``key``: the others wait for it and look again (and compute
        it themselves if it failed there)."""
        while True:
            with self._lock:
                have = lookup()
                if have is not None:
                    return have
                busy = self._computing.get(key)
                if busy is None:
                    busy = self._computing[key] = threading.Event()
                    break
            busy.wait()
        try:
            return compute()
        finally:
            with self._lock:
                del self._computing[key]
            busy.set()

    def solution(self, s: Session, lam_range, degree: int) -> tuple[SmoothSolution, tuple]:
        """A solution of ``s`` at ``degree`` for the lambdas ``lam_range`` and the lambdas
        its elements are sized for: of those kept, the one with the fewest elements whose
        frames have not failed at a lambda as far from 1 (frames converge on elements
        sized for other lambdas too: an animation's next lambda is not solved again),
        else one solved with elements sized for ``lam_range``."""
        data = (s.a0, s.b0, s.r, s.chain, degree)
        lo, hi = min(lam_range), max(lam_range)

        def usable(fails: list) -> bool:
            return not any(lo <= f if f < 1 else hi >= f for f in fails)

        def lookup():
            kept = [(k, v) for k, v in self._items.items() if k[:-1] == data and usable(v[3])]
            if not kept:
                return None
            k, v = min(kept, key=lambda kv: kv[1][0].x.nodes.size * kv[1][0].y.nodes.size)
            self._items.move_to_end(k)
            return v[0], v[1]

        def compute():
            sol = solve_smooth(
                s.a0, s.b0, s.r, backlund=s.chain, lam_range=lam_range, degree=degree
            )
            with self._lock:
                self._items[(*data, tuple(lam_range))] = (sol, tuple(lam_range), OrderedDict(), [])
                while len(self._items) > self.most:
                    self._items.popitem(last=False)
            return sol, tuple(lam_range)

        return self._once(("solution", *data), lookup, compute)

    def failed(self, sol: SmoothSolution, lam: float) -> None:
        """The frames of ``sol`` did not converge at ``lam``: it is not offered again for
        lambdas as far from 1 (:meth:`solution` gives another, or solves one)."""
        with self._lock:
            for v in self._items.values():
                if v[0] is sol:
                    v[3].append(float(lam))

    def forget(self, sol: SmoothSolution | None = None) -> None:
        """Forget ``sol`` (every solution when None: the app bench times fresh solves)."""
        with self._lock:
            for key in [k for k, v in self._items.items() if sol is None or v[0] is sol]:
                del self._items[key]

    def surfaces_nodes(self, sol: SmoothSolution, lam: float, stages: list[int]) -> list:
        """``sol.surfaces_nodes(lam, stages)``, kept with the solution."""
        key = (float(lam), tuple(stages))

        def kept() -> OrderedDict | None:
            return next((v[2] for v in self._items.values() if v[0] is sol), None)

        def lookup():
            have = kept()
            if have is None or key not in have:
                return None
            have.move_to_end(key)
            return have[key]

        def compute():
            out = sol.surfaces_nodes(lam, stages)
            for F in out:
                F.setflags(write=False)  # shared: nobody may change it
            with self._lock:
                have = kept()
                if have is not None:
                    have[key] = out
                    while len(have) > self.surfaces:
                        have.popitem(last=False)
            return out

        return self._once(("surfaces", id(sol), *key), lookup, compute)


SMOOTH_STORE = SmoothStore()
"""The smooth solutions every :class:`Pipeline` of this process shares by default."""


class Pipeline:
    """Caching evaluator of sessions (see the module docstring); ``store``: where its
    smooth solutions are kept (:data:`SMOOTH_STORE` by default)."""

    def __init__(self, store: SmoothStore | None = None) -> None:
        self._net: tuple[object, KNet] | None = None
        self._store = SMOOTH_STORE if store is None else store
        # smooth frames by (key, preview, most), most recent last: an animation that
        # loops finds its frames here after the first pass
        self._smooth_frames: OrderedDict[tuple, SmoothFrame] = OrderedDict()
        self.smooth_cache_bytes = 256 * 2**20
        # the smooth normals at the solution's nodes, by (solution, lambda, stage), the
        # last four: a change of n, of the sampling or of the display marches no frame
        self._node_normals: OrderedDict[tuple, tuple[weakref.ref, np.ndarray]] = OrderedDict()
        self._lock = threading.Lock()

    @staticmethod
    def _net_key(s: Session, n) -> tuple:
        return (s.a0, s.b0, s.r, n, s.sampling, s.chain)

    def adopt(self, frame: NetFrame | None) -> None:
        """Take the solved net a frame kept (another pipeline's) as this one's, so that
        asking for the same net does not solve it again. Call it only while no other
        thread uses this pipeline."""
        if frame is not None and frame.net is not None and frame.session is not None:
            self._net = (self._net_key(frame.session, frame.key.n), frame.net)

    def net(self, s: Session, n: int | None = None) -> KNet:
        n = s.n if n is None else n
        key = self._net_key(s, n)
        if self._net is None or self._net[0] != key:
            self._net = None  # let the old net go before the new one is allocated
            self._net = (key, solve_net(s.a0, s.b0, s.r, n, backlund=s.chain, sampling=s.sampling))
        return self._net[1]

    def net_frame(
        self,
        s: Session,
        n: int | None = None,
        lam: float | None = None,
        morph: float | None = None,
        *,
        most: int | None = None,
        cancel: Callable[[], None] = _nothing,
        stages: bool = False,
        full: bool = True,
    ) -> NetFrame:
        """The shown stage of the net (n defaults to the session's, lam likewise).

        morph : a stage parameter u in [0, R]; the frame then blends stages floor(u) and
        floor(u) + 1 vertex by vertex (the Baecklund animation), F_prev is stage floor(u).
        most : display budget (cells a side of the arrays shown), None for all.
        stages : also every stage of the chain at the shown vertices (``F_stages``), for
        a view of the chain together.
        full : False for a frame that needs only the shown vertices (a picture, a movie):
        a net of more than KEEP_NET_VERTICES is then streamed in bands of rows, never
        held (the frame has no F_full, net or phi_full); see :func:`estimate_frame`.
        """
        t = time.perf_counter()
        key = FrameKey.of(s, n, lam, morph)
        want, weights = _shown_stages(s, key)
        every = list(range(len(s.chain) + 1)) if stages else []
        ix, iy = shown_indices(key.n, most)
        nx, ny = check_cells(key.n)
        if not full and (nx + 1) * (ny + 1) > KEEP_NET_VERTICES:
            return self._streamed_frame(s, key, want, weights, every, (ix, iy), cancel, t)
        net = self.net(s, key.n)
        cancel()
        keep = (nx + 1) * (ny + 1) <= KEEP_NET_VERTICES
        if keep:
            F = net.surfaces(key.lam, want)
            phi = phi_full = _mix([net.phi(k) for k in want], weights)  # for the inspector
        else:  # phi only where it is shown, beside the surface (both kernels free the GIL)
            with ThreadPoolExecutor(1) as beside:
                shown_phi = beside.submit(lambda: [net.phi_at(k, ix, iy) for k in want])
                F = net.surfaces(key.lam, want)
                phi, phi_full = _mix(shown_phi.result(), weights), None
        F_now, F_prev = _mix(F, weights), (F[0] if len(want) == 2 else None)
        del F
        cancel()
        check_finite(F_now, "the net")
        g = net.grid
        axes = (F_now[:, g.j0].copy(), F_now[g.i0, :].copy())
        whole = len(ix) * len(iy) == F_now.shape[0] * F_now.shape[1]
        if not whole:
            sub = np.ix_(ix, iy)
            shown, prev = F_now[sub], (None if F_prev is None else F_prev[sub])
            phi = phi[sub] if keep else phi
        else:
            shown, prev = F_now, F_prev
        F_stages = None
        if every:
            F_stages = tuple(
                G if whole else G[np.ix_(ix, iy)] for G in net.surfaces(key.lam, every)
            )
        ms = (time.perf_counter() - t) * 1e3
        return NetFrame(
            key, shown, prev, phi, F_now, ms, s, F_stages,
            net if keep else None, phi_full, (ix, iy), axes,
        )  # fmt: skip

    def _streamed_frame(self, s, key, want, weights, every, shown, cancel, t) -> NetFrame:
        """:meth:`net_frame` from the net streamed in bands (``full=False``): the stages
        ``want`` mixed by ``weights`` and the stages ``every``, at the vertices
        ``shown`` = (ix, iy) of each band's rows, and the axes at every vertex."""
        ix, iy = shown
        g = check_grid(s.r, key.n)
        order = sorted(set(want) | set(every))
        S = len(order)
        F = np.empty((S, len(ix), len(iy), 3))
        P = np.empty((S, len(ix), len(iy)))
        row, col = np.empty((S, g.nx + 1, 3)), np.empty((S, g.ny + 1, 3))
        bands = iter_net_rows(
            s.a0, s.b0, s.r, key.n, lam=key.lam, stages=order, backlund=s.chain,
            sampling=s.sampling, band=_band(g.nx),
        )  # fmt: skip
        for j, Fb, Pb in bands:
            m = Fb.shape[2]
            if not math.isfinite(float(np.sum(Fb))):  # NaN and inf survive a sum
                raise ValueError(
                    f"the discrete surface is not finite at lambda = {key.lam:g}: "
                    "try a lambda nearer 1"
                )
            cols = np.flatnonzero((iy >= j) & (iy < j + m))
            F[:, :, cols] = Fb[:, ix[:, None], iy[cols] - j]
            P[:, :, cols] = Pb[:, ix[:, None], iy[cols] - j]
            col[:, j : j + m] = Fb[:, g.i0]
            if j <= g.j0 < j + m:
                row[:] = Fb[:, :, g.j0 - j]
            cancel()
        at = [order.index(k) for k in want]
        F_now, phi = _mix(F[at], weights), _mix(P[at], weights)
        check_finite(F_now, "the net")
        axes = (_mix(row[at], weights), _mix(col[at], weights))
        F_prev = F[at[0]] if len(want) == 2 else None
        F_stages = tuple(F[order.index(k)] for k in every) if every else None
        whole = len(ix) == g.nx + 1 and len(iy) == g.ny + 1
        ms = (time.perf_counter() - t) * 1e3
        return NetFrame(
            key, F_now, F_prev, phi, F_now if whole else None, ms, s, F_stages,
            None, None, (ix, iy), axes,
        )  # fmt: skip

    def smooth(self, s: Session, lam_range=(1.0,), degree: int = SMOOTH_DEGREE) -> SmoothSolution:
        """The smooth solution (kept in the store). Its elements are sized for
        ``lam_range``; a solution sized for other lambdas is kept while its frames
        converge."""
        return self._store.solution(s, lam_range, degree)[0]

    def smooth_normals(self, s: Session, ix: np.ndarray, iy: np.ndarray) -> np.ndarray:
        """The smooth frame's unit normal N = Phi^-1 (-i sigma_3) Phi
        (:func:`~kviewer.core.instruments.frame_normals`) of the shown stage at the
        vertices ix x iy of the session's lattice: float (len(ix), len(iy), 3).

        The normals at the solution's nodes are kept (the frame march takes seconds);
        the cache holds no solution alive and may be read from any thread."""
        sol = self.smooth(s, (s.lam, 1.0))
        key = (id(sol), s.lam, s.shown_stage)
        with self._lock:
            nodes = self._node_normals.get(key)
        if nodes is None or nodes[0]() is not sol:
            (psi,) = sol.frames(s.lam, [s.shown_stage])
            nodes = (weakref.ref(sol), frame_normals(psi))
            with self._lock:
                self._node_normals[key] = nodes
                while len(self._node_normals) > 4:
                    self._node_normals.popitem(last=False)
        g = s.grid
        N = sol.y.interpolate(sol.x.interpolate(nodes[1], g.xs[ix], 0), g.ys[iy], 1)
        return N / np.linalg.norm(N, axis=-1, keepdims=True)

    def _smooth_nodes(
        self, s: Session, lam: float, stages: list[int], degree: int
    ) -> tuple[SmoothSolution, list[np.ndarray]]:
        """F_lambda of ``stages`` (ascending) at the nodes, one frame march for all."""
        while True:
            sol, sized = self._store.solution(s, (lam, 1.0), degree)
            try:
                return sol, self._store.surfaces_nodes(sol, lam, stages)
            except RuntimeError:
                if lam in sized:
                    raise
                # elements too long for this lambda: another kept solution, or one
                # solved with elements sized for it (kept beside this one)
                self._store.failed(sol, lam)

    def prepare_smooth(
        self, s: Session, n: int | None = None, lam: float | None = None, morph=None
    ) -> None:
        """Solve what :meth:`smooth_frame` of this key (not a preview) needs before its
        net is there: the smooth solution and its surfaces at the nodes, into the store.
        The window starts it beside the net's solve; the smooth frame then only
        interpolates them and measures the distance to the net."""
        key = FrameKey.of(s, n, lam, morph)
        self._smooth_nodes(s, key.lam, _shown_stages(s, key)[0], SMOOTH_DEGREE)

    def smooth_frame(
        self,
        s: Session,
        n: int | None = None,
        lam: float | None = None,
        morph: float | None = None,
        *,
        net: NetFrame | None = None,
        most: int | None = None,
        preview: bool = False,
        cancel: Callable[[], None] = _nothing,
    ) -> SmoothFrame:
        """The smooth surface of the shown stage (or of the blend ``morph``, as in
        :meth:`net_frame`) at the shown vertices of the n x n net.

        net : the net frame of the same key: the distance |F^eps - F| is then measured at
        every vertex of the full net (streamed in bands of rows, so a net of 4096 x 4096
        needs no second full-size array). preview : a quick preview of the surface, for
        a drag (extrapolated from nets, see :data:`PREVIEW_ORDER`).
        """
        t = time.perf_counter()
        key = FrameKey.of(s, n, lam, morph)
        if net is not None and net.key != key:
            raise ValueError("the net frame given belongs to another key")
        kept = self.kept_smooth_frame(key, preview=preview, most=most)
        streamed = net is not None and net.F_full is None
        if kept is not None and (
            net is None or kept.max_distance is not None or (streamed and kept.distance is not None)
        ):
            return kept

        if preview and _extrapolates(key):
            frame = self._extrapolated(s, key, most, net, cancel, t)
            self._remember((key, preview, most), frame)
            return frame
        stages, weights = _shown_stages(s, key)
        degree = PREVIEW_DEGREE if preview else SMOOTH_DEGREE
        sol, nodes = self._smooth_nodes(s, key.lam, stages, degree)
        cancel()
        values = _mix(nodes, weights)
        b = _mix([sol.b[k] for k in stages], weights)
        ix, iy = shown_indices(key.n, most)
        grid = check_grid(s.r, key.n)
        tx, ty = grid.xs[ix], grid.ys[iy]
        F = sol.y.interpolate(sol.x.interpolate(values, tx, 0), ty, 1)
        phi = sol.y.interpolate(sol.x.interpolate(b, tx, 0), ty, 1)  # the smooth b is phi
        check_finite(F, "the smooth surface")
        distance = dmax = None
        if streamed:  # no full net to measure: the shown vertices
            distance = np.linalg.norm(F - net.F, axis=-1)
        elif net is not None:
            distance, dmax = _distance(sol, values, net.F_full, grid, ix, iy, cancel)
        ms = (time.perf_counter() - t) * 1e3
        nbytes = F.nbytes + phi.nbytes + (0 if distance is None else distance.nbytes)
        frame = SmoothFrame(key, F, phi, ms, distance, dmax, preview, nbytes)
        self._remember((key, preview, most), frame)
        return frame

    def _extrapolated(self, s, key, most, net, cancel, t) -> SmoothFrame:
        """The smooth preview: Richardson's extrapolation of the nets of n and 2n cells
        at the shown vertices, (2^p F^(eps/2) - F^eps) / (2^p - 1), p the order of the
        sampling (2 midpoint, 1 vertex); see :data:`PREVIEW_ORDER`."""
        morph = None if isinstance(key.stage, int) else key.stage
        ix, iy = shown_indices(key.n, most)
        coarse = net
        if net is None or net.F.shape[:2] != (len(ix), len(iy)):
            coarse = self.net_frame(s, key.n, key.lam, morph, most=most, cancel=cancel)
        nx, ny = check_cells(key.n)
        fine = self.net(s, 2 * nx if isinstance(key.n, int) else (2 * nx, 2 * ny))
        cancel()
        # the fine net's shown stage (or blend) at the coarse net's shown vertices only
        used = [(k, w) for k, w in zip(*_shown_stages(s, key)) if w != 0.0]
        at = np.ix_(2 * ix, 2 * iy)
        F2 = fine.surfaces(key.lam, [k for k, _ in used])
        F2 = sum(w * G[at] for (_, w), G in zip(used, F2))
        c = 2.0 ** PREVIEW_ORDER[key.sampling]
        F = (c * F2 - coarse.F) / (c - 1)
        check_finite(F, "the smooth preview")
        distance = dmax = None
        if net is not None:
            distance = np.linalg.norm(F - coarse.F, axis=-1)
            if coarse.F_full is coarse.F:  # every vertex is shown: the net's maximum
                dmax = float(distance.max())
        ms = (time.perf_counter() - t) * 1e3
        nbytes = F.nbytes + (0 if distance is None else distance.nbytes)
        return SmoothFrame(key, F, None, ms, distance, dmax, True, nbytes)

    def kept_smooth_frame(
        self, key: FrameKey, *, preview: bool = False, most: int | None = None
    ) -> SmoothFrame | None:
        """A smooth frame of ``key`` computed before, or None; never computes. Safe to
        call from another thread."""
        with self._lock:
            frame = self._smooth_frames.get((key, preview, most))
            if frame is not None:
                self._smooth_frames.move_to_end((key, preview, most))
            return frame

    def _remember(self, k: tuple, frame: SmoothFrame) -> None:
        """Keep the frame; forget the oldest beyond the byte budget and other data."""
        with self._lock:
            frames = self._smooth_frames
            for old in [o for o in frames if o[0].data != k[0].data]:  # other data: dead
                del frames[old]
            frames[k] = frame
            while len(frames) > 1 and sum(f.nbytes for f in frames.values()) > (
                self.smooth_cache_bytes
            ):
                frames.popitem(last=False)


def _distance(
    sol: SmoothSolution,
    values: np.ndarray,
    F_net: np.ndarray,
    grid: Grid,
    ix: np.ndarray,
    iy: np.ndarray,
    cancel: Callable[[], None],
) -> tuple[np.ndarray, float]:
    """|F^eps - F| at the shown vertices (ix x iy) and its maximum over all vertices,
    with the smooth surface interpolated to the net in bands of rows."""
    rows = sol.grid_rows(values, (grid.nx, grid.ny))
    band = max(1, 2**21 // (grid.nx + 1))  # about 50 MiB of smooth rows at a time
    shown = np.empty((len(ix), len(iy)))
    dmax = 0.0
    for j0 in range(0, grid.ny + 1, band):
        m = min(band, grid.ny + 1 - j0)
        d = np.linalg.norm(rows(j0, m) - F_net[:, j0 : j0 + m], axis=-1)
        dmax = max(dmax, float(d.max()))
        cols = np.flatnonzero((iy >= j0) & (iy < j0 + m))
        shown[:, cols] = d[ix][:, iy[cols] - j0]
        cancel()
    return shown, dmax


def check_finite(F: np.ndarray, what: str) -> None:
    """A non-finite point is an error, never a NaN frame, mesh, picture or file: one-line
    ValueError naming ``what`` ("the net", "the smooth surface", "the mesh")."""
    if not np.all(np.isfinite(F)):
        raise ValueError(
            f"{what} has non-finite points (NaN or inf: the data or lambda are too extreme)"
        )


def _extrapolates(key: FrameKey) -> bool:
    """Whether the smooth preview of ``key`` is extrapolated from nets (small enough)."""
    return max(check_cells(key.n)) <= PREVIEW_EXTRAPOLATED


def _shown_stages(s: Session, key: FrameKey) -> tuple[list[int], tuple[float, ...]]:
    """The stages a frame evaluates and the weights that mix them into the shown one:
    the shown stage (after the one before it, F_prev), or the two stages of a blend."""
    if isinstance(key.stage, int):  # no morph: FrameKey.of keeps the int stage
        st = s.shown_stage
        return ([st - 1, st], (0.0, 1.0)) if st > 0 else ([st], (1.0,))
    k, w = _blend(key.stage, len(s.chain))
    return [k, k + 1], (1 - w, w)


def _mix(arrays, weights: tuple[float, ...]) -> np.ndarray:
    """sum w a over the weights that are not 0; a weight 1 alone: the array itself."""
    terms = [(w, a) for w, a in zip(weights, arrays) if w != 0.0]
    if len(terms) == 1 and terms[0][0] == 1.0:
        return terms[0][1]
    return sum(w * a for w, a in terms)


def _blend(u: float, steps: int) -> tuple[int, float]:
    """Stage floor(u) and the weight of the next one, for u in [0, steps]."""
    if steps < 1:
        raise ValueError("the Baecklund animation needs a chain of at least one step")
    u = min(max(u, 0.0), float(steps))
    k = min(int(u), steps - 1)
    return k, u - k
