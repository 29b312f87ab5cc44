"""Budgets checked before any work starts: pictures, movies, convergence studies.

Pure numbers (no VTK, no Qt), so the command line and the window ask the same questions.
Two kinds of answer:

* a request that cannot be done (a size of 0, fps = inf, a side above what the renderer
  can allocate) is a ``ValueError`` with its reason, always;
* a request that can be done but is large returns an :class:`Estimate` whose
  :meth:`Estimate.check` raises :class:`OverBudget` (a ValueError carrying the estimate)
  unless the user has said yes (``--yes`` on the command line, a question in the window).

The time constants were measured on this project's 2-core CI machine (software OpenGL
through EGL): see :data:`NS_PER_VERTEX_STUDY`, :data:`NS_PER_PIXEL_FRAME`.
"""

from __future__ import annotations

import math
import numbers
import os
from dataclasses import dataclass

from .text import format_bytes, format_duration

try:
    import resource  # POSIX only: the process's memory limits
except ImportError:  # Windows: MemAvailable is not there either
    resource = None

__all__ = [
    "MAX_FPS",
    "MAX_FRAMES",
    "MAX_MOVIE_SIZE",
    "MAX_PICTURE_SIDE",
    "Estimate",
    "OverBudget",
    "available_memory",
    "convergence_estimate",
    "movie_estimate",
    "picture_estimate",
]

MAX_PICTURE_SIDE = 16384  # px a side after --scale: the usual GL maximum render buffer
MAX_MOVIE_SIZE = (7680, 4320)  # 8K UHD, either orientation
MIN_SIDE = 16
MAX_FPS = 120.0
MAX_FRAMES = 10_000

# default budgets (what runs without asking)
TIME_BUDGET_S = 300.0
MEMORY_BUDGET = 4 * 2**30
PICTURE_BUDGET = 2**30  # 16 bytes a pixel: about 8192 x 8192 px without asking

# measured: the streamed convergence study, generic preset, r = 4, k = 5..12: 32-38 ns per
# vertex of all nets together on a quiet machine (smooth reference included), 60-90 ns
# with a parallel job beside it; 233-513 MiB, growing with the finest net's width
NS_PER_VERTEX_STUDY = 100.0
STUDY_BASE_BYTES = 300 * 2**20
STUDY_BYTES_PER_COLUMN = 12 * 2**10  # per grid column of every net (bands are streamed)
# measured: one movie frame (solve + off-screen render + encode) at 960 x 720, software GL
NS_PER_PIXEL_FRAME = 150.0
FRAME_BASE_S = 0.02
# measured: generic preset (smooth surface shown), 30 frames of 960 x 720: 1.8 s a frame
SMOOTH_FRAME_S = 1.5


@dataclass(frozen=True)
class Estimate:
    """What a job will cost: seconds, bytes of memory, and a short description."""

    what: str
    seconds: float
    memory: int
    time_budget: float = TIME_BUDGET_S
    memory_budget: int = MEMORY_BUDGET

    @property
    def over(self) -> bool:
        return self.seconds > self.time_budget or self.memory > self.memory_budget

    def __str__(self) -> str:
        time, memory = format_duration(self.seconds), format_bytes(self.memory)
        return f"{self.what}: about {time} and {memory} of memory"

    def check(self, yes: bool = False) -> Estimate:
        """Raise OverBudget when over the budget and not confirmed; memory beyond the
        machine's physical memory is refused even when confirmed."""
        total = physical_memory()
        if total and self.memory > total:
            raise ValueError(f"{self}, more than this machine's {format_bytes(total)}: refused")
        if self.over and not yes:
            raise OverBudget(self)
        return self


class OverBudget(ValueError):
    """A job over the time or memory budget; ``estimate`` says by how much."""

    def __init__(self, estimate: Estimate) -> None:
        self.estimate = estimate
        super().__init__(
            f"{estimate} (budget {format_duration(estimate.time_budget)}, "
            f"{format_bytes(estimate.memory_budget)}); run it anyway with --yes"
        )


def physical_memory() -> int:
    try:
        return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES")
    except (ValueError, OSError, AttributeError):
        return 0


def available_memory() -> int:
    """Bytes of memory this process can really have now: the kernel's MemAvailable
    (``/proc/meminfo``), capped by the soft ``RLIMIT_AS`` and ``RLIMIT_DATA`` limits where
    they are set. 0 if neither is known (not Linux)."""
    have = []
    try:
        with open("/proc/meminfo") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    have.append(int(line.split()[1]) * 1024)
                    break
    except (OSError, ValueError, IndexError):
        pass
    if resource is not None:
        for limit in (resource.RLIMIT_AS, resource.RLIMIT_DATA):
            soft, _hard = resource.getrlimit(limit)
            if soft != resource.RLIM_INFINITY and soft > 0:
                have.append(soft)
    return min(have) if have else 0


def _number(name: str, v, lo: float, hi: float) -> float:
    if isinstance(v, bool) or not isinstance(v, numbers.Real):
        raise ValueError(f"{name} must be a number, got {v!r}")
    v = float(v)
    if not math.isfinite(v) or not (lo <= v <= hi):
        raise ValueError(f"{name} must be between {lo:g} and {hi:g}, got {v:g}")
    return v


def _size(size, most: tuple[int, int], what: str) -> tuple[int, int]:
    try:
        w, h = size
    except (TypeError, ValueError):
        raise ValueError(f"{what} size must be two numbers W H, got {size!r}") from None
    for v in (w, h):
        if isinstance(v, bool) or not isinstance(v, numbers.Integral):
            raise ValueError(f"{what} size must be whole numbers, got {size!r}")
    w, h = int(w), int(h)
    if min(w, h) < MIN_SIDE:
        raise ValueError(f"{what} size must be at least {MIN_SIDE} x {MIN_SIDE}, got {w} x {h}")
    lo, hi = sorted(most)
    if max(w, h) > hi or min(w, h) > lo:
        raise ValueError(f"{what} size must be at most {most[0]} x {most[1]}, got {w} x {h}")
    return w, h


def picture_estimate(size, scale: int = 1) -> Estimate:
    """A picture of ``size`` (W, H) times ``scale``: ValueError past
    :data:`MAX_PICTURE_SIDE` a side; the estimate counts the render buffers (RGBA
    colour, depth, the image copy: about 16 bytes a pixel)."""
    w, h = _size(size, (MAX_PICTURE_SIDE, MAX_PICTURE_SIDE), "picture")
    if isinstance(scale, bool) or not isinstance(scale, numbers.Integral) or scale < 1:
        raise ValueError(f"scale must be a whole number >= 1, got {scale!r}")
    W, H = w * scale, h * scale
    if max(W, H) > MAX_PICTURE_SIDE:
        raise ValueError(
            f"the picture would be {W} x {H} px; at most {MAX_PICTURE_SIDE} px a side "
            "(lower --size or --scale)"
        )
    px = W * H
    seconds = FRAME_BASE_S + px * NS_PER_PIXEL_FRAME * 1e-9
    return Estimate(f"a {W} x {H} picture", seconds, 16 * px, memory_budget=PICTURE_BUDGET)


def movie_frames(fps: float, seconds: float) -> int:
    """round(fps x seconds) after checking both: fps finite in [1, MAX_FPS], seconds
    positive, at most MAX_FRAMES frames."""
    fps = _number("fps", fps, 1.0, MAX_FPS)
    if isinstance(seconds, bool) or not isinstance(seconds, numbers.Real):
        raise ValueError(f"seconds must be a number, got {seconds!r}")
    if not (math.isfinite(seconds) and seconds > 0):
        raise ValueError(f"seconds must be positive and finite, got {seconds!r}")
    frames = round(fps * seconds)
    if frames > MAX_FRAMES:
        raise ValueError(f"{fps:g} fps x {seconds:g} s is {frames} frames; at most {MAX_FRAMES}")
    return max(1, frames)


def movie_size(size, ext: str) -> tuple[int, int]:
    """The frame size a movie file gets: checked, and rounded to a multiple of 16 for
    MP4 (H.264 macro blocks)."""
    w, h = _size(size, MAX_MOVIE_SIZE, "movie")
    if ext == "mp4":
        w, h = (max(MIN_SIDE, 16 * round(v / 16)) for v in (w, h))
    return w, h


def movie_estimate(
    frames: int, size, ext: str = "mp4", n: int = 128, smooth: bool = False
) -> Estimate:
    """A movie of ``frames`` frames of ``size`` of a net with n cells a side (``smooth``:
    with the smooth surface, solved per frame). Memory: the render buffers and the net's
    frames (GIF: add the palette images the encoder keeps, see scene.movie)."""
    w, h = movie_size(size, ext)
    px = w * h
    per_frame = FRAME_BASE_S + px * NS_PER_PIXEL_FRAME * 1e-9 + (n + 1) ** 2 * 100e-9
    per_frame += SMOOTH_FRAME_S if smooth else 0.0
    memory = 16 * px + 400 * (n + 1) ** 2 + 200 * 2**20
    return Estimate(f"{frames} frames of {w} x {h}", frames * per_frame, memory)


def convergence_estimate(r, ks) -> Estimate:
    """The streamed convergence study over eps = 2^-k, k in ``ks``, on the domain ``r``
    (a number R for [0, R]^2, a pair (Rx, Ry) or a box ((x0, x1), (y0, y1))): time linear
    in the vertices of all nets, memory linear in their widths (bands)."""
    from .grid import check_box

    ks = sorted(set(int(k) for k in ks))
    if not ks:
        raise ValueError("give at least one k")
    if isinstance(r, numbers.Real) and not isinstance(r, bool):
        r = _number("r", r, 1e-300, 1e300)
    box = check_box(r)
    if max(ks) > 60 or min(ks) < -60:
        raise ValueError(f"k must be between -60 and 60, got {ks[0]}..{ks[-1]}")
    widths = [box.width * 2.0**k + 1 for k in ks]
    vertices = sum(w * (box.height * 2.0**k + 1) for w, k in zip(widths, ks))
    seconds = 1.0 + vertices * NS_PER_VERTEX_STUDY * 1e-9
    memory = STUDY_BASE_BYTES + STUDY_BYTES_PER_COLUMN * sum(widths)
    where = f"r = {r:g}" if isinstance(r, float) else str(box)
    return Estimate(
        f"a convergence study of {_count(vertices)} vertices (k = {ks[0]}..{ks[-1]}, {where})",
        seconds,
        int(min(memory, 2.0**62)),
    )


def _count(v: float) -> str:
    for unit, f in (("", 1), ("thousand", 1e3), ("million", 1e6), ("billion", 1e9)):
        if v < 1000 * f or unit == "billion":
            return f"{v / f:.3g} {unit}".strip()
    return f"{v:.3g}"
