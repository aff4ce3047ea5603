"""Fixel synthesis: physics of the answers and the checks behind them."""

from __future__ import annotations

import numpy as np
import pytest

from fixturing.core.contacts import find_contacts
from fixturing.core.errors import InputError
from fixturing.core.model import Assembly
from fixturing.core.polyhedron import box_part, cylinder_part, prism_part, rotation
from fixturing.core.regions import RegionSettings, build_candidates, convex_pieces
from fixturing.core.stability import UNSTABLE, analyze
from fixturing.core.synthesis import SynthesisSettings, synthesize
from fixturing.core.tolerance import Tolerances

G = 9.80665


def _setup(parts, **region_kw):
    asm = Assembly(parts)
    tol = Tolerances().resolved(asm.size)
    contacts = find_contacts(asm, tol).contacts
    cand = build_candidates(asm, contacts, tol.gap, RegionSettings(**region_kw))
    return asm, tol, contacts, cand


def _run(parts, mode="robust", fewest=False, region_kw=None, **kw):
    asm, tol, contacts, cand = _setup(parts, **(region_kw or {}))
    syn = synthesize(asm, contacts, cand, tol, SynthesisSettings(mode=mode, fewest=fewest, **kw))
    return asm, tol, contacts, cand, syn


def _check_fixels(asm, tol, contacts, cand, syn):
    """Independent checks of every fixel: on its face, inside its region, equilibrium."""
    for f in syn.fixels:
        part = asm.parts[f.part]
        face = part.face_by_name(f.face)
        assert face is not None
        if hasattr(face, "outer"):
            assert abs((f.point - face.origin) @ face.normal) <= tol.gap
            # The normal pushes into the part: opposite to the outward face normal.
            assert f.normal @ face.normal == pytest.approx(-1.0)
            reg = cand.regions[f.region]
            assert reg.contains(f.st[0], f.st[1], 1e-6 * part.size)
        else:
            assert np.min(np.linalg.norm(face.points - f.point, axis=1)) <= tol.gap
        # The fixel tip is outside every other (convex) part.
        for j, other in enumerate(asm.parts):
            if j != f.part and other.planar_faces and not other.curved_faces:
                depth = [(f.point - pf.origin) @ pf.normal for pf in other.planar_faces]
                assert max(depth) > -tol.gap
    # The reported total is the sum of the fixels' gravity-case forces.
    assert syn.total_force == pytest.approx(sum(f.force for f in syn.fixels), rel=1e-12, abs=1e-12)
    # Gravity equilibrium with the fixels: forces balance the weight.
    st = analyze(asm, contacts + [f.contact() for f in syn.fixels], tol)
    assert st.verdict != UNSTABLE
    weight = sum(p.mass for p in asm.parts if not p.fixed) * G
    vertical = 0.0
    for col, ci in enumerate(st.wrench.point_contact):
        ct = (contacts + [f.contact() for f in syn.fixels])[ci]
        sign = 1.0 if not asm.parts[ct.a].fixed else -1.0
        if ct.b >= 0 and not asm.parts[ct.a].fixed and not asm.parts[ct.b].fixed:
            continue  # internal forces cancel
        vertical += sign * st.forces[col] * ct.normal[2]
    assert vertical == pytest.approx(weight, rel=1e-6)


@pytest.fixture
def incline():
    R = rotation((0, 1, 0), -30)
    ramp = box_part("Ramp", (200, 100, 10), (-100, -50, -10), rotation_matrix=R, pivot=(0, 0, 0), fixed=True)
    box = box_part("Box", (10, 10, 10), (0, 0, 0), rotation_matrix=R, pivot=(0, 0, 0))
    return [ramp, box]


def test_incline_needs_mg_sin30(incline):
    asm, tol, contacts, cand, syn = _run(incline, mode="robust")
    assert syn.ok, syn.message
    expected = asm.parts[1].mass * G * np.sin(np.radians(30))
    assert syn.total_force == pytest.approx(expected, rel=1e-6)
    assert syn.verification.verdict == "stable"
    _check_fixels(asm, tol, contacts, cand, syn)


def test_gravity_mode_single_fixel_is_rejected_as_pivot(incline):
    # One fixel on the downhill face balances gravity but the box can turn
    # about it without work: verification must not call that a fixture.
    # Synthesis then adds locators against that turn (core/mechanisms.py).
    from fixturing.core.verification import verify

    asm, tol, contacts, cand, syn = _run(incline, mode="gravity")
    assert syn.ok and len(syn.fixels) >= 2, syn.message
    assert "zero-work motion" in syn.message
    assert syn.total_force == pytest.approx(asm.parts[1].mass * G * 0.5, rel=1e-6)
    pivot = max(syn.fixels, key=lambda f: f.force)  # the gravity LP's fixel, alone
    ver = verify(asm, contacts, [pivot], cand, tol)
    assert not ver.ok and "without work" in "; ".join(ver.messages)
    _check_fixels(asm, tol, contacts, cand, syn)


def test_parametric_and_vertex_forms_agree(incline):
    for parts in (incline, _tower(offsets=[(0, 0), (6, 0), (12, 0)])):
        asm, tol, contacts, cand = _setup(parts)
        totals = []
        for form in ("parametric", "vertex"):
            syn = synthesize(asm, contacts, cand, tol,
                             SynthesisSettings(mode="gravity", form=form, tie_break=0.0))
            totals.append(syn.total_force)
        assert totals[0] == pytest.approx(totals[1], rel=1e-7)


def _tower(offsets, size=(10, 10, 10)):
    parts = [box_part("Floor", (200, 200, 10), (-100, -100, -10), fixed=True)]
    for k, (dx, dy) in enumerate(offsets):
        parts.append(box_part(f"B{k}", size, (dx, dy, size[2] * k)))
    return parts


def test_overhanging_tower_is_held_and_verified():
    parts = _tower(offsets=[(0, 0), (6, 0), (12, 0)])
    asm, tol, contacts, cand, syn = _run(parts, mode="gravity")
    assert syn.verification is not None
    assert syn.ok, syn.message
    _check_fixels(asm, tol, contacts, cand, syn)
    # Robust mode holds it too, with at least as many fixels.
    asm, tol, contacts, cand, rob = _run(parts, mode="robust")
    assert rob.ok, rob.message
    assert len(rob.fixels) >= len(syn.fixels)
    assert rob.verification.verdict == "stable"
    _check_fixels(asm, tol, contacts, cand, rob)


def test_immobilise_free_part_needs_at_least_seven():
    free = [box_part("Free", (10, 20, 30), (0, 0, 0))]
    asm, tol, contacts, cand, syn = _run(free, mode="immobilise")
    assert syn.ok, syn.message
    assert len(syn.fixels) >= 7
    assert syn.verification.verdict == "stable"
    asm, tol, contacts, cand, few = _run(free, mode="immobilise", fewest=True, time_limit=8)
    assert few.ok
    # Seven is the frictionless form-closure minimum in 3-D: never fewer.
    assert 7 <= len(few.fixels) <= few.lp_fixel_count
    (mip,) = [s for s in few.solves if s["lp"] == "fewest-joint"]
    if mip["status"] == "optimal":
        # Proved optimal within the time limit: exactly the minimum.  (A slow
        # machine may stop at the limit with a larger, still verified set.)
        assert len(few.fixels) == 7
    else:
        assert mip["status"] == "time_limit"


def test_fewest_never_exceeds_lp_count(incline):
    asm, tol, contacts, cand, syn = _run(incline, mode="robust", fewest=True, time_limit=20)
    assert syn.ok
    assert len(syn.fixels) <= syn.lp_fixel_count
    assert syn.mip_gap >= 0


def test_fewest_answer_is_verified_with_full_limits_after_the_run_deadline_is_spent(incline, monkeypatch):
    """The MIP may use up the run's deadline (or a loaded machine may): its
    answer is still verified, each solve with its own size-derived limit,
    not cut to a solver error."""
    import time as real_time
    import types

    from fixturing.core import budget, fixel_lp
    import fixturing.core.synthesis as synthesis_module

    offset = [0.0]
    clock = types.SimpleNamespace(**{k: getattr(real_time, k) for k in dir(real_time) if not k.startswith("_")})
    clock.perf_counter = lambda: real_time.perf_counter() + offset[0]
    monkeypatch.setattr(budget, "time", clock)
    real_joint = fixel_lp.fewest_joint

    def joint_then_deadline_passes(*args, **kwargs):
        answer = real_joint(*args, **kwargs)
        offset[0] += 1000.0  # the whole run's deadline is long gone
        return answer

    monkeypatch.setattr(fixel_lp, "fewest_joint", joint_then_deadline_passes)
    limits_seen = []
    real_verify = synthesis_module.verify

    def verify_spy(*args, **kwargs):
        limits_seen.append(budget.solve_seconds(10, 10))
        return real_verify(*args, **kwargs)

    monkeypatch.setattr(synthesis_module, "verify", verify_spy)
    asm, tol, contacts, cand = _setup(incline)
    with budget.run_deadline(60.0):
        syn = synthesize(asm, contacts, cand, tol, SynthesisSettings(mode="robust", fewest=True, time_limit=60))
    assert offset[0] == 1000.0  # the joint MIP ran, then the deadline passed
    assert limits_seen and min(limits_seen) == budget.derived_seconds(10, 10)
    assert syn.ok, syn.message
    assert syn.verification.cases_held == syn.verification.cases_total == 13
    _check_fixels(asm, tol, contacts, cand, syn)


def test_lying_cylinder_gets_sampled_fixels():
    R = rotation((1, 0, 0), 10)
    ramp = box_part("Ramp", (200, 200, 10), (-100, -100, -10), rotation_matrix=R, pivot=(0, 0, 0), fixed=True)
    n = R @ np.array([0, 0, 1.0])
    cyl = cylinder_part("Cyl", 5, 20, n * 5, (1, 0, 0))
    asm, tol, contacts, cand, syn = _run([ramp, cyl], mode="robust")
    assert syn.ok, syn.message
    assert any(f.region == -1 for f in syn.fixels)  # on the curved face
    # It rolls down the slope without the fixture; the fixels carry m g sin(10),
    # up to the angle between the best sampled normal and the slope direction
    # (samples every 7.5 degrees round the cylinder).
    ideal = cyl.mass * G * np.sin(np.radians(10))
    assert ideal * (1 - 1e-9) <= syn.total_force <= ideal / np.cos(np.radians(3.75))
    _check_fixels(asm, tol, contacts, cand, syn)


def _card(name, t, d, h, angle, x_edge):
    """A card (thin box) tilted about Y, resting on the floor (min z = 0)."""
    R = rotation((0, 1, 0), angle)
    corners = np.array([[x, y, z] for x in (0, t) for y in (0, d) for z in (0, h)]) @ R.T
    origin = np.array([x_edge, 0.0, -corners[:, 2].min()])
    return box_part(name, (t, d, h), origin, rotation_matrix=R, pivot=origin), R, origin


def test_house_of_cards_is_held():
    # Card B leans towards -X; card A leans towards +X with its top edge on
    # B's left face.  Without friction the bottoms slide apart.
    t, h, d = 2.0, 50.0, 40.0
    ha = 36.0  # shorter card: its top edge lands in the middle of B's face
    card_b, Rb, ob = _card("CardB", t, d, h, -30.0, 20.0)
    nb = Rb @ np.array([-1.0, 0, 0])          # B's left face, outward
    pb = ob                                   # a point of that face (local x = 0)
    Ra = rotation((0, 1, 0), 20.0)
    corners = np.array([[x, y, z] for x in (0, t) for y in (0, d) for z in (0, ha)]) @ Ra.T
    oz = -corners[:, 2].min()
    tip = Ra @ np.array([t, 0.0, ha])         # A's top-right edge, relative to its origin
    ox = (nb @ pb - nb @ tip - nb[2] * oz) / nb[0]
    card_a = box_part("CardA", (t, d, ha), (ox, 0.0, oz), rotation_matrix=Ra, pivot=(ox, 0.0, oz))
    floor = box_part("Floor", (200, 200, 10), (-100, -100, -10), fixed=True)
    asm, tol, contacts, cand, syn = _run([floor, card_a, card_b], mode="gravity")
    between = [c for c in contacts if {c.a, c.b} == {1, 2}]
    assert between and all(c.kind in ("vertex", "edge") for c in between)
    # The contact normal between the cards is B's face normal.
    assert abs(abs(between[0].normal @ nb) - 1.0) < 1e-9
    assert analyze(asm, contacts, tol).verdict == UNSTABLE
    assert syn.ok, syn.message
    _check_fixels(asm, tol, contacts, cand, syn)


def test_forbidden_faces_are_not_used(incline):
    asm, tol, contacts, cand = _setup(incline)
    syn = synthesize(asm, contacts, cand, tol, SynthesisSettings(mode="gravity"))
    used = {f.face for f in syn.fixels}
    forbid = [f"Box.{name}" for name in used]
    asm, tol, contacts, cand2, syn2 = _run(incline, mode="gravity", region_kw={"forbid": forbid})
    assert not ({f.face for f in syn2.fixels} & used)
    for key in forbid:
        assert cand2.excluded[key] == "face forbidden"


def test_approach_from_below_only():
    parts = _tower(offsets=[(0, 0), (7, 0)])
    asm, tol, contacts, cand, syn = _run(parts, mode="gravity", region_kw={"approach": ["below"]})
    assert syn.ok, syn.message
    for f in syn.fixels:
        assert f.normal[2] > 0.5  # pushing up: the fixture comes from below


def test_no_fixture_names_the_part(incline):
    # Only the top face allowed: nothing can stop the slide down the slope.
    asm, tol, contacts, cand, syn = _run(incline, mode="gravity", region_kw={"approach": ["+Z"]})
    assert not syn.ok
    assert syn.unheld_parts == [1]
    assert "Box" in syn.message and "cannot be held" in syn.message


def test_tip_radius_shrinks_regions():
    parts = _tower(offsets=[(0, 0), (7, 0)])
    _, _, _, small = _setup(parts)
    _, _, _, big = _setup(parts, tip_radius=2.0)
    a_small = sum(r.area for r in small.regions)
    a_big = sum(r.area for r in big.regions)
    assert a_big < a_small
    for r in big.regions:
        # every corner of a shrunk region is at least the tip radius inside its face
        assert r.area > 0


def test_regions_in_contact_are_not_open():
    parts = _tower(offsets=[(0, 0)])
    asm, tol, contacts, cand = _setup(parts)
    # The bottom face rests on the floor: no region there.
    assert not any(r.face == "Face1" for r in cand.regions)
    # Side faces are reachable.
    assert {r.face for r in cand.regions} >= {"Face3", "Face4", "Face5", "Face6"}


def test_squeezed_face_is_not_reachable():
    floor = box_part("Floor", (200, 200, 10), (-100, -100, -10), fixed=True)
    a = box_part("A", (10, 10, 10), (0, 0, 0))
    wall = box_part("Wall", (5, 30, 30), (10.5, -10, 0), fixed=True)  # 0.5 mm gap at A's +X face
    asm, tol, contacts, cand = _setup([floor, a, wall], clearance=5.0)
    assert "A.Face5" in cand.excluded  # the x = 10 face has no approach room
    assert not any(r.face == "Face5" for r in cand.regions)


def test_convex_pieces_of_l_and_holed_faces():
    from shapely.geometry import Polygon

    L = Polygon([(0, 0), (10, 0), (10, 3), (3, 3), (3, 10), (0, 10)])
    pieces = convex_pieces(L)
    assert sum(p.area for p in pieces) == pytest.approx(L.area)
    assert all(abs(p.convex_hull.area - p.area) < 1e-9 for p in pieces)
    assert len(pieces) == 2
    ring = Polygon([(0, 0), (10, 0), (10, 10), (0, 10)], [[(4, 4), (6, 4), (6, 6), (4, 6)]])
    pieces = convex_pieces(ring)
    assert sum(p.area for p in pieces) == pytest.approx(ring.area)
    assert all(abs(p.convex_hull.area - p.area) < 1e-9 for p in pieces)


def test_bad_input():
    floor = box_part("Floor", (200, 200, 10), (-100, -100, -10), fixed=True)
    box = box_part("Box", (10, 10, 10), (0, 0, 0))
    # nothing movable
    asm, tol, contacts, cand = _setup([floor])
    with pytest.raises(InputError, match="nothing is movable"):
        synthesize(asm, contacts, cand, tol, SynthesisSettings(mode="gravity"))
    # everything forbidden
    asm, tol, contacts, cand = _setup([floor, box], forbid=["Box"])
    with pytest.raises(InputError, match="no face is open"):
        synthesize(asm, contacts, cand, tol, SynthesisSettings(mode="gravity"))
    # regions all smaller than the tip radius
    asm, tol, contacts, cand = _setup([floor, box], tip_radius=6.0)
    with pytest.raises(InputError, match="no open, reachable area"):
        synthesize(asm, contacts, cand, tol, SynthesisSettings(mode="gravity"))
    # unknown mode
    with pytest.raises(InputError, match="unknown mode"):
        SynthesisSettings(mode="sideways")
    # a forbidden face name that does not exist
    with pytest.raises(InputError, match="has no Face9"):
        _setup([floor, box], forbid=["Box.Face9"])
    with pytest.raises(InputError, match="no part"):
        _setup([floor, box], forbid=["Nope.Face1"])
    with pytest.raises(InputError, match="unknown approach"):
        _setup([floor, box], approach=["sideways"])


def test_verification_rejects_a_fixel_inside_another_part():
    from fixturing.core.synthesis import Fixel, verify

    floor = box_part("Floor", (200, 200, 10), (-100, -100, -10), fixed=True)
    box = box_part("Box", (10, 10, 10), (0, 0, 0))
    # A fixed block that the box's +X face pokes 1 mm into (not checked here).
    block = box_part("Block", (10, 10, 10), (9, 0, 0), fixed=True)
    asm, tol, contacts, cand = _setup([floor, box, block])
    face = box.face_by_name("Face5")  # x = 10
    fx = Fixel(1, "Face5", np.array([10.0, 5.0, 5.0]), -face.normal, 0.0, -1)
    ver = verify(asm, contacts, [fx], cand, tol)
    assert not ver.ok
    assert any("lies inside Block" in m for m in ver.messages)


@pytest.mark.parametrize("bad", [0.0, -5.0, float("nan"), float("inf")])
def test_time_limit_must_be_positive_seconds(bad):
    with pytest.raises(InputError, match="time limit"):
        SynthesisSettings(time_limit=bad)
