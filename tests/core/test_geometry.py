"""The numpy geometry of the pictures (kviewer.core.geometry), without VTK: cells cut on
the sphere stay on it and keep their corners, quads and line runs skip the holes of a
grid, the build's partial net has exactly the cells whose vertices are present."""

from __future__ import annotations

import numpy as np

from kviewer.core.geometry import (
    REFINE_ANGLE,
    facing_direction,
    fibonacci_directions,
    filled_cells,
    grid_faces,
    line_runs,
    refine_on_sphere,
    sphere_refinement,
)


def cap(centre: np.ndarray, half_width: float, m: int = 9) -> np.ndarray:
    """An m x m grid of unit vectors around ``centre``: float (m, m, 3)."""
    e1 = np.cross(centre, [0.0, 0.0, 1.0] if abs(centre[2]) < 0.9 else [1.0, 0.0, 0.0])
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(centre, e1)
    u, v = np.meshgrid(*2 * [np.linspace(-half_width, half_width, m)], indexing="ij")
    N = centre + u[..., None] * e1 + v[..., None] * e2
    return N / np.linalg.norm(N, axis=-1, keepdims=True)


def test_fibonacci_directions_cover_the_upper_half_sphere_evenly():
    d = fibonacci_directions(400)
    np.testing.assert_allclose(np.linalg.norm(d, axis=1), 1.0, atol=1e-12)
    assert d[:, 2].min() >= 0
    # every direction of the half sphere is within a few degrees of one of them
    probe = fibonacci_directions(5000)
    nearest = np.arccos(np.clip((probe @ d.T).max(axis=1), -1, 1))
    assert np.degrees(nearest.max()) < 8


def test_refined_cells_lie_on_the_sphere_and_keep_their_corners():
    N = cap(np.array([0.0, 0.6, 0.8]), 0.9, 5)
    phi = np.linspace(0, 1, 25).reshape(5, 5)
    m = sphere_refinement(N, most=256)
    R, V = refine_on_sphere(N, phi, m)
    assert R.shape == (4 * m + 1, 4 * m + 1, 3) and V.shape == R.shape[:2]
    np.testing.assert_allclose(np.linalg.norm(R, axis=-1), 1.0, atol=1e-12)
    np.testing.assert_allclose(R[::m, ::m], N, atol=1e-12)
    np.testing.assert_allclose(V[::m, ::m], phi, atol=1e-12)
    # no drawn edge spans more than REFINE_ANGLE
    for a, b in ((R[1:], R[:-1]), (R[:, 1:], R[:, :-1])):
        angle = np.arccos(np.clip(np.sum(a * b, axis=-1), -1, 1))
        assert angle.max() <= REFINE_ANGLE + 1e-12


def test_refinement_stays_within_the_display_budget():
    N = cap(np.array([0.0, 0.0, 1.0]), 1.5, 33)
    assert sphere_refinement(N, most=64) == 2  # 32 cells a side: at most 64 after cutting
    assert sphere_refinement(N, most=16) == 1


def test_quads_and_line_runs_skip_the_holes_of_a_grid():
    ok = np.ones((5, 4), bool)
    ok[2, 1] = False
    q = grid_faces(ok).reshape(-1, 5)
    assert (q[:, 0] == 4).all() and len(q) == 4 * 3 - 4  # all but the four around (2, 1)
    assert 1 * 5 + 2 not in q[:, 1:]  # the point (2, 1), column-major
    X, Y = np.meshgrid(np.arange(5.0), np.arange(4.0), indexing="ij")
    F = np.stack([X, Y, np.zeros_like(X)], -1)
    P, cells = line_runs(F, 0, 1, 0, ok)  # the x-lines j = 0, 1, 2, 3
    lengths = []
    k = 0
    while k < len(cells):
        lengths.append(int(cells[k]))
        k += cells[k] + 1
    assert sorted(lengths) == [2, 2, 5, 5, 5]  # j = 1 is broken at i = 2
    assert len(P) == sum(lengths)
    assert not np.any((P[:, 0] == 2) & (P[:, 1] == 1))


def test_a_map_is_seen_from_the_side_it_covers():
    centre = np.array([0.3, -0.5, -0.8])
    centre /= np.linalg.norm(centre)
    N = cap(centre, 0.6)
    d = facing_direction(N, grid_faces(np.ones(N.shape[:2], bool)))
    assert d @ centre > 0.95


def test_the_filled_part_has_the_cells_whose_vertices_are_present():
    I, J = np.meshgrid(np.arange(7), np.arange(6), indexing="ij")
    mask = np.abs(I - 3) + np.abs(J - 2) <= 2  # a diamond around (3, 2)
    faces, seg, family = filled_cells(mask, 1, (3, 2))
    q = faces.reshape(-1, 5)
    assert len(q) == 4  # the four squares around the centre
    pts = np.argwhere(mask)  # the order of F[mask]
    np.testing.assert_array_equal(np.abs(np.diff(pts[seg], axis=1)).sum(axis=-1), 1)
    along = np.abs(pts[seg[:, 1]] - pts[seg[:, 0]])
    np.testing.assert_array_equal(along[:, 0] == 1, family == 0)
    # every other line through the origin (3, 2): of the rows j = 0, 2, 4 and the columns
    # i = 1, 3, 5, only the row j = 2 and the column i = 3 have two neighbours present
    faces, seg, family = filled_cells(mask, 2, (3, 2))
    assert set(pts[seg[family == 0]][..., 1].ravel()) == {2}
    assert set(pts[seg[family == 1]][..., 0].ravel()) == {3}
    assert len(seg) == 4 + 4
