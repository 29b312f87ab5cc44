"""SVG and PDF of a 3D view, with the lines as vector paths.

VTK's GL2PS exporter (``vtkGL2PSExporter``, pyvista's ``Plotter.save_graphic``) is in
the VTK wheel used here (9.7), but under the OpenGL2 back end it writes every 3D prop as
one raster image: only 2D actors (text) stay vector, because the OpenGL feedback buffer
GL2PS read 3D primitives from went with the old back end. Checked: an SVG of a sphere
and a line from ``save_graphic(raster=False)`` holds one ``<image>`` and no ``<path>``.
A paper's figure wants the asymptotic lines crisp at any zoom, so kviewer writes its own:

* the surfaces (and the legend) rendered off-screen as for a PNG, with the line actors
  hidden: one embedded raster image, at the picture's full size;
* every visible line (both families of asymptotic lines, the highlighted axes, the
  Baecklund segments) projected through the view's camera and clipped against the
  depth buffer of the surfaces (a vertex hidden behind a surface by more than a small
  tolerance splits its line), drawn as vector paths in the actors' colours and widths;
* written through matplotlib's SVG and PDF back ends (its ``Figure``, no pyplot state,
  so safe on a worker thread), in memory, then atomically; the session's JSON goes into
  the document's metadata (SVG ``<dc:description>``, PDF ``Subject``).
"""

from __future__ import annotations

import io

import numpy as np
import vtk
from vtk.util import numpy_support

from ..core.files import write_atomic
from ..core.session import Session

__all__ = ["LINE_ACTORS", "project", "visible_runs", "write_vector"]

LINE_ACTORS = ("x_lines", "y_lines", "highlight", "segments")


def _depth_buffer(plotter) -> np.ndarray:
    """The window's depth buffer, float (H, W) in [0, 1], row 0 at the top."""
    w, h = plotter.window_size
    arr = vtk.vtkFloatArray()
    plotter.render_window.GetZbufferData(0, 0, w - 1, h - 1, arr)
    return numpy_support.vtk_to_numpy(arr).reshape(h, w)[::-1].copy()


def _eye_depth(z_ndc: np.ndarray, near: float, far: float) -> np.ndarray:
    """Distance along the view direction of NDC depths in [-1, 1]."""
    return 2.0 * near * far / ((far + near) - z_ndc * (far - near))


def project(camera, points: np.ndarray, w: int, h: int) -> tuple[np.ndarray, np.ndarray]:
    """Pixel coordinates (x right, y up from the bottom), float (N, 2), and NDC depth,
    float (N,), of world ``points`` (N, 3) seen by a VTK camera in a w x h frame."""
    m = camera.GetCompositeProjectionTransformMatrix(w / h, -1.0, 1.0)
    M = np.array([[m.GetElement(i, j) for j in range(4)] for i in range(4)])
    P = np.c_[points, np.ones(len(points))] @ M.T
    ndc = P[:, :3] / P[:, 3:4]
    xy = np.c_[(ndc[:, 0] + 1.0) * 0.5 * w, (ndc[:, 1] + 1.0) * 0.5 * h]
    return xy, ndc[:, 2]


def visible_runs(
    xy: np.ndarray, depth: np.ndarray, visible: np.ndarray, lines: list[np.ndarray]
) -> list[np.ndarray]:
    """The pieces of polylines (index arrays into xy) whose vertices are all visible:
    each line is split where a vertex is hidden; pieces of one vertex are dropped."""
    runs = []
    for idx in lines:
        ok = visible[idx]
        if not ok.any():
            continue
        # boundaries of the runs of True
        edges = np.flatnonzero(np.diff(np.r_[0, ok.astype(np.int8), 0]))
        for a, b in zip(edges[::2], edges[1::2]):
            if b - a >= 2:
                runs.append(xy[idx[a:b]])
    return runs


def _polylines(mesh) -> list[np.ndarray]:
    flat = np.asarray(mesh.lines, dtype=np.int64)
    out, i = [], 0
    while i < flat.size:
        k = int(flat[i])
        out.append(flat[i + 1 : i + 1 + k])
        i += k + 1
    return out


def write_vector(scene, path: str, session: Session | None, transparent: bool = False):
    """Write the scene's view as SVG or PDF (by ``path``'s extension) to ``path``
    atomically; returns the raster part (the surfaces and the legend), uint8 (H, W, 3|4).
    The scene's line actors are hidden in the raster and drawn as paths."""
    from matplotlib.collections import LineCollection
    from matplotlib.figure import Figure

    fmt = path.rsplit(".", 1)[-1].lower()
    if fmt not in ("svg", "pdf"):
        raise ValueError("a vector picture must be a .svg or .pdf file")
    plotter = scene.plotter
    w, h = plotter.window_size
    shown = [n for n in LINE_ACTORS if n in scene.meshes and scene.is_visible(n)]
    for n in shown:
        scene.set_visible(n, False)
    img = scene.screenshot(None, transparent=transparent)
    # the depth of the surfaces alone, without the export passes (SSAA keeps no depth)
    plotter.disable_anti_aliasing()
    plotter.render()
    zbuf = _depth_buffer(plotter)
    cam = plotter.camera
    near, far = cam.GetClippingRange()
    pts_all = np.concatenate(
        [np.asarray(scene.meshes[n].points) for n in shown] or [np.zeros((0, 3))]
    )
    span = float(np.ptp(pts_all, axis=0).max()) if len(pts_all) else 1.0
    tol = 0.01 * span  # a vertex on its own surface is never hidden by it
    dpi = 72.0  # one pixel is one point: line widths carry over
    fig = Figure(figsize=(w / dpi, h / dpi), dpi=dpi)
    ax = fig.add_axes((0.0, 0.0, 1.0, 1.0))
    ax.set_axis_off()
    ax.imshow(img, extent=(0, w, 0, h), origin="upper", interpolation="none")
    ax.set_xlim(0, w)
    ax.set_ylim(0, h)
    for n in shown:
        mesh = scene.meshes[n]
        pts = np.asarray(mesh.points, dtype=float)
        xy, z = project(cam, pts, w, h)
        inside = (xy[:, 0] >= 0) & (xy[:, 0] < w) & (xy[:, 1] >= 0) & (xy[:, 1] < h)
        col = np.clip(xy[:, 0].astype(int), 0, w - 1)
        row = np.clip((h - 1 - xy[:, 1]).astype(int), 0, h - 1)
        # the farthest surface depth around the pixel: a vertex on a silhouette is kept
        surf = zbuf[row, col]
        for dr, dc in ((-1, 0), (1, 0), (0, -1), (0, 1)):
            surf = np.maximum(surf, zbuf[np.clip(row + dr, 0, h - 1), np.clip(col + dc, 0, w - 1)])
        empty = surf >= 1.0  # nothing drawn there: the vertex is in front of the background
        eye = _eye_depth(z, near, far)
        eye_surf = _eye_depth(2.0 * np.minimum(surf, 1.0 - 1e-12) - 1.0, near, far)
        visible = inside & (empty | (eye <= eye_surf + tol))
        runs = visible_runs(xy, z, visible, _polylines(mesh))
        if not runs:
            continue
        prop = scene.actors[n].prop
        ax.add_collection(
            LineCollection(
                runs,
                colors=[tuple(prop.color)],
                linewidths=float(prop.line_width),
                capstyle="round",
                joinstyle="round",
            )
        )
    for n in shown:
        scene.set_visible(n, True)
    meta = {}
    if session is not None:
        text = session.to_json()
        meta = {"Description": text} if fmt == "svg" else {"Subject": text}
    meta["Creator" if fmt == "svg" else "Creator"] = "kviewer"
    buf = io.BytesIO()
    fig.savefig(buf, format=fmt, dpi=dpi, transparent=transparent, metadata=meta)
    data = buf.getvalue()
    if not data:
        raise RuntimeError(f"matplotlib wrote no {fmt.upper()} data")
    write_atomic(path, data)
    return img
