"""The teaching views (kviewer.scene.views) rendered headless: each picture shows what it
should where it should. Off-screen pyvista; run under xvfb-run like the rest of tests/scene.

Pixels are read from the screenshot; positions come from VTK's own camera (its composite
projection matrix), so that what the view wrote into the camera is checked too."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pytest
import pyvista as pv
import vtk
from PIL import Image

from kviewer.core.consistency import bianchi_quadrilateral
from kviewer.core.geometry import grid_faces, line_runs, sphere_points
from kviewer.core.instruments import star_normals
from kviewer.core.pipeline import Pipeline
from kviewer.core.session import Session
from kviewer.scene import views
from kviewer.scene.legend import sci
from kviewer.scene.scene import COLORS
from kviewer.scene.views import (
    BIANCHI_COLORS,
    NOTES,
    VIEWS,
    bianchi_steps,
    bianchi_view,
    build_frames,
    domain_view,
    gauss_view,
    make_plotter,
    render_view,
)

W, H = 640, 400


@pytest.fixture
def plotters():
    made = []

    def make(view: str = "gauss", **kw) -> pv.Plotter:
        p = make_plotter(view, (W, H), **kw)
        made.append(p)
        return p

    yield make
    for p in made:
        p.close()


def rgb(color: str) -> np.ndarray:
    return np.array(pv.Color(color).int_rgb, float)


def near(img: np.ndarray, color: str, tol: float = 40.0) -> np.ndarray:
    """Pixels within ``tol`` (RGB distance) of ``color``: bool (h, w)."""
    return np.linalg.norm(img[..., :3].astype(float) - rgb(color), axis=-1) < tol


def foreground(img: np.ndarray) -> np.ndarray:
    return ~near(img, COLORS["background"], 6.0)


def shot(p: pv.Plotter) -> np.ndarray:
    p.render()
    return p.screenshot(None)


def to_pixels(renderer, points: np.ndarray) -> np.ndarray:
    """World points (N, 3) to pixel (column, row) of the renderer's picture (row 0 at
    the top), through VTK's camera."""
    w, h = renderer.GetSize()
    M = renderer.GetActiveCamera().GetCompositeProjectionTransformMatrix(w / h, -1, 1)
    m = np.array([[M.GetElement(i, j) for j in range(4)] for i in range(4)])
    P = np.c_[points, np.ones(len(points))] @ m.T
    q = P[:, :2] / P[:, 3:4]
    return np.c_[(q[:, 0] + 1) / 2 * w, h - (q[:, 1] + 1) / 2 * h]


@pytest.fixture(scope="module")
def generic() -> Session:
    return Session.from_preset("generic").replace(n=32)


@pytest.fixture(scope="module")
def boxed() -> Session:
    """Generic data on a box around the origin, not centred, with a rectangular lattice:
    the axes x = 0 and y = 0 run through the inside of the picture."""
    return Session.from_preset("generic").replace(r=((-1.0, 3.0), (-2.0, 1.0)), n=(32, 24))


# --- every view renders ------------------------------------------------------------------


@pytest.mark.parametrize("view", VIEWS)
def test_each_view_renders_a_picture_with_its_colours(tmp_path, generic, view):
    path = tmp_path / f"{view}.png"
    opts = {"smooth": False} if view == "gauss" else {}
    img = render_view(generic, view, str(path), size=(W, H), **opts)
    assert img.shape[:2] == (H, W)
    assert Image.open(path).size == (W, H)
    assert Image.open(path).text["kviewer-session"] == generic.to_json()  # provenance
    assert foreground(img).mean() > 0.12, "the picture is nearly empty"
    if view in ("surface", "gauss", "domain"):  # the phi colour map and its legend
        assert near(img, "#2d004b", 60).sum() + near(img, "#7f3b08", 60).sum() > 50
    if view == "domain":
        assert near(img, COLORS["x_lines"], 30).sum() > 100  # the axis y = 0
        assert near(img, COLORS["y_lines"], 30).sum() > 100  # the axis x = 0
    assert NOTES[view] and len(NOTES[view]) > 100


def test_render_view_refuses_bad_requests_before_any_work(tmp_path, generic):
    with pytest.raises(ValueError, match="view must be one of"):
        render_view(generic, "sphere", str(tmp_path / "a.png"))
    with pytest.raises(ValueError, match="has no option phi"):
        render_view(generic, "gauss", str(tmp_path / "a.png"), phi="net")
    with pytest.raises(ValueError, match="has no option pick"):
        render_view(generic, "bianchi", str(tmp_path / "a.png"), pick=(1, 2))
    with pytest.raises(ValueError, match=r"\.png"):
        render_view(generic, "domain", str(tmp_path / "a.jpg"))
    with pytest.raises(ValueError, match="layout"):
        render_view(generic, "bianchi", str(tmp_path / "a.png"), layout="stacked")
    with pytest.raises(ValueError, match="outside the net"):
        render_view(generic, "domain", None, pick=(33, 0))
    assert not list(tmp_path.iterdir())


# --- the Gauss map -------------------------------------------------------------------------


def test_gauss_view_draws_unit_normals_close_to_the_smooth_ones(plotters, generic):
    p = plotters("gauss")
    res = gauss_view(p, generic, smooth=True)
    N = np.asarray(res.meshes["gauss"].points)
    np.testing.assert_allclose(np.linalg.norm(N, axis=1), 1.0, atol=1e-12)
    # the drawn grid holds the star normals at its every m-th point (cells cut on the sphere)
    data = views.prepare_gauss(generic, smooth=False)
    m = (data.mesh.shape[0] - 1) // 32
    assert len(N) == (32 * m + 1) ** 2
    net = Pipeline().net(generic)
    stars = star_normals(net.surface(generic.lam), net.phi(0))
    np.testing.assert_allclose(data.mesh[::m, ::m], stars, atol=1e-12)
    Ns = np.asarray(res.meshes["smooth"].points)
    np.testing.assert_allclose(np.linalg.norm(Ns, axis=1), 1.0, atol=1e-12)
    # midpoint sampling at eps = 1/8: the discrete map within O(eps^2) of the smooth one
    assert 1e-5 < res.numbers["max_normal_error"] < 0.05
    assert sci(res.numbers["max_normal_error"]) in res.caption
    img = shot(p)
    assert near(img, COLORS["x_lines"], 45).sum() > 50
    assert near(img, COLORS["y_lines"], 45).sum() > 50
    # seen from outside: the image's points facing the camera project inside the picture
    px = to_pixels(p.renderer, N)
    inside = (px[:, 0] > 0) & (px[:, 0] < W) & (px[:, 1] > 0) & (px[:, 1] < H)
    assert inside.mean() > 0.9


# --- the parameter plane -------------------------------------------------------------------


def test_domain_view_draws_the_axes_where_x_and_y_vanish(plotters, boxed):
    p = plotters("domain")
    res = domain_view(p, boxed, caption=False)
    img = shot(p)
    b = boxed.box
    (c0, _), (_, r0) = to_pixels(
        p.renderer, np.array([[0.0, (b.y0 + b.y1) / 2, 0], [(b.x0 + b.x1) / 2, 0.0, 0]])
    )
    (xl, yb), (xr, yt) = to_pixels(p.renderer, np.array([[b.x0, b.y0, 0], [b.x1, b.y1, 0]]))
    blue = near(img, COLORS["y_lines"], 30)  # x = 0, a vertical line across the box
    red = near(img, COLORS["x_lines"], 30)  # y = 0, a horizontal one
    cols = np.flatnonzero(blue.sum(axis=0) > 0.8 * (yb - yt))
    rows = np.flatnonzero(red.sum(axis=1) > 0.8 * (xr - xl))
    assert len(cols) and np.all(np.abs(cols - c0) <= 3), (cols, c0)
    assert len(rows) and np.all(np.abs(rows - r0) <= 3), (rows, r0)
    # x = 0 is a quarter of the way across the box [-1, 3], y = 0 two thirds up [-2, 1]
    assert abs((c0 - xl) / (xr - xl) - 0.25) < 0.01
    assert abs((yb - r0) / (yb - yt) - 2 / 3) < 0.01
    # the view's own pixel scale agrees with the camera's
    assert abs((xr - xl) / b.width - res.numbers["pixels_per_unit"]) < 0.5
    # parallel projection, straight from above
    cam = p.renderer.GetActiveCamera()
    assert cam.GetParallelProjection()
    np.testing.assert_allclose(cam.GetDirectionOfProjection(), (0, 0, -1), atol=1e-12)


def test_domain_view_draws_the_singular_curves_and_the_picked_vertex(plotters):
    s = Session.from_preset("amsler").replace(n=64)
    p = plotters("domain")
    res = domain_view(p, s, pick=(40, 44), caption=False)
    img = shot(p)
    curves = np.asarray(res.meshes["singular"].points)
    # every point of a singular curve lies where sin phi changes sign: check with the net
    g = s.grid
    phi = Pipeline().net(s).phi(0)
    i = np.clip(np.searchsorted(g.xs, curves[:, 0]) - 1, 0, g.nx - 1)
    j = np.clip(np.searchsorted(g.ys, curves[:, 1]) - 1, 0, g.ny - 1)
    corners = np.sin(np.stack([phi[i, j], phi[i + 1, j], phi[i, j + 1], phi[i + 1, j + 1]]))
    assert np.all((corners.min(axis=0) <= 1e-12) & (corners.max(axis=0) >= -1e-12))
    assert near(img, "#111111", 40).sum() > 200  # drawn, in black
    ((cx, cy),) = to_pixels(p.renderer, np.array([[g.xs[40], g.ys[44], 0.0]]))
    patch = img[int(cy) - 2 : int(cy) + 3, int(cx) - 2 : int(cx) + 3]
    assert near(patch, "#ff9f1c", 40).all()  # the picked vertex, in orange


# --- the Bianchi quadrilateral ------------------------------------------------------------


def test_bianchi_caption_reports_the_closing_error_of_the_quadrilateral(plotters, generic):
    p = plotters("bianchi")
    res = bianchi_view(p, generic)
    q = bianchi_quadrilateral(
        generic.a0, generic.b0, generic.r, generic.n, *bianchi_steps(generic),
        sampling=generic.sampling,
    )  # fmt: skip
    assert res.numbers["closing"] == q.closing
    assert q.closing < 1e-10
    assert sci(q.closing) in res.caption
    img = shot(p)
    # one surface a panel, each in its own colour: of the panel's pixels near one of the
    # four colours (shading darkens them), most are near its surface's
    names = ["F", "F1", "F2", "F12"]
    ref = np.array([rgb(BIANCHI_COLORS[n]) for n in names])
    for k, name in enumerate(names):
        r, c = divmod(k, 2)
        panel = img[r * H // 2 + 20 : (r + 1) * H // 2 - 20, c * W // 2 + 5 : (c + 1) * W // 2 - 5]
        px = panel[foreground(panel)].astype(float)
        d = np.linalg.norm(px[:, None, :] - ref[None], axis=-1)
        counts = np.bincount(d.argmin(axis=1)[d.min(axis=1) < 50], minlength=4)
        assert names[int(np.argmax(counts))] == name, (name, counts)
        assert counts.max() > 300


def test_bianchi_uses_the_sessions_first_two_steps(generic):
    s = generic.replace(chain=((0.9, 0.3), (1.3, 1.0), (2.0, 0.1)))
    assert bianchi_steps(s) == ((0.9, 0.3), (1.3, 1.0))
    assert bianchi_steps(generic.replace(chain=((0.9, 0.3),))) != ((0.9, 0.3),)


def test_bianchi_overlay_joins_corresponding_vertices(plotters, generic):
    p = plotters("bianchi", layout="overlay")
    res = bianchi_view(p, generic, layout="overlay", join=8)
    quads = res.meshes["quadrilaterals"]
    assert quads.n_cells == 5 * 5  # vertices 0, 8, ..., 32 a side
    q = bianchi_quadrilateral(generic.a0, generic.b0, generic.r, generic.n, *bianchi_steps(generic))
    first = np.asarray(quads.points)[:4]
    np.testing.assert_allclose(first, [q.F[0, 0], q.F1[0, 0], q.F12[0, 0], q.F2[0, 0]])
    with pytest.raises(ValueError, match="shape=\\(2, 2\\)"):
        bianchi_view(p, generic, layout="grid")


# --- the build animation -------------------------------------------------------------------


def test_build_frame_t_has_the_vertices_within_t_of_the_origin(plotters, boxed):
    anim = build_frames(boxed)
    I, J = np.meshgrid(np.arange(33), np.arange(25), indexing="ij")
    d = np.abs(I - anim.i0) + np.abs(J - anim.j0)
    assert (anim.i0, anim.j0) == (8, 16)
    assert len(anim) == d.max() + 1  # no chain: Hirota's fill only
    p = plotters("surface")
    for t in (0, 1, 5, 17, int(d.max())):
        res = anim.show(p, t)
        assert res.meshes["net"].n_points == int((d <= t).sum())
        pts = np.asarray(res.meshes["net"].points)
        np.testing.assert_allclose(pts, anim.F[0][d <= t])
    assert foreground(shot(p)).mean() > 0.1


def test_build_of_a_baecklund_step_goes_along_the_axis_then_the_columns(plotters):
    s = Session.from_preset("vacuum").replace(n=32)
    anim = build_frames(s)
    g = s.grid
    T = max(g.i0, g.nx - g.i0) + max(g.j0, g.ny - g.j0)  # the farthest vertex
    phases = [f.phase for f in anim.frames]
    assert phases.count("hirota") == T + 1
    assert phases.count("x") == max(g.i0, g.nx - g.i0) + 1
    assert phases.count("y") == max(g.j0, g.ny - g.j0)
    p = plotters("surface")
    first_x = phases.index("x")
    res = anim.show(p, first_x + 3)  # theta on |i - i0| <= 3 of the x-axis
    assert res.meshes["net"].n_points == 7
    np.testing.assert_allclose(
        np.asarray(res.meshes["net"].points), anim.F[1][g.i0 - 3 : g.i0 + 4, g.j0]
    )
    res = anim.show(p, phases.index("y") + 1)  # and then the rows |j - j0| <= 2
    assert res.meshes["net"].n_points == (g.nx + 1) * 5
    assert "dBTy" in res.caption


def test_gauss_sphere_hides_the_far_side_of_the_map(plotters):
    """The sphere is opaque: a translucent one, without depth peeling, blended its far
    triangles and the far side of the map over the near side in mesh order (grey saw
    teeth over the map near its folds). A patch of the map straight behind the sphere
    must not show through it."""
    s = Session.from_preset("generic").replace(n=8)
    # seen from d (between the sphere's parallels and meridians), a cap around -d
    lat, lon = np.radians(45.0), np.radians(15.0)
    d = np.array([np.cos(lat) * np.cos(lon), np.cos(lat) * np.sin(lon), np.sin(lat)])
    e1 = np.cross(d, [0.0, 0.0, 1.0])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(d, e1)
    u, v = np.meshgrid(np.linspace(-0.3, 0.3, 9), np.linspace(-0.3, 0.3, 9), indexing="ij")
    N = -d + u[..., None] * e1 + v[..., None] * e2
    N /= np.linalg.norm(N, axis=-1, keepdims=True)
    ok = np.ones(u.shape, bool)
    sph = sphere_points()
    data = views.GaussData(
        s, np.arange(9), np.arange(9), N, np.full(u.shape, np.pi), grid_faces(ok),
        {"x_lines": line_runs(N, 0, 4, 0), "y_lines": line_runs(N, 1, 4, 0)},
        None, {}, None, d, e2, sph[sph @ d > 0], None,
    )  # fmt: skip
    p = plotters("gauss")
    views.draw_gauss(p, data, caption=False)
    img = shot(p)
    ((cx, cy),) = to_pixels(p.renderer, d[None])  # the point of the sphere nearest to us
    patch = img[int(cy) - 3 : int(cy) + 4, int(cx) - 3 : int(cx) + 4, :3].astype(float)
    # the sphere's light grey, lit, without a tint of the map's dark purple (phi = pi)
    assert patch.min() > 150 and np.ptp(patch, axis=-1).max() < 25, patch


def test_gauss_map_of_a_coarse_net_lies_on_the_sphere_not_under_it():
    """Flat quads of a coarse net are chords that sank under the sphere (radius 0.992)
    in their middle: the map showed only as stars around its vertices. Its cells are cut
    on the sphere, so every quad's centre is outside the sphere drawn."""
    s = Session.from_preset("generic").replace(n=16)
    data = views.prepare_gauss(s, smooth=False)
    P = data.mesh.transpose(1, 0, 2).reshape(-1, 3)
    q = data.faces.reshape(-1, 5)[:, 1:]
    centres = P[q].mean(axis=1)
    assert len(q) >= 16 * 16
    assert np.linalg.norm(centres, axis=1).min() > 0.996


# --- the registry ------------------------------------------------------------------------


def test_a_view_is_one_registry_entry_for_every_front_end(monkeypatch, generic):
    """A view added to VIEWS (its module's ``View``) is rendered by render_view with its
    own options checked, and offered by the CLI's ``--view``."""
    from kviewer.cli.render import parser
    from kviewer.scene import catalog

    @dataclass
    class DiscData:
        session: Session
        radius: float
        view: str = "disc"

    def prepare(s, *, pipeline=None, cancel=None, radius=1.0):
        return DiscData(s, radius)

    def draw(plotter, data, *, caption=True, note=False, fit=True):
        disc = pv.Disc(outer=data.radius, c_res=48)
        plotter.add_mesh(disc, color="#d1603d", lighting=False, reset_camera=False)
        plotter.view_xy()
        return views.ViewResult("disc", {"disc": disc}, note="a disc")

    disc = views.View(
        "disc", "Disc", "a disc", prepare, draw, prepare_options=frozenset({"radius"})
    )
    monkeypatch.setitem(views.VIEWS, "disc", disc)
    monkeypatch.setattr(
        catalog, "VIEW_NAMES", (*catalog.VIEW_NAMES, catalog.ViewName("disc", "Disc", "a disc"))
    )
    img = render_view(generic, "disc", None, size=(W, H), radius=0.5)
    assert near(img, "#d1603d", 30).mean() > 0.1
    with pytest.raises(ValueError, match="has no option pick"):
        render_view(generic, "disc", None, pick=(1, 1))
    (action,) = [a for a in parser()._actions if "--view" in a.option_strings]
    assert tuple(action.choices) == tuple(views.VIEWS) and "disc" in action.choices


# --- the Baecklund cube -----------------------------------------------------------------


def text_actors(renderer) -> list:
    props = renderer.GetViewProps()
    props.InitTraversal()
    found = [props.GetNextProp() for _ in range(props.GetNumberOfItems())]
    return [a for a in found if isinstance(a, vtk.vtkTextActor) and a.GetInput()]


def display_box(actor, renderer) -> tuple[float, float, float, float]:
    """A text actor's text in display pixels, by VTK: its anchor (a world point and an
    offset, for a corner's label) and the text's bounding box about it."""
    box = [0.0] * 4
    actor.GetBoundingBox(renderer, box)
    x, y = actor.GetPositionCoordinate().GetComputedDisplayValue(renderer)
    return x + box[0], x + box[1], y + box[2], y + box[3]


def test_cube_reports_a_small_closing_error_and_draws_its_eight_corners(plotters, generic):
    from kviewer.core.consistency import CUBE_NAMES, baecklund_cube
    from kviewer.scene.views.cube import CUBE_COLORS, cube_steps, cube_view

    p = plotters("cube")
    res = cube_view(p, generic)
    c = baecklund_cube(generic.a0, generic.b0, generic.r, generic.n, cube_steps(generic))
    assert res.numbers["closing"] == c.closing < 1e-12
    assert res.numbers["closing_net"] < 1e-12
    assert f"closing error  max ∣F₁₂₃ − F₁₂₃′∣ = {sci(c.closing)}" in res.caption
    np.testing.assert_allclose(res.meshes["corners"].points, [c.points[k] for k in CUBE_NAMES])
    assert sum(res.meshes[f"edges{d}"].n_cells for d in (1, 2, 3)) == 12
    labels = [a.GetInput() for a in res.actors["labels"]]
    assert labels == ["F", "F₁", "F₂", "F₃", "F₁₂", "F₁₃", "F₂₃", "F₁₂₃"]
    img = shot(p)
    assert foreground(img).mean() > 0.1, "the picture is nearly empty"
    for d in (1, 2, 3):  # the three directions' edges, each in its colour
        assert near(img, CUBE_COLORS[d], 45).sum() > 150, d
    # each corner's ball is where VTK's camera puts the corner
    px = to_pixels(p.renderer, np.asarray(res.meshes["corners"].points))
    for x, y in px.round().astype(int):
        patch = img[max(y - 1, 0) : y + 2, max(x - 1, 0) : x + 2, :3].astype(float)
        assert np.linalg.norm(patch - rgb("#3a3f45"), axis=-1).min() < 60, (x, y)


@pytest.mark.parametrize("size", [(400, 300), (1600, 1000), (320, 560)])
def test_cube_labels_lie_inside_the_picture_at_any_size(size, generic):
    p = make_plotter("cube", size)
    try:
        views.draw_view(p, views.prepare_view("cube", generic, aspect=size[0] / size[1]))
        p.render()
        w, h = p.renderer.GetSize()
        actors = text_actors(p.renderer)
        assert len(actors) >= 8 + 3 + 2 + 7  # corners, steps, caption lines, the lattice
        for a in actors:
            x0, x1, y0, y1 = display_box(a, p.renderer)
            assert 0 <= x0 < x1 <= w and 0 <= y0 < y1 <= h, (a.GetInput(), (x0, x1, y0, y1))
        # a corner's label is beside its ball, and no two corners' labels overlap
        res_labels = [a for a in actors if a.GetInput().startswith("F") and len(a.GetInput()) <= 4]
        boxes = [display_box(a, p.renderer) for a in res_labels]
        for i, a in enumerate(boxes):
            for b in boxes[i + 1 :]:
                assert min(a[1], b[1]) <= max(a[0], b[0]) or min(a[3], b[3]) <= max(a[2], b[2])
    finally:
        p.close()


def test_cube_takes_the_sessions_first_three_steps_and_refuses_bad_options(tmp_path, generic):
    from kviewer.scene.views.cube import DEFAULT_CUBE_STEPS, cube_steps

    s = generic.replace(chain=((0.9, 0.3), (1.3, 1.0), (2.0, 0.1), (0.7, 2.0)))
    assert cube_steps(s) == ((0.9, 0.3), (1.3, 1.0), (2.0, 0.1))
    assert cube_steps(generic.replace(chain=((0.9, 0.3),))) == DEFAULT_CUBE_STEPS
    with pytest.raises(ValueError, match="three steps"):
        render_view(generic, "cube", str(tmp_path / "c.png"), steps=((0.9, 0.3),))
    with pytest.raises(ValueError, match="outside the net"):
        render_view(generic, "cube", str(tmp_path / "c.png"), vertex=(40, 0))
    assert not list(tmp_path.iterdir())
    assert "cube" in VIEWS and VIEWS["cube"].panel  # the CLI's --view and the window's panel


@pytest.mark.parametrize("view", ["gauss", "domain", "bianchi"])
@pytest.mark.parametrize("size", [(320, 560), (400, 300), (1600, 1000)])
def test_no_label_of_a_teaching_view_is_clipped(view, size, generic):
    # the Bianchi caption was cut at the dock's edge to "max |F12 - F21| = 3.6x10^-1"
    # (it is 3.6e-13), and "max" read "nax"
    p = make_plotter(view, size)
    try:
        views.draw_view(p, views.prepare_view(view, generic))
        p.render()
        for r in p.renderers:
            (ox, oy), (w, h) = r.GetOrigin(), r.GetSize()  # the viewport, in display px
            for a in text_actors(r):
                x0, x1, y0, y1 = display_box(a, r)
                inside = ox - 1 <= x0 < x1 <= ox + w + 1 and oy - 1 <= y0 < y1 <= oy + h + 1
                assert inside, (a.GetInput(), (x0, x1, y0, y1), (ox, oy, w, h))
    finally:
        p.close()
