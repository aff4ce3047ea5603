"""The large-model path of the friction analysis, against the direct LPs.

From :data:`fixturing.core.stability.QP_MAX_POINTS` cone columns on, the
friction analysis starts from the frictionless forces (spread over each
point's cone edges: an equilibrium that uses no friction) and proves parts
still from the loaded edges (:func:`fixturing.core.frictional.locked_parts`)
instead of solving the zero-work LPs.  These tests check that the verdicts,
the smallest coefficient and the moving parts are those of the direct path.
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp

from fixturing.core import stability
from fixturing.core.friction import FrictionSettings
from fixturing.core.frictional import even_forces, locked_parts, spread_forces, zero_work_with_forces
from fixturing.core.model import Assembly
from fixturing.core.pipeline import run_analysis
from fixturing.core.polyhedron import box_part
from fixturing.core.stability import equilibrium_forces, zero_work_parts
from fixturing.core.tolerance import Tolerances
from fixturing.core.wrench import build_friction_wrench, build_wrench

G = 9.80665


def tower(n: int, shift: float = 0.0, friction_top: float | None = None) -> list:
    """A floor and ``n`` 20 x 20 x 10 boxes, each shifted by ``shift`` along x."""
    parts = [box_part("Floor", (200, 200, 10), (-100, -100, -10), fixed=True)]
    for i in range(n):
        parts.append(box_part(f"B{i}", (20, 20, 10), (-10 + shift * i, -10, 10 * i)))
    if friction_top is not None:
        parts[-1].friction = friction_top
    return parts


def analyse(parts, mu: float, direct: bool, monkeypatch):
    monkeypatch.setattr(stability, "QP_MAX_POINTS", 10 ** 9 if direct else 0)
    asm = Assembly(parts, friction=FrictionSettings(mu=mu))
    return run_analysis(asm, require_fixed=True)


@pytest.mark.parametrize("shift, verdict", [(0.0, "stable"), (3.0, "stable"), (12.0, "unstable")])
def test_large_path_gives_the_direct_verdict_and_min_mu(shift, verdict, monkeypatch):
    """A straight tower, a leaning one that stands, and one whose top boxes pass their
    support's edge (a 12 mm step on a 20 mm box: the upper half's centre of mass
    overhangs) give the same verdict and smallest coefficient both ways."""
    parts = tower(6, shift)
    big = analyse(parts, 0.5, direct=False, monkeypatch=monkeypatch)
    small = analyse(parts, 0.5, direct=True, monkeypatch=monkeypatch)
    assert big.verdict == small.verdict == verdict
    assert big.stability.friction.min_mu_to_hold == small.stability.friction.min_mu_to_hold
    if verdict == "stable":
        fr = big.stability.friction
        # The spread forces carry the weight with no tangential part at all.
        assert np.all(fr.tangential == 0.0) and np.all(fr.utilisation == 0.0)
        weight = sum(p.mass for p in parts if not p.fixed) * G
        floor_force = sum(f.sum(0) for ct, f in zip(big.contacts, big.contact_force_vectors())
                          if parts[ct.b].fixed or parts[ct.a].fixed)
        assert floor_force[2] == pytest.approx(weight, rel=1e-6)
        # No zero-work LP was needed: every box is locked to the floor.
        assert "zero-work" not in [s["lp"] for s in big.stability.solves]


def test_spread_forces_are_an_equilibrium_inside_the_cones():
    parts = tower(4, 2.0)
    asm = Assembly(parts, friction=FrictionSettings(mu=0.4))
    contacts = run_analysis(Assembly(parts), require_fixed=True).contacts
    plain, wm = build_wrench(asm, contacts), build_friction_wrench(asm, contacts)
    c0, _ = equilibrium_forces(plain, Tolerances(), [])
    c = spread_forces(wm, c0)
    assert np.all(c >= 0)
    assert np.linalg.norm(wm.W @ c + wm.g) <= 1e-12 * np.linalg.norm(wm.g)


def test_locked_parts_and_restricted_zero_work_match_the_full_lp():
    """Box B0 on the floor with friction is locked; B1 on it has Friction = 0 and slides
    freely: the restricted LP finds the same moving part as the LP over every part."""
    parts = tower(2, friction_top=0.0)
    asm = Assembly(parts, friction=FrictionSettings(mu=0.5))
    tol = Tolerances()
    contacts = run_analysis(Assembly(parts), require_fixed=True).contacts
    wm = build_friction_wrench(asm, contacts)
    # The frictionless forces spread over each contact's points, as the large-model path
    # does: an LP vertex (SciPy's backend has no QP) may load only two of B0's points.
    c0 = equilibrium_forces(build_wrench(asm, contacts), tol, [])[0]
    c = spread_forces(wm, even_forces(contacts, c0))
    assert locked_parts(contacts, wm, c, tol) == {1}
    solves: list = []
    assert zero_work_with_forces(asm, contacts, wm, c, tol, solves) == zero_work_parts(wm, tol, []) == [2]
    assert all(s["variables"] == 6 for s in solves)  # only B1's velocity is unknown


def test_two_loaded_points_do_not_lock_a_contact():
    """Loaded edges at two points leave the turn about the line through them: rank 5."""
    parts = tower(1)
    asm = Assembly(parts, friction=FrictionSettings(mu=0.5))
    tol = Tolerances()
    contacts = run_analysis(Assembly(parts), require_fixed=True).contacts
    wm = build_friction_wrench(asm, contacts)
    c = np.zeros(wm.n_columns)
    assert locked_parts(contacts, wm, c + 1.0, tol) == {1}
    two = np.isin(wm.column_point, [0, 1])
    c[two] = 1.0
    assert locked_parts(contacts, wm, c, tol) == set()
    # A third point off that line locks it again.
    c[wm.column_point == 2] = 1.0
    assert locked_parts(contacts, wm, c, tol) == {1}


def test_interior_forces_load_every_point_some_equilibrium_loads(monkeypatch):
    """A brick bridging two bricks (running bond): every corner of both bearing
    patches carries load in some equilibrium, and the interior-point forces load
    them all, so all three bricks are proven still."""
    from fixturing.core import lp
    from fixturing.core.frictional import interior_forces

    if lp.resolve_backend(None) != "highspy":
        pytest.skip("the interior-point forces need highspy")
    monkeypatch.setattr(stability, "QP_MAX_POINTS", 0)
    parts = [box_part("Floor", (200, 200, 10), (-100, -100, -10), fixed=True),
             box_part("L", (20, 10, 5), (-20, 0, 0)), box_part("R", (20, 10, 5), (0, 0, 0)),
             box_part("Top", (20, 10, 5), (-10, 0, 5))]
    asm = Assembly(parts, friction=FrictionSettings(mu=0.5))
    tol = Tolerances()
    contacts = run_analysis(Assembly(parts), require_fixed=True).contacts
    plain, wm = build_wrench(asm, contacts), build_friction_wrench(asm, contacts)
    c = interior_forces(plain, tol, [])
    assert c is not None and np.linalg.norm(plain.W @ c + plain.g) <= 1e-6 * np.linalg.norm(plain.g)
    top = asm.index("Top")
    bearing = [k for k, ct in enumerate(contacts) if top in (ct.a, ct.b) and abs(ct.normal[2]) > 0.9]
    assert len(bearing) == 2
    pts = np.isin(plain.point_contact, bearing)
    assert np.all(c[pts] > 1e-6 * c.max())
    assert locked_parts(contacts, wm, spread_forces(wm, c), tol) == {1, 2, 3}


def test_fixel_lp_on_many_cone_columns_gives_a_verified_fixture_whose_forces_balance_weight(monkeypatch):
    """A toppling tower (every box 12 mm further out on a 20 mm box: the stacks above
    overhang their support) with mu = 0.5 between the parts, fixtured in gravity mode
    with the fixel LP on the cone columns solved as for large models (interior point,
    then crossover to a vertex).  The fixture is verified, and the fixel forces
    (along their normals) with the cone forces at the floor carry the whole weight."""
    from fixturing.core.contacts import find_contacts
    from fixturing.core.regions import RegionSettings, build_candidates
    from fixturing.core.stability import analyze
    from fixturing.core.synthesis import SynthesisSettings, synthesize

    monkeypatch.setattr(stability, "QP_MAX_POINTS", 0)
    parts = tower(6, 12.0)
    asm = Assembly(parts, friction=FrictionSettings(mu=0.5))
    tol = Tolerances().resolved(asm.size)
    contacts = find_contacts(asm, tol).contacts
    assert analyze(asm, contacts, tol).verdict == "unstable"
    cand = build_candidates(asm, contacts, tol.gap, RegionSettings())
    syn = synthesize(asm, contacts, cand, tol, SynthesisSettings(mode="gravity"))
    assert syn.ok, syn.message
    from fixturing.core import lp

    # The interior-point path needs highspy; SciPy's backend keeps the simplex.
    ipm = "interior point, crossover, split tie-break" if lp.resolve_backend(None) == "highspy" else None
    assert [s.get("method") for s in syn.solves if s["lp"] == "gravity"] == [ipm]
    assert syn.fixels and all(f.force > 0 for f in syn.fixels)
    for f in syn.fixels:
        face = parts[f.part].face_by_name(f.face)
        assert abs((f.point - face.origin) @ face.normal) <= tol.gap
    st = analyze(asm, contacts + [f.contact() for f in syn.fixels], tol, min_mu=False)
    assert st.verdict == "stable"
    fr = st.friction
    assert np.all(fr.utilisation <= 1 + 1e-9)
    # External support of the movable boxes: floor cones and fixels.
    support = np.zeros(3)
    start = 0
    for ct in contacts + [f.contact() for f in syn.fixels]:
        f = fr.point_force[start:start + len(ct.points)].sum(axis=0)
        start += len(ct.points)
        if ct.b < 0 or parts[ct.b].fixed:
            support += f
        elif parts[ct.a].fixed:
            support -= f
    weight = sum(p.mass for p in parts if not p.fixed) * G
    assert support == pytest.approx([0.0, 0.0, weight], abs=1e-6 * weight)
    # The same LP by the simplex: the same fixture quality (both optimal, both verified).
    monkeypatch.setattr(stability, "QP_MAX_POINTS", 10 ** 9)
    direct = synthesize(asm, contacts, cand, tol, SynthesisSettings(mode="gravity"))
    assert direct.ok
    assert "method" not in [k for s in direct.solves for k in s]


def test_centred_forces_load_every_cone_edge_and_lock_the_box(monkeypatch):
    """A box resting on a floor with mu = 0.5: every edge of every corner cone carries
    load in some equilibrium (an edge and the opposite edge of the same cone share a
    corner's W / 4), so the centred equilibrium loads all of them, balances the weight,
    stays within its bound, and proves the box still."""
    from fixturing.core import lp
    from fixturing.core.contacts import find_contacts
    from fixturing.core.frictional import CENTRED_BOUND, centred_forces

    if lp.resolve_backend(None) != "highspy":
        pytest.skip("the centred forces need highspy's interior-point method")
    monkeypatch.setattr(stability, "QP_MAX_POINTS", 0)
    parts = tower(1)
    asm = Assembly(parts, friction=FrictionSettings(mu=0.5))
    tol = Tolerances().resolved(asm.size)
    contacts = find_contacts(asm, tol).contacts
    wm = build_friction_wrench(asm, contacts)
    c, _ = equilibrium_forces(wm, tol, [], interior=True)
    solves: list = []
    x = centred_forces(wm, c, tol, solves)
    assert x is not None and solves[-1]["lp"] == "force-centred"
    assert np.linalg.norm(wm.W @ x + wm.g) <= 1e-7 * np.linalg.norm(wm.g)
    assert x.max() <= CENTRED_BOUND * c.max() * (1 + 1e-9)
    assert x.min() > 1e-3 * x.max()
    assert locked_parts(contacts, wm, x, tol) == {1}
    # Vertical balance: the edges' forces carry the box's weight.
    from fixturing.core.frictional import point_forces
    assert point_forces(wm, x).sum(axis=0)[2] == pytest.approx(parts[1].mass * G, rel=1e-6)


def _toppling_tower_problem():
    """The toppling 6-box tower with mu = 0.5: parts, assembly, tolerances, contacts, candidates."""
    from fixturing.core.contacts import find_contacts
    from fixturing.core.regions import RegionSettings, build_candidates

    parts = tower(6, 12.0)
    asm = Assembly(parts, friction=FrictionSettings(mu=0.5))
    tol = Tolerances().resolved(asm.size)
    contacts = find_contacts(asm, tol).contacts
    return parts, asm, tol, contacts, build_candidates(asm, contacts, tol.gap, RegionSettings())


def _tower_fixel_lp():
    """The gravity-case fixel LP of a toppling 6-box tower with mu = 0.5."""
    from fixturing.core import fixel_lp
    from fixturing.core.synthesis import SynthesisSettings

    parts, asm, tol, contacts, cand = _toppling_tower_problem()
    settings = SynthesisSettings(mode="gravity")
    problem = fixel_lp.fixel_problem(asm, contacts, cand, tol, settings, None)
    prob = fixel_lp._Problem(asm, contacts, cand, [])
    return problem.gravity, fixel_lp._case_problem(prob, problem.gravity, settings, False)


def test_split_tie_break_lp_has_the_optimum_of_the_fixel_lp(monkeypatch):
    """The fixel LP of a toppling 6-box tower with mu = 0.5, solved with the tie-break
    split (``ds = p - m``, no ``|ds| <= u`` rows) by interior point and crossover: its
    answer, mapped back, satisfies every row and bound of the LP as built (equilibrium
    of every box, each fixel inside its region, ``u = |ds|``), and its objective equals
    the simplex optimum of that LP to 1e-7."""
    from fixturing.core import fixel_lp, lp

    if lp.resolve_backend(None) != "highspy":
        pytest.skip("the interior-point path needs highspy")
    g, (c, A_eq, A_ub, b_ub, lo, hi, _, base, nr, sbase, ns) = _tower_fixel_lp()
    direct = lp.solve(c, A_eq=A_eq, b_eq=-g, A_ub=A_ub, b_ub=b_ub, lb=lo, ub=hi)
    split = fixel_lp._solve_split(c, A_eq, g, A_ub, b_ub, base, nr, None)
    assert direct.ok and split.ok
    assert split.size["split_rows"] == A_eq.shape[0] + A_ub.shape[0] - 4 * nr
    x = split.x
    assert len(x) == len(c)
    scale = max(float(np.abs(g).max()), 1.0)
    assert np.abs(A_eq @ x + g).max() <= 1e-7 * scale
    assert np.all(A_ub @ x <= 1e-7 * scale)
    assert np.all(x >= lo - 1e-9) and np.all(x <= hi)
    assert c @ x == pytest.approx(c @ direct.x, rel=1e-7)
    assert x[base:base + nr].sum() > 0


def test_split_fixel_lp_gets_the_unsplit_lps_derived_time_limit(monkeypatch):
    """The split LP's size differs from the LP as built (at 300 boxes it has fewer
    non-zeros: a derived limit of 131 s instead of 170 s), so its own derived limit
    could be shorter than the simplex path's: it is given the unsplit LP's.  A limit
    the user sets (--time-limit) still decides."""
    from fixturing.core import budget, fixel_lp, lp

    if lp.resolve_backend(None) != "highspy":
        pytest.skip("the interior-point path needs highspy")
    g, (c, A_eq, A_ub, b_ub, lo, hi, _, base, nr, sbase, ns) = _tower_fixel_lp()
    seen = []
    real = lp.solve

    def spy(cost, **kw):
        res = real(cost, **kw)
        nnz = kw["A_eq"].nnz + kw["A_ub"].nnz
        seen.append((budget.derived_seconds(len(cost), nnz), res.size["time_limit"]))
        return res

    monkeypatch.setattr(fixel_lp.lp, "solve", spy)
    unsplit = budget.derived_seconds(len(c), A_eq.nnz + A_ub.nnz)
    assert fixel_lp._solve_split(c, A_eq, g, A_ub, b_ub, base, nr, None).ok
    (own, used), = seen
    assert own != pytest.approx(unsplit, rel=1e-9)  # the split LP's size differs ...
    assert used == pytest.approx(unsplit, rel=1e-9)  # ... it gets the unsplit LP's limit
    seen.clear()
    with budget.use_limits(7.0):
        fixel_lp._solve_split(c, A_eq, g, A_ub, b_ub, base, nr, None)
    assert seen[0][1] == pytest.approx(7.0)


def test_clean_fall_down_motion_on_many_cone_columns_is_the_least_l1_motion(monkeypatch):
    """The toppling 6-box tower with mu = 0.5 on the large-model path: the cleaned
    fall-down motion (HiGHS' interior-point method, without crossover) is admissible
    (every cone edge stays or opens, ``W^T q >= 0``), lowers the weight at no less than
    ``motion_keep_lp`` of the best rate, and its L1 norm is the simplex optimum of the
    same least-L1 LP."""
    from fixturing.core import lp
    from fixturing.core.stability import _motion_lp, fall_down_motion

    monkeypatch.setattr(stability, "QP_MAX_POINTS", 0)
    parts = tower(6, 12.0)
    asm = Assembly(parts, friction=FrictionSettings(mu=0.5))
    tol = Tolerances()
    contacts = run_analysis(Assembly(parts), require_fixed=True).contacts
    wm = build_friction_wrench(asm, contacts)
    solves: list = []
    motion, rate = fall_down_motion(wm, tol, solves)
    assert motion
    clean = [s for s in solves if s["lp"] == "velocity-clean"]
    assert len(clean) == 1 and clean[0]["status"] == lp.OPTIMAL
    if lp.resolve_backend(None) == "highspy":
        assert clean[0]["method"] == "interior point"
    # Rebuild q (scaled rows) from the motion and check it against the LP's rows.
    q = np.zeros(len(wm.g))
    for m in motion:
        r0 = wm.row_of_part[m.part]
        q[r0:r0 + 3], q[r0 + 3:r0 + 6] = m.v, m.w * wm.length_scale
    q /= wm.row_scale
    q *= rate / float(-wm.g @ q)  # the motion's own scale: rate = -g.q
    assert np.all(wm.W.T @ q >= -1e-7 * np.abs(q).max())
    # Least L1 among motions keeping motion_keep_lp of the best rate (the first pass's).
    nq = len(wm.g)
    best = -float(lp.solve(*_motion_lp(wm, 1.0, 0.0)[:1], A_ub=_motion_lp(wm, 1.0, 0.0)[1],
                           b_ub=np.zeros(wm.W.shape[1]), lb=np.zeros(2 * nq),
                           ub=np.ones(2 * nq)).objective)
    assert -rate >= tol.motion_keep_lp * best * (1 - 1e-6) and best > 0
    row = sp.csr_matrix(np.concatenate([-wm.g, wm.g])[None, :])
    c2, A2, b2, lo, hi = _motion_lp(wm, 0.0, 1.0, (row, np.array([-tol.motion_keep_lp * best])))
    ref = lp.solve(c2, A_ub=A2, b_ub=b2, lb=lo, ub=hi)
    assert ref.ok and np.abs(q).sum() <= ref.objective * (1 + 1e-6) + 1e-9


def test_verification_with_friction_counts_gravity_held_only_with_an_equilibrium():
    """Verification with friction takes the gravity case as held from the stability
    check's own equilibrium (no second LP): the toppling 6-box tower with mu = 0.5 holds
    1 of 1 cases with its gravity fixture, whose forces balance the weight, and 0 of 1
    without fixels (no equilibrium: the case is solved and fails)."""
    from fixturing.core.synthesis import SynthesisSettings, synthesize
    from fixturing.core.verification import verify

    parts, asm, tol, contacts, cand = _toppling_tower_problem()
    syn = synthesize(asm, contacts, cand, tol, SynthesisSettings(mode="gravity"))
    assert syn.ok, syn.message
    g = build_friction_wrench(asm, contacts).g
    ver = verify(asm, contacts, syn.fixels, cand, tol, [("gravity", g)])
    assert ver.ok and (ver.cases_held, ver.cases_total) == (1, 1)
    assert ver.residual <= tol.lp_feasibility
    bare = verify(asm, contacts, [], cand, tol, [("gravity", g)])
    assert not bare.ok and (bare.cases_held, bare.cases_total) == (0, 1)
    assert "load case gravity is not held" in bare.messages


def test_fixel_lp_stopped_at_its_limit_names_no_unheld_parts(monkeypatch):
    """A fixel LP that stops at its time limit proved nothing about which parts cannot
    be held: no per-part search runs (one LP per part, as long again on a large model),
    no part is named, and the message gives the status."""
    from fixturing.core import budget, fixel_lp
    from fixturing.core.synthesis import SynthesisSettings, synthesize

    _, asm, tol, contacts, cand = _toppling_tower_problem()
    calls = []
    real = fixel_lp.unheld_parts
    monkeypatch.setattr(fixel_lp, "unheld_parts", lambda *a, **k: calls.append(1) or real(*a, **k))
    with budget.use_limits(1e-9):
        syn = synthesize(asm, contacts, cand, tol, SynthesisSettings(mode="gravity"))
    assert not syn.ok and syn.unheld_parts == [] and not calls
    assert "time_limit" in syn.message
    # With time the same LP finds a fixture (test_synthesis checks that an
    # infeasible case still names its parts).
    syn = synthesize(asm, contacts, cand, tol, SynthesisSettings(mode="gravity"))
    assert syn.ok and syn.fixels


def test_cone_fixel_lp_at_its_limit_falls_back_to_the_frictionless_fixels(monkeypatch):
    """Frictionless fixels and a cone fixel LP that stops at its limit (forced here on the
    6-box toppling tower, mu = 0.5): the frictionless fixel LP's fixels are used (every
    cone contains its normal, so they hold with friction too).  The fixture is verified
    with the cones (that checks each fixel lies on its face), every fixel carries load, and the floor's
    cone forces plus the fixel forces carry the whole weight."""
    from fixturing.core import budget, fixel_lp, lp
    from fixturing.core.synthesis import SynthesisSettings, synthesize

    if lp.resolve_backend(None) != "highspy":
        pytest.skip("the interior-point path needs highspy")
    monkeypatch.setattr(stability, "QP_MAX_POINTS", 0)
    real = fixel_lp._solve_split

    def stopped(*a, **k):
        with budget.use_limits(1e-9):
            return real(*a, **k)

    monkeypatch.setattr(fixel_lp, "_solve_split", stopped)
    parts, asm, tol, contacts, cand = _toppling_tower_problem()
    syn = synthesize(asm, contacts, cand, tol, SynthesisSettings(mode="gravity"))
    names = [s["lp"] for s in syn.solves]
    assert "gravity" in names and "gravity-frictionless" in names
    first = syn.solves[names.index("gravity")]
    assert first["status"] in lp.LIMITS
    assert syn.ok and syn.verification.ok and syn.fixels
    weight = sum(p.mass for p in parts if not p.fixed) * G
    for f in syn.fixels:
        assert f.force > 0 and parts[f.part].face_by_name(f.face) is not None
    check = run_analysis(Assembly(parts, friction=FrictionSettings(mu=0.5)),
                         extra_contacts=[f.contact() for f in syn.fixels], require_fixed=True)
    assert check.verdict == "stable"
    floor = sum(fv.sum(0) for ct, fv in zip(check.contacts, check.contact_force_vectors())
                if ct.b >= 0 and (parts[ct.b].fixed or parts[ct.a].fixed))
    fix = sum(fv.sum(0) for ct, fv in zip(check.contacts, check.contact_force_vectors()) if ct.b < 0)
    assert (floor + fix)[2] == pytest.approx(weight, rel=1e-6)
    assert abs((floor + fix)[0]) <= 1e-6 * weight and abs((floor + fix)[1]) <= 1e-6 * weight


def test_frictionless_fallback_without_an_answer_leaves_the_cone_lps_stop_as_the_failure(monkeypatch):
    """The frictionless fixel LP is a restriction of the friction model: when it has no
    answer, that proves nothing.  A box on a 30 degree incline with mu = 0.5 slides
    (tan 30 > 0.5); a fixel on its top face, pressing it onto the incline, lets
    friction hold it, which no frictionless fixel there can.  With the cone LP
    forced to stop at its limit, the result is that stop (no "no fixture exists", no
    part named as unholdable), and with time the cone LP finds the fixture."""
    from fixturing.core import budget, fixel_lp, lp
    from fixturing.core.contacts import find_contacts
    from fixturing.core.polyhedron import rotation
    from fixturing.core.regions import RegionSettings, build_candidates
    from fixturing.core.synthesis import SynthesisSettings, synthesize

    if lp.resolve_backend(None) != "highspy":
        pytest.skip("the interior-point path needs highspy")
    R = rotation((0, 1, 0), -30)
    ramp = box_part("Ramp", (200, 100, 10), (-100, -50, -10), rotation_matrix=R, pivot=(0, 0, 0), fixed=True)
    box = box_part("Box", (10, 10, 10), (0, 0, 0), rotation_matrix=R, pivot=(0, 0, 0))
    up = R @ np.array([0.0, 0.0, 1.0])
    top = max(box.planar_faces, key=lambda f: float(f.normal @ up))
    forbid = [f"Box.{f.name}" for f in box.planar_faces if f is not top]
    asm = Assembly([ramp, box], friction=FrictionSettings(mu=0.5))
    tol = Tolerances().resolved(asm.size)
    contacts = find_contacts(asm, tol).contacts
    cand = build_candidates(asm, contacts, tol.gap, RegionSettings(forbid=forbid))
    assert {cand.regions[r].face for r in range(len(cand.regions))} == {top.name}
    monkeypatch.setattr(stability, "QP_MAX_POINTS", 0)
    held = synthesize(asm, contacts, cand, tol, SynthesisSettings(mode="gravity"))
    assert held.ok and held.verification.ok and held.fixels
    assert all(f.face == top.name for f in held.fixels)
    real = fixel_lp._solve_split

    def stopped(*a, **k):
        with budget.use_limits(1e-9):
            return real(*a, **k)

    monkeypatch.setattr(fixel_lp, "_solve_split", stopped)
    calls = []
    real_unheld = fixel_lp.unheld_parts
    monkeypatch.setattr(fixel_lp, "unheld_parts", lambda *a, **k: calls.append(1) or real_unheld(*a, **k))
    syn = synthesize(asm, contacts, cand, tol, SynthesisSettings(mode="gravity"))
    names = [s["lp"] for s in syn.solves]
    assert "gravity-frictionless" in names
    assert syn.solves[names.index("gravity-frictionless")]["status"] in lp.NO_FEASIBLE_POINT_IF_BOUNDED
    assert not syn.ok and syn.unheld_parts == [] and not calls
    assert "no fixture exists" not in syn.message and "time_limit" in syn.message
