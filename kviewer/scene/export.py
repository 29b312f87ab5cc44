"""Mesh and data exports. Every file is written atomically (kviewer.core.files): the
folder checked before the work, the contents built in memory and written through
Python's checked I/O under a temporary name beside the target, renamed into place when
complete and of the right size."""

from __future__ import annotations

import io
import json
import os

import numpy as np
import pyvista as pv

from ..core.budget import Estimate
from ..core.files import check_output, write_atomic
from ..core.pipeline import check_finite
from ..core.provenance import SESSION_KEY
from .meshes import grid_mesh, grid_surface, net_lines
from .offscreen import offscreen_plotter

__all__ = [
    "MESH_FORMATS",
    "check_mesh_export",
    "check_mesh_path",
    "export_session_mesh",
    "lines_polydata",
    "mesh_bytes",
    "net_polydata",
    "save_mesh",
    "write_convergence",
]


MESH_FORMATS = ("vtp", "vts", "ply", "obj", "stl", "gltf")


def net_polydata(F, phi=None) -> pv.PolyData:
    """The quads of a net as PolyData (:func:`~kviewer.scene.meshes.grid_surface`, as
    drawn), points in the net's structured order (i fastest), so that point k of every
    format is the vertex (k mod (n + 1), k div (n + 1)); a VTP file also keeps the
    lattice's shape (field data ``grid_shape``)."""
    return grid_surface(F) if phi is None else grid_surface(F, phi=phi)


def lines_polydata(F) -> pv.PolyData:
    """Both families of asymptotic polylines, every line of the net; cell data
    ``family`` is 0 for the a0-lines (y = const) and 1 for the b0-lines (x = const)."""
    return net_lines(F)


def save_mesh(mesh, path: str, session=None) -> None:
    """Save a mesh atomically in the format of ``path``'s extension (MESH_FORMATS, any
    case). The file is built in memory first and written through Python's own I/O, so
    that a full disk is an OSError (VTK's file writers crash or stay silent there) and
    the size on disk is checked before the rename."""
    ext = check_mesh_path(mesh, path)
    check_output(path)
    check_finite(np.asarray(mesh.points), "the mesh")
    write_atomic(path, mesh_bytes(mesh, ext, session))


def check_mesh_path(mesh, path: str) -> str:
    """The format of ``path`` if ``mesh`` can be written in it, else ValueError."""
    ext = os.path.splitext(os.fspath(path))[1].lower().lstrip(".")
    if ext not in MESH_FORMATS:
        raise ValueError(f"unknown mesh format .{ext}; use one of {', '.join(MESH_FORMATS)}")
    if mesh is None:
        return ext
    if ext == "vts" and not isinstance(mesh, pv.StructuredGrid):
        raise ValueError(".vts holds structured grids: export the surface, not the lines")
    if ext in ("stl", "gltf") and mesh.n_lines:
        raise ValueError(f".{ext} holds surfaces only: export the lines as .vtp, .ply or .obj")
    return ext


def mesh_bytes(mesh, ext: str, session=None) -> bytes:
    """The file contents of ``mesh`` in format ``ext`` (one of MESH_FORMATS); with
    ``session`` (a Session) its JSON goes with it where the format has room (provenance):
    VTP / VTS a string field array ``kviewer-session``, PLY and OBJ a comment line,
    glTF the asset's extras; STL has none."""
    note = None if session is None else json.dumps(session.to_dict(), separators=(",", ":"))
    if ext in ("vtp", "vts"):
        if note is not None:
            mesh = mesh.copy(deep=False)
            mesh.field_data[SESSION_KEY] = np.array([note])
        return _xml_bytes(mesh, ext)
    if ext == "gltf":
        return _gltf_bytes(_surface(mesh), note)
    poly = _surface(mesh)
    faces = _cells(poly.faces) if poly.n_faces else []
    lines = _cells(poly.lines) if poly.n_lines else []
    pts = np.asarray(poly.points, dtype=float)
    if ext == "ply":
        phi = poly.point_data.get("phi")
        return _ply_bytes(pts, faces, lines, None if phi is None else np.asarray(phi), note)
    if ext == "obj":
        return _obj_bytes(pts, faces, lines, note)
    if ext == "stl":
        return _stl_bytes(pts, faces)
    raise ValueError(f"unknown mesh format .{ext}")


def _surface(mesh):
    if isinstance(mesh, pv.PolyData):
        return mesh
    return mesh.extract_surface(algorithm="dataset_surface")


def _cells(flat) -> list[np.ndarray]:
    """A VTK cell array [k, i1..ik, k, ...] as a list of index arrays (one 2D array when
    every cell has the same size)."""
    flat = np.asarray(flat, dtype=np.int64)
    if flat.size == 0:
        return []
    k = int(flat[0])
    if flat.size % (k + 1) == 0:
        cells = flat.reshape(-1, k + 1)
        if np.all(cells[:, 0] == k):
            return [cells[:, 1:]]
    out, i = [], 0
    while i < flat.size:
        k = int(flat[i])
        out.append(flat[i + 1 : i + 1 + k][None, :])
        i += k + 1
    return out


def _xml_bytes(mesh, ext: str) -> bytes:
    import vtk

    if ext == "vts":
        writer = vtk.vtkXMLStructuredGridWriter()
    else:
        writer = vtk.vtkXMLPolyDataWriter()
        mesh = _surface(mesh)
    writer.SetInputData(mesh)
    writer.WriteToOutputStringOn()  # appended, base64, zlib: ASCII text
    ok = writer.Write()
    if ok != 1 or writer.GetErrorCode() != 0:
        raise RuntimeError(f"VTK could not write the .{ext} data (error {writer.GetErrorCode()})")
    text = writer.GetOutputString()
    if not text or not text.isascii():
        raise RuntimeError(f"VTK gave no .{ext} data")
    return text.encode("ascii")


def _gltf_bytes(mesh: pv.PolyData, note: str | None = None) -> bytes:

    import vtk

    plotter = offscreen_plotter(300, 300)
    try:
        plotter.add_mesh(mesh.triangulate(), color="#d8d2c4")
        exporter = vtk.vtkGLTFExporter()
        exporter.SetRenderWindow(plotter.render_window)
        exporter.SetInlineData(True)
        exporter.SetSaveNormal(True)
        text = exporter.WriteToString()
    finally:
        plotter.close()
    try:
        doc = json.loads(text)
        assert doc["meshes"] and doc["buffers"]
    except (ValueError, KeyError, TypeError, AssertionError):
        raise RuntimeError("VTK's glTF exporter gave no valid document") from None
    if note is not None:
        doc.setdefault("asset", {}).setdefault("extras", {})[SESSION_KEY] = json.loads(note)
        text = json.dumps(doc)
    return text.encode("utf-8")


def _ply_bytes(pts, faces, lines, phi=None, note: str | None = None) -> bytes:
    """Binary little-endian PLY: double x y z (and float phi), faces as lists, the
    polylines as edges (the standard ``edge`` element)."""
    edges = [np.stack([c[:, :-1].ravel(), c[:, 1:].ravel()], axis=-1) for c in lines]
    edges = np.concatenate(edges) if edges else np.zeros((0, 2), np.int64)
    n_faces = sum(len(c) for c in faces)
    head = ["ply", "format binary_little_endian 1.0", "comment written by kviewer"]
    if note is not None:  # one line of ASCII JSON (json.dumps escapes the rest)
        head.append(f"comment {SESSION_KEY} {note}")
    head += [f"element vertex {len(pts)}"] + [f"property double {c}" for c in "xyz"]
    vdtype = [("x", "<f8"), ("y", "<f8"), ("z", "<f8")]
    if phi is not None and len(phi) == len(pts):
        head.append("property float phi")
        vdtype.append(("phi", "<f4"))
    head += [f"element face {n_faces}", "property list uchar int vertex_indices"]
    if len(edges):
        head += [f"element edge {len(edges)}", "property int vertex1", "property int vertex2"]
    head.append("end_header")
    v = np.empty(len(pts), dtype=vdtype)
    v["x"], v["y"], v["z"] = pts.T
    if len(vdtype) == 4:
        v["phi"] = phi
    parts = [("\n".join(head) + "\n").encode("ascii"), v.tobytes()]
    for c in faces:
        rec = np.empty(len(c), dtype=[("k", "u1"), ("i", "<i4", (c.shape[1],))])
        rec["k"], rec["i"] = c.shape[1], c
        parts.append(rec.tobytes())
    parts.append(edges.astype("<i4").tobytes())
    return b"".join(parts)


def _obj_bytes(pts, faces, lines, note: str | None = None) -> bytes:
    """Wavefront OBJ: vertices, faces (f) and polylines (l), 1-based."""
    buf = io.StringIO()
    buf.write("# written by kviewer\n")
    if note is not None:
        buf.write(f"# {SESSION_KEY} {note}\n")
    np.savetxt(buf, pts, fmt="v %.10g %.10g %.10g")
    for tag, cells in (("f", faces), ("l", lines)):
        for c in cells:
            np.savetxt(buf, c + 1, fmt=tag + " %d" * c.shape[1])
    return buf.getvalue().encode("ascii")


def _stl_bytes(pts, faces) -> bytes:
    """Binary STL: every face fanned into triangles, with its normal."""
    tris = [c[:, [0, j, j + 1]] for c in faces for j in range(1, c.shape[1] - 1)]
    tri = np.concatenate(tris) if tris else np.zeros((0, 3), np.int64)
    p = pts[tri]  # (m, 3, 3)
    nrm = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    length = np.linalg.norm(nrm, axis=-1, keepdims=True)
    nrm = np.divide(nrm, length, out=np.zeros_like(nrm), where=length > 0)
    rec = np.zeros(len(tri), dtype=[("n", "<f4", 3), ("v", "<f4", (3, 3)), ("a", "<u2")])
    rec["n"], rec["v"] = nrm, p
    header = b"binary STL written by kviewer".ljust(80, b" ")
    return header + np.uint32(len(tri)).tobytes() + rec.tobytes()


def write_convergence(result, prefix: str) -> tuple[str, str]:
    """The Fig. 3 table as PREFIX.csv and its log-log plot as PREFIX.png (atomically)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    from .convergence_plot import draw_convergence

    csv, png = prefix + ".csv", prefix + ".png"
    check_output(csv)
    check_output(png)
    table = result.table().encode()
    fig = Figure(figsize=(6.4, 4.8), dpi=120)  # no pyplot: no global backend, no figure kept
    FigureCanvasAgg(fig)
    draw_convergence(fig, result)
    buf = io.BytesIO()
    fig.savefig(buf, format="png")
    picture = buf.getvalue()
    check_output(csv, need_bytes=len(table) + len(picture))  # room for both, or neither
    write_atomic(csv, table)
    try:
        write_atomic(png, picture)
    except OSError:
        os.unlink(csv)  # the pair or nothing
        raise
    return csv, png


def check_mesh_export(session, path: str, what: str = "net", yes: bool = False) -> Estimate:
    """Everything a mesh export needs checked before its solve: what (net, smooth,
    lines), the format for it, the folder, and the estimated time and memory
    (:func:`~kviewer.core.budget.mesh_estimate`: OverBudget unless ``yes``, ValueError
    beyond the memory this process can have). Returns the estimate."""
    from ..core.budget import mesh_estimate
    from ..core.pipeline import estimate_smooth_frame

    if what not in ("net", "smooth", "lines"):
        raise ValueError(f"export what? {what!r} (net, smooth or lines)")
    ext = check_mesh_path(None, path)
    if what == "lines" and ext in ("stl", "gltf", "vts"):
        check_mesh_path(lines_polydata(np.zeros((2, 2, 3))), path)
    est = mesh_estimate(session.grid.vertices, ext)
    if what == "smooth":
        est = est + estimate_smooth_frame(session)
    est.check(yes)
    check_output(path)
    return est


def export_session_mesh(
    session, path: str, what: str = "net", pipeline=None, yes: bool = False
) -> pv.DataSet:
    """Write the session's net, smooth surface ("smooth", at the net's vertices) or the
    asymptotic polylines ("lines") to ``path``; returns the mesh written. Every vertex of
    the net is written: what that costs is estimated first
    (:func:`~kviewer.core.budget.mesh_estimate`), over the budget it needs ``yes``, and
    beyond the memory this process can have it is refused (ValueError), before the solve."""
    from ..core.pipeline import Pipeline

    ext = check_mesh_path(None, path)
    check_mesh_export(session, path, what, yes)
    pipe = pipeline or Pipeline()
    frame = pipe.smooth_frame(session) if what == "smooth" else pipe.net_frame(session)
    check_finite(frame.F, "the smooth surface" if what == "smooth" else "the net")
    if what == "lines":
        mesh = lines_polydata(frame.F)
    elif ext == "vts":
        mesh = grid_mesh(frame.F, phi=frame.phi)
    else:
        mesh = net_polydata(frame.F, frame.phi)
    save_mesh(mesh, path, session)
    return mesh
