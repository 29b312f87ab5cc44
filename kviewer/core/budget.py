"""Budgets checked before any work starts: pictures, movies, convergence studies.

Pure numbers (no VTK, no Qt), so the command line and the window ask the same questions.
Two kinds of answer:

* a request that cannot be done (a size of 0, fps = inf, a side above what the renderer
  can allocate) is a ``ValueError`` with its reason, always;
* a request that can be done but is large returns an :class:`Estimate` whose
  :meth:`Estimate.check` raises :class:`OverBudget` (a ValueError carrying the estimate)
  unless the user has said yes (``--yes`` on the command line, a question in the window);
* a request that needs more memory than this process can have now
  (:func:`available_memory`: the free memory, and the process's own limits) is refused
  by :meth:`Estimate.check` even when confirmed: asking VTK or numpy for it would end in
  a MemoryError at best, and in ``std::bad_alloc`` (SIGABRT) inside VTK at worst.

The time constants were measured on this project's 2-core CI machine (software OpenGL
through EGL): see :data:`NS_PER_VERTEX_STUDY`, :data:`NS_PER_PIXEL_FRAME`.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass, replace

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
    "mesh_estimate",
    "movie_estimate",
    "picture_cells",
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

# measured: what an off-screen picture adds to the process (VmPeak, from where the command
# line checks it to the written PNG; Mesa llvmpipe through EGL, VTK 9.7, the dini preset
# with its translucent smooth surface, 1024^2 to 12000^2 px): the renderer maps 1.2 GiB
# (VTK's and Mesa's libraries, the GL context) before its first pixel, then 105 bytes a
# pixel while VTK's SSAA pass can render sqrt(5) times larger a side (its texture at most
# MAX_PICTURE_SIDE), 46 beyond (window colour and depth, depth peeling, the read-back,
# numpy's and PIL's copies, the PNG); with margins
RENDERER_BYTES = int(1.25 * 2**30)
PICTURE_BYTES_PER_PIXEL = 52
SSAA_BYTES_PER_PIXEL = 115
SSAA_SIDE = math.sqrt(5.0)  # vtkSSAAPass renders w sqrt(5) x h sqrt(5)
# measured the same way: an SVG / PDF adds the depth buffer, matplotlib's image and the
# document with its embedded PNG (14 bytes a pixel at 4096^2, after the SSAA peak)
VECTOR_BYTES_PER_PIXEL = 30
# measured: ``kviewer export`` of the generic preset at n = 1024 (VmPeak growth per vertex,
# the solve and the frame included; the glTF's renderer mapped besides), and its time on
# this project's 2-core machine (the OBJ is text: numpy's savetxt)
MESH_BYTES_PER_VERTEX = {"vtp": 400, "vts": 280, "ply": 400, "obj": 450, "stl": 950, "gltf": 600}
MESH_NS_PER_VERTEX = {"vtp": 6e3, "vts": 5e3, "ply": 1.5e3, "obj": 15e3, "stl": 5e3, "gltf": 6e3}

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
    """What a job will cost: seconds, bytes of memory, and a short description.

    ``mapped``: address space the job maps beyond the memory it allocates (the
    renderer's libraries and GL context): it counts against what the process can have
    (:func:`available_memory`, which a ``ulimit -v`` bounds), not against the budget.
    Estimates add up: ``picture + net`` is one job doing both.
    """

    what: str
    seconds: float
    memory: int
    time_budget: float = TIME_BUDGET_S
    memory_budget: int = MEMORY_BUDGET
    mapped: int = 0

    @property
    def over(self) -> bool:
        return self.seconds > self.time_budget or self.memory > self.memory_budget

    def __str__(self) -> str:
        time, memory = format_duration(self.seconds), format_bytes(self.memory)
        return f"{self.what}: about {time} and {memory} of memory"

    def __add__(self, other: Estimate) -> Estimate:
        return replace(
            self,
            what=f"{self.what} and {other.what}",
            seconds=self.seconds + other.seconds,
            memory=self.memory + other.memory,
            mapped=max(self.mapped, other.mapped),
        )

    def check(self, yes: bool = False) -> Estimate:
        """Raise OverBudget when over the budget and not confirmed. A job that needs more
        memory than this process can have now (:func:`available_memory`) is refused, a
        ValueError, even when confirmed."""
        need = self.memory + self.mapped
        room, why = _room()
        if room and need > room:
            raise ValueError(
                f"{self.what} needs about {format_bytes(need)} of memory, more than the "
                f"{format_bytes(room)} {why}: refused"
            )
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


def available_memory() -> int:
    """Bytes of memory this process can really have now: the kernel's MemAvailable
    (``/proc/meminfo``: free memory and reclaimable caches), and at most the room left
    under the soft ``RLIMIT_AS`` (``ulimit -v``: the limit less the address space the
    process has mapped, VmSize) and ``RLIMIT_DATA`` (less its data, VmData) where they
    are set. 0 if neither is known (not Linux). What every estimate is held against
    (:meth:`Estimate.check`), in the command line and in the window."""
    return _room()[0]


def _room() -> tuple[int, str]:
    """:func:`available_memory` and what bounds it, for a message."""
    have = []
    free = _proc_numbers("/proc/meminfo").get("MemAvailable")
    if free is not None:
        have.append((free, "of memory available"))
    if resource is not None:
        used = _proc_numbers("/proc/self/status")
        for limit, field, name in (
            (resource.RLIMIT_AS, "VmSize", "ulimit -v"),
            (resource.RLIMIT_DATA, "VmData", "ulimit -d"),
        ):
            soft, _hard = resource.getrlimit(limit)
            if soft != resource.RLIM_INFINITY and soft > 0:
                room = max(1, soft - used.get(field, 0))
                have.append((room, f"left to this process under its limit ({name})"))
    return min(have) if have else (0, "")


def _proc_numbers(path: str) -> dict[str, int]:
    """The "Key: value kB" lines of a /proc file, in bytes ({} where there is none)."""
    out = {}
    try:
        with open(path) as fh:
            for line in fh:
                key, _, value = line.partition(":")
                parts = value.split()
                if len(parts) == 2 and parts[1] == "kB":
                    out[key] = int(parts[0]) * 1024
    except (OSError, ValueError):
        pass
    return out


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


def picture_estimate(size, scale: int = 1, fmt: str = "png") -> Estimate:
    """A picture of ``size`` (W, H) times ``scale`` (``fmt``: png, or svg / pdf with the
    lines as paths): ValueError past :data:`MAX_PICTURE_SIDE` a side. The estimate
    counts what VTK and the encoders allocate (:data:`SSAA_BYTES_PER_PIXEL` while VTK
    anti-aliases by rendering larger, :data:`PICTURE_BYTES_PER_PIXEL` beyond,
    :data:`VECTOR_BYTES_PER_PIXEL` more for SVG / PDF) and the renderer's own
    :data:`RENDERER_BYTES` as mapped; not the net it shows."""
    W, H = _picture_size(size, scale)
    px = W * H
    per_px = render_bytes_per_pixel(W, H)
    per_px += VECTOR_BYTES_PER_PIXEL if fmt in ("svg", "pdf") else 0
    seconds = FRAME_BASE_S + px * NS_PER_PIXEL_FRAME * 1e-9
    return Estimate(f"a {W} x {H} picture", seconds, per_px * px, mapped=RENDERER_BYTES)


def render_bytes_per_pixel(w: int, h: int) -> int:
    """Bytes a pixel of an off-screen render of w x h px with kviewer's export quality
    (SSAA and depth peeling) costs, read back as an array (see :data:`SSAA_SIDE`)."""
    fits = max(w, h) * SSAA_SIDE <= MAX_PICTURE_SIDE
    return SSAA_BYTES_PER_PIXEL if fits else PICTURE_BYTES_PER_PIXEL


def mesh_estimate(vertices: int, ext: str) -> Estimate:
    """A mesh file (``ext`` one of the mesh formats) of a net of ``vertices`` vertices,
    every one of them (an export wants the whole net): its solve, the mesh and the
    file's bytes, built in memory before the atomic write."""
    if ext not in MESH_BYTES_PER_VERTEX:
        raise ValueError(f"unknown mesh format .{ext}")
    return Estimate(
        f"a .{ext} mesh of {_count(vertices)} vertices",
        1.0 + vertices * MESH_NS_PER_VERTEX[ext] * 1e-9,
        int(vertices * MESH_BYTES_PER_VERTEX[ext]),
        mapped=RENDERER_BYTES if ext == "gltf" else 0,  # VTK's exporter reads a render window
    )


def picture_cells(size, scale: int = 1) -> int:
    """Cells a side a picture of ``size`` times ``scale`` shows of a net at most (its
    display budget, :func:`kviewer.core.pipeline.display_indices`): one a pixel along
    its longer side; a finer net shows every k-th vertex."""
    return max(_picture_size(size, scale))


def _picture_size(size, scale) -> tuple[int, int]:
    w, h = _size(size, (MAX_PICTURE_SIDE, MAX_PICTURE_SIDE), "picture")
    if isinstance(scale, bool) or not isinstance(scale, numbers.Integral) or scale < 1:
        raise ValueError(f"scale must be a whole number >= 1, got {scale!r}")
    W, H = w * scale, h * scale
    if max(W, H) > MAX_PICTURE_SIDE:
        raise ValueError(
            f"the picture would be {W} x {H} px; at most {MAX_PICTURE_SIDE} px a side "
            "(lower --size or --scale)"
        )
    return W, H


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
    frames: int,
    size,
    ext: str = "mp4",
    n: int = 128,
    smooth: bool = False,
    net: Estimate | None = None,
) -> Estimate:
    """A movie of ``frames`` frames of ``size`` of a net with n cells a side (``smooth``:
    with the smooth surface, solved per frame). Memory: the renderer and its buffers (as
    a picture's, :func:`render_bytes_per_pixel`) and the net's frames: ``net``, the
    estimate of one frame's net (:func:`kviewer.core.pipeline.estimate_frame`), or about
    400 bytes a vertex held (GIF: add the palette images the encoder keeps, see
    scene.movie)."""
    w, h = movie_size(size, ext)
    px = w * h
    solve = (n + 1) ** 2 * 100e-9 if net is None else net.seconds
    per_frame = FRAME_BASE_S + px * NS_PER_PIXEL_FRAME * 1e-9 + solve
    per_frame += SMOOTH_FRAME_S if smooth else 0.0
    frames_memory = 400 * (n + 1) ** 2 if net is None else net.memory
    memory = render_bytes_per_pixel(w, h) * px + frames_memory + 200 * 2**20
    return Estimate(
        f"{frames} frames of {w} x {h}", frames * per_frame, memory, mapped=RENDERER_BYTES
    )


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
