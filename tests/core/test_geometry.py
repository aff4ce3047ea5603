"""Geometric helpers: convex hulls under rounding noise."""

from __future__ import annotations

import numpy as np
from scipy.spatial import ConvexHull

from fixturing.core.geometry import hull_2d, hull_points_along


def test_hull_keeps_corners_whose_x_differs_by_an_ulp():
    # Points read from a CAD kernel: the edge x = const carries values that
    # differ in the last bit.  The bottom-left corner must survive.
    x, x2 = 0.5492321915628293, 0.5492321915628295
    pts = np.array([[x, 10.0], [x2, 0.0], [x2, 5.0], [3.0, 0.0], [3.0, 10.0]])
    assert sorted(hull_2d(pts).tolist()) == [0, 1, 3, 4]


def test_hull_matches_qhull_on_noisy_duplicates():
    rng = np.random.default_rng(7)
    for _ in range(500):
        P = rng.uniform(-1, 1, (8, 2))
        noisy = np.vstack([P, P[:4] + rng.normal(0, 1e-16, (4, 2))])
        got = set(hull_2d(noisy).tolist())
        for v in ConvexHull(P).vertices:
            assert v in got or (v < 4 and v + 8 in got)


def test_collinear_and_single_points():
    line = np.array([[0, 0], [1, 1], [2, 2], [3, 3.0]])
    assert sorted(hull_2d(line).tolist()) == [0, 3]
    assert hull_2d(np.array([[1.0, 2.0], [1.0, 2.0]])).tolist() == [0]


def test_hull_along_normal_projects_out_the_normal():
    pts = np.array([[0, 0, 0], [1, 0, 5], [1, 1, -3], [0, 1, 2], [0.5, 0.5, 9.0]])
    out = hull_points_along(pts, np.array([0, 0, 1.0]))
    assert len(out) == 4  # the interior point is dropped whatever its height
