"""Pictures worth projecting: framing, legend layout, crisp asymptotic lines, the chain
together. Off-screen pyvista (EGL), no Qt.

Framing is measured through VTK's own camera (its composite projection matrix), not
through kviewer's camera module, so that writing the view into the camera is checked
too."""

from __future__ import annotations

import numpy as np
import pytest
import pyvista as pv

from kviewer.core.animation import AnimationSettings
from kviewer.core.curves import Constant
from kviewer.core.pipeline import FrameKey, Pipeline
from kviewer.core.presets import PRESETS
from kviewer.core.session import Session
from kviewer.scene.camera import (
    View,
    apply_view,
    needs_refit,
    projected_area,
    sample_points,
    shadow_areas,
)
from kviewer.scene.legend import sci
from kviewer.scene.meshes import grid_shape
from kviewer.scene.movie import movie_views
from kviewer.scene.offscreen import offscreen_plotter
from kviewer.scene.render import show_frames
from kviewer.scene.scene import COLORS, KScene


@pytest.fixture
def plotters():
    made = []

    def make(w: int, h: int) -> pv.Plotter:
        p = offscreen_plotter(w, h)
        made.append(p)
        return p

    yield make
    for p in made:
        p.close()


def ndc(camera, points: np.ndarray, aspect: float) -> np.ndarray:
    """Points (N, 3) projected by a VTK camera to normalised device coordinates (N, 3)."""
    M = camera.GetCompositeProjectionTransformMatrix(aspect, -1, 1)
    m = np.array([[M.GetElement(i, j) for j in range(4)] for i in range(4)])
    P = np.c_[points, np.ones(len(points))] @ m.T
    return P[:, :3] / P[:, 3:4]


def spans(camera, points: np.ndarray, aspect: float) -> tuple[float, bool]:
    """The larger of the fractions of the frame's width and height the points' projected
    bounding box spans, and whether it lies inside the frame."""
    q = ndc(camera, points, aspect)[:, :2]
    lo, hi = q.min(axis=0), q.max(axis=0)
    return float(((hi - lo) / 2).max()), bool(np.all(lo >= -1) and np.all(hi <= 1))


def shown_scene(plotters, s: Session, w: int = 960, h: int = 540) -> tuple[KScene, object]:
    """A scene as render_session builds it (without its smooth surface, which does not
    move the frame: it has the net's shape)."""
    scene = KScene(plotters(w, h))
    net = Pipeline().net_frame(s, stages=s.display.show_chain)
    show_frames(scene, s, net, None)
    scene.reset_camera()
    return scene, net


# --- the view that shows a surface largest -----------------------------------------------
@pytest.mark.parametrize("name", ["generic", "amsler", "dini", "two-soliton"])
def test_shadow_areas_of_the_hull_are_the_areas_of_each_projections_hull(name):
    """Cauchy's formula (half the sum of |A_f n_f . d| over the 3D hull's faces, one hull
    for all directions) against a 2D hull of each projection, as the camera search did."""
    from kviewer.core.geometry import fibonacci_directions

    s = Session.from_preset(name).replace(n=32)
    P = sample_points(Pipeline().net_frame(s).F, 1500)
    P = P - P.mean(axis=0)
    D = fibonacci_directions(60)
    exact = np.array([projected_area(P, d) for d in D])
    assert np.allclose(shadow_areas(P, D), exact, rtol=1e-9, atol=0)
    box = np.random.default_rng(3).uniform(-1, 1, (200, 3)) * [3.0, 1.0, 0.2]
    assert np.allclose(shadow_areas(box, D), [projected_area(box, d) for d in D], rtol=1e-9)
    flat = box * [1.0, 1.0, 0.0]  # no 3D hull: each projection's own
    assert np.allclose(shadow_areas(flat, D), [projected_area(flat, d) for d in D])


# --- when the window refits --------------------------------------------------------------
def test_needs_refit_on_domain_chain_and_stage_never_during_a_drag():
    s = Session.from_preset("vacuum")
    key = FrameKey.of(s)
    assert needs_refit(None, key, dragging=False)
    assert needs_refit(key, FrameKey.of(s.replace(r=3.0)), dragging=False)
    assert needs_refit(key, FrameKey.of(s.replace(stage=0)), dragging=False)
    longer = s.replace(chain=s.chain + ((1.5, 0.3),))
    assert needs_refit(key, FrameKey.of(longer), dragging=False)
    assert not needs_refit(key, FrameKey.of(s.replace(r=3.0)), dragging=True)
    assert not needs_refit(key, FrameKey.of(s.replace(lam=1.7)), dragging=False)
    assert not needs_refit(key, FrameKey.of(s.replace(n=64)), dragging=False)
    assert not needs_refit(key, FrameKey.of(s.replace(b0=Constant(0.1))), dragging=False)
    # the Baecklund animation's blends do not refit on every frame
    assert not needs_refit(FrameKey.of(s, morph=0.2), FrameKey.of(s, morph=0.3), False)


# --- framing -----------------------------------------------------------------------------
@pytest.mark.parametrize("name", list(PRESETS))
def test_each_preset_fills_the_picture(plotters, name):
    s = Session.from_preset(name)
    scene, net = shown_scene(plotters, s)
    span, inside = spans(scene.plotter.camera, net.F.reshape(-1, 3), 960 / 540)
    assert inside, name
    assert span >= 0.4, (name, span)


@pytest.mark.parametrize("size", [(1920, 1080), (600, 1000)])
def test_a_picture_is_framed_for_its_own_aspect(plotters, size):
    w, h = size
    s = Session.from_preset("breather")
    scene, net = shown_scene(plotters, s, w, h)
    span, inside = spans(scene.plotter.camera, net.F.reshape(-1, 3), w / h)
    assert inside and span >= 0.6, span


def test_reset_on_amsler_247_is_not_edge_on(plotters):
    s = Session.from_preset("amsler").replace(b0=Constant(2.47))
    scene, net = shown_scene(plotters, s)
    from scipy.spatial import ConvexHull

    q = ndc(scene.plotter.camera, net.F.reshape(-1, 3), 960 / 540)[:, :2]
    q[:, 0] *= 960 / 540  # to the frame's proportions
    frame_area = 4 * 960 / 540
    # measured: 0.19 of the frame (the principal-axis view it replaces: 0.05)
    assert ConvexHull(q).volume / frame_area >= 0.15


def test_default_family_movie_fills_every_frame():
    s = Session.from_preset("generic")
    settings = AnimationSettings(kind="family")  # its defaults: follow, 96 frames
    assert settings.view_framing == "follow"
    specs = settings.frames(s)
    pipe = Pipeline()
    w, h = 960, 720
    views = movie_views(pipe, s, settings, specs, w / h, (-0.9, 0.9, -0.75, 0.82))
    cam = pv.Camera()
    fractions = []
    for spec, view in zip(specs, views):
        apply_view(cam, view)
        F = pipe.net_frame(s, lam=spec.lam).F
        span, inside = spans(cam, F.reshape(-1, 3), w / h)
        assert inside, spec.label
        fractions.append(span)
    assert min(fractions) >= 0.4, min(fractions)
    # no jitter: the distance turns only where the surface's size does (F_lambda is
    # smallest near lambda = 1, which the ping-pong passes twice, and largest at its two
    # ends: 3 turns), and moves by at most a few per cent a frame
    d = np.array([v.distance for v in views])
    step = np.diff(d)
    step = step[np.abs(step) > 1e-9 * d.max()]
    assert np.count_nonzero(np.diff(np.sign(step))) <= 3
    assert np.max(np.abs(np.diff(d)) / d[1:]) < 0.08


def test_fixed_framing_fits_all_frames_with_one_camera():
    s = Session.from_preset("two-soliton")
    settings = AnimationSettings(kind="family", framing="fixed", fps=6, seconds=2)
    specs = settings.frames(s)
    views = movie_views(Pipeline(), s, settings, specs, 4 / 3, (-0.9, 0.9, -0.9, 0.9))
    assert all(np.allclose(v.position, views[0].position) for v in views)
    with pytest.raises(ValueError, match="framing"):
        settings.replace(framing="zoom").validate()


# --- legends -----------------------------------------------------------------------------
def _overlap(a, b) -> bool:
    return a[0] < b[1] and b[0] < a[1] and a[2] < b[3] and b[2] < a[3]


@pytest.mark.parametrize("size", [(480, 270), (960, 540), (1920, 1080)])
@pytest.mark.parametrize("color_by", ["phi", "distance"])
def test_legend_title_ticks_and_bar_do_not_overlap(plotters, size, color_by):
    scene = KScene(plotters(*size))
    n = 16
    F = np.random.default_rng(0).normal(size=(n + 1, n + 1, 3))
    scene.update_net(F, np.linspace(0, 3, (n + 1) ** 2).reshape(n + 1, n + 1), np.abs(F[..., 0]))
    scene.set_color_by(color_by)
    scene.render()
    boxes = scene._legend.text_boxes()
    names = list(boxes)
    for i, a in enumerate(names):
        x0, x1, y0, y1 = boxes[a]
        assert 0 <= x0 < x1 <= size[0] and 0 <= y0 < y1 <= size[1], (a, boxes[a])
        for b in names[i + 1 :]:
            assert not _overlap(boxes[a], boxes[b]), (a, b, boxes[a], boxes[b])
    texts = [a.GetInput() for a in scene._legend.labels[:3]]
    if color_by == "phi":
        assert texts == ["0", "π/2", "π"]
    else:
        assert all("×10" in t for t in texts[1:]), texts


def test_legends_only_for_what_is_shown(plotters):
    scene = KScene(plotters(400, 300))
    F = np.random.default_rng(1).normal(size=(9, 9, 3))
    scene.update_net(F, np.ones((9, 9)))
    assert scene._legend.visible
    scene.set_visible("net", False)
    assert not scene._legend.visible
    scene.set_visible("net", True)
    scene.set_color_by("plain")
    assert not scene._legend.visible


def test_scientific_notation():
    assert sci(0.00123) == "1.2×10⁻³"
    assert sci(0.0) == "0"
    assert sci(9.96e-5) == "1.0×10⁻⁴"


# --- crisp asymptotic lines --------------------------------------------------------------
def test_asymptotic_lines_are_continuous(plotters):
    """Where a line point is visible (its depth matches the depth buffer), the pixel is
    the line's colour: the surface does not cut the line into dashes."""
    # without the highlight: it covers the x-line y = 0 in another colour
    s = Session.from_preset("amsler").replace(
        show_smooth=False, color_by="plain", highlight_axes=False
    )
    w, h = 960, 540
    scene, _ = shown_scene(plotters, s, w, h)
    scene.render()
    img = scene.plotter.screenshot(None)[..., :3].astype(int)
    zbuf = scene.plotter.get_image_depth(fill_value=np.inf)  # flipped: row 0 at the top
    mesh = scene.meshes["x_lines"]
    cam = scene.plotter.camera
    # points along each polyline, between its vertices too
    t = np.linspace(0, 1, 4, endpoint=False)[None, :, None]
    P = []
    for cell in mesh.cell:
        L = np.asarray(cell.points)
        P.append((L[:-1, None] * (1 - t) + L[1:, None] * t).reshape(-1, 3))
    P = np.concatenate(P)
    q = ndc(cam, P, w / h)
    px = np.round((q[:, 0] + 1) / 2 * w - 0.5).astype(int)
    py = np.round((1 - (q[:, 1] + 1) / 2) * h - 0.5).astype(int)
    ok = (px >= 1) & (px < w - 1) & (py >= 1) & (py < h - 1)
    # the depth of each point as pyvista's depth image has it (view-space z, negative)
    M = cam.GetViewTransformMatrix()
    V = np.array([[M.GetElement(i, j) for j in range(4)] for i in range(4)])
    z = (np.c_[P, np.ones(len(P))] @ V.T)[:, 2]
    visible = ok.copy()
    visible[ok] = np.abs(zbuf[py[ok], px[ok]] - z[ok]) < 1e-3 * np.abs(z[ok])
    # the x-lines are red (lit, so darker or lighter); the plain surface is nearly grey
    assert COLORS["x_lines"] == "#9b2226"
    near = np.zeros(len(P), bool)
    for dy in (-1, 0, 1):
        for dx in (-1, 0, 1):
            c = img[np.clip(py + dy, 0, h - 1), np.clip(px + dx, 0, w - 1)]
            near |= c[:, 0] - np.maximum(c[:, 1], c[:, 2]) > 40
    assert visible.sum() > 500
    assert near[visible].mean() > 0.9, near[visible].mean()


# --- the chain together, highlights as options --------------------------------------------
def test_chain_together_ghosts_earlier_stages_with_labels(plotters):
    s = Session.from_preset("vacuum").replace(show_chain=True)
    scene, net = shown_scene(plotters, s)
    assert net.F_stages is not None and len(net.F_stages) == 2
    assert scene.is_visible("ghost0_curve")  # the vacuum's F0 is a line
    labels = [a.GetInput() for a in scene._labels if a.GetVisibility()]
    assert labels == ["F0", "F1"]
    s2 = s.replace(show_chain=False)
    show_frames(scene, s2, Pipeline().net_frame(s2), None)
    assert not scene.is_visible("ghost0") and not scene.is_visible("ghost0_curve")
    assert not any(a.GetVisibility() for a in scene._labels)


def test_a_stage_that_is_a_curve_is_ghosted_as_its_lines(plotters):
    """The vacuum's F0 is a straight line: its quads have no area, and it was drawn as
    nothing in the window and as scattered dots in a browser (a trial)."""
    from kviewer.scene.html import scene_content

    s = Session.from_preset("vacuum").replace(show_chain=True)
    s = s.replace(chain=(*s.chain, (1.5, 0.4)))
    scene, net = shown_scene(plotters, s)
    F0, F1 = net.F_stages[:2]
    assert scene.is_visible("ghost0_curve") and not scene.is_visible("ghost0")
    assert scene.is_visible("ghost1") and not scene.is_visible("ghost1_curve")
    assert scene.actors["ghost1"].prop.opacity < 0.5
    img = scene.screenshot()[..., :3].astype(int)
    h, w = img.shape[:2]
    bg = np.array(pv.Color(COLORS["background"]).int_rgb)
    cam = scene.plotter.camera
    # F0's points off the other surfaces' pictures (the line runs beyond them) are drawn
    q = ndc(cam, F0.reshape(-1, 3), w / h)[:, :2]
    px = np.round((q + 1) / 2 * [w - 1, h - 1]).astype(int)
    inside = np.all((px >= 2) & (px < [w - 2, h - 2]), axis=1)
    drawn = np.abs(img[h - 1 - px[inside, 1], px[inside, 0]] - bg).sum(axis=-1) > 24
    assert drawn.mean() > 0.95, drawn.mean()
    items = {m["name"]: m for m in scene_content(scene)["meshes"]}
    assert items["ghost0_curve"]["kind"] == "lines" and items["ghost1"]["kind"] == "grid"


@pytest.mark.parametrize("name", ["generic", "amsler", "breather"])
def test_a_drags_quick_translucency_draws_the_smooth_surface_as_the_full_pass(plotters, name):
    """While a knot is dragged the translucent smooth surface is blended in the order
    drawn (Scene.set_quick), not by VTK's order-independent pass: over its net it gives
    the same picture, where it is far from the net (a coarse net) and where it folds over
    itself."""
    s = Session.from_preset(name).replace(n=8, show_smooth=True)
    pipe = Pipeline()
    net = pipe.net_frame(s)
    scene = KScene(plotters(640, 480))
    show_frames(scene, s, net, pipe.smooth_frame(s, net=net))
    scene.reset_camera()
    assert scene.is_visible("smooth") and scene.actors["smooth"].prop.opacity < 1
    full = scene.screenshot()[..., :3].astype(int)
    scene.set_quick(True)
    quick = scene.screenshot()[..., :3].astype(int)
    scene.set_quick(False)
    again = scene.screenshot()[..., :3].astype(int)
    assert np.array_equal(full, again)
    scene.set_visible("smooth", False)  # the smooth surface makes a difference here
    bare = scene.screenshot()[..., :3].astype(int)
    assert (np.abs(full - bare).max(axis=-1) > 8).mean() > 0.01
    # the same picture but for the edges of the polygons: there the two passes differ,
    # in about 1 % of the pixels (0.1 to 0.4 grey levels in the mean)
    d = np.abs(full - quick).max(axis=-1)
    assert d.mean() < 1.0 and (d > 8).mean() < 0.02, (d.mean(), (d > 8).mean())


def test_axes_highlight_is_a_display_option_not_a_preset_name(plotters):
    s = Session.from_preset("amsler")
    assert s.display.highlight_axes
    assert not Session.from_preset("generic").display.highlight_axes
    scene, _ = shown_scene(plotters, s.replace(preset="my own"))
    assert scene.is_visible("highlight")
    scene2, _ = shown_scene(plotters, s.replace(highlight_axes=False))
    assert not scene2.is_visible("highlight")
    # a session written before the option existed still loads
    d = s.to_dict()
    del d["display"]["highlight_axes"], d["display"]["show_chain"]
    assert not Session.from_dict(d).display.show_chain


def test_view_direction_helpers():
    v = View(np.zeros(3), np.array([0.0, 0.0, 5.0]), np.array([0.0, 1.0, 0.0]))
    assert v.distance == 5.0 and np.allclose(v.direction, [0, 0, 1])


# --- boxes around the origin, rectangular lattices (issue 10) ------------------------------
def _line_deviation(line: np.ndarray) -> float:
    d = line - line[0]
    u = d[-1] / np.linalg.norm(d[-1])
    return float(np.abs(d - np.outer(d @ u, u)).max())


def _cells_of(mesh) -> list[np.ndarray]:
    flat, out, i = np.asarray(mesh.lines), [], 0
    while i < len(flat):
        out.append(np.asarray(mesh.points)[flat[i + 1 : i + 1 + flat[i]]])
        i += flat[i] + 1
    return out


def test_full_amsler_highlights_the_axes_row_j0_and_column_i0_straight(plotters):
    s = Session.from_preset("amsler")
    scene, net = shown_scene(plotters, s)
    g = net.grid
    assert (g.i0, g.j0) == (128, 128)  # the axes cross in the middle of the box
    row, col = _cells_of(scene.meshes["highlight"])
    np.testing.assert_array_equal(row, net.F_full[:, g.j0])  # y = 0
    np.testing.assert_array_equal(col, net.F_full[g.i0, :])  # x = 0
    for line in (row, col):
        assert _line_deviation(line) < 1e-9  # straight, through all four quadrants
        d = np.linalg.norm(line, axis=1)
        assert d.min() < 1e-12 and d[0] > 2 and d[-1] > 2  # the origin in its middle
    # not the box's sides (what the highlight drew before boxes)
    assert _line_deviation(net.F_full[:, 0]) > 0.1


def test_a_thinned_view_still_highlights_the_exact_axes_and_draws_lines_through_them(plotters):
    # 256 cells shown as every 3rd vertex: the origin's vertex 128 is not among them
    s = Session.from_preset("amsler")
    net = Pipeline().net_frame(s, most=100)
    assert net.F.shape[:2] == (87, 87)
    scene = KScene(plotters(640, 480))
    show_frames(scene, s, net, None)
    row, col = _cells_of(scene.meshes["highlight"])
    assert np.abs(row).min() < 1e-12 and np.abs(col).min() < 1e-12  # through F = 0
    assert _line_deviation(row) < 1e-9 and _line_deviation(col) < 1e-9
    # the asymptotic lines drawn every k-th include the shown row nearest y = 0
    from kviewer.core.frame_lines import frame_origin

    io, jo = frame_origin(net)
    assert abs(3 * io - 128) <= 1 and abs(3 * jo - 128) <= 1
    x_lines = _cells_of(scene.meshes["x_lines"])
    assert any(np.array_equal(L, net.F[:, jo]) for L in x_lines)


def test_lines_drawn_every_kth_pass_through_the_origin(plotters):
    # 80 cells a side: every 3rd line; the origin is vertex 20 (not a multiple of 3)
    s = Session.from_preset("generic").replace(r=((-1.0, 3.0), (-1.0, 3.0)), n=80)
    scene, net = shown_scene(plotters, s)
    assert (net.grid.i0, net.grid.j0) == (20, 20)
    x_lines = _cells_of(scene.meshes["x_lines"])
    y_lines = _cells_of(scene.meshes["y_lines"])
    assert any(np.array_equal(L, net.F[:, 20]) for L in x_lines)  # y = 0
    assert any(np.array_equal(L, net.F[20, :]) for L in y_lines)  # x = 0
    assert len(x_lines) == len(range(20 % 3, 81, 3))


def test_a_rectangular_net_replaced_by_its_transpose_is_rebuilt(plotters):
    # 8 x 16 cells and 16 x 8 cells have as many points: the cells must be rebuilt
    scene = KScene(plotters(400, 300))
    for nx, ny in ((8, 16), (16, 8)):
        x, y = np.meshgrid(np.arange(nx + 1.0), np.arange(ny + 1.0), indexing="ij")
        F = np.stack([x, y, 0.1 * x * y], -1)
        scene.update_net(F, np.ones((nx + 1, ny + 1)))
        scene.update_highlight((F[:, 0], F[0, :]))
        assert grid_shape(scene.meshes["net"]) == (nx + 1, ny + 1)
        lines = _cells_of(scene.meshes["x_lines"])
        assert all(len(L) == nx + 1 for L in lines)
        np.testing.assert_array_equal(lines[0], F[:, 0])
        row, col = _cells_of(scene.meshes["highlight"])
        assert len(row) == nx + 1 and len(col) == ny + 1


@pytest.mark.parametrize("name", ["amsler", "breather", "pseudosphere", "dini", "two-soliton"])
def test_presets_on_boxes_are_framed_in_a_wide_and_a_tall_picture(plotters, name):
    s = Session.from_preset(name)
    assert not s.box.is_quadrant
    for w, h in ((1200, 900), (600, 1000)):
        scene, net = shown_scene(plotters, s, w, h)
        span, inside = spans(scene.plotter.camera, net.F.reshape(-1, 3), w / h)
        assert inside and span >= 0.4, (name, (w, h), span)


def test_chain_label_sits_at_the_corner_farthest_from_the_origin(plotters):
    s = Session.from_preset("vacuum").replace(r=((-0.5, 1.5), (-0.5, 1.5)), n=64, show_chain=True)
    scene, net = shown_scene(plotters, s)
    label = next(a for a in scene._labels if a.GetInput() == "F1")
    np.testing.assert_allclose(label.GetPositionCoordinate().GetValue(), net.F[-1, -1])
    s2 = s.replace(r=((-1.5, 0.5), (-0.5, 1.5)))
    scene2, net2 = shown_scene(plotters, s2)
    label = next(a for a in scene2._labels if a.GetInput() == "F1")
    np.testing.assert_allclose(label.GetPositionCoordinate().GetValue(), net2.F[0, -1])


def test_mesh_exports_of_a_box_keep_its_shape(tmp_path):
    from kviewer.scene.export import export_session_mesh

    s = Session.from_preset("dini").replace(n=(12, 32))
    mesh = export_session_mesh(s, str(tmp_path / "l.vtp"), "lines")
    assert mesh.n_lines == 33 + 13
    fam = np.asarray(mesh.cell_data["family"])
    sizes = np.array([len(L) for L in _cells_of(mesh)])  # points per polyline
    assert set(sizes[fam == 0]) == {13} and set(sizes[fam == 1]) == {33}
    grid = export_session_mesh(s, str(tmp_path / "n.vts"), "net")
    assert tuple(grid.dimensions) == (13, 33, 1)


# --- every frame of the default movies, measured on the pictures written ----------------
MOVIES = [
    ("two-soliton", "family"),
    ("generic", "family"),
    ("vacuum", "backlund"),
    ("generic", "convergence"),
    ("generic", "build"),
]


@pytest.mark.parametrize("name,kind", MOVIES)
def test_every_frame_of_a_default_movie_fills_half_the_frame_clear_of_the_legend(
    tmp_path, monkeypatch, name, kind
):
    """Issue 18: the default family movie of the two-soliton had frames where the surface
    spanned 39 % of the frame. Each frame as it goes to the GIF encoder (the rendered
    picture): the drawn pixels outside the legend and the caption span at least half the
    frame's width or height, and inside the legend's box every frame shows the legend
    (the pixels every frame shares there) to within a few pixels."""
    import kviewer.scene.movie as movie

    frames = []
    add = movie._GifSink.add
    monkeypatch.setattr(
        movie._GifSink, "add", lambda sink, img: (frames.append(img), add(sink, img))
    )
    s = Session.from_preset(name)
    w, h = 480, 360
    out = tmp_path / "m.gif"
    if kind == "build":
        movie.write_build_movie(s, str(out), size=(w, h), fps=6, seconds=4)
    else:
        movie.write_movie(s, AnimationSettings(kind=kind, fps=6), str(out), size=(w, h))
    assert len(frames) == 24
    stack = np.stack(frames).astype(float)
    bg = np.array(pv.Color(COLORS["background"]).int_rgb, float)
    drawn = np.abs(stack - bg).max(axis=-1) > 12
    scene = KScene(offscreen_plotter(w, h))
    scene.update_net(np.random.default_rng(0).normal(size=(5, 5, 3)), np.ones((5, 5)))
    top = scene.legend_fraction() if kind != "build" else 0.0
    scene.plotter.close()
    legend = np.zeros((h, w), bool)
    legend[h - int(np.ceil(top * h)) :, int(0.25 * w) : int(0.75 * w)] = True
    caption = np.zeros((h, w), bool)
    caption[: int(0.08 * h)] = True
    spans = []
    for k, d in enumerate(drawn):
        ys, xs = np.nonzero(d & ~legend & ~caption)
        spans.append(max((np.ptp(xs) + 1) / w, (np.ptp(ys) + 1) / h))
        if top:  # the legend's pixels are the ones most frames share
            reference = np.median(stack[:, legend], axis=0)
            covered = np.abs(stack[k][legend] - reference).max(axis=-1) > 40
            assert covered.sum() <= 20, (k, covered.sum())
    assert min(spans) >= 0.5, (min(spans), int(np.argmin(spans)))


def test_an_edit_moves_the_points_of_the_surfaces_drawn_and_keeps_their_quads(plotters):
    # a StructuredGrid was turned into polygons again at every render after an edit (a
    # geometry filter and a new index buffer: half of a drag frame in software GL)
    scene = KScene(plotters(400, 300))
    x, y = np.meshgrid(np.linspace(0, 1, 9), np.linspace(0, 2, 17), indexing="ij")
    for t in (0.1, 0.2):
        F = np.stack([x, y, t * x * y], -1)
        scene.update_net(F, np.ones(x.shape))
        scene.update_smooth(F + 0.01, 0.35)
        if t == 0.1:
            polys = {k: scene.meshes[k].GetPolys() for k in ("net", "smooth")}
            stamps = {k: p.GetMTime() for k, p in polys.items()}
        scene.render()
    for k in ("net", "smooth"):
        mesh = scene.meshes[k]
        assert isinstance(mesh, pv.PolyData) and grid_shape(mesh) == (9, 17)
        assert mesh.GetPolys() is polys[k] and polys[k].GetMTime() == stamps[k]
        np.testing.assert_allclose(mesh.points[-1], F[-1, -1] + (0.01 if k == "smooth" else 0))
