"""Candidate regions: shadows of other parts, blocked approach rays, and the run's deadline."""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from fixturing.core import budget, regions
from fixturing.core.contacts import find_contacts
from fixturing.core.model import Assembly
from fixturing.core.pipeline import FixtureOptions, run_fixture
from fixturing.core.polyhedron import box_part, cylinder_part, prism_part
from fixturing.core.regions import RegionSettings, build_candidates
from fixturing.core.tolerance import Tolerances

#: No margin: the open area is then the face minus the shadow, exactly.
EXACT = RegionSettings(margin=0.0, clearance=30.0)


def _candidates(parts, settings=EXACT):
    asm = Assembly(parts)
    tol = Tolerances().resolved(asm.size)
    contacts = [c for c in find_contacts(asm, tol).contacts if c.b >= 0]
    return asm, build_candidates(asm, contacts, tol.gap, settings, tol=tol)


def _top_area(asm, cand, part=0):
    """Open area of the part's top face (its outward normal is +Z)."""
    top = next(f for f in asm.parts[part].planar_faces if f.normal[2] > 0.99)
    return sum(r.area for r in cand.regions if r.part == part and r.face == top.name)


def _base(**kw):
    return box_part("Base", (40.0, 40.0, 10.0), (0.0, 0.0, 0.0), **kw)


def test_a_part_hovering_over_a_face_shadows_its_footprint():
    asm, alone = _candidates([_base()])
    assert _top_area(asm, alone) == pytest.approx(1600.0)
    # A fixed 10 x 10 block 5 mm above the middle of the top face: a fixel
    # coming from above cannot reach the 100 mm^2 under it.
    block = box_part("Block", (10.0, 10.0, 5.0), (15.0, 15.0, 15.0), fixed=True)
    asm, cand = _candidates([_base(), block])
    assert _top_area(asm, cand) == pytest.approx(1500.0)
    centre = np.array([20.0, 20.0, 10.0])
    top = next(f for f in asm.parts[0].planar_faces if f.normal[2] > 0.99)
    for r in (r for r in cand.regions if r.face == top.name):
        st = top.to_plane(centre[None])[0] - top.to_plane(r.origin[None])[0]
        assert not r.contains(*st, tol=-1e-6)  # no region reaches under the block


def test_a_part_beside_the_approach_prism_or_beyond_the_clearance_shadows_nothing():
    beside = box_part("Beside", (10.0, 10.0, 5.0), (45.0, 15.0, 15.0), fixed=True)
    far_above = box_part("Far", (10.0, 10.0, 5.0), (15.0, 15.0, 45.0), fixed=True)
    asm, cand = _candidates([_base(), beside, far_above])
    assert _top_area(asm, cand) == pytest.approx(1600.0)


def test_a_curved_part_over_a_face_shadows_it():
    # A fixed rod (radius 3, axis along Y) 4 mm above the top face.
    rod = cylinder_part("Rod", 3.0, 40.0, base=(20.0, 0.0, 17.0), axis=(0.0, 1.0, 0.0), fixed=True)
    asm, cand = _candidates([_base(), rod])
    lost = 1600.0 - _top_area(asm, cand)
    # At least the rod's 6 mm wide footprint over the 40 mm face, at most a
    # few sample spacings more (the shadow is the samples' hull, grown).
    assert 6.0 * 40.0 * 0.9 <= lost <= 16.0 * 40.0


def test_an_overhang_of_the_part_itself_shadows_its_lower_step():
    # An L profile: the upper arm overhangs the lower step along +X.
    xz = [(0, 0), (40, 0), (40, 10), (10, 10), (10, 20), (60, 20), (60, 30), (0, 30)]
    ell = prism_part("Ell", [(z, x) for x, z in reversed(xz)], 20.0, axis="y")  # (z, x) profile
    asm, cand = _candidates([ell])
    step = [f for f in asm.parts[0].planar_faces
            if f.normal[2] > 0.99 and np.isclose(f.origin[2], 10.0)]
    assert len(step) == 1
    # The step (x 10..40, z = 10) lies under the arm (x 10..60, z 20..30): no fixel from above.
    assert f"Ell.{step[0].name}" in cand.excluded
    assert not [r for r in cand.regions if r.face == step[0].name]


def test_a_curved_face_sample_facing_a_nearby_part_is_blocked():
    # A movable rod lying along X, a fixed wall 5 mm beside it at +Y.
    rod = cylinder_part("Rod", 5.0, 40.0, base=(0.0, 0.0, 5.0), axis=(1.0, 0.0, 0.0))
    wall = box_part("Wall", (60.0, 10.0, 40.0), (-10.0, 10.0, -10.0), fixed=True)
    asm, cand = _candidates([rod, wall])
    _, alone = _candidates([cylinder_part("Rod", 5.0, 40.0, base=(0.0, 0.0, 5.0),
                                          axis=(1.0, 0.0, 0.0))])
    outward = np.array([-s.normal for s in cand.samples])
    assert len(alone.samples) > len(cand.samples) > 0
    assert not np.any(outward[:, 1] > 0.5)  # nothing approaches from the wall's side
    assert np.any(outward[:, 1] < -0.5)  # the other side stays open


def _many_sided(n=64):
    ang = np.linspace(0.0, 2.0 * np.pi, n, endpoint=False)
    # Profile coordinates (z, x), extruded along Y: a disc standing on its edge at z = 0.
    disc = prism_part("Disc", np.column_stack((20.0 * np.cos(ang) + 20.0, 20.0 * np.sin(ang))),
                      10.0, axis="y")
    floor = box_part("Floor", (100.0, 100.0, 10.0), (-50.0, -50.0, -10.0), fixed=True)
    return [disc, floor]


class _Clock:
    """A stand-in for ``time.perf_counter`` that advances one second per call."""

    def __init__(self):
        self.now = itertools.count()

    def perf_counter(self):
        return float(next(self.now))


def test_a_deadline_cuts_the_stage_short_keeping_the_full_runs_regions_of_the_faces_visited(monkeypatch):
    asm, full = _candidates(_many_sided(), RegionSettings())
    assert not full.cut_short
    clock = _Clock()
    monkeypatch.setattr(regions, "time", clock)
    monkeypatch.setattr(budget, "stage_end", lambda share: 20.5)
    asm2, part = _candidates(_many_sided(), RegionSettings())
    assert "after 21 of 66 faces" in part.cut_short  # clock readings 0..20 are before the end
    visited = {(r.part, r.face) for r in part.regions} | set(part.excluded)
    assert 0 < len(part.regions) < len(full.regions)
    # The same regions as the full run on those faces, in the full run's order.
    same = [r for r in full.regions if (r.part, r.face) in visited]
    assert [(r.part, r.face) for r in part.regions] == [(r.part, r.face) for r in same]
    for a, b in zip(part.regions, same):
        assert np.array_equal(a.polygon, b.polygon) and np.array_equal(a.origin, b.origin)
    # Spread over the surface: the faces visited point all around the disc.
    normals = np.array([-r.normal for r in part.regions])
    assert normals[:, 0].max() > 0.7 and normals[:, 0].min() < -0.7 and normals[:, 2].max() > 0.7


def test_spread_order_visits_every_item_once_and_takes_the_parts_in_turn():
    items = [(0, True, k) for k in range(5)] + [(3, True, k) for k in range(3)]
    order = regions._spread_order(items)
    assert sorted(order) == list(range(8))
    assert [items[k][0] for k in order[:6]] == [0, 3, 0, 3, 0, 3]
    assert order[:2] == [0, 5] and order[2] == 4  # bit-reversed: the far end of part 0 second


def test_a_run_whose_deadline_has_passed_says_the_candidate_stage_was_cut_short():
    asm = Assembly(_many_sided())
    with budget.run_deadline(1e-9):
        out = run_fixture(asm, FixtureOptions())
    assert any(w.startswith("time limit: candidate regions") for w in out.analysis.warnings)
    syn = out.synthesis
    assert syn is not None and not syn.ok and "time limit" in syn.message
    assert not syn.fixels


def test_without_a_deadline_nothing_is_cut_short():
    asm, cand = _candidates(_many_sided(200), RegionSettings())
    assert not cand.cut_short
    assert {r.face for r in cand.regions} | {k.split(".")[1] for k in cand.excluded} == \
        {f.name for f in asm.parts[0].planar_faces}


def test_fewest_elements_stop_at_the_runs_deadline_saying_so():
    from fixturing.core.friction import FrictionSettings
    from fixturing.core.synthesis import SynthesisSettings, synthesize

    asm = Assembly([box_part("Box", (40.0, 30.0, 20.0), (0, 0, 0), mass=1.0)],
                   friction=FrictionSettings(fixel_mu=0.5, edges=4))
    tol = Tolerances().resolved(asm.size)
    cand = build_candidates(asm, [], tol.gap, RegionSettings())
    settings = SynthesisSettings(mode="immobilise", fewest=True, elements=("line", "plane"))
    assert synthesize(asm, [], cand, tol, settings).ok  # it has a fixture given the time
    with budget.run_deadline(1e-9):
        syn = synthesize(asm, [], cand, tol, settings)
    assert not syn.ok and not syn.elements and not syn.fixels
    assert "time_limit" in syn.message and "load case 1 of 12" in syn.message
    assert not syn.solves  # no solve was started after the deadline


def test_fixture_quality_is_not_computed_once_the_runs_deadline_has_passed():
    from fixturing.core.fixture_quality import fixture_quality
    from fixturing.core.synthesis import SynthesisSettings, synthesize

    asm = Assembly([box_part("Box", (40.0, 30.0, 20.0), (0, 0, 0), mass=1.0)])
    tol = Tolerances().resolved(asm.size)
    cand = build_candidates(asm, [], tol.gap, RegionSettings())
    syn = synthesize(asm, [], cand, tol, SynthesisSettings(mode="immobilise"))
    assert syn.ok
    contacts = [f.contact() for f in syn.fixels]
    q = fixture_quality(asm, contacts)
    assert q is not None and q.parts[0].closure.closed  # an immobilising fixture: form closure
    with budget.run_deadline(1e-9):
        assert fixture_quality(asm, contacts) is None
