"""The 3D view as one self-contained HTML page: ``kviewer export ... --out scene.html``.

A teacher puts the file on a course page; a student opens it (from the web or from
``file://``) and turns the surface with the mouse. Nothing is fetched when it is viewed:
no CDN script, no font, no request of any kind. The page holds, inline:

* the session's JSON, first in ``<head>``, in ``<script type="application/json"
  id="kviewer-session">`` (``<``, ``>`` and ``&`` written as JSON escapes, so the text
  cannot end the element), which :meth:`kviewer.core.session.Session.load` reads back
  from the top of the page, and a button that saves it as a session file;
* what the desktop's :class:`~kviewer.scene.scene.KScene` shows for the session, read
  from its meshes and actors after :func:`~kviewer.scene.render.show_frames` (the same
  meshes, visibility, colours through the same lookup tables, opacities, line colours
  and widths, and the camera it fits), as base64 float32 / uint8 arrays in
  ``<script type="application/json" id="kviewer-scene">``;
* the colour legend in HTML and CSS: a gradient sampled from the net's lookup table over
  its range, with the scene legend's own ticks and title (a WebGL page, like vtk.js,
  draws no VTK 2D actors);
* a WebGL 2 viewer of its own (``kviewer/resources/html_viewer.js``, about 400 lines of
  plain JavaScript): surfaces on a grid with per-vertex colours, flat or smooth shaded,
  lines as screen-space quads of their width; drag rotates, the wheel or a pinch zooms,
  shift- or right-drag pans, double-click or R resets.

Why not vtk.js: no standalone vtk.js ships with pyvista or trame-vtk (trame-vtk has it
only inside its 1.7 MB Vue component bundle, which needs Vue and trame's client state
over a websocket), pyvista's ``export_html`` is deprecated and needs trame, and a net is
a grid of coloured quads and polylines: the own viewer is 15 KB, the file small (about
0.6 MB for a 128 x 128 net with its smooth surface) and it depends on nothing that may
change under it.

Size: the page shows at most :data:`MOST` cells a side (every k-th vertex beyond, as the
window's display budget does; the net is solved at its full n), so a surface has at most
(MOST + 1)^2 vertices and a page of a net with its smooth surface stays under about 6 MB.
"""

from __future__ import annotations

import base64
import html
import json
import os
from importlib import resources

import numpy as np
import pyvista as pv
import vtk
from vtkmodules.util.numpy_support import numpy_to_vtk, vtk_to_numpy

from ..core.files import check_output, write_atomic
from ..core.pipeline import NetFrame, Pipeline, SmoothFrame, check_finite, needs_smooth
from ..core.presets import PRESETS
from ..core.provenance import SESSION_KEY
from ..core.session import Session
from ..core.text import format_number
from .camera import best_direction, fit_view
from .meshes import GRID_SHAPE, grid_shape
from .offscreen import offscreen_plotter
from .render import show_frames
from .scene import COLORS, KScene

__all__ = [
    "HTML_EXTENSIONS",
    "MOST",
    "caption",
    "page_legend",
    "export_html",
    "frames_html",
    "is_html_path",
    "page_html",
    "scene_content",
    "session_script",
]

HTML_EXTENSIONS = ("html", "htm")
MOST = 384
"""Cells a side the page shows at most: (385)^2 = 148 thousand vertices a surface. The
viewer draws that fluently in software WebGL (SwiftShader), and the file of a net with
its smooth surface stays under about 6 MB."""
FIT_SIZE = (1600, 900)  # the view the camera is fitted for (a narrower page moves it back)
HEADER = 0.08  # the fraction of the page's height its title takes at the top
LEGEND_STOPS = 32  # colours of the legend's gradient: PuOr and viridis are smooth between


def is_html_path(path: str | os.PathLike) -> bool:
    """Whether ``path`` names an HTML page (.html or .htm, any case)."""
    ext = os.path.splitext(os.fspath(path))[1].lower().lstrip(".")
    return ext in HTML_EXTENSIONS


def export_html(s: Session, path: str | os.PathLike, *, pipeline: Pipeline | None = None) -> int:
    """Write the session's 3D view as one self-contained page ``path`` (atomically; the
    folder checked before the solve); returns the bytes written."""
    if not is_html_path(path):
        raise ValueError("an HTML scene must be a .html or .htm file")
    check_output(path)
    pipe = pipeline or Pipeline()
    net = pipe.net_frame(s, most=MOST, stages=s.display.show_chain)
    smooth = pipe.smooth_frame(s, net=net, most=MOST) if needs_smooth(s) else None
    data = frames_html(s, net, smooth).encode("utf-8")
    write_atomic(path, data)
    return len(data)


def frames_html(s: Session, net: NetFrame, smooth: SmoothFrame | None) -> str:
    """The page of frames already solved: a KScene shows them off-screen, as the window
    would (no render is needed: the meshes, colours and camera are read, not drawn)."""
    check_finite(net.F, "the net")
    if smooth is not None:
        check_finite(smooth.F, "the smooth surface")
    plotter = offscreen_plotter(*FIT_SIZE)
    try:
        scene = KScene(plotter)
        show_frames(scene, s, net, smooth)
        # the window's three-quarter view, framed below the page's title
        points, aspect = scene.frame_points(), scene.aspect()
        d, up = best_direction(points, aspect)
        scene.set_view(fit_view(points, d, up, aspect, box=scene.box(top=HEADER)))
        content = scene_content(scene)
    finally:
        plotter.close()
    return page_html(s, content)


def _b64(a: np.ndarray) -> str:
    return base64.b64encode(np.ascontiguousarray(a).tobytes()).decode("ascii")


def _map(lut, lo: float, hi: float, values: np.ndarray) -> np.ndarray:
    """Values through a VTK lookup table over [lo, hi], as the mapper maps them: uint8
    (N, 3). A copy of the table is ranged, so the scene's own is left as it is."""
    table = vtk.vtkLookupTable()
    table.DeepCopy(lut)
    table.BuildSpecialColors()  # the copy's below / above / NaN entries (garbage else)
    table.SetRange(lo, hi if hi > lo else lo + 1.0)
    arr = numpy_to_vtk(np.ascontiguousarray(values, dtype=float), deep=True)
    rgb = table.MapScalars(arr, vtk.VTK_COLOR_MODE_MAP_SCALARS, -1, vtk.VTK_RGB)
    return vtk_to_numpy(rgb).reshape(-1, 3).astype(np.uint8)


def _polylines(mesh: pv.PolyData) -> tuple[np.ndarray, list[int]]:
    """The points of each polyline of ``mesh`` in order, one after the other, and the
    number of points of each."""
    flat = np.asarray(mesh.lines, dtype=np.int64)
    order, lengths, i = [], [], 0
    while i < len(flat):
        k = int(flat[i])
        order.append(flat[i + 1 : i + 1 + k])
        lengths.append(k)
        i += k + 1
    pts = np.asarray(mesh.points, dtype=np.float32)
    return (pts[np.concatenate(order)] if order else pts[:0]), lengths


def scene_content(scene: KScene) -> dict:
    """What ``scene`` shows, as the page's viewer reads it: ``meshes`` (the visible
    surfaces on a grid and polylines, with their colours, opacity, shading and width),
    ``camera``, ``background``, ``legend`` (or None) and ``labels`` (the chain's stage
    labels at their 3D points)."""
    meshes = []
    for name, mesh in scene.meshes.items():
        if not scene.is_visible(name):
            continue
        actor = scene.actors[name]
        prop = actor.prop
        item: dict = {"name": name, "opacity": float(prop.opacity)}
        if GRID_SHAPE in mesh.field_data:
            nx, ny = grid_shape(mesh)
            item |= {
                "kind": "grid",
                "dims": [int(nx), int(ny)],
                "points": _b64(np.asarray(mesh.points, dtype=np.float32)),
                "shading": "flat" if prop.interpolation.name == "FLAT" else "smooth",
                "light": [
                    float(prop.ambient),
                    float(prop.diffuse),
                    float(prop.specular),
                    float(prop.specular_power),
                ],
                "push": 1.0 if prop.opacity >= 1 else 3.0,  # as KScene's polygon offsets
            }
            mapper = actor.mapper
            scalars = mesh.active_scalars
            if mapper.scalar_visibility and scalars is not None:
                lo, hi = mapper.scalar_range
                item["colors"] = _b64(_map(mapper.lookup_table, lo, hi, scalars))
        elif isinstance(mesh, pv.PolyData) and mesh.n_lines:
            pts, lengths = _polylines(mesh)
            item |= {
                "kind": "lines",
                "points": _b64(pts),
                "lengths": lengths,
                "width": float(prop.line_width),
            }
        else:
            continue  # points only (the inspector's star): not part of a session's view
        item["color"] = [float(c) for c in prop.color.float_rgb]
        meshes.append(item)
    cam = scene.plotter.camera
    return {
        "meshes": meshes,
        "camera": {
            "position": [float(v) for v in cam.position],
            "focal": [float(v) for v in cam.focal_point],
            "up": [float(v) for v in cam.up],
            "angle": float(cam.view_angle),
            "aspect": scene.aspect(),
        },
        "background": [float(c) for c in pv.Color(COLORS["background"]).float_rgb],
        "legend": page_legend(scene),
        "labels": _labels(scene),
    }


def page_legend(scene: KScene) -> dict | None:
    """The scene's colour legend as a page draws it (this file, and ``kviewer web``: vtk.js
    and WebGL show no VTK 2D actors): ``{"title", "gradient"`` (a CSS linear-gradient of the
    lookup table over the legend's range), ``"ticks": [{"at": percent, "text"}]}``, or None
    where the scene shows no legend."""
    content = scene.legend_content()
    if content is None:
        return None
    lut, lo, hi, ticks, title = content
    rgb = _map(lut, lo, hi, np.linspace(lo, hi, LEGEND_STOPS))
    stops = ", ".join(
        f"rgb({r}, {g}, {b}) {100 * k / (LEGEND_STOPS - 1):.1f}%" for k, (r, g, b) in enumerate(rgb)
    )
    span = hi - lo if hi > lo else 1.0
    return {
        "title": title,
        "gradient": f"linear-gradient(to right, {stops})",
        "ticks": [{"at": round(100 * (v - lo) / span, 2), "text": text} for v, text in ticks],
    }


def _labels(scene: KScene) -> list[dict]:
    """The text actors KScene places in the world (the chain's F0, F1, ...)."""
    out = []
    for a in getattr(scene, "_labels", []):
        if a.GetVisibility() and a.GetInput():
            at = a.GetPositionCoordinate().GetValue()
            out.append({"text": a.GetInput(), "at": [float(v) for v in at]})
    return out


def session_script(s: Session) -> str:
    """The session's JSON as the text of a <script> element: ``<``, ``>`` and ``&`` as
    JSON escapes (the same JSON to any parser, and it cannot close the element)."""
    text = s.to_json()
    return text.replace("&", "\\u0026").replace("<", "\\u003c").replace(">", "\\u003e")


def caption(s: Session) -> tuple[str, str]:
    """The page's title (the preset's, or "K-surface") and a line saying what it shows."""
    preset = PRESETS.get(s.preset)
    title = preset.title if preset is not None else "K-surface"
    g = s.grid
    if g.eps_x == g.eps_y:
        eps = f"ε = {format_number(g.eps_x, 4)}"
    else:
        eps = f"ε = {format_number(g.eps_x, 4)} × {format_number(g.eps_y, 4)}"
    cells = f"{g.nx}" if g.nx == g.ny else f"{g.nx} × {g.ny}"
    parts = [f"{cells} cells on {g.box}", eps, f"λ = {format_number(s.lam, 4)}"]
    if s.chain:
        parts.append(f"Bäcklund stage {s.shown_stage} of {len(s.chain)}")
    return title, " · ".join(parts)


def _viewer_js() -> str:
    return (resources.files("kviewer") / "resources" / "html_viewer.js").read_text("utf-8")


_STYLE = """
html, body { margin: 0; height: 100%; overflow: hidden; background: #eef0f2;
  font-family: "DejaVu Sans", "Helvetica Neue", Arial, sans-serif; color: #333; }
#kviewer-canvas { position: absolute; inset: 0; width: 100%; height: 100%;
  touch-action: none; cursor: grab; display: block; }
#kviewer-canvas:active { cursor: grabbing; }
header { position: absolute; top: 0.8em; left: 1em; right: 1em; pointer-events: none; }
header h1 { font-size: 1.25em; font-weight: 600; margin: 0 0 0.2em; }
header p { margin: 0; font-size: 0.9em; color: #555; }
#kviewer-tools { position: absolute; top: 0.8em; right: 1em; display: flex; gap: 0.5em; }
#kviewer-tools button { font: inherit; font-size: 0.85em; padding: 0.35em 0.8em;
  border: 1px solid #b9bec5; border-radius: 4px; background: #fff; color: #333;
  cursor: pointer; }
#kviewer-tools button:hover { background: #f4f6f8; }
#kviewer-legend { position: absolute; left: 32%; right: 32%; bottom: 1.2em;
  text-align: center; pointer-events: none; font-size: 0.95em; }
#kviewer-legend .title { margin-bottom: 0.4em; }
#kviewer-legend .bar { height: 0.9em; border: 1px solid #555; }
#kviewer-legend .ticks { position: relative; height: 1.5em; }
#kviewer-legend .ticks span { position: absolute; top: 0.35em; transform: translateX(-50%);
  white-space: nowrap; }
#kviewer-legend .ticks span::before { content: ""; position: absolute; left: 50%;
  top: -0.45em; height: 0.35em; border-left: 1px solid #555; }
#kviewer-help { position: absolute; left: 1em; bottom: 0.8em; max-width: 28%;
  font-size: 0.8em; color: #777; pointer-events: none; }
#kviewer-error { position: absolute; top: 40%; left: 10%; right: 10%; text-align: center;
  font-size: 1.1em; color: #9b2226; }
.kviewer-label { position: absolute; transform: translate(-50%, -120%); font-weight: bold;
  font-size: 1.05em; color: #1a1a1a; pointer-events: none; }
@media (max-width: 700px) { #kviewer-legend { left: 12%; right: 12%; }
  #kviewer-help { display: none; } }
"""


def _legend_html(legend: dict | None) -> str:
    if legend is None:
        return ""
    ticks = "".join(
        f'<span style="left: {t["at"]}%">{html.escape(t["text"])}</span>' for t in legend["ticks"]
    )
    return (
        '<div id="kviewer-legend">'
        f'<div class="title">{html.escape(legend["title"])}</div>'
        f'<div class="bar" style="background: {legend["gradient"]}"></div>'
        f'<div class="ticks">{ticks}</div></div>'
    )


def page_html(s: Session, content: dict) -> str:
    """The page: the session first (the loader reads only the top), then the style, the
    view's text, the scene's data and the viewer."""
    title, line = caption(s)
    name = (s.preset or "scene") + ".json"
    data = dict(content, session_name=name)
    data.pop("legend", None)  # drawn in HTML below, not by the viewer
    scene_json = json.dumps(data, separators=(",", ":")).replace("<", "\\u003c")
    return f"""<!DOCTYPE html>
<html lang="en">
<head>
<script type="application/json" id="{SESSION_KEY}">
{session_script(s)}
</script>
<meta charset="utf-8">
<meta name="viewport" content="width=device-width, initial-scale=1">
<meta name="generator" content="kviewer">
<title>{html.escape(title)} (kviewer)</title>
<style>{_STYLE}</style>
</head>
<body>
<canvas id="kviewer-canvas" aria-label="{html.escape(title)}, a rotatable 3D view"></canvas>
<div id="kviewer-labels"></div>
<header><h1>{html.escape(title)}</h1><p>{html.escape(line)}</p></header>
<div id="kviewer-tools"><button id="kviewer-reset" type="button">Reset view</button>
<button id="kviewer-save" type="button" title="the session, to open in kviewer">Session \
(.json)</button></div>
{_legend_html(content.get("legend"))}
<div id="kviewer-help">drag: rotate · shift-drag: pan · wheel: zoom · double-click: reset</div>
<div id="kviewer-error" hidden></div>
<script type="application/json" id="kviewer-scene">{scene_json}</script>
<script>
{_viewer_js()}
</script>
</body>
</html>
"""
