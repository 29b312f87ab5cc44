"""Frame parameters of the three animations; shared by the app and the movie writer.

* family: lambda = exp(t), t swept over [-log L, log L];
* backlund: a stage parameter u in [0, R]; the surface is (1 - s) F_k + s F_{k+1} with
  k = floor(u), s = u - k, vertex by vertex (``Pipeline.net_frame(morph=u)``);
* convergence: eps = 2^-k over a range of k.

A loop runs the sweep once (its last frame is its end); ping-pong runs there and back as
one period (its last frame is the neighbour of its first).
"""

from __future__ import annotations

import numpy as np

__all__ = ["MODES", "family_lambdas", "stage_parameters", "sweep"]

MODES = ("loop", "ping-pong")


def sweep(frames: int, mode: str = "ping-pong") -> np.ndarray:
    """``frames`` values in [0, 1]: 0 -> 1 (loop) or 0 -> 1 -> 0 (ping-pong)."""
    if frames < 1:
        raise ValueError("an animation needs at least one frame")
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
    if not (np.isfinite(L) and L > 1.0):
        raise ValueError(f"the family range L must be above 1, got {L!r}")
    return np.exp(np.log(L) * (2.0 * sweep(frames, mode) - 1.0))


def stage_parameters(stages: int, frames: int, mode: str = "loop") -> np.ndarray:
    """u in [0, R] for a chain of R = stages - 1 steps: float (frames,)."""
    if stages < 2:
        raise ValueError("the Baecklund animation needs a chain of at least one step")
    return (stages - 1) * sweep(frames, mode)
