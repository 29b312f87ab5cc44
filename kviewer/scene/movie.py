"""Movies of the three animations, rendered off-screen frame by frame.

The number of frames is exactly round(fps x seconds); each frame is computed and rendered
on its own (never screen-recorded), so a movie is deterministic. The file is written
under a temporary name and renamed when complete: a cancelled or failed export leaves no
file behind.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import pyvista as pv

from ..core.animation import family_lambdas, stage_parameters, sweep
from ..core.files import atomic_path
from ..core.pipeline import Pipeline
from ..core.session import Session
from .render import distance, show_frames
from .scene import KScene

__all__ = ["ANIMATIONS", "Cancelled", "FrameSpec", "animation_frames", "write_movie"]

ANIMATIONS = ("family", "backlund", "convergence")


class Cancelled(Exception):
    """The user cancelled the export."""


@dataclass(frozen=True)
class FrameSpec:
    """What one frame shows: lambda, a Baecklund blend parameter, the net's n."""

    lam: float
    morph: float | None
    n: int
    label: str


def animation_frames(
    s: Session,
    kind: str,
    frames: int,
    *,
    L: float = 3.0,
    mode: str | None = None,
    ks: tuple[int, ...] = (3, 4, 5, 6, 7),
) -> list[FrameSpec]:
    """The frames of an animation of session ``s``."""
    if kind == "family":
        lams = family_lambdas(L, frames, mode or "ping-pong")
        return [FrameSpec(float(v), None, s.n, f"lambda = {v:.3f}") for v in lams]
    if kind == "backlund":
        us = stage_parameters(len(s.chain) + 1, frames, mode or "loop")
        return [
            FrameSpec(s.lam, float(u), s.n, f"F{int(u)} -> F{min(int(u) + 1, len(s.chain))}")
            for u in us
        ]
    if kind == "convergence":
        ns = [s.r * 2.0**k for k in ks]
        if any(abs(n - round(n)) > 1e-9 or n < 1 for n in ns):
            raise ValueError(f"r * 2^k must be a whole number for every k (r = {s.r:g})")
        idx = np.minimum((sweep(frames, mode or "loop") * len(ks)).astype(int), len(ks) - 1)
        return [FrameSpec(s.lam, None, int(round(ns[i])), f"eps = 2^-{ks[i]}") for i in idx]
    raise ValueError(f"unknown animation {kind!r}; choose one of {', '.join(ANIMATIONS)}")


def write_movie(
    s: Session,
    kind: str,
    path: str,
    *,
    fps: float = 24.0,
    seconds: float = 4.0,
    size: tuple[int, int] = (960, 720),
    L: float = 3.0,
    mode: str | None = None,
    ks: tuple[int, ...] = (3, 4, 5, 6, 7),
    progress: Callable[[int, int], None] | None = None,
    cancelled: Callable[[], bool] | None = None,
) -> int:
    """Write an MP4 or GIF of an animation; returns the number of frames written.

    Raises ValueError for bad parameters, Cancelled if ``cancelled()`` turned true.
    """
    ext = path.lower().rsplit(".", 1)[-1]
    if ext not in ("mp4", "gif"):
        raise ValueError("a movie must be a .mp4 or .gif file")
    if not (fps > 0 and seconds > 0):
        raise ValueError("fps and seconds must be positive")
    count = max(1, int(round(fps * seconds)))
    specs = animation_frames(s, kind, count, L=L, mode=mode, ks=ks)
    w, h = size if ext == "gif" else (max(16, 16 * round(v / 16)) for v in size)  # H.264: x16
    pipe = Pipeline()
    want_smooth = s.display.show_smooth or s.display.color_by == "distance"
    with atomic_path(path) as tmp:
        plotter = pv.Plotter(off_screen=True, window_size=[w, h])
        try:
            if ext == "gif":
                plotter.open_gif(tmp, fps=fps)
            else:
                plotter.open_movie(tmp, framerate=fps, quality=7)
            scene = KScene(plotter)
            view = _fixed_view(pipe, s, specs)
            for i, spec in enumerate(specs):
                if cancelled is not None and cancelled():
                    raise Cancelled
                si = s if spec.n == s.n else s.replace(n=spec.n)
                net = pipe.net_frame(si, lam=spec.lam, morph=spec.morph)
                smooth = (
                    pipe.smooth_frame(si, lam=spec.lam, morph=spec.morph) if want_smooth else None
                )
                show_frames(scene, si, net, smooth)
                if i == 0:
                    scene.reset_camera(view)
                elif kind == "convergence":
                    # a slow orbit: frames that hold one eps still differ (and GIF encoders
                    # would merge identical frames, changing the frame count)
                    plotter.camera.azimuth = plotter.camera.azimuth + 40.0 / count
                d = distance(net, smooth)
                if kind == "convergence" and d is not None:
                    text = f"{spec.label}   distance to the smooth surface {d.max():.2e}"
                else:
                    text = spec.label
                plotter.add_text(
                    text, position="upper_left", font_size=11, color="#333333", name="label"
                )
                plotter.write_frame()
                if progress is not None:
                    progress(i + 1, count)
        finally:
            plotter.close()
    return count


def _fixed_view(pipe: Pipeline, s: Session, specs: list[FrameSpec]) -> np.ndarray:
    """Points of a sample of the frames: one camera fitted to them serves the whole movie
    (cheap: the frames of a family share one solve)."""
    pts = []
    for spec in specs[:: max(1, len(specs) // 24)] + specs[-1:]:
        si = s if spec.n == s.n else s.replace(n=spec.n)
        F = pipe.net_frame(si, lam=spec.lam, morph=spec.morph).F
        pts.append(F[:: max(1, F.shape[0] // 32), :: max(1, F.shape[1] // 32)].reshape(-1, 3))
    return np.concatenate(pts)
