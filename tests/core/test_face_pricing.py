"""Column generation over faces: the gravity fixel LP of large frictionless models.

From :data:`fixturing.core.face_pricing.PRICING_MIN_FACES` open planar
faces, a gravity fixture builds candidate regions only on the faces the
fixel LP needs, and proves the others useless by pricing their polygons'
vertices with the LP's duals.  The tests lower the threshold to reach that
path on small toppling towers.
"""

from __future__ import annotations

import numpy as np
import pytest

from fixturing.core import face_pricing, fixel_lp, lp
from fixturing.core.contacts import find_contacts
from fixturing.core.model import Assembly
from fixturing.core.pipeline import FixtureOptions, run_fixture
from fixturing.core.polyhedron import box_part
from fixturing.core.regions import RegionSettings, _face_regions, build_candidates
from fixturing.core.stability import analyze
from fixturing.core.synthesis import SynthesisSettings, synthesize
from fixturing.core.tolerance import Tolerances

from test_split_simplex import _assert_fixel_forces_balance, toppling_tower  # noqa: E402 - shared scene

NOTE = "the others priced out by the LP's duals"


def _needs_highspy():
    if lp.resolve_backend(None) != "highspy":
        pytest.skip("faces are priced with highspy's row duals only")


def _scene(n: int):
    parts = toppling_tower(n)
    asm = Assembly(parts)
    tol = Tolerances().resolved(asm.size)
    contacts = find_contacts(asm, tol).contacts
    return parts, asm, tol, contacts


def _unit_price(prob, y: np.ndarray, part: int, point: np.ndarray, normal: np.ndarray) -> float:
    """``1 - y . a`` of a unit fixel force along ``normal`` (into the part) at ``point``."""
    r0 = prob.wm.row_of_part[part]
    a = np.r_[normal, np.cross(point - prob.assembly.parts[part].com, normal) / prob.L]
    return 1.0 - float(y[r0:r0 + 6] @ (a * prob.wm.row_scale[r0:r0 + 6]))


def test_priced_gravity_fixture_matches_the_full_lp_and_balances_weight(monkeypatch):
    """A toppling 10-box tower with the threshold lowered: the gravity fixture is built
    on some of the faces only; it is verified, its total force is the full LP's (1e-6),
    each fixel lies on its face inside its region, its forces balance the weight with
    compressive contact forces, and the message says on how many faces regions were built."""
    _needs_highspy()
    parts, asm, tol, contacts = _scene(10)
    full_cand = build_candidates(asm, contacts, tol.gap, RegionSettings())
    settings = SynthesisSettings(mode="gravity")
    full = synthesize(asm, contacts, full_cand, tol, settings)
    assert full.ok
    assert analyze(asm, contacts, tol).verdict == "unstable"

    cand = build_candidates(asm, contacts, tol.gap, RegionSettings(), lazy=True)
    assert not cand.regions and len(cand.pending) == cand.lazy.faces == 60
    syn = synthesize(asm, contacts, cand, tol, settings)
    assert syn.ok, syn.message
    built = cand.lazy.built
    assert 0 < built < 60
    assert f"regions on {built} of 60 faces; {NOTE}" in syn.message
    grav = [s for s in syn.solves if s["lp"] == "gravity"]
    assert len(grav) == 1 and grav[0]["faces_built"] == built and grav[0]["faces_open"] == 60
    assert syn.total_force == pytest.approx(full.total_force, rel=1e-6)
    # Only built faces carry regions, and those are the full run's regions of those faces.
    built_faces = {(r.part, r.face) for r in full_cand.regions} & {(r.part, r.face) for r in cand.regions}
    assert len(cand.regions) == sum((r.part, r.face) in built_faces for r in full_cand.regions)
    for f in syn.fixels:
        face = parts[f.part].face_by_name(f.face)
        assert abs((f.point - face.origin) @ face.normal) <= tol.gap
        reg = cand.regions[f.region]
        assert (reg.part, reg.face) == (f.part, f.face)
        assert np.all(reg.halfplanes[:, :2] @ f.st <= reg.halfplanes[:, 2] + 1e-6 * max(1.0, np.abs(f.st).max()))
    st = analyze(asm, contacts + [f.contact() for f in syn.fixels], tol)
    assert st.verdict in ("stable", "neutral")
    _assert_fixel_forces_balance(asm, contacts, syn.fixels)


def test_a_face_priced_out_has_no_region_with_a_negative_reduced_cost():
    """The faces left unbuilt: every corner of every region they would have (built here
    afterwards) prices >= -eps at the final duals, and no lower than the face's own price
    (its eroded polygon contains its regions); the fixels' columns price at 0."""
    _needs_highspy()
    parts, asm, tol, contacts = _scene(10)
    cand = build_candidates(asm, contacts, tol.gap, RegionSettings(), lazy=True)
    settings = SynthesisSettings(mode="gravity")
    problem = fixel_lp.fixel_problem(asm, contacts, cand, tol, settings)
    seq = fixel_lp.lp_sequence(problem, settings)
    assert not seq.failed
    report = problem.pricing
    assert report.converged and report.prices
    prob = fixel_lp._Problem(asm, contacts, cand, [])
    lz = cand.lazy
    checked = 0
    for (i, name), face_price in report.prices.items():
        face = parts[i].face_by_name(name)
        regions, _, _ = _face_regions(asm, i, face, lz.by_part.get(i, []), lz.gap, lz.clearance,
                                      lz.settings, lz.tol, lz.bboxes)
        for reg in regions:
            for st in reg.polygon:
                p = _unit_price(prob, report.duals, i, reg.point(*st), reg.normal)
                assert p >= -tol.reduced_cost
                assert p >= face_price - 1e-9
                checked += 1
    assert checked > 0
    # The master's duals are optimal for the LP over the built regions too (same
    # optimum): a fixel carrying force has reduced cost 0 there, its cost being 1 plus
    # the tie-break's pull to its region's centre.
    for f in seq.fixels:
        tie = settings.tie_break * float(np.abs(f.st).sum()) / prob.L
        assert abs(_unit_price(prob, report.duals, f.part, f.point, f.normal) + tie) <= 1e-6


def test_pricing_gives_up_and_builds_every_face(monkeypatch):
    """When the loop does not end within its rounds, every face is built and the LP solved
    as without pricing: the same fixture as the full candidate set, and the record says why."""
    _needs_highspy()
    parts, asm, tol, contacts = _scene(6)
    settings = SynthesisSettings(mode="gravity")
    full = synthesize(asm, contacts, build_candidates(asm, contacts, tol.gap, RegionSettings()), tol,
                      settings)
    monkeypatch.setattr(face_pricing, "MAX_ROUNDS", 1)
    cand = build_candidates(asm, contacts, tol.gap, RegionSettings(), lazy=True)
    syn = synthesize(asm, contacts, cand, tol, settings)
    assert cand.lazy is None  # every face built
    assert syn.ok and NOTE not in syn.message
    grav = [s for s in syn.solves if s["lp"] == "gravity"]
    assert grav[0]["pricing"].startswith("every face built: relaxed face regions still carried force")
    assert [f.point.tolist() for f in syn.fixels] == [f.point.tolist() for f in full.fixels]
    assert syn.total_force == full.total_force


def test_other_modes_and_small_models_build_every_face(monkeypatch):
    """Robust mode with a lazy set builds every face first (the same fixture as the full
    set); below the threshold run_fixture builds every face and prices nothing."""
    _needs_highspy()
    parts, asm, tol, contacts = _scene(4)
    full = synthesize(asm, contacts, build_candidates(asm, contacts, tol.gap, RegionSettings()), tol,
                      SynthesisSettings(mode="robust"))
    cand = build_candidates(asm, contacts, tol.gap, RegionSettings(), lazy=True)
    robust = synthesize(asm, contacts, cand, tol, SynthesisSettings(mode="robust"))
    assert cand.lazy is None
    assert [f.point.tolist() for f in robust.fixels] == [f.point.tolist() for f in full.fixels]

    out = run_fixture(Assembly(toppling_tower(4)), FixtureOptions(synthesis=SynthesisSettings(mode="gravity")))
    assert out.synthesis.ok and out.candidates.lazy is None and NOTE not in out.synthesis.message
    monkeypatch.setattr(face_pricing, "PRICING_MIN_FACES", 1)
    out = run_fixture(Assembly(toppling_tower(4)), FixtureOptions(synthesis=SynthesisSettings(mode="gravity")))
    assert out.synthesis.ok and NOTE in out.synthesis.message


def test_the_shrunk_hull_of_a_face_contains_its_regions():
    """Every corner of every region of every face of the toppling tower (and of a face with
    a tip radius) lies in that face's shrunk hull: the polygon that is priced for it."""
    parts, asm, tol, contacts = _scene(6)
    for settings in (RegionSettings(), RegionSettings(tip_radius=1.5)):
        cand = build_candidates(asm, contacts, tol.gap, settings)
        assert cand.regions
        for reg in cand.regions:
            face = parts[reg.part].face_by_name(reg.face)
            hull = face_pricing.shrunk_hull(face, settings)
            assert hull is not None
            e = np.roll(hull, -1, axis=0) - hull
            corners = face.to_plane(np.array([reg.point(*st) for st in reg.polygon]))
            # Left of every counter-clockwise edge (inside), to rounding.
            side = e[:, 0][None] * (corners[:, 1:2] - hull[:, 1][None]) - e[:, 1][None] * (corners[:, :1] - hull[:, 0][None])
            assert np.all(side >= -1e-9 * max(1.0, float(np.abs(hull).max())) ** 2)


def test_shrunk_hull_of_odd_faces():
    """A square with a hole shrinks by the margin of its area without the hole; a clockwise
    L-shaped face shrinks its hull; a sliver thinner than twice the shrink has none."""
    from fixturing.core.model import PlanarFace

    z, x = (0.0, 0.0, 1.0), (1.0, 0.0, 0.0)
    square = np.array([[0, 0], [10, 0], [10, 10], [0, 10]], float)
    hole = np.array([[4, 4], [6, 4], [6, 6], [4, 6]], float)
    settings = RegionSettings(margin=0.1)
    holed = PlanarFace(0, (0, 0, 0), z, x, None, square, [hole])
    d = 0.1 * np.sqrt(96.0)
    got = face_pricing.shrunk_hull(holed, settings)
    assert got is not None and len(got) == 4
    assert np.allclose(np.sort(got[:, 0]), [d, d, 10 - d, 10 - d], atol=1e-6)
    ell = PlanarFace(1, (0, 0, 0), z, x, None, np.array([[0, 0], [0, 10], [4, 10], [4, 4], [10, 4], [10, 0]], float))
    got = face_pricing.shrunk_hull(ell, settings)
    d = 0.1 * np.sqrt(64.0)
    assert got is not None
    assert got[:, 0].min() == pytest.approx(d, abs=1e-6) and got[:, 1].max() == pytest.approx(10 - d, abs=1e-6)
    sliver = PlanarFace(2, (0, 0, 0), z, x, None, np.array([[0, 0], [100, 0], [100, 1], [0, 1]], float))
    assert face_pricing.shrunk_hull(sliver, RegionSettings(tip_radius=0.6, margin=0.0)) is None
