"""Framing: which way the camera looks, how far away it stands, and when to refit.

Pure numpy on point arrays (the VTK camera is only written in :func:`apply_view`), so
that the framing of pictures, movies and the window is one computation and can be
tested without rendering.

* :func:`best_direction`: among candidate view directions, the one whose orthographic
  projection of the points has the largest convex-hull area, tilted for depth
  (a three-quarter view: never edge-on), and the in-plane rotation that fills the frame's
  aspect best.
* :func:`fit_view`: for a direction, the focal point and distance at which the points'
  perspective projection fills a target box of the frame (exact for a perspective
  camera: every point lies inside the box, the box is touched on one side).
* :func:`follow_views` / :func:`fixed_views`: the two framings of a movie.
* :func:`needs_refit` / :func:`off_frame`: the decisions of when the window refits (a
  change of what is shown, or a surface that left its box or shrank in it).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..core.animation import FRAMINGS
from ..core.geometry import fibonacci_directions

__all__ = [
    "FRAMINGS",
    "VIEW_ANGLE",
    "View",
    "apply_view",
    "best_direction",
    "widen_view",
    "fit_view",
    "fixed_views",
    "follow_views",
    "needs_refit",
    "off_frame",
    "projected_box",
    "sample_points",
]

VIEW_ANGLE = 30.0  # VTK's vertical view angle, degrees
TILT = math.radians(28.0)  # the three-quarter view: this far off the largest view
# the frame's box the points are fitted into, in normalised device coordinates
# (x0, x1, y0, y1); callers lift y0 above a legend
BOX = (-0.9, 0.9, -0.9, 0.9)


@dataclass(frozen=True)
class View:
    """A camera: focal point, position and up vector, float (3,) each."""

    focal: np.ndarray
    position: np.ndarray
    up: np.ndarray
    view_angle: float = VIEW_ANGLE

    @property
    def direction(self) -> np.ndarray:
        """Unit vector from the focal point towards the camera."""
        d = self.position - self.focal
        return d / np.linalg.norm(d)

    @property
    def distance(self) -> float:
        return float(np.linalg.norm(self.position - self.focal))


def sample_points(points: np.ndarray, most: int = 3000) -> np.ndarray:
    """At most about ``most`` of the finite points (N, 3), every k-th, float (M, 3)."""
    P = np.asarray(points, dtype=float).reshape(-1, 3)
    P = P[np.all(np.isfinite(P), axis=1)]
    return P[:: max(1, len(P) // most)]


def _plane_basis(d: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Two unit vectors spanning the plane orthogonal to d."""
    a = np.array([1.0, 0.0, 0.0]) if abs(d[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    e1 = np.cross(d, a)
    e1 /= np.linalg.norm(e1)
    return e1, np.cross(d, e1)


def _hull_area(Q: np.ndarray) -> float:
    """Area of the convex hull of 2D points Q (M, 2); 0 for degenerate sets."""
    from scipy.spatial import ConvexHull, QhullError

    if len(Q) < 3 or np.ptp(Q, axis=0).min() <= 1e-12 * max(1.0, np.abs(Q).max()):
        return 0.0
    try:
        return float(ConvexHull(Q).volume)  # in 2D, "volume" is the area
    except QhullError:
        return 0.0


def shadow_areas(P: np.ndarray, directions: np.ndarray) -> np.ndarray:
    """The areas of the orthographic projections of the convex hull of P (M, 3) along
    each of ``directions`` (K, 3, unit), float (K,): by Cauchy's formula, half the sum
    over the hull's faces of |A_f n_f . d| (each point of the shadow is covered by the
    front and the back of the body once). One hull for all directions; the same areas
    as :func:`projected_area` (measured in tests/scene), which computes a hull for each.
    A flat or degenerate set (no 3D hull) gets :func:`projected_area`'s areas."""
    from scipy.spatial import ConvexHull, QhullError

    try:
        hull = ConvexHull(P)
    except (QhullError, ValueError):
        return np.array([projected_area(P, d) for d in directions])
    a, b, c = (hull.points[hull.simplices[:, k]] for k in range(3))
    faces = 0.5 * np.cross(b - a, c - a)  # area times unit normal
    return 0.5 * np.abs(np.asarray(directions, float) @ faces.T).sum(axis=1)


def projected_area(points: np.ndarray, direction: np.ndarray) -> float:
    """Area of the convex hull of the orthographic projection of ``points`` along
    ``direction``."""
    d = np.asarray(direction, dtype=float)
    d = d / np.linalg.norm(d)
    e1, e2 = _plane_basis(d)
    P = sample_points(points, 1500)
    P = P - P.mean(axis=0)
    return _hull_area(np.stack([P @ e1, P @ e2], axis=1))


def best_direction(
    points: np.ndarray, aspect: float = 16 / 9, tilt: float = TILT
) -> tuple[np.ndarray, np.ndarray]:
    """A three-quarter view of ``points``: (direction towards the camera, up), unit
    float (3,) each.

    The direction that shows the points largest (convex hull of the projection) is found
    among candidates on the sphere; the view is then tilted by ``tilt`` towards the
    neighbouring direction that still shows them largest, so that the shape has depth
    (a surface seen exactly face-on looks flat; never edge-on either). The up vector is
    the in-plane rotation that lets the projection fill a frame of ``aspect`` (width /
    height) best, turned so that +z points up on the screen where that is a choice.
    """
    P = sample_points(points, 1500)
    if len(P) < 3 or np.ptp(P, axis=0).max() <= 0:
        return np.array([1.0, 1.0, 1.0]) / math.sqrt(3.0), np.array([0.0, 0.0, 1.0])
    P = P - P.mean(axis=0)
    cands = fibonacci_directions(400)
    areas = shadow_areas(P, cands)
    d0 = cands[int(np.argmax(areas))]
    e1, e2 = _plane_basis(d0)
    ring = [
        math.cos(tilt) * d0 + math.sin(tilt) * (math.cos(t) * e1 + math.sin(t) * e2)
        for t in np.linspace(0.0, 2 * math.pi, 24, endpoint=False)
    ]
    ring_areas = shadow_areas(P, np.array(ring))
    # of the near-best tilts, the one seen from higher up (+z): a view from above
    good = ring_areas >= 0.97 * ring_areas.max()
    score = np.where(good, np.array([d[2] for d in ring]), -np.inf)
    d = ring[int(np.argmax(score))]
    d = d / np.linalg.norm(d)
    if d[2] < 0:  # the opposite side shows the same outline: look from above
        d = -d
    return d, _best_up(P, d, aspect)


def _best_up(P: np.ndarray, d: np.ndarray, aspect: float) -> np.ndarray:
    """The up vector (orthogonal to d) whose screen rotation fills ``aspect`` best; of
    the rotations within 2 % of the best, the one that keeps +z most upright."""
    e1, e2 = _plane_basis(d)
    Q = np.stack([P @ e1, P @ e2], axis=1)
    ts = np.radians(np.arange(0.0, 180.0, 3.0))
    ups, fills = [], []
    for t in ts:
        c, s = math.cos(t), math.sin(t)
        w, h = np.ptp(Q @ np.array([c, s])), np.ptp(Q @ np.array([-s, c]))
        fills.append(min(aspect / max(w, 1e-12), 1.0 / max(h, 1e-12)))
        ups.append(-s * e1 + c * e2)
    fills = np.array(fills)
    upright = np.array([abs(u[2]) for u in ups])
    k = int(np.argmax(np.where(fills >= fills.max() / 1.02, upright, -1.0)))
    up = ups[k] if ups[k][2] >= 0 else -ups[k]
    return up / np.linalg.norm(up)


def _basis(direction: np.ndarray, up: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The camera's right, true up and backward (towards the camera) unit vectors."""
    w = np.asarray(direction, dtype=float)
    w = w / np.linalg.norm(w)
    u = np.cross(up, w)
    if np.linalg.norm(u) < 1e-9:  # up parallel to the direction
        u = _plane_basis(w)[0]
    u /= np.linalg.norm(u)
    return u, np.cross(w, u), w


def _tans(aspect: float, view_angle: float) -> tuple[float, float]:
    ty = math.tan(math.radians(view_angle) / 2.0)
    return aspect * ty, ty


def _distance_for(
    P: np.ndarray,
    focal: np.ndarray,
    basis: tuple[np.ndarray, np.ndarray, np.ndarray],
    box: tuple[float, float, float, float],
    tx: float,
    ty: float,
) -> float:
    """The least distance from ``focal`` along w at which every point projects into
    ``box`` (screen x = pu / ((D - pw) tx), likewise y)."""
    u, v, w = basis
    R = P - focal
    pu, pv, pw = R @ u, R @ v, R @ w
    x0, x1, y0, y1 = box
    need = [pw.max() + 1e-6 * max(1.0, np.abs(R).max())]
    for p, lo, hi, t in ((pu, x0, x1, tx), (pv, y0, y1, ty)):
        pos, neg = p > 0, p < 0
        if pos.any():
            need.append(np.max(p[pos] / (hi * t) + pw[pos]) if hi > 0 else np.inf)
        if neg.any():
            need.append(np.max(-p[neg] / (-lo * t) + pw[neg]) if lo < 0 else np.inf)
    return float(max(need))


def fit_view(
    points: np.ndarray,
    direction: np.ndarray,
    up: np.ndarray,
    aspect: float,
    *,
    box: tuple[float, float, float, float] = BOX,
    view_angle: float = VIEW_ANGLE,
    focal: np.ndarray | None = None,
) -> View:
    """The view along ``direction`` (towards the camera) whose perspective projection of
    ``points`` lies in ``box`` (normalised device coordinates x0, x1, y0, y1 of a frame
    of ``aspect`` = width / height) and touches it: the focal point is moved so that
    the projected bounding box is centred in ``box`` (unless ``focal`` is given), and
    the distance is the least that fits."""
    P = sample_points(points)
    if len(P) == 0:
        raise ValueError("no finite points to frame")
    basis = _basis(direction, up)
    u, v, w = basis
    tx, ty = _tans(aspect, view_angle)
    size = float(np.ptp(P, axis=0).max()) or 1.0
    bx, by = (box[0] + box[1]) / 2, (box[2] + box[3]) / 2
    hx, hy = (box[1] - box[0]) / 2, (box[3] - box[2]) / 2
    if focal is not None:
        c = np.asarray(focal, dtype=float)
        D = _distance_for(P, c, basis, box, tx, ty)
    else:
        lo, hi = P.min(axis=0), P.max(axis=0)
        c = (lo + hi) / 2
        for _ in range(6):  # centre the perspective projection's box in the target box
            D = _distance_for(P, c, basis, (-hx, hx, -hy, hy), tx, ty)
            R = P - c
            depth = D - R @ w
            sx, sy = (R @ u) / (depth * tx), (R @ v) / (depth * ty)
            ox, oy = (sx.max() + sx.min()) / 2, (sy.max() + sy.min()) / 2
            if abs(ox) < 1e-4 and abs(oy) < 1e-4:
                break
            c = c + ox * D * tx * u + oy * D * ty * v
        # place the centred shape at the box's centre: shift the focal point the other way
        c = c - bx * D * tx * u - by * D * ty * v
        D = _distance_for(P, c, basis, box, tx, ty)
    D = max(D, 1e-6 * size)
    return View(c, c + D * w, v, view_angle)


def projected_box(
    points: np.ndarray, view: View, aspect: float
) -> tuple[float, float, float, float]:
    """(x0, x1, y0, y1) of the perspective projection of ``points`` in normalised device
    coordinates of a frame of ``aspect`` (the frame is [-1, 1]^2)."""
    P = sample_points(points, 20000)
    u, v, w = _basis(view.direction, view.up)
    tx, ty = _tans(aspect, view.view_angle)
    R = P - view.focal
    depth = view.distance - R @ w
    sx, sy = (R @ u) / (depth * tx), (R @ v) / (depth * ty)
    return float(sx.min()), float(sx.max()), float(sy.min()), float(sy.max())


def widen_view(view: View, aspect: float, to_aspect: float) -> View:
    """``view`` of a frame of ``aspect`` in a frame of ``to_aspect`` that shows all of it,
    about its centre, with more around it (as the picture dialog previews it): a wider
    frame keeps the vertical view angle (more at the sides), a narrower one widens it
    (more above and below). Nothing the first frame shows is cut (a picture of a
    portrait view cut to 16:9 lost the ends of a long surface)."""
    if to_aspect >= aspect:
        return view
    t = math.tan(math.radians(view.view_angle) / 2.0) * aspect / to_aspect
    return View(view.focal, view.position, view.up, math.degrees(2.0 * math.atan(t)))


def apply_view(camera, view: View) -> None:
    """Write ``view`` into a pyvista / VTK camera (perspective, vertical view angle)."""
    camera.SetFocalPoint(*map(float, view.focal))
    camera.SetPosition(*map(float, view.position))
    camera.SetViewUp(*map(float, view.up))
    camera.SetViewAngle(float(view.view_angle))
    camera.SetParallelProjection(False)
    camera.SetUseHorizontalViewAngle(False)


def _rotate(d: np.ndarray, axis: np.ndarray, angle: float) -> np.ndarray:
    """Rodrigues' rotation of d about the unit axis."""
    k = axis / np.linalg.norm(axis)
    c, s = math.cos(angle), math.sin(angle)
    return d * c + np.cross(k, d) * s + k * (k @ d) * (1 - c)


def _orbit(d: np.ndarray, up: np.ndarray, frames: int, orbit: float) -> list[np.ndarray]:
    """The direction of each of ``frames`` frames turned by up to ``orbit`` degrees
    about the up axis (a slow turn over the movie)."""
    angles = np.radians(orbit) * np.arange(frames) / max(frames, 1)
    return [_rotate(d, up, a) for a in angles]


def fixed_views(
    point_sets: list[np.ndarray],
    aspect: float,
    *,
    box: tuple[float, float, float, float] = BOX,
    orbit: float = 0.0,
) -> list[View]:
    """One camera fitted to the points of all frames (``orbit`` degrees: a slow turn
    about the up axis over the movie, each turned view far enough for all of them)."""
    pooled = np.concatenate([sample_points(p, 1000) for p in point_sets])
    d, up = best_direction(pooled, aspect)
    dirs = _orbit(d, up, len(point_sets), orbit)
    c = fit_view(pooled, d, up, aspect, box=box).focal
    tx, ty = _tans(aspect, VIEW_ANGLE)
    probe = dirs[:: max(1, len(dirs) // 8)] + dirs[-1:]
    D = max(_distance_for(pooled, c, _basis(di, up), box, tx, ty) for di in probe)
    return [View(c, c + D * di, _basis(di, up)[1]) for di in dirs]


def follow_views(
    point_sets: list[np.ndarray],
    aspect: float,
    *,
    box: tuple[float, float, float, float] = BOX,
    smooth_frames: float = 6.0,
    zoom_per_frame: float = 0.03,
    periodic: bool = True,
    orbit: float = 0.0,
) -> list[View]:
    """A camera per frame that keeps each frame filling ``box``, without jitter.

    The direction and up vector are those of all frames together (the camera does not
    turn, but for ``orbit``); the focal points of the per-frame fits are smoothed with
    a Gaussian of ``smooth_frames`` frames (wrapped around for a movie that loops), and
    the distance is the least that fits each frame from its smoothed focal point,
    raised to the least envelope that changes by at most ``zoom_per_frame`` (relative)
    from one frame to the next: never closer than a frame needs (it lies inside the
    box), no jumps, and zoomed in again as soon as that rate allows (a running maximum
    over a fixed window held a shrinking surface at a third of the frame).
    """
    from scipy.ndimage import gaussian_filter1d

    sets = [sample_points(p, 1000) for p in point_sets]
    d, up = best_direction(np.concatenate(sets), aspect)
    dirs = _orbit(d, up, len(sets), orbit)
    bases = [_basis(di, up) for di in dirs]
    foci = np.array([fit_view(P, di, up, aspect, box=box).focal for P, di in zip(sets, dirs)])
    mode = "wrap" if periodic else "nearest"
    sigma = max(float(smooth_frames), 1e-3)
    truncate = 3.0
    if len(sets) > 1:
        foci = gaussian_filter1d(foci, sigma, axis=0, mode=mode, truncate=truncate)
    tx, ty = _tans(aspect, VIEW_ANGLE)
    D = np.array([_distance_for(P, c, b, box, tx, ty) for P, c, b in zip(sets, foci, bases)])
    if len(sets) > 1:
        D = np.exp(slope_envelope(np.log(D), math.log1p(zoom_per_frame), periodic))
    return [View(c, c + Di * b[2], b[1]) for c, Di, b in zip(foci, D, bases)]


def slope_envelope(v: np.ndarray, slope: float, periodic: bool = False) -> np.ndarray:
    """The least sequence >= ``v`` whose neighbours differ by at most ``slope``:
    max over j of v[j] - slope |i - j| (the distance wrapped around when
    ``periodic``), by one pass each way."""
    v = np.asarray(v, dtype=float)
    n = len(v)
    w = np.tile(v, 3) if periodic else v.copy()
    for k in range(1, len(w)):
        w[k] = max(w[k], w[k - 1] - slope)
    for k in range(len(w) - 2, -1, -1):
        w[k] = max(w[k], w[k + 1] - slope)
    return w[n : 2 * n] if periodic else w


LEAST_SPAN = 0.5  # the least share of the frame's width or height a framed surface spans


def off_frame(
    points: np.ndarray,
    view: View,
    aspect: float,
    box: tuple[float, float, float, float] = BOX,
    least: float = LEAST_SPAN,
) -> bool:
    """Whether ``points`` seen through ``view`` have left ``box`` (by more than 2 % of
    the frame: over the legend, off the picture) or span less than ``least`` of the
    frame's width and height both: the window refits then, whatever changed (lambda, the
    Amsler angle, the stages shown, an animation's frame), so the view follows what is
    shown but keeps the user's own framing while it still shows the surface well."""
    x0, x1, y0, y1 = projected_box(points, view, aspect)
    tol = 0.04
    outside = x0 < box[0] - tol or x1 > box[1] + tol or y0 < box[2] - tol or y1 > box[3] + tol
    return outside or max(x1 - x0, y1 - y0) / 2 < least


def needs_refit(old, new, dragging: bool) -> bool:
    """Whether the window refits its camera when frame key ``new`` replaces ``old``
    (:class:`~kviewer.core.pipeline.FrameKey`, or None before the first frame).

    Yes for the first frame and for a change of the domain r, of the chain's length, or
    of the stage shown; never during a drag, and not for lambda, n, sampling or curve
    edits (the surface moves a little and the user keeps the view). Animation frames
    (a float blend of stages) do not refit either. The preset and file loads refit
    through a full camera reset instead.
    """
    if dragging:
        return False
    if old is None:
        return True
    r_old, r_new = old.data[2], new.data[2]
    if r_old != r_new or len(old.data[3]) != len(new.data[3]):
        return True
    stages = (old.stage, new.stage)
    return all(isinstance(x, int) for x in stages) and old.stage != new.stage
