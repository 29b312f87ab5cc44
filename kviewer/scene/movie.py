"""Movies of the animations, rendered off-screen frame by frame.

The number of frames is exactly round(fps x seconds); each frame is computed and rendered
on its own (never screen-recorded), so a movie is deterministic. What a movie is comes
from one :class:`~kviewer.core.animation.AnimationSettings`; its size, frame count and
cost are checked before the first frame (:mod:`kviewer.core.budget`), and so is the
output folder.

Every writer's errors are checked: a GIF is encoded in memory and written through
Python's own I/O (a full disk is an OSError), an MP4 goes through ffmpeg whose exit
status is checked and whose output is re-read for its frame count before the rename. A
cancelled or failed export leaves no file behind (kviewer.core.files).
"""

from __future__ import annotations

import contextlib
import io
import json
import math
import os
import subprocess
import tempfile
from collections.abc import Callable
from dataclasses import replace

import numpy as np
import pyvista as pv

from ..core.animation import ANIMATIONS, AnimationSettings, FrameSpec, animation_frames
from ..core.budget import MEMORY_BUDGET, Estimate, movie_estimate, movie_frames, movie_size
from ..core.files import atomic_path, check_output, write_atomic
from ..core.frame_lines import distance
from ..core.grid import check_cells
from ..core.pipeline import (
    KEEP_NET_VERTICES,
    Pipeline,
    check_finite,
    estimate_frame,
    needs_smooth,
)
from ..core.session import Session
from .camera import fixed_views, follow_views
from .legend import sci
from .offscreen import offscreen_plotter
from .render import show_frames
from .scene import KScene

__all__ = [
    "ANIMATIONS",
    "Cancelled",
    "FrameSpec",
    "animation_frames",
    "check_movie",
    "write_build_movie",
    "write_movie",
]

MOVIE_FORMATS = ("mp4", "gif")


class Cancelled(Exception):
    """The user cancelled the export."""


def _ext(path: str) -> str:
    ext = os.path.splitext(os.fspath(path))[1].lower().lstrip(".")
    if ext not in MOVIE_FORMATS:
        raise ValueError("a movie must be a .mp4 or .gif file")
    return ext


def check_movie(
    s: Session,
    settings: AnimationSettings,
    path: str,
    size: tuple[int, int] = (960, 720),
    yes: bool = False,
) -> tuple[list[FrameSpec], Estimate]:
    """Everything a movie needs checked before its first frame: the format, the settings
    (fps, seconds, frames, L, mode, ks), the frame size, the output folder, and the
    estimated time and memory (OverBudget unless ``yes``). Returns the frames and the
    estimate."""
    ext = _ext(path)
    settings.validate()
    movie_size(size, ext)
    if settings.kind == "backlund" and not s.chain:
        raise ValueError("the session has no Baecklund step to animate")
    specs = settings.frames(s)
    w, h = movie_size(size, ext)
    # the largest lattice of the frames, at the frames' display budget (one cell a pixel)
    cells = max((check_cells(sp.n) for sp in specs), key=lambda c: (c[0] + 1) * (c[1] + 1))
    vertices = (cells[0] + 1) * (cells[1] + 1)
    full = holds_net(s, specs)
    net = estimate_frame(s, cells, most=max(w, h), full=full, stages=s.display.show_chain)
    if not full and vertices > KEEP_NET_VERTICES:  # streamed twice a frame: camera, view
        net = replace(net, seconds=2 * net.seconds)
    n = math.ceil(math.sqrt(vertices)) - 1
    est = movie_estimate(len(specs), size, ext, n=n, smooth=needs_smooth(s), net=net)
    if ext == "gif":  # the encoder keeps every frame (one byte a pixel) until the end
        est = replace(est, memory=est.memory + 2 * w * h * len(specs))
    est.check(yes)
    check_output(path)
    return specs, est


def holds_net(s: Session, specs: list[FrameSpec]) -> bool:
    """Whether a movie's frames keep their net (solved once, each frame an F_lambda of
    it: fast) rather than stream it in bands for every frame (slower, in the memory of
    the frames shown): kept while the largest net is within the memory budget."""
    cells = max((check_cells(sp.n) for sp in specs), key=lambda c: (c[0] + 1) * (c[1] + 1))
    return estimate_frame(s, cells, stages=s.display.show_chain).memory <= MEMORY_BUDGET


def provenance_text(s: Session) -> str:
    """The session as one line of JSON: what a movie's or a mesh's comment carries."""
    return json.dumps(s.to_dict(), separators=(",", ":"))


def write_movie(
    s: Session,
    settings: AnimationSettings,
    path: str,
    *,
    size: tuple[int, int] = (960, 720),
    progress: Callable[[int, int], None] | None = None,
    cancelled: Callable[[], bool] | None = None,
    yes: bool = False,
) -> int:
    """Write an MP4 or GIF of an animation; returns the number of frames written.

    Raises ValueError for bad parameters or a job over budget (OverBudget, unless
    ``yes``), OSError for the file, RuntimeError when a writer fails, Cancelled if
    ``cancelled()`` turned true. Never leaves a partial file.
    """
    path = os.fspath(path)
    specs, _ = check_movie(s, settings, path, size, yes)
    ext = _ext(path)
    w, h = movie_size(size, ext)
    most, full = max(w, h), holds_net(s, specs)
    pipe = Pipeline()
    want_smooth = needs_smooth(s)
    chain = s.display.show_chain
    state: dict = {}  # the scene, made on the first frame's plotter, and the views

    def draw(plotter: pv.Plotter, i: int) -> None:
        if "scene" not in state:
            state["scene"] = KScene(plotter)
            state["scene"].set_quality(export=True)
        scene, spec = state["scene"], specs[i]
        si = s if spec.n == s.n else s.replace(n=spec.n)
        # a frame needs at most a cell a pixel: a finer net is streamed, every k-th vertex
        kw = dict(lam=spec.lam, morph=spec.morph, most=most)
        net = pipe.net_frame(si, **kw, stages=chain, full=full)
        check_finite(net.F, "the net")
        smooth = pipe.smooth_frame(si, **kw, net=net) if want_smooth else None
        if smooth is not None:
            check_finite(smooth.F, "the smooth surface")
        show_frames(scene, si, net, smooth)
        d = distance(net, smooth)
        if settings.kind == "convergence" and d is not None:
            text = f"{spec.label}   distance to the smooth surface {sci(d.max())}"
        else:
            text = spec.label
        scene.set_caption(text)
        if "views" not in state:  # after the first frame: the legend's height is known
            state["views"] = movie_views(
                pipe, s, settings, specs, w / h, scene.box(top=0.08), full=full
            )
        scene.set_view(state["views"][i])

    return _encode(
        path, ext, (w, h), float(settings.fps), len(specs), provenance_text(s), draw,
        progress, cancelled,
    )  # fmt: skip


def _encode(
    path: str,
    ext: str,
    size: tuple[int, int],
    fps: float,
    count: int,
    note: str,
    draw: Callable[[pv.Plotter, int], None],
    progress: Callable[[int, int], None] | None,
    cancelled: Callable[[], bool] | None,
) -> int:
    """Render ``count`` frames off-screen (``draw(plotter, i)`` sets up frame i) into the
    movie ``path``, its comment ``note`` (provenance). Each frame's size is checked; the
    file appears only when complete (GIF encoded in memory, MP4 renamed into place)."""
    w, h = size
    sink = _GifSink(fps, note) if ext == "gif" else None
    with contextlib.nullcontext() if sink else atomic_path(path) as tmp:
        if sink is None:
            sink = _Mp4Sink(tmp, w, h, fps, count, note)
        plotter = offscreen_plotter(w, h)
        try:
            for i in range(count):
                if cancelled is not None and cancelled():
                    raise Cancelled
                draw(plotter, i)
                plotter.render()  # pyvista's screenshot reads the window without rendering
                img = plotter.screenshot(None)
                if img is None or img.shape[:2] != (h, w):
                    raise RuntimeError(
                        f"the renderer gave a frame of {None if img is None else img.shape} "
                        f"instead of {h} x {w}"
                    )
                sink.add(np.ascontiguousarray(img[..., :3]))
                if progress is not None:
                    progress(i + 1, count)
            sink.close()
        finally:
            plotter.close()
            sink.abort()
    if isinstance(sink, _GifSink):
        write_atomic(path, sink.data)
    return count


BUILD_HOLD_S = 1.0  # the finished net stays this long at the end of a build movie...
BUILD_HOLD_SHARE = 0.2  # ...but at most this share of it


def build_movie_frames(anim_len: int, fps: float, seconds: float) -> list[int]:
    """The build steps t (0 .. anim_len - 1) that the round(fps x seconds) frames of a
    build movie show, like every movie's: evenly spaced over the build (a step shown
    twice if there are few), and at the end the finished net held BUILD_HOLD_S, within
    the ``seconds`` and at most BUILD_HOLD_SHARE of them. A one-frame movie shows the
    finished net."""
    count = movie_frames(fps, seconds)  # ValueError for fps, seconds, too many frames
    hold = min(round(fps * BUILD_HOLD_S), int(BUILD_HOLD_SHARE * count))
    build = count - hold
    ts = np.round(np.linspace(0, anim_len - 1, build)).astype(int) if build > 1 else [anim_len - 1]
    return [int(t) for t in ts] + [anim_len - 1] * hold


def write_build_movie(
    s: Session,
    path: str,
    *,
    size: tuple[int, int] = (960, 720),
    fps: float = 24.0,
    seconds: float = 5.0,
    progress: Callable[[int, int], None] | None = None,
    cancelled: Callable[[], bool] | None = None,
    yes: bool = False,
) -> int:
    """An MP4 or GIF of the net being built (:func:`kviewer.scene.views.build_frames`):
    Hirota's equation filling the net diagonal by diagonal from the two axes, then each
    Baecklund step along the x-axis and up and down the columns. Checked and written like
    :func:`write_movie` (no partial file); returns the number of frames."""
    from .views import build_frames

    path = os.fspath(path)
    ext = _ext(path)
    AnimationSettings(kind="family", fps=fps, seconds=seconds).validate()  # fps, seconds
    w, h = movie_size(size, ext)
    count = movie_frames(fps, seconds)
    # the build holds the whole net, solved once, before its first frame
    est = movie_estimate(count, size, ext, n=64) + estimate_frame(s)
    if ext == "gif":
        est = replace(est, memory=est.memory + 2 * w * h * count)
    est.check(yes)
    check_output(path)
    anim = build_frames(s)
    ts = build_movie_frames(len(anim), fps, seconds)
    return _encode(
        path, ext, (w, h), float(fps), len(ts), provenance_text(s),
        lambda plotter, i: anim.show(plotter, ts[i]), progress, cancelled,
    )  # fmt: skip


class _GifSink:
    """GIF frames quantized as they come (one byte a pixel), encoded in memory at the end
    so that the bytes reach the disk through Python's checked I/O."""

    def __init__(self, fps: float, comment: str = "") -> None:
        self.fps, self.frames, self.data, self.comment = fps, [], b"", comment

    def add(self, img: np.ndarray) -> None:
        from PIL import Image

        self.frames.append(Image.fromarray(img).quantize(colors=256, dither=0))

    def close(self) -> None:
        buf = io.BytesIO()
        first, *rest = self.frames
        first.save(
            buf,
            format="GIF",
            save_all=True,
            append_images=rest,
            duration=1000.0 / self.fps,
            loop=0,
            optimize=False,
            comment=self.comment.encode(),
        )
        self.data, self.frames = buf.getvalue(), []

    def abort(self) -> None:
        self.frames = []


class _Mp4Sink:
    """H.264 through the bundled ffmpeg; its exit status and its stderr are checked, and
    the file is re-read for its frame count before it may be renamed into place."""

    def __init__(
        self, path: str, w: int, h: int, fps: float, count: int, comment: str = ""
    ) -> None:
        import imageio_ffmpeg

        self.path, self.count, self.size = path, count, (w, h)
        self.err = tempfile.TemporaryFile()
        cmd = [
            imageio_ffmpeg.get_ffmpeg_exe(),
            "-y",
            "-v",
            "error",
            "-f",
            "rawvideo",
            "-vcodec",
            "rawvideo",
            "-s",
            f"{w}x{h}",
            "-pix_fmt",
            "rgb24",
            "-r",
            f"{fps:.6f}",
            "-i",
            "-",
            "-an",
            "-vcodec",
            "libx264",
            "-pix_fmt",
            "yuv420p",
            "-crf",
            "15",
            "-metadata",
            f"comment={comment}",
            "-f",
            "mp4",
            path,
        ]
        self.proc = subprocess.Popen(
            cmd, stdin=subprocess.PIPE, stdout=subprocess.DEVNULL, stderr=self.err
        )

    def _failure(self, what: str) -> RuntimeError | OSError:
        self.err.seek(0)
        text = self.err.read().decode(errors="replace").strip().splitlines()
        last = text[-1] if text else "no message"
        if "No space left" in " ".join(text):
            return OSError(f"cannot write the movie: no space left on the device ({last})")
        return RuntimeError(f"ffmpeg {what}: {last}")

    def add(self, img: np.ndarray) -> None:
        try:
            self.proc.stdin.write(img.tobytes())
        except (BrokenPipeError, OSError):
            self.proc.wait()
            raise self._failure(f"stopped (exit status {self.proc.returncode})") from None

    def close(self) -> None:
        try:
            self.proc.stdin.close()
        except (BrokenPipeError, OSError):
            pass
        rc = self.proc.wait()
        if rc != 0:
            raise self._failure(f"failed (exit status {rc})")
        import imageio_ffmpeg

        try:
            frames, _ = imageio_ffmpeg.count_frames_and_secs(self.path)
        except (RuntimeError, OSError) as exc:
            raise OSError(f"the movie written cannot be read back: {exc}") from None
        if frames != self.count:
            raise OSError(f"the movie has {frames} frames instead of {self.count}")

    def abort(self) -> None:
        if self.proc.poll() is None:
            self.proc.kill()
            self.proc.wait()
        self.err.close()


ZOOM_PER_SECOND = 1.5  # how fast a following camera may move in or out (relative)


def movie_views(
    pipe: Pipeline,
    s: Session,
    settings: AnimationSettings,
    specs: list[FrameSpec],
    aspect: float,
    box: tuple[float, float, float, float],
    full: bool = True,
) -> list:
    """The camera of every frame (:class:`~kviewer.scene.camera.View`), by the
    settings' framing: "follow" fits each frame (smoothed over a tenth of a second,
    wrapped around: a movie loops), "fixed" fits all of them at once. The convergence
    movie turns slowly (40 degrees): frames that hold one eps still differ, and GIF
    encoders would merge identical frames, changing the frame count. ``full``: as the
    frames are computed (:func:`holds_net`)."""
    sets = _frame_points(pipe, s, specs, s.display.show_chain, full)
    orbit = 40.0 if settings.kind == "convergence" else 0.0
    if settings.view_framing == "follow":
        return follow_views(
            sets,
            aspect,
            box=box,
            smooth_frames=0.08 * settings.fps,
            zoom_per_frame=ZOOM_PER_SECOND / settings.fps,
            orbit=orbit,
        )
    return fixed_views(sets, aspect, box=box, orbit=orbit)


def _frame_points(
    pipe: Pipeline, s: Session, specs: list[FrameSpec], chain: bool, full: bool = True
) -> list[np.ndarray]:
    """A sample of the points of every frame (with the ghosted stages when the chain is
    shown), one array (M, 3) per frame; frames of the same (lambda, blend, n) share one
    (a family's frames share one solve; each n of a convergence movie is solved once
    if its frames are consecutive)."""
    seen: dict[tuple, np.ndarray] = {}
    out = []
    for spec in specs:
        key = (spec.lam, spec.morph, spec.n)
        if key not in seen:
            si = s if spec.n == s.n else s.replace(n=spec.n)
            net = pipe.net_frame(
                si, lam=spec.lam, morph=spec.morph, most=32, stages=chain, full=full
            )
            check_finite(net.F, "the net")
            shown = [net.F] + (
                list(net.F_stages[: int(np.ceil(net.key.stage))]) if chain and net.F_stages else []
            )
            seen[key] = np.concatenate([F.reshape(-1, 3) for F in shown])
        out.append(seen[key])
    return out
