"""Cases that once gave wrong answers: each checks the physics by hand."""

from __future__ import annotations

import numpy as np
import pytest

from fixturing.core.model import Assembly
from fixturing.core.pipeline import run_analysis
from fixturing.core.polyhedron import box_part, prism_part, rotation
from fixturing.core.regions import RegionSettings, build_candidates
from fixturing.core.synthesis import SynthesisSettings, synthesize

G = 9.80665


def floor(size=400.0):
    return box_part("Floor", (size, size, 10), (-size / 2, -size / 2, -10), fixed=True)


@pytest.mark.parametrize("mass", [1e-2, 1e-5, 1e-7])
def test_light_part_next_to_a_heavy_one_keeps_its_verdict(mass):
    # A tilted box on its edge with its centre of mass beside the edge falls,
    # whatever a 1 t box elsewhere weighs.
    heavy = box_part("Heavy", (50, 50, 50), (100, 100, 0), mass=1000.0)
    tiny = box_part("Tiny", (10, 10, 10), (0, 0, 0), rotation_matrix=rotation((0, 1, 0), -20), mass=mass)
    res = run_analysis(Assembly([floor(), heavy, tiny]))
    assert res.verdict == "unstable"
    assert [m.part for m in res.stability.motion] == [2]
    floating = box_part("Floating", (10, 10, 10), (0, 0, 50), mass=mass)
    assert run_analysis(Assembly([floor(), heavy, floating])).verdict == "unstable"


def _prism_xz(name, profile_xz, depth, **kw):
    """A prism from an (x, z) profile extruded along Y over [0, depth]."""
    for prof in (profile_xz, profile_xz[::-1]):
        try:
            return prism_part(name, [(z, x) for x, z in prof], depth, axis="y", **kw)
        except Exception:  # noqa: BLE001 - wrong winding: try the other one
            continue
    raise AssertionError("bad profile")


def test_bar_on_two_ridges_rests_on_both():
    # A triangular bar, edge down, across a base with two ridges at x = +-15:
    # two crossing-edge contacts share the normal +Z; each carries m g / 2.
    base = _prism_xz("Base", [(-30, -10), (30, -10), (30, -5), (15, 0), (0, -5), (-15, 0), (-30, -5)],
                     20, z0=-10, fixed=True)
    bar = None
    for prof in ([(0, 0), (5, 5), (-5, 5)], [(0, 0), (-5, 5), (5, 5)]):
        try:
            bar = prism_part("Bar", prof, 80, z0=-40, axis="x", mass=1.0)
            break
        except Exception:  # noqa: BLE001
            continue
    res = run_analysis(Assembly([base, bar]))
    pts = np.vstack([c.points for c in res.contacts])
    assert sorted(np.round(pts[:, 0], 6)) == [-15.0, 15.0]
    assert res.verdict == "neutral"
    forces = np.concatenate(res.contact_forces())
    assert forces == pytest.approx([G / 2, G / 2], rel=1e-6)


def test_stepped_support_leaves_no_open_region_on_either_step():
    base = _prism_xz("Base", [(0, -100), (40, -100), (40, 5), (20, 5), (20, 0), (0, 0)], 20, fixed=True)
    step = _prism_xz("Step", [(0, 0), (20, 0), (20, 5), (40, 5), (40, 15), (0, 15)], 20, mass=1.0)
    asm = Assembly([base, step])
    res = run_analysis(asm)
    cand = build_candidates(asm, res.contacts, res.tolerances.gap, RegionSettings())
    # No region may push up on a face that lies flat on the base.
    assert not [r for r in cand.regions if r.normal[2] > 0.99]


def test_own_overhang_blocks_the_approach():
    # A C-profile: the inner floor of the C lies under the upper arm, inside
    # the clearance: no fixel may go there when approaching from above.
    c_part = _prism_xz("C", [(0, 0), (40, 0), (40, 10), (10, 10), (10, 40), (40, 40), (40, 50), (0, 50)],
                       20, mass=1.0)
    asm = Assembly([floor(), c_part])
    res = run_analysis(asm)
    cand = build_candidates(asm, res.contacts, res.tolerances.gap,
                            RegionSettings(approach=["above"], clearance=35.0))
    for r in cand.regions:
        pts = np.array([r.point(*st) for st in r.polygon])
        assert not (np.all(np.abs(pts[:, 2] - 10.0) < 1e-6) and pts[:, 0].min() >= 10.0 - 1e-6)


def test_tipping_cube_against_a_wedge_is_not_a_fixture():
    # A cube standing on an edge against a 45-degree wedge can tip away from
    # it without work (first order): the gravity mode must not call that held.
    cube = box_part("Cube", (10, 10, 10), (0, 0, 0), rotation_matrix=rotation((0, 1, 0), -45),
                    pivot=(0, 0, 0), mass=1.0)
    wedge = None
    for prof in ([(0, 0), (20, -20), (0, -20)], [(0, 0), (0, -20), (20, -20)]):
        try:
            wedge = prism_part("Wedge", prof, 20, z0=-5, axis="y", fixed=True)
            break
        except Exception:  # noqa: BLE001
            continue
    asm = Assembly([floor(), wedge, cube])
    res = run_analysis(asm)
    assert res.verdict == "neutral"
    cand = build_candidates(asm, res.contacts, res.tolerances.gap, RegionSettings())
    syn = synthesize(asm, res.contacts, cand, res.tolerances, SynthesisSettings(mode="gravity"))
    # Gravity alone needs no fixel, but the free tipping is not level: the
    # answer "no fixels needed" would be wrong.
    assert not (syn.ok and not syn.fixels), syn.message


def test_slightly_tilted_box_is_not_a_face_contact_wherever_the_floor_starts():
    # A box tilted 0.3 degrees rests on one edge; its far edge is ~0.05 mm up.
    for shift in (0.0, -10.0):
        fl = box_part("Floor", (100, 100, 10), (shift - 50, -50, -10), fixed=True)
        box = box_part("Box", (10, 10, 10), (0, 0, 0), rotation_matrix=rotation((0, 1, 0), -0.3),
                       pivot=(0, 0, 0))
        res = run_analysis(Assembly([fl, box]))
        kinds = {c.kind for c in res.contacts}
        assert kinds == {"vertex"}
        assert res.verdict == "unstable"  # it rocks back onto its face


def test_fixture_forces_do_not_depend_on_the_frame():
    parts = [floor()] + [box_part(f"B{k}", (10, 10, 10), (6 * k, 0, 10 * k)) for k in range(3)]
    R = rotation((1, 2, 3), 37)

    def turned(p):
        V = p.vertices @ R.T
        from fixturing.core.polyhedron import polyhedron_part

        faces = [[int(np.argmin(np.linalg.norm(p.vertices - v, axis=1))) for v in f.vertices3d()]
                 for f in p.planar_faces]
        return polyhedron_part(p.name, V, faces, fixed=p.fixed, mass=p.mass)

    totals = []
    for ps, gvec in ((parts, np.array([0, 0, -G])), ([turned(p) for p in parts], R @ np.array([0, 0, -G]))):
        asm = Assembly(ps, gravity=gvec)
        res = run_analysis(asm)
        cand = build_candidates(asm, res.contacts, res.tolerances.gap, RegionSettings())
        syn = synthesize(asm, res.contacts, cand, res.tolerances, SynthesisSettings(mode="gravity"))
        assert syn.ok, syn.message
        totals.append(syn.total_force)
    assert totals[0] == pytest.approx(totals[1], rel=1e-6)


def test_fewest_finds_a_fixel_needing_a_large_force():
    # A plank balanced far off its support; obstacles leave only a narrow
    # strip of its top by the pivot open, so the one fixel pushes with about
    # 80 / 0.735 = 109 times the plank's weight (moment balance by hand).
    plank = box_part("Plank", (200, 20, 10), (0, 0, 0), mass=1.0)
    support = box_part("Support", (20, 20, 100), (0, 0, -100), fixed=True)
    left = box_part("ObsL", (23, 30, 8), (-5, -5, 12), fixed=True)
    right = box_part("ObsR", (183, 30, 8), (22, -5, 12), fixed=True)
    asm = Assembly([support, left, right, plank])
    forbid = [f"Plank.{f.name}" for f in plank.planar_faces
              if f.normal[2] < -0.99 or abs(f.normal[0]) > 0.99]
    res = run_analysis(asm)
    cand = build_candidates(asm, res.contacts, res.tolerances.gap, RegionSettings(forbid=forbid))
    plain = synthesize(asm, res.contacts, cand, res.tolerances, SynthesisSettings(mode="gravity"))
    few = synthesize(asm, res.contacts, cand, res.tolerances,
                     SynthesisSettings(mode="gravity", fewest=True, time_limit=10))
    assert plain.ok and few.ok, (plain.message, few.message)
    assert max(f.force for f in plain.fixels) > 50 * G
    assert len(few.fixels) <= len(plain.fixels)
    assert few.total_force == pytest.approx(plain.total_force, rel=1e-3)


def test_fewest_falls_back_to_a_verified_fixture():
    # A toppling tower with a one-second MIP: whatever the MIP returns in
    # time, the answer shown is a verified fixture (the LP's if need be).
    parts = [floor()] + [box_part(f"B{k}", (10, 10, 10), (3.0 * k, 0, 10 * k)) for k in range(12)]
    asm = Assembly(parts)
    res = run_analysis(asm)
    assert res.verdict == "unstable"
    cand = build_candidates(asm, res.contacts, res.tolerances.gap, RegionSettings())
    syn = synthesize(asm, res.contacts, cand, res.tolerances,
                     SynthesisSettings(mode="gravity", fewest=True, time_limit=1.0))
    assert syn.ok, syn.message
    assert syn.fixels and syn.verification.ok
    assert len(syn.fixels) <= syn.lp_fixel_count


def _toppling_tower(n: int, seed: int = 20240613) -> list:
    """``n`` 20 x 20 x 10 boxes, each 15-35 % of its width further out than the
    one below, the lowest reaching 45 % past the floor's edge (the benchmark's
    toppling tower)."""
    rng = np.random.default_rng(seed)
    boxes, x = [], 0.0
    for k in range(n):
        x += (0.15 + 0.20 * rng.random()) * 20.0 if k else 0.0
        boxes.append(box_part(f"Box{k + 1}", (20, 20, 10), (x, (rng.random() - 0.5) * 2.0, 10.0 * k)))
    edge = boxes[0].vertices[:, 0].min() + 11.0
    lo_y = boxes[0].vertices[:, 1].min() - 90.0
    return [box_part("Floor", (200, 200, 10), (edge - 200, lo_y, -10), fixed=True)] + boxes


def test_immobilise_holds_every_unit_wrench_on_a_toppling_tower():
    # 50 boxes: the fixels kept from earlier load cases once cost nothing in
    # the later cases' LPs, so that fixels squeezing the stack formed loops
    # of forces free to grow; the simplex returned forces of 1e12 weights
    # that balanced a case only on HiGHS' copy of the matrix (tiny entries
    # dropped), and the final fixels then failed verification ("load case
    # MY+ is not held").  Now every unit wrench must be balanced by
    # compressive forces of a physical size on the contacts and fixels.
    from fixturing.core import fixel_lp, lp
    from fixturing.core.wrench import fixel_column_owner, fixture_wrench

    asm = Assembly(_toppling_tower(50))
    res = run_analysis(asm)
    assert res.verdict == "unstable"
    between = [c for c in res.contacts if c.b >= 0]
    cand = build_candidates(asm, between, res.tolerances.gap, RegionSettings())
    settings = SynthesisSettings(mode="immobilise")
    syn = synthesize(asm, between, cand, res.tolerances, settings)
    assert syn.ok, syn.message
    assert syn.verification.cases_held == syn.verification.cases_total == 12
    assert all(f.part > 0 for f in syn.fixels)  # never on the floor
    wm = fixture_wrench(asm, between, syn.fixels)
    owner = fixel_column_owner(wm, len(between))
    assert set(owner[owner >= 0]) == set(range(len(syn.fixels)))
    cases = fixel_lp.fixel_problem(asm, between, cand, res.tolerances, settings).cases
    assert len(cases) == 12
    for name, g in cases:
        # Unit force (or moment) on every box at once, rows scaled per box.
        out = lp.solve(np.ones(wm.n_columns), A_eq=wm.W, b_eq=-g)
        assert out.status == lp.OPTIMAL, name
        assert np.all(out.x >= -1e-9)
        assert np.linalg.norm(wm.W @ out.x + g) <= 1e-9 * np.linalg.norm(g), name
        assert out.x.max() < 1e4, name
    # Gravity: the fixels' forces with the contacts balance every box's weight.
    out = lp.solve(np.ones(wm.n_columns), A_eq=wm.W, b_eq=-wm.g)
    assert out.status == lp.OPTIMAL
    assert np.linalg.norm(wm.W @ out.x + wm.g) <= 1e-9 * np.linalg.norm(wm.g)
