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
