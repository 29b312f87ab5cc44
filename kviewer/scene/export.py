"""Mesh and data exports. Every file is written atomically (kviewer.core.files): under a
temporary name beside the target, renamed into place when complete."""

from __future__ import annotations

import os

import numpy as np
import pyvista as pv

from ..core.files import atomic_path
from .meshes import grid_mesh, grid_points, polylines

__all__ = [
    "MESH_FORMATS",
    "export_session_mesh",
    "lines_polydata",
    "net_polydata",
    "save_mesh",
    "write_convergence",
]


MESH_FORMATS = ("vtp", "vts", "ply", "obj", "stl", "gltf")


def net_polydata(F, phi=None) -> pv.PolyData:
    """The quads of a net as PolyData, points in the net's structured order (i fastest),
    so that point k of every format is the vertex (k mod (n + 1), k div (n + 1))."""
    n1, m1 = F.shape[:2]
    k = np.arange(n1 * m1).reshape(m1, n1)  # k[j, i]
    a, b, c, d = k[:-1, :-1], k[:-1, 1:], k[1:, 1:], k[1:, :-1]
    faces = np.stack([np.full(a.shape, 4), a, b, c, d], axis=-1).ravel()
    mesh = pv.PolyData(grid_points(F), faces=faces)
    if phi is not None:
        mesh.point_data["phi"] = np.ascontiguousarray(phi.T).ravel()
    return mesh


def lines_polydata(F) -> pv.PolyData:
    """Both families of asymptotic polylines, every line of the net; cell data
    ``family`` is 0 for the a0-lines (y = const) and 1 for the b0-lines (x = const)."""
    xl, yl = polylines(F, 0), polylines(F, 1)
    both = xl.merge(yl, merge_points=False)
    both.cell_data["family"] = np.concatenate([np.zeros(xl.n_cells, int), np.ones(yl.n_cells, int)])
    return both


def save_mesh(mesh, path: str) -> None:
    """Save a mesh atomically in the format of ``path``'s extension (MESH_FORMATS)."""
    ext = os.path.splitext(path)[1].lower().lstrip(".")
    if ext not in MESH_FORMATS:
        raise ValueError(f"unknown mesh format .{ext}; use one of {', '.join(MESH_FORMATS)}")
    if ext == "vts" and not isinstance(mesh, pv.StructuredGrid):
        raise ValueError(".vts holds structured grids: export the surface, not the lines")
    if ext in ("stl", "gltf") and mesh.n_lines:
        raise ValueError(f".{ext} holds surfaces only: export the lines as .vtp, .ply or .obj")
    with atomic_path(path) as tmp:
        if ext == "gltf":
            plotter = pv.Plotter(off_screen=True)
            try:
                plotter.add_mesh(_surface(mesh).triangulate(), color="#d8d2c4")
                plotter.export_gltf(tmp, inline_data=True, rotate_scene=False)
            finally:
                plotter.close()
        elif ext == "stl":
            _surface(mesh).triangulate().save(tmp)
        else:
            mesh.save(tmp)


def _surface(mesh):
    if isinstance(mesh, pv.PolyData):
        return mesh
    return mesh.extract_surface(algorithm="dataset_surface")


def write_convergence(result, prefix: str) -> tuple[str, str]:
    """The Fig. 3 table as PREFIX.csv and its log-log plot as PREFIX.png (atomically)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    csv, png = prefix + ".csv", prefix + ".png"
    with atomic_path(csv) as tmp, open(tmp, "w") as fh:
        fh.write(result.table())
    fig, ax = plt.subplots(figsize=(6.4, 4.8), dpi=120)
    eps = result.eps
    for err, slope, label, style in (
        (result.err_smooth, result.slope_smooth, "against the smooth surface", "o-"),
        (result.err_finest, result.slope_finest, "against the finest net (the paper's way)", "s--"),
    ):
        if err is None:
            continue
        ok = np.isfinite(err) & (err > 0)
        ax.loglog(eps[ok], err[ok], style, label=f"{label}: slope {slope:.2f}")
    ax.loglog(
        eps,
        eps * (result.err_smooth[0] if result.err_smooth is not None else 1) / eps[0],
        ":",
        color="gray",
        label="slope 1",
    )
    ax.loglog(
        eps,
        eps**2 * (result.err_smooth[0] if result.err_smooth is not None else 1) / eps[0] ** 2,
        "-.",
        color="gray",
        label="slope 2",
    )
    ax.set_xlabel("eps")
    ax.set_ylabel("max |F^eps - F|")
    ax.set_title(f"r = {result.r:g}, {result.sampling} sampling")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    with atomic_path(png) as tmp:
        fig.savefig(tmp, format="png")
    plt.close(fig)
    return csv, png


def export_session_mesh(session, path: str, what: str = "net", pipeline=None) -> pv.DataSet:
    """Write the session's net, smooth surface ("smooth", at the net's vertices) or the
    asymptotic polylines ("lines") to ``path``; returns the mesh written."""
    from ..core.pipeline import Pipeline

    if what not in ("net", "smooth", "lines"):
        raise ValueError(f"export what? {what!r} (net, smooth or lines)")
    pipe = pipeline or Pipeline()
    frame = pipe.smooth_frame(session) if what == "smooth" else pipe.net_frame(session)
    if what == "lines":
        mesh = lines_polydata(frame.F)
    elif path.lower().endswith(".vts"):
        mesh = grid_mesh(frame.F, phi=frame.phi)
    else:
        mesh = net_polydata(frame.F, frame.phi)
    save_mesh(mesh, path)
    return mesh
