"""The three animations: their settings (one frozen dataclass read by the window's panel,
the animator, the movie writer and the command line) and the frames they show.

* family: lambda = exp(t), t swept over [-log L, log L];
* backlund: a stage parameter u in [0, R]; the surface is (1 - s) F_k + s F_{k+1} with
  k = floor(u), s = u - k, vertex by vertex (``Pipeline.net_frame(morph=u)``);
* convergence: eps = 2^-k over a range of k.

A loop runs the sweep once (its last frame is its end); ping-pong runs there and back as
one period (its last frame is the neighbour of its first).
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass, fields, replace
from typing import Any

import numpy as np

from .budget import MAX_FRAMES, movie_frames

__all__ = [
    "ANIMATIONS",
    "DEFAULT_FRAMINGS",
    "DEFAULT_MODES",
    "FRAMINGS",
    "MODES",
    "AnimationSettings",
    "FrameSpec",
    "animation_frames",
    "family_lambdas",
    "stage_parameters",
    "stage_label",
    "sweep",
]

ANIMATIONS = ("family", "backlund", "convergence")
MODES = ("loop", "ping-pong")
DEFAULT_MODES = {"family": "ping-pong", "backlund": "loop", "convergence": "loop"}
# the camera of a movie: "follow" keeps each frame filling the view (smoothly), "fixed"
# fits all frames at once. The family changes size and shape a lot with lambda (fixed, the
# lambda = 1 surface is small in a corner), and so do the chain's stages (fixed, the
# vacuum's seed spanned under half the frame); the convergence frames are nearly the
# same surface
FRAMINGS = ("follow", "fixed")
DEFAULT_FRAMINGS = {"family": "follow", "backlund": "follow", "convergence": "fixed"}
_KINDS = "'family', 'backlund' (the Baecklund chain) or 'convergence'"
MAX_L = 1e3  # lambda over [1e-3, 1e3] already leaves the surface unreadable
MAX_K = 16  # eps = 2^-16: a net of r 65536 cells a side; the net's own budget decides


def sweep(frames: int, mode: str = "ping-pong") -> np.ndarray:
    """``frames`` values in [0, 1]: 0 -> 1 (loop) or 0 -> 1 -> 0 (ping-pong)."""
    if frames < 1:
        raise ValueError("an animation needs at least one frame")
    if frames > MAX_FRAMES:
        raise ValueError(f"an animation has at most {MAX_FRAMES} frames, got {frames}")
    if mode not in MODES:
        raise ValueError(f"mode must be one of {MODES}, got {mode!r}")
    if frames == 1:
        return np.zeros(1)
    if mode == "loop":
        return np.linspace(0.0, 1.0, frames)
    # there and back as one period, sampled so that no frame repeats its neighbour (for an
    # odd count the samples sit half a step off the turning points) and the cycle closes
    t = (np.arange(frames) + (0.5 if frames % 2 else 0.0)) / frames
    return 1.0 - np.abs(1.0 - 2.0 * t)


def family_lambdas(L: float, frames: int, mode: str = "ping-pong") -> np.ndarray:
    """lambda = exp(t), t over [-log L, log L] (L > 1): float (frames,)."""
    if not (np.isfinite(L) and 1.0 < L <= MAX_L):
        raise ValueError(f"the family range L must be above 1 and at most {MAX_L:g}, got {L!r}")
    return np.exp(np.log(L) * (2.0 * sweep(frames, mode) - 1.0))


def stage_label(u: float, steps: int) -> str:
    """The caption of the chain's frame at u in [0, steps]: "F0 -> F1" on the way from
    stage 0 to 1, and the stage itself where the sweep stands on one ("F2" at the end
    of a chain of two steps, where the loop turns; not "F2 -> F2")."""
    k = min(int(u), steps)
    if u == k:
        return f"F{k}"
    return f"F{k} -> F{k + 1}"


def stage_parameters(stages: int, frames: int, mode: str = "loop") -> np.ndarray:
    """u in [0, R] for a chain of R = stages - 1 steps: float (frames,)."""
    if stages < 2:
        raise ValueError("the Baecklund animation needs a chain of at least one step")
    return (stages - 1) * sweep(frames, mode)


@dataclass(frozen=True)
class FrameSpec:
    """What one frame shows: lambda, a Baecklund blend parameter, the net's n (cells a
    side, or (nx, ny))."""

    lam: float
    morph: float | None
    n: int | tuple[int, int]
    label: str


@dataclass(frozen=True)
class AnimationSettings:
    """What an animation is, for the window and for movies alike.

    kind: one of :data:`ANIMATIONS`; fps and seconds: the sweep takes ``seconds`` at
    ``fps`` frames a second (``count`` frames in all); L: the family's range
    [1/L, L]; mode: "loop" or "ping-pong" (None: the kind's default); ks: the
    convergence animation's k = log2(1/eps); framing: the movie's camera, "follow"
    or "fixed" (None: the kind's default, :data:`DEFAULT_FRAMINGS`).
    """

    kind: str = "family"
    fps: float = 24.0
    seconds: float = 4.0
    L: float = 3.0
    mode: str | None = None
    ks: tuple[int, ...] = (3, 4, 5, 6, 7)
    framing: str | None = None

    def __post_init__(self) -> None:
        object.__setattr__(self, "ks", tuple(self.ks))

    def replace(self, **changes: Any) -> AnimationSettings:
        return replace(self, **changes)

    def to_dict(self) -> dict[str, Any]:
        """The settings as JSON values (what ``kviewer movie --settings`` reads)."""
        return {f.name: getattr(self, f.name) for f in fields(self)} | {"ks": list(self.ks)}

    @classmethod
    def from_dict(cls, d: Any) -> AnimationSettings:
        """The settings of :meth:`to_dict` (validated); ValueError naming an unknown key."""
        if not isinstance(d, dict):
            raise ValueError(f"animation settings must be a JSON object, got {type(d).__name__}")
        names = {f.name for f in fields(cls)}
        unknown = sorted(set(d) - names)
        if unknown:
            known = ", ".join(sorted(names))
            raise ValueError(f"unknown animation setting {unknown[0]!r}; the settings are {known}")
        if not isinstance(d.get("ks", ()), (list, tuple)):
            raise ValueError(f"ks must be a list of whole numbers, got {d['ks']!r}")
        return cls(**d).validate()

    @property
    def sweep_mode(self) -> str:
        return self.mode or DEFAULT_MODES.get(self.kind, "loop")

    @property
    def view_framing(self) -> str:
        return self.framing or DEFAULT_FRAMINGS.get(self.kind, "fixed")

    @property
    def count(self) -> int:
        """The number of frames, round(fps x seconds) (at least 1); checks both."""
        return movie_frames(self.fps, self.seconds)

    def validate(self) -> AnimationSettings:
        """Raise a one-line ValueError for anything that cannot be animated: an unknown
        kind, mode or framing, fps outside [1, 120] or not finite, seconds not positive, more than
        :data:`~kviewer.core.budget.MAX_FRAMES` frames, L outside (1, 1000], ks empty or
        out of range. Returns self."""
        if self.kind not in ANIMATIONS:
            raise ValueError(f"unknown animation {self.kind!r}; choose one of {_KINDS}")
        if self.mode is not None and self.mode not in MODES:
            raise ValueError(f"mode must be one of {', '.join(MODES)}, got {self.mode!r}")
        if self.framing is not None and self.framing not in FRAMINGS:
            raise ValueError(f"framing must be one of {', '.join(FRAMINGS)}, got {self.framing!r}")
        self.count  # noqa: B018 (checks fps, seconds, frames)
        if isinstance(self.L, bool) or not isinstance(self.L, numbers.Real):
            raise ValueError(f"L must be a number, got {self.L!r}")
        if not (math.isfinite(self.L) and 1.0 < self.L <= MAX_L):
            raise ValueError(f"the family range L must be above 1 and at most {MAX_L:g}")
        if not self.ks:
            raise ValueError("the convergence animation needs at least one k")
        for k in self.ks:
            if isinstance(k, bool) or not isinstance(k, numbers.Integral):
                raise ValueError(f"k must be a whole number, got {k!r}")
            if not 0 <= k <= MAX_K:
                raise ValueError(
                    f"k = {k} is out of range: the convergence animation takes k = 0..{MAX_K} "
                    "(eps = 2^-k; the domain may allow fewer)"
                )
        return self

    def frames(self, s) -> list[FrameSpec]:
        """The frames of this animation of session ``s`` (validated first)."""
        self.validate()
        return animation_frames(s, self.kind, self.count, L=self.L, mode=self.mode, ks=self.ks)


def animation_frames(
    s,
    kind: str,
    frames: int,
    *,
    L: float = 3.0,
    mode: str | None = None,
    ks: tuple[int, ...] = (3, 4, 5, 6, 7),
) -> list[FrameSpec]:
    """The ``frames`` frames of an animation of session ``s`` (a
    :class:`~kviewer.core.session.Session`)."""
    if kind not in ANIMATIONS:
        raise ValueError(f"unknown animation {kind!r}; choose one of {_KINDS}")
    mode = mode or DEFAULT_MODES[kind]
    if kind == "family":
        lams = family_lambdas(L, frames, mode)
        return [FrameSpec(float(v), None, s.n, f"lambda = {v:.3f}") for v in lams]
    if kind == "backlund":
        us = stage_parameters(len(s.chain) + 1, frames, mode)
        return [FrameSpec(s.lam, float(u), s.n, stage_label(u, len(s.chain))) for u in us]
    ks = tuple(ks)
    if not ks:
        raise ValueError("the convergence animation needs at least one k")
    from .convergence import check_ks, convergence_grids  # the study's lattices, nested

    check_ks(s.r, ks, MAX_K)  # which k, and the k this domain takes
    grids = [convergence_grids(s.r, [k])[0] for k in ks]
    ns = [g.nx if g.nx == g.ny else (g.nx, g.ny) for g in grids]
    idx = np.minimum((sweep(frames, mode) * len(ks)).astype(int), len(ks) - 1)
    return [FrameSpec(s.lam, None, ns[i], f"eps = 2^-{ks[i]}") for i in idx]
