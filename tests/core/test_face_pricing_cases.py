"""Column generation over faces on harder cases: mixed part sizes, and a start without the faces it needs.

The companion of ``test_face_pricing.py``.  A tower of boxes of two sizes
has rows of different scales (the vertex columns must be scaled as the
regions' are), and a lazy set whose only unbuilt faces are exactly the ones
the optimal fixture uses makes the LP over the built regions feasible but
dearer than the relaxed master: it must not be taken as the answer.
"""

from __future__ import annotations

import numpy as np
import pytest

from fixturing.core import face_pricing, lp
from fixturing.core.contacts import find_contacts
from fixturing.core.model import Assembly
from fixturing.core.polyhedron import box_part
from fixturing.core.regions import RegionSettings, build_candidates
from fixturing.core.synthesis import SynthesisSettings, synthesize
from fixturing.core.tolerance import Tolerances

from test_split_simplex import _assert_fixel_forces_balance, toppling_tower  # noqa: E402 - shared scene


def _needs_highspy():
    if lp.resolve_backend(None) != "highspy":
        pytest.skip("faces are priced with highspy's row duals only")


def mixed_toppling_tower(n: int) -> list:
    """A floor and ``n`` boxes, alternately 20 x 20 x 10 and 36 x 36 x 24, each centre 12 mm
    further along x than the one below (the upper part of the tower leans out and falls)."""
    parts = [box_part("Floor", (400, 400, 10), (-200, -200, -10), fixed=True)]
    z = 0.0
    for i in range(n):
        w, h = (20.0, 10.0) if i % 2 == 0 else (36.0, 24.0)
        parts.append(box_part(f"B{i}", (w, w, h), (12.0 * i - w / 2, -w / 2, z)))
        z += h
    return parts


def _scene(parts):
    asm = Assembly(parts)
    tol = Tolerances().resolved(asm.size)
    contacts = find_contacts(asm, tol).contacts
    return asm, tol, contacts


def test_priced_fixture_of_a_tower_of_mixed_sizes_has_the_full_lps_force():
    """Boxes of two sizes (rows scaled differently): the priced gravity fixture is verified,
    balances the weight, and its total force is the full LP's (1e-6)."""
    _needs_highspy()
    asm, tol, contacts = _scene(mixed_toppling_tower(8))
    assert len(set(np.round(asm.parts[1].bbox[3:] - asm.parts[1].bbox[:3], 6))
               | set(np.round(asm.parts[2].bbox[3:] - asm.parts[2].bbox[:3], 6))) > 2
    settings = SynthesisSettings(mode="gravity")
    full = synthesize(asm, contacts, build_candidates(asm, contacts, tol.gap, RegionSettings()), tol, settings)
    assert full.ok
    cand = build_candidates(asm, contacts, tol.gap, RegionSettings(), lazy=True)
    syn = synthesize(asm, contacts, cand, tol, settings)
    assert syn.ok, syn.message
    assert 0 < cand.lazy.built < cand.lazy.faces
    assert syn.total_force == pytest.approx(full.total_force, rel=1e-6)
    _assert_fixel_forces_balance(asm, contacts, syn.fixels)


def test_lp_over_built_regions_dearer_than_the_master_is_not_the_answer(monkeypatch):
    """Every face is built except those the optimal fixture uses, and the LP over the built
    regions is tried in every round: it is feasible but dearer than the relaxed master, so
    it is refused, the faces the master loads are built, and the answer has the full LP's
    total force (1e-6)."""
    _needs_highspy()
    parts = toppling_tower(10)
    asm, tol, contacts = _scene(parts)
    settings = SynthesisSettings(mode="gravity")
    full = synthesize(asm, contacts, build_candidates(asm, contacts, tol.gap, RegionSettings()), tol, settings)
    assert full.ok
    needed = {(f.part, f.face) for f in full.fixels}
    cand = build_candidates(asm, contacts, tol.gap, RegionSettings(), lazy=True)
    cand.build_faces([(i, f.name) for i, f in cand.pending if (i, f.name) not in needed])
    assert {(i, f.name) for i, f in cand.pending} == needed
    monkeypatch.setattr(face_pricing, "TRY_SHARE", 1.0)
    tried = []
    real = face_pricing._restricted

    def restricted(*a, **kw):
        out = real(*a, **kw)
        tried.append(out[0].objective if out[0].ok else None)
        return out

    monkeypatch.setattr(face_pricing, "_restricted", restricted)
    syn = synthesize(asm, contacts, cand, tol, settings)
    assert syn.ok, syn.message
    assert tried[0] is not None and tried[0] > 1.5 * tried[-1]  # refused: feasible, far dearer
    assert syn.total_force == pytest.approx(full.total_force, rel=1e-6)
    assert {(f.part, f.face) for f in syn.fixels} <= {(r.part, r.face) for r in cand.regions}
    _assert_fixel_forces_balance(asm, contacts, syn.fixels)


@pytest.mark.parametrize("width", [1.0, 0.01, 1e-4])
def test_regions_shrink_stays_inside_the_shrunk_hull_at_sharp_reflex_corners(width):
    """The pricing bound needs every region inside its face's shrunk hull.  Regions are
    the open area shrunk with mitre joins (``_face_regions``); at a reflex corner sharper
    than the mitre limit (a slit of width ``width`` cut into the face, with a notch of
    another part's shadow beside it) the shrink must still remove everything within the
    shrink distance of the hull's edges."""
    from shapely.geometry import Polygon

    from fixturing.core.model import PlanarFace

    outer = np.array([[0, 0], [10, 0], [10, 10], [5 + width, 10], [5, 9.5], [5 - width, 10], [0, 10]], float)
    face = PlanarFace(0, (0, 0, 0), (0.0, 0.0, 1.0), (1.0, 0.0, 0.0), None, outer)
    settings = RegionSettings(tip_radius=0.8, margin=0.02)
    hull = face_pricing.shrunk_hull(face, settings)
    assert hull is not None
    shadow = Polygon([(7, 10.5), (7.2, 6), (7.4, 10.5)])  # a sharp notch from above
    open_poly = Polygon(outer).difference(shadow)
    shrink = settings.tip_radius + settings.margin * np.sqrt(Polygon(outer).area)
    eroded = open_poly.buffer(-shrink, join_style=2)
    assert not eroded.is_empty
    ring = np.r_[hull, hull[:1]]
    e = np.diff(ring, axis=0)
    normal = np.column_stack((e[:, 1], -e[:, 0])) / np.linalg.norm(e, axis=1)[:, None]  # outward (ccw)
    for geom in getattr(eroded, "geoms", [eroded]):
        pts = np.asarray(geom.exterior.coords)
        assert np.all((pts - hull[None, 0]) @ normal[0] <= 1e-9)
        assert np.all(np.einsum("pj,kj->pk", pts, normal) <= np.einsum("kj,kj->k", hull, normal) + 1e-9)


@pytest.mark.parametrize("width", [0.5, 1e-3])
def test_regions_of_a_slit_plate_lie_in_their_faces_shrunk_hulls(width):
    """The same through the region code itself: a plate on a floor, with a small box on it,
    whose outline has a slit of width ``width`` cut 0.6 mm deep from one edge (a reflex
    corner as sharp as the slit, nearer to the edge than the shrink distance); every
    corner of every region ``build_candidates`` makes, with a tip radius and a margin,
    lies in its face's shrunk hull (the polygon priced for it).  With bevelled joins in
    the region code this fails."""
    from fixturing.core.polyhedron import prism_part

    profile = [(0, 0), (60, 0), (60, 40), (30 + width, 40), (30, 39.4), (30 - width, 40), (0, 40)]
    parts = [box_part("Floor", (200, 200, 10), (-70, -80, -10), fixed=True),
             prism_part("Plate", profile, 8.0),
             box_part("Cap", (10, 10, 6), (40, 5, 8.0))]
    asm, tol, contacts = _scene(parts)
    for settings in (RegionSettings(tip_radius=1.2), RegionSettings(tip_radius=0.5, margin=0.02)):
        cand = build_candidates(asm, contacts, tol.gap, settings)
        plate = [r for r in cand.regions if asm.parts[r.part].name == "Plate"]
        assert plate
        for reg in plate:
            face = asm.parts[reg.part].face_by_name(reg.face)
            hull = face_pricing.shrunk_hull(face, settings)
            assert hull is not None
            e = np.roll(hull, -1, axis=0) - hull
            corners = face.to_plane(np.array([reg.point(*st) for st in reg.polygon]))
            side = e[:, 0][None] * (corners[:, 1:2] - hull[:, 1][None]) \
                - e[:, 1][None] * (corners[:, :1] - hull[:, 0][None])
            assert np.all(side >= -1e-9 * max(1.0, float(np.abs(hull).max())) ** 2)
