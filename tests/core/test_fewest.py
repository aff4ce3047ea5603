"""Fewest fixels: the rounding heuristic, the per-region bounds, the cuts, the MIP start."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from fixturing.core import budget, fewest, fixel_lp, lp
from fixturing.core.model import Assembly
from fixturing.core.pipeline import run_analysis
from fixturing.core.polyhedron import box_part
from fixturing.core.regions import RegionSettings, build_candidates
from fixturing.core.synthesis import SynthesisSettings, synthesize
from fixturing.core.verification import verify

G = 9.80665


def _floor(size=400.0):
    return box_part("Floor", (size, size, 10), (-size / 2, -size / 2, -10), fixed=True)


def _tower(n: int, step: float = 3.0):
    """Boxes of 10 mm, each ``step`` mm further along +x: from about three boxes up it falls."""
    return Assembly([_floor()] + [box_part(f"B{k}", (10, 10, 10), (step * k, 0, 10 * k), mass=1.0)
                                  for k in range(n)])


def _problem(asm, settings):
    res = run_analysis(asm)
    between = [c for c in res.contacts if c.b >= 0]
    cand = build_candidates(asm, between, res.tolerances.gap, RegionSettings())
    problem = fixel_lp.fixel_problem(asm, between, cand, res.tolerances, settings)
    return res, between, cand, problem


def _synthesised(asm, settings):
    """Analysis, candidate regions and synthesis of ``asm`` (its part-part contacts only)."""
    res = run_analysis(asm)
    between = [c for c in res.contacts if c.b >= 0]
    cand = build_candidates(asm, between, res.tolerances.gap, RegionSettings())
    return res, cand, synthesize(asm, between, cand, res.tolerances, settings)


def _model(problem, settings):
    (_, g), = problem.cases
    prob = fixel_lp._Problem(problem.assembly, problem.contacts, problem.candidates, [], 0.0)
    c, A_eq, A_ub, b_ub, lo, hi, _, base, nr, sbase, ns = fixel_lp._case_problem(prob, g, settings, False)
    start = lp.solve(c, A_eq=A_eq, b_eq=-g, A_ub=A_ub, b_ub=b_ub, lb=lo, ub=hi)
    assert start.ok
    model = fewest.unit_model(prob, c, A_eq, A_ub, b_ub, lo, hi, g, base, nr, sbase, ns)
    return prob, model, start, (base, nr, sbase, ns)


def test_heuristic_answer_is_verified_and_needs_fewer_fixels_than_the_lp():
    asm = _tower(16)
    settings = SynthesisSettings(mode="gravity", fewest=True)
    res, between, cand, problem = _problem(asm, settings)
    assert res.verdict == "unstable"
    prob, model, start, (base, nr, sbase, ns) = _model(problem, settings)
    thr = problem.tol.fixel_force
    heur = fewest.heuristic(model, start.x, thr, None, None,
                            check=lambda x: fixel_lp._no_mechanism(problem, prob, x, base, nr, sbase, ns))
    lp_units = model.support(start.x, thr)
    assert 0 < len(heur.units) < len(lp_units)
    # The heuristic's solution is an equilibrium with forces only in its units.
    (_, g), = problem.cases
    assert np.abs(model.A_eq @ heur.x + g).max() < 1e-8
    assert np.all(heur.x >= model.lo - 1e-12)
    closed = np.setdiff1d(np.arange(model.n_units), heur.units)
    assert np.all(model.unit_forces(heur.x)[closed] <= 1e-12)
    # ... and, independently verified, a fixture.
    fixels = fixel_lp._merge_new(fixel_lp._extract(prob, heur.x, base, nr, sbase, ns, thr), [],
                                 problem.tol)
    fixels = fixel_lp.gravity_forces(problem, fixels, [])
    ver = verify(asm, between, fixels, cand, problem.tol, problem.cases)
    assert ver.ok, ver.messages
    assert len(fixels) == len(heur.units)
    assert all(f.force > 0 for f in fixels)


def test_restricted_lp_equals_full_lp_on_its_support():
    asm = _tower(6)
    settings = SynthesisSettings(mode="gravity", fewest=True)
    _, _, _, problem = _problem(asm, settings)
    prob, model, start, _ = _model(problem, settings)
    units = model.support(start.x, problem.tol.fixel_force)
    sub = model.restricted(units, None, None)
    assert sub.ok
    assert sub.objective == pytest.approx(start.objective, rel=1e-6)
    # Closing one more unit than the support can only cost more, or fail.
    fewer = model.restricted(units[1:], None, None)
    assert (not fewer.ok) or fewer.objective >= start.objective - 1e-9


def test_a_part_toppling_alone_needs_its_own_fixel_a_sandwiched_one_does_not():
    # B0 overhangs its support by 70 % of its width: it falls on its own.
    # C1 overhangs as far, but C2 (x 104..114) rests on it also left of the
    # support's edge (x 110) and, held rigidly, can press it down there: C1
    # is not needy.  C2's centre (x 109) lies over C1: it stands.
    sup = box_part("Sup", (10, 10, 10), (0, 0, 0), fixed=True)
    b0 = box_part("B0", (10, 10, 10), (7, 0, 10), mass=1.0)
    sup2 = box_part("Sup2", (10, 10, 10), (100, 0, 0), fixed=True)
    c1 = box_part("C1", (10, 10, 10), (107, 0, 10), mass=1.0)
    c2 = box_part("C2", (10, 10, 10), (104, 0, 20), mass=1.0)
    asm = Assembly([_floor(1000), sup, b0, sup2, c1, c2])
    settings = SynthesisSettings(mode="gravity", fewest=True)
    _, _, _, problem = _problem(asm, settings)
    prob, model, _, _ = _model(problem, settings)
    needy = fewest.needy_parts(model, prob.wm.row_of_part, None)
    names = sorted(asm.parts[p].name for p in needy)
    assert names == ["B0"]


def test_carried_load_adds_the_parts_resting_above():
    asm = _tower(5, step=1.0)
    settings = SynthesisSettings(mode="gravity", fewest=True)
    _, between, _, problem = _problem(asm, settings)
    prob = fixel_lp._Problem(asm, between, problem.candidates, [], 0.0)
    loads = fewest.carried_loads(asm, between, problem.gravity, prob.wm.row_of_part)
    own = {p: float(np.abs(problem.gravity[r0:r0 + 6]).sum()) for p, r0 in prob.wm.row_of_part.items()}
    by_height = sorted(loads, key=lambda p: asm.parts[p].com[2])
    # The bottom box carries all five, the top one only itself.
    assert loads[by_height[0]] == pytest.approx(sum(own.values()))
    assert loads[by_height[-1]] == pytest.approx(own[by_height[-1]])


def test_fewest_result_is_verified_and_never_above_the_lp_count():
    asm = _tower(16)
    res, cand, syn = _synthesised(asm, SynthesisSettings(mode="gravity", fewest=True, time_limit=10.0))
    assert syn.ok and syn.verification.ok, syn.message
    assert 0 < len(syn.fixels) < syn.lp_fixel_count
    assert 0.0 <= syn.mip_gap <= 1.0
    steps = [s for s in syn.solves if "rounding" in s["lp"]]
    assert steps and steps[0]["steps"].startswith("lp ")
    mip = [s for s in syn.solves if s.get("integers")]
    assert mip and mip[0]["start_fixels"] >= len(syn.fixels)


def test_run_deadline_cuts_every_limit_and_nests():
    assert budget.remaining() is None
    with budget.run_deadline(5.0):
        assert 0 < budget.remaining() <= 5.0
        assert budget.solve_seconds(10, 10, requested=30.0) <= 5.0
        assert budget.exact_deadline(1000).seconds <= 5.0
        with budget.run_deadline(60.0):  # an outer deadline that ends sooner stays
            assert budget.remaining() <= 5.0
        with budget.run_deadline(1.0):
            assert budget.remaining() <= 1.0
    assert budget.remaining() is None
    with budget.run_deadline(1e-6):
        assert budget.solve_seconds(10, 10, requested=30.0) == budget.MIN_SOLVE_SECONDS
    with pytest.raises(ValueError):
        with budget.run_deadline(0.0):
            pass


def test_fewest_under_a_run_deadline_gives_no_solve_more_than_the_time_left():
    asm = _tower(24)
    res = run_analysis(asm)
    between = [c for c in res.contacts if c.b >= 0]
    cand = build_candidates(asm, between, res.tolerances.gap, RegionSettings())
    limit = 6.0
    with budget.run_deadline(limit):
        syn = synthesize(asm, between, cand, res.tolerances,
                         SynthesisSettings(mode="gravity", fewest=True, time_limit=120.0))
    assert syn.ok and syn.verification.ok, syn.message
    assert len(syn.fixels) <= syn.lp_fixel_count
    # The search shares the run's deadline; the answer's forces and its
    # verification run to their end with their own limits.
    limits = [s["time_limit"] for s in syn.solves if "time_limit" in s and s["lp"] != "gravity-forces"]
    assert limits and max(limits) <= limit
    mip = [s for s in syn.solves if s.get("integers")]
    # The MIP (if there was time for it) got what was left, not its own 120 s.
    assert all(s["time_limit"] < limit for s in mip)


def test_joint_fewest_under_a_run_deadline_gets_only_the_time_left():
    asm = _tower(3)
    res = run_analysis(asm)
    between = [c for c in res.contacts if c.b >= 0]
    cand = build_candidates(asm, between, res.tolerances.gap, RegionSettings())
    limit = 15.0
    with budget.run_deadline(limit):
        syn = synthesize(asm, between, cand, res.tolerances,
                         SynthesisSettings(mode="robust", fewest=True, time_limit=120.0))
    assert syn.ok and syn.verification.ok, syn.message
    assert syn.verification.cases_held == syn.verification.cases_total == 13
    joint = [s for s in syn.solves if s["lp"] == "fewest-joint"]
    assert all(s["time_limit"] < limit for s in joint)
    assert joint or "left no time" in syn.message


def test_motion_cuts_hold_for_every_verified_fixture_found_by_enumeration(monkeypatch):
    from itertools import combinations

    from fixturing.core.motion_cuts import MotionSeparator

    # Two stacks of three boxes, 4 mm further out each: each topples, so
    # every fixture needs at least one fixel on each stack.
    boxes = [box_part(f"{t}{k}", (10, 10, 10), (x0 + 4.0 * k, 0, 10 * k), mass=1.0)
             for t, x0 in (("A", 0.0), ("B", 100.0)) for k in range(3)]
    asm = Assembly([_floor(1000)] + boxes)
    settings = SynthesisSettings(mode="gravity", fewest=True)
    res, between, cand, problem = _problem(asm, settings)
    assert res.verdict == "unstable"
    prob, model, start, cols = _model(problem, settings)
    thr = problem.tol.fixel_force
    check = lambda x: fixel_lp._no_mechanism(problem, prob, x, *cols)
    heur = fewest.heuristic(model, start.x, thr, None, None, check=check)
    loads = fewest.carried_loads(asm, between, problem.gravity, prob.wm.row_of_part)
    bounds = fewest.unit_bounds(model, loads, heur, 1e6)
    sep = MotionSeparator(model, prob.wm, np.asarray(asm.gravity, float), problem.tol)
    n, nr = len(model.c), cols[1]
    tie = np.arange(n - 2 * nr, n)
    closure = fewest.resting_closure(asm, between, prob.wm.row_of_part)
    pool, stats = fewest.motion_cut_pool(model, sep, heur, bounds, [], tie, None, None, closure=closure)
    assert stats["motion_cuts"] == len(pool) > 0
    # Knapsack rows, with bounds of a tenth of the carried load (never below
    # 1.5 times the heuristic's forces), so that some coefficients fall below 1.
    monkeypatch.setattr(fewest, "KNAPSACK", True)
    tight = fewest.unit_bounds(model, {p: 0.1 * v / fewest.LOAD_FACTOR for p, v in loads.items()}, heur, 1e6)
    knap, _ = fewest.motion_cut_pool(model, sep, heur, tight, [], tie, None, None, closure=closure)
    assert any(isinstance(c, tuple) and np.any(c[1] < 1) for c in knap)
    # Unit sets: one on each stack (every pair across), and random ones of three to five.
    on_a = [k for k in range(model.n_units) if asm.parts[model.unit_part[k]].name.startswith("A")]
    on_b = [k for k in range(model.n_units) if asm.parts[model.unit_part[k]].name.startswith("B")]
    rng = np.random.default_rng(3)
    subsets = [(a, b) for a in on_a for b in on_b if rng.random() < 0.5]
    subsets += [(k,) for k in range(model.n_units)]
    subsets += [rng.choice(model.n_units, k, replace=False) for k in rng.integers(3, 6, size=60)]
    subsets += list(combinations(heur.units, max(1, len(heur.units) - 1)))
    # The heuristic's units with one to three others (equilibria within the tight bounds).
    subsets += [np.union1d(heur.units, rng.choice(model.n_units, k, replace=False))
                for k in rng.integers(1, 4, size=30)]
    thr = problem.tol.fixel_force
    verified = within = 0
    for units in subsets:
        r = model.restricted(np.asarray(units, int), None, None)
        if not (r.ok and r.x is not None):
            continue
        fixels = fixel_lp._merge_new(fixel_lp._extract(prob, r.x, *cols, thr), [], problem.tol)
        fixels = fixel_lp.gravity_forces(problem, fixels, [])
        if not verify(asm, between, fixels, problem.candidates, problem.tol, problem.cases).ok:
            continue
        verified += 1
        sup = model.support(r.x, thr)
        # Cover: some unit of every cut holds a fixel of every verified fixture ...
        for cut in pool + knap:
            u, _ = fewest._cut_pair(cut)
            assert np.intersect1d(sup, u).size, (sup, u)
    # The knapsack rows hold for every equilibrium within their bounds
    # (verified or not): the restricted LPs with the bounds on the forces.
    bounded = replace(model, hi=model.hi.copy())
    for k, fc in enumerate(model.force_cols):
        bounded.hi[fc] = tight[k]
    for units in subsets:
        r = bounded.restricted(np.asarray(units, int), None, None)
        if not (r.ok and r.x is not None):
            continue
        within += 1
        z = np.zeros(model.n_units)
        z[np.asarray(units, int)] = 1.0
        for cut in knap:
            assert fewest.cut_value(cut, z) >= 1.0 - 1e-9, (units, cut)
    assert verified >= 10 and within >= 10, (verified, within)
    # The relaxation with the cuts proves that two fixels are needed; without them it does not.
    arr = fewest._mip_matrices(model, bounds, [], tie)
    plain = lp.solve(arr["c"], A_eq=arr["A_eq"], b_eq=arr["b_eq"], A_ub=arr["A_ub"], b_ub=arr["b_ub"],
                     lb=arr["lb"], ub=arr["ub"])
    arr = fewest._mip_matrices(model, bounds, pool, tie)
    cut = lp.solve(arr["c"], A_eq=arr["A_eq"], b_eq=arr["b_eq"], A_ub=arr["A_ub"], b_ub=arr["b_ub"],
                   lb=arr["lb"], ub=arr["ub"])
    assert plain.ok and cut.ok
    assert plain.objective < 1.5 < 2.0 - 1e-6 <= cut.objective


def _disc(n: int):
    """A disc (radius 50 mm, 10 mm thick) of ``n`` side faces standing on its rim on a fixed floor."""
    from fixturing.core.polyhedron import prism_part

    ang = np.linspace(0.0, 2.0 * np.pi, n, endpoint=False)
    # prism_part's profile is (z, x) for an extrusion along Y.
    disc = prism_part("Disc", np.column_stack((50.0 * np.cos(ang) + 50.0, 50.0 * np.sin(ang))), 10.0, axis="y")
    return Assembly([disc, _floor()])


def test_robust_fixels_on_a_200_sided_disc_lie_in_their_regions_and_verify():
    # The LP's fixels of least force (1e-4 of the largest) sit at (ds, dt) / c: the
    # solver's tolerance on the half-plane rows, divided by that small c, put them
    # 0.05 mm outside the 200-gon faces' regions, and verification rejected the
    # fixture (the LP's, and so the fewest-fixel fallback's).
    asm = _disc(200)
    res, cand, syn = _synthesised(asm, SynthesisSettings(mode="robust"))
    assert syn.ok and syn.verification.ok, syn.message
    assert syn.verification.cases_held == syn.verification.cases_total
    big = [f for f in syn.fixels if cand.regions[f.region].area > 5000.0]
    assert big, "no fixel on the disc's flat faces"
    slack = res.tolerances.region_slack * asm.parts[0].size
    for f in syn.fixels:
        reg = cand.regions[f.region]
        assert reg.contains(f.st[0], f.st[1], slack), f.face
        assert np.allclose(reg.point(*f.st), f.point)


def test_extracted_fixel_of_tiny_force_outside_its_region_is_moved_onto_it():
    asm = _disc(12)
    res = run_analysis(asm)
    between = [c for c in res.contacts if c.b >= 0]
    cand = build_candidates(asm, between, res.tolerances.gap, RegionSettings())
    prob = fixel_lp._Problem(asm, between, cand, [], 0.0)
    g = fixel_lp.fixel_problem(asm, between, cand, res.tolerances, SynthesisSettings()).gravity
    c, A_eq, A_ub, b_ub, lo, hi, _, base, nr, sbase, ns = fixel_lp._case_problem(prob, g, SynthesisSettings(), False)
    k = max(range(nr), key=lambda j: prob.regions[j].area)
    reg = prob.regions[k]
    far = reg.polygon[0] * 1.01           # 1 % past a corner: outside
    near = reg.polygon[0] * (1 + 1e-12)   # within verification's slack: kept as it is
    x = np.zeros(len(c))
    x[base + (k + 1) % nr] = 1.0          # the largest force, at another region's centre
    x[base + k] = 1e-4
    x[base + nr + k], x[base + 2 * nr + k] = 1e-4 * far / prob.L
    got = fixel_lp._extract(prob, x, base, nr, sbase, ns, res.tolerances.fixel_force, res.tolerances)
    moved = [f for f in got if f.region == prob.region_ids[k]]
    assert len(moved) == 1
    assert reg.contains(moved[0].st[0], moved[0].st[1], 1e-9)
    assert np.linalg.norm(moved[0].st - reg.polygon[0]) < 0.011 * np.linalg.norm(reg.polygon[0])
    assert np.allclose(moved[0].point, reg.point(*moved[0].st))
    x[base + nr + k], x[base + 2 * nr + k] = 1e-4 * near / prob.L
    kept = [f for f in fixel_lp._extract(prob, x, base, nr, sbase, ns, res.tolerances.fixel_force,
                                         res.tolerances) if f.region == prob.region_ids[k]]
    assert np.allclose(kept[0].st, near, rtol=1e-9, atol=0)


def test_robust_fewest_on_a_200_sided_disc_is_verified_and_never_above_the_lp_count():
    # In 20 s (here 3) the joint MIP's best had more fixels than the LP (26 against
    # 16); it is now started from the LP's fixels and never answers with more.
    asm = _disc(200)
    res, cand, syn = _synthesised(asm, SynthesisSettings(mode="robust", fewest=True, time_limit=3.0))
    assert syn.ok and syn.verification.ok, syn.message
    assert syn.verification.cases_held == syn.verification.cases_total == 13
    assert 0 < len(syn.fixels) <= syn.lp_fixel_count
    joint = [s for s in syn.solves if s["lp"] == "fewest-joint"]
    assert joint and joint[0]["start_fixels"] == syn.lp_fixel_count
    if joint[0].get("answer") == "start":
        assert len(syn.fixels) == syn.lp_fixel_count
        assert f"no set of fewer than the LP's {syn.lp_fixel_count} fixels" in syn.message


def test_gravity_fewest_on_a_rocking_disc_gives_the_lp_fixture_with_its_locators():
    # The disc on its rim is neutral: gravity needs no fixel, and the 200-gon
    # rocks without work.  Without --fewest the LP's empty fixture gets locators
    # against that motion; --fewest answered "failed verification" with no fixel.
    asm = _disc(200)
    res, cand, syn = _synthesised(asm, SynthesisSettings(mode="gravity", fewest=True, time_limit=5.0))
    assert res.verdict == "neutral"
    assert syn.ok and syn.verification.ok, syn.message
    assert syn.fixels and "zero-work motion" in syn.message
    # The gravity case's forces still balance the weight: the locators carry (almost) nothing.
    assert sum(f.force for f in syn.fixels) < 1e-6 * asm.parts[0].mass * G


def test_cover_bound_counts_the_fewest_units_meeting_every_row():
    # Disjoint rows: one unit each.
    assert fewest.cover_bound([np.array([0, 1]), np.array([2, 3]), np.array([4])], 6) == pytest.approx(3.0)
    # A triangle of pairs: no two rows are disjoint, the relaxation is 1.5, the cover needs 2.
    tri = [np.array([0, 1]), np.array([1, 2]), np.array([0, 2])]
    assert fewest.cover_bound(tri, 3) == pytest.approx(2.0)
    # Knapsack rows (units, coefficients) carry no count: left out.
    assert fewest.cover_bound([(np.array([0, 1]), np.array([0.5, 0.5]))], 2) == 0.0
    assert fewest.cover_bound([], 4) == 0.0


def test_smallest_falling_groups_give_valid_disjoint_rows_that_prove_the_optimum(monkeypatch):
    from fixturing.core.motion_cuts import MotionSeparator

    asm = _tower(12)
    # A generous limit: the MIP stops as soon as it proves the optimum (the
    # assertions below need it proven, also on a slow or loaded machine).
    settings = SynthesisSettings(mode="gravity", fewest=True, time_limit=120)
    res, between, cand, problem = _problem(asm, settings)
    assert res.verdict == "unstable"
    prob, model, start, cols = _model(problem, settings)
    sep = MotionSeparator(model, prob.wm, np.asarray(asm.gravity, float), problem.tol)
    closure = fewest.resting_closure(asm, between, prob.wm.row_of_part)
    rows = [c.units for cuts in fewest.smallest_falling_groups(sep, closure) for c in cuts]
    assert len(rows) >= 3
    everything = np.arange(model.n_units)
    for units in rows:
        # Each row is valid: with every unit open except its own, no equilibrium exists.
        r = model.restricted(np.setdiff1d(everything, units), None, None)
        assert not r.ok, units
        # ... and it is local: it leaves out the top box's units, which the full closure's row holds.
        assert len(units) < model.n_units // 2
    bound = fewest.cover_bound(rows, model.n_units)
    assert bound == pytest.approx(3.0)
    # Without these rows the other cuts prove less than three.
    monkeypatch.setattr(fewest, "GROUP_PARTS", 0)
    _, _, before = _synthesised(asm, replace(settings, time_limit=20))
    (mip_before,) = [s for s in before.solves if s.get("integers")]
    monkeypatch.setattr(fewest, "GROUP_PARTS", 16)
    # With them the MIP's bound meets a verified fixture of three fixels: the optimum.
    _, _, syn = _synthesised(asm, settings)
    (mip,) = [s for s in syn.solves if s.get("integers")]
    assert syn.ok and syn.verification.ok and len(syn.fixels) == 3
    assert mip["cover_bound"] == pytest.approx(3.0) and mip["groups"] >= 3
    assert mip["lower_bound"] >= 3.0 - 1e-6 and syn.mip_gap < 0.01
    assert mip_before["cover_bound"] < 3.0 - 1e-6
