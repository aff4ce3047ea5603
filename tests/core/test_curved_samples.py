"""Curved-face samples of large models: a bounded, spread subset per face becomes fixel points."""

from __future__ import annotations

import numpy as np
import pytest

from fixturing.core import regions
from fixturing.core.model import Assembly
from fixturing.core.pipeline import FixtureOptions, run_fixture
from fixturing.core.polyhedron import box_part, cylinder_part
from fixturing.core.regions import RegionSettings, build_candidates, sample_cap, sample_order
from fixturing.core.synthesis import SynthesisSettings
from fixturing.core.tolerance import Tolerances


def _rod(name="Rod", y=0.0, mass=2.0):
    """A rod of radius 5 lying along X (48 x 9 samples on its side, Face3)."""
    return cylinder_part(name, 5.0, 80.0, base=(0.0, y, 5.0), axis=(1.0, 0.0, 0.0), mass=mass)


def _candidates(parts, settings):
    asm = Assembly(parts)
    tol = Tolerances().resolved(asm.size)
    return asm, build_candidates(asm, [], tol.gap, settings, tol=tol)


def test_sample_cap_keeps_small_faces_whole_and_thins_the_large_ones_to_the_budget():
    counts = [10, 40, 400, 400]
    assert sample_cap(counts, 850) is None  # everything fits: nothing thinned
    assert sample_cap(counts, 0) is None  # no bound
    cap = sample_cap(counts, 450)
    kept = np.minimum(counts, cap)
    assert kept.sum() <= 450 < np.minimum(counts, cap + 1).sum()  # the largest such cap
    assert kept[0] == 10 and kept[1] == 40  # faces under the cap keep every sample
    # A budget below the per-face minimum still keeps the minimum of each face.
    assert sample_cap(counts, 20) == regions.MIN_FACE_SAMPLES


def test_sample_order_takes_the_faces_extremes_first_then_spreads_over_it():
    side = _rod().curved_faces[0]
    order = list(sample_order(side.points, side.normals))
    assert sorted(order) == list(range(len(side.points)))  # every sample once
    first = side.points[order[:12]]
    lo, hi = side.points.min(0), side.points.max(0)
    assert np.allclose(first.min(0), lo) and np.allclose(first.max(0), hi)
    assert np.allclose(side.normals[order[:12]].min(0), side.normals.min(0))
    # The next samples are spread: 40 of them reach both ends and all around.
    head = side.points[order[:40]]
    assert np.ptp(head[:, 0]) == pytest.approx(np.ptp(side.points[:, 0]))
    angles = np.arctan2(side.normals[order[:40], 2], side.normals[order[:40], 1])
    assert np.max(np.diff(np.sort(angles))) < np.pi / 3  # no 60 degree gap around the rod


def test_a_model_over_the_budget_offers_a_bounded_subset_of_each_faces_own_samples():
    parts = [_rod(f"Rod{k}", y=20.0 * k) for k in range(4)]  # 4 faces of 432 samples
    asm, full = _candidates(parts, RegionSettings(max_samples=0))
    assert not full.thinned and len(full.samples) == 4 * 432
    _, same = _candidates(parts, RegionSettings(max_samples=4 * 432))
    assert not same.thinned
    assert [(s.part, tuple(s.point)) for s in same.samples] == [(s.part, tuple(s.point)) for s in full.samples]
    _, thin = _candidates(parts, RegionSettings(max_samples=400))
    assert "1728 sample points" in thin.thinned and "at most 100" in thin.thinned
    for i, part in enumerate(asm.parts):
        side = part.curved_faces[0]
        mine = np.array([s.point for s in thin.samples if s.part == i])
        assert len(mine) == 100
        # Each is one of the face's own samples (verification asks for that),
        # with its inward normal, and the face's extent is kept.
        d = np.linalg.norm(mine[:, None, :] - side.points[None], axis=2)
        assert np.all(d.min(1) == 0.0)
        assert np.allclose(mine.min(0), side.points.min(0)) and np.allclose(mine.max(0), side.points.max(0))
    for s in thin.samples:
        side = asm.parts[s.part].curved_faces[0]
        k = int(np.argmin(np.linalg.norm(side.points - s.point, axis=1)))
        assert np.array_equal(s.normal, -side.normals[k])


def test_a_thinned_model_still_gets_a_verified_fixture_on_its_curved_faces_that_balances_the_weight():
    rod = _rod(mass=2.0)
    forbid = ["Rod.Face1", "Rod.Face2"]  # the end discs: fixels go on the curved side only
    options = FixtureOptions(synthesis=SynthesisSettings(mode="gravity"),
                             regions=RegionSettings(forbid=forbid, max_samples=30))
    out = run_fixture(Assembly([rod]), options)
    assert any("at most 30 of each face's" in w for w in out.analysis.warnings)
    assert len(out.candidates.samples) == 30
    syn = out.synthesis
    assert syn.ok and syn.verification.ok
    assert syn.fixels and all(f.face == "Face3" for f in syn.fixels)
    weight = 2.0 * 9.80665  # standard gravity, N
    force = sum(f.force * f.normal for f in syn.fixels)
    assert force[2] == pytest.approx(weight, rel=1e-6)
    assert np.allclose(force[:2], 0.0, atol=1e-6 * weight)
    # The same model with every sample: also verified, and nothing was thinned.
    full = run_fixture(Assembly([_rod(mass=2.0)]), FixtureOptions(
        synthesis=SynthesisSettings(mode="gravity"), regions=RegionSettings(forbid=forbid)))
    assert full.synthesis.ok and not full.candidates.thinned
    assert not any("sample points" in w for w in full.analysis.warnings)


def test_samples_the_approach_rules_out_do_not_count_against_the_budget():
    parts = [_rod(f"Rod{k}", y=20.0 * k) for k in range(4)]
    below = [s for s in _candidates(parts, RegionSettings(approach=["below"], max_samples=0))[1].samples]
    assert 0 < len(below) < 4 * 432 / 2  # only the lower part of each rod faces down
    # A budget above what "below" allows thins nothing, though the rods have 1728 samples.
    _, cand = _candidates(parts, RegionSettings(approach=["below"], max_samples=len(below)))
    assert not cand.thinned and len(cand.samples) == len(below)
    _, cand = _candidates(parts, RegionSettings(approach=["below"], max_samples=len(below) - 4))
    assert f"{len(below)} sample points" in cand.thinned
    assert len(cand.samples) <= len(below) - 4
    assert all(-s.normal[2] <= -0.5 for s in cand.samples)  # each still faces down
