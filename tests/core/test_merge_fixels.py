"""Fixels of a load case that repeat a kept fixel (or an earlier new one) are not added twice.

``fixel_lp._merge_new`` finds the candidate pairs with a k-d tree; its
answer must be the one of the definition: in order, a new fixel is dropped
when some kept fixel or some new fixel taken before it lies within the gap
with a normal that agrees.
"""

from __future__ import annotations

import numpy as np
import pytest

from fixturing.core.fixel_lp import _merge_new
from fixturing.core.fixels import Fixel
from fixturing.core.tolerance import Tolerances


def _reference(new, kept, tol):
    """The definition, every pair compared."""
    out = []
    for f in new:
        if any(np.linalg.norm(f.point - g.point) <= tol.gap and f.normal @ g.normal > tol.same_normal_cos
               for g in kept + out):
            continue
        out.append(f)
    return out


def _fixel(p, n):
    n = np.asarray(n, float)
    return Fixel(0, "Face1", np.asarray(p, float), n / np.linalg.norm(n), 1.0, -1)


@pytest.mark.parametrize("seed", range(4))
def test_merge_equals_the_pairwise_definition(seed):
    rng = np.random.default_rng(seed)
    tol = Tolerances(gap=0.01)
    normals = [(0, 0, 1), (0, 0, -1), (1, 0, 0), (0.02, 0, 1), (0.06, 0, 1)]
    base = rng.random((60, 3)) * 0.2  # crowded: many pairs within a few gaps
    kept = [_fixel(p, normals[rng.integers(len(normals))]) for p in base[:30]]
    new = []
    for k in range(200):
        p = base[rng.integers(len(base))].copy()
        step = rng.normal(size=3)
        step *= tol.gap * rng.choice([0.5, 1.0, 1.5, 3.0]) / np.linalg.norm(step)
        new.append(_fixel(p + step, normals[rng.integers(len(normals))]))
    # Points at exactly the gap along an axis (the boundary of "within the gap").
    new.append(_fixel(kept[0].point + np.array([tol.gap, 0, 0]), kept[0].normal))
    new.append(_fixel(new[5].point - np.array([0, 0, tol.gap]), new[5].normal))
    got = _merge_new(new, kept, tol)
    want = _reference(new, kept, tol)
    assert [id(f) for f in got] == [id(f) for f in want]
    assert 0 < len(got) < len(new)  # the scene has repeats and new fixels


def test_merge_without_kept_fixels_and_the_same_point_twice():
    tol = Tolerances(gap=0.01)
    a = _fixel((0, 0, 0), (0, 0, 1))
    b = _fixel((0, 0, 0), (0, 0, 1))  # the same point and normal: dropped
    c = _fixel((0, 0, 0), (0, 0, -1))  # the other side: kept
    assert _merge_new([a, b, c], [], tol) == [a, c]
    assert _merge_new([], [a], tol) == []
    assert _merge_new([b], [a], tol) == []


def test_points_in_boxes_equals_testing_every_box():
    """Verification's search for the parts around each fixel (``_points_in_boxes``): per
    point, every box that holds it when shrunk by the margin, in ascending order, as when
    every box is tested; also for points exactly on a shrunk box's faces."""
    from fixturing.core.verification import _points_in_boxes

    rng = np.random.default_rng(3)
    margin = 0.1
    for trial in range(20):
        nb, npt = int(rng.integers(0, 40)), int(rng.integers(0, 200))
        lo = rng.random((nb, 3)) * 10
        boxes = np.hstack([lo, lo + 1.0 + rng.random((nb, 3)) * 3])
        pts = rng.random((npt, 3)) * 12
        if nb and npt > 2:
            pts[0], pts[1] = boxes[0, :3] + margin, boxes[0, 3:] - margin
        got = _points_in_boxes(pts, boxes, margin)
        assert len(got) == npt
        for p, idx in zip(pts, got):
            want = [j for j in range(nb)
                    if np.all(p >= boxes[j, :3] + margin) and np.all(p <= boxes[j, 3:] - margin)]
            assert list(idx) == want
        if nb and npt > 2:
            assert 0 in got[0] and 0 in got[1]


@pytest.mark.parametrize("chunk", [1, 7, 1_000_000])
def test_points_in_boxes_of_a_column_in_chunks(monkeypatch, chunk):
    """Boxes stacked in a column share their x and y ranges: the search goes along z, in
    chunks of at most ``chunk`` pairs (at least one box each), with the same answer as
    testing every box."""
    from fixturing.core import verification

    monkeypatch.setattr(verification, "_PAIR_CHUNK", chunk)
    rng = np.random.default_rng(5)
    nb = 30
    boxes = np.array([[0.0, 0.0, 10.0 * k, 20.0, 20.0, 10.0 * k + 10.0] for k in range(nb)])
    pts = np.column_stack((rng.random(300) * 22 - 1, rng.random(300) * 22 - 1, rng.random(300) * 310 - 5))
    pts[:nb, 2] = boxes[:, 2] + 0.1  # on a shrunk box's bottom face
    got = verification._points_in_boxes(pts, boxes, 0.1)
    for p, idx in zip(pts, got):
        want = [j for j in range(nb) if np.all(p >= boxes[j, :3] + 0.1) and np.all(p <= boxes[j, 3:] - 0.1)]
        assert list(idx) == want
    assert all(len(got[k]) == 1 and got[k][0] == k for k in range(nb) if np.all(pts[k, :2] >= 0.1)
               and np.all(pts[k, :2] <= 19.9))
