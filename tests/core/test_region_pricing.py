"""Column generation over candidate regions for the robust load cases (core/region_pricing.py).

The split-form robust LP (from :data:`fixturing.core.fixel_lp.SPLIT_SIMPLEX_MIN_REGIONS`
regions; the tests lower the threshold) solves each load case on a working set of
regions, added while the case's duals price a region's vertex below zero.  Every case
must reach the optimum of the LP over every region with the same kept fixels.
"""

from __future__ import annotations

import numpy as np
import pytest
import scipy.sparse as sp

from fixturing.core import fixel_lp, lp, region_pricing, warmlp
from fixturing.core.contacts import find_contacts
from fixturing.core.model import Assembly
from fixturing.core.polyhedron import box_part
from fixturing.core.regions import RegionSettings, build_candidates
from fixturing.core.synthesis import SynthesisSettings, synthesize
from fixturing.core.tolerance import Tolerances

from test_split_simplex import _robust_with_objectives


def _needs_highspy():
    if lp.resolve_backend(None) != "highspy":
        pytest.skip("the split simplex path (and its pricing) is taken with highspy only")


def _scene(n: int):
    """A floor and ``n`` boxes, each 12 mm further along x than the one below: it topples."""
    parts = [box_part("Floor", (200, 200, 10), (-100, -100, -10), fixed=True)]
    for i in range(n):
        parts.append(box_part(f"B{i}", (20, 20, 10), (-10 + 12.0 * i, -10, 10 * i)))
    asm = Assembly(parts)
    tol = Tolerances().resolved(asm.size)
    contacts = find_contacts(asm, tol).contacts
    cand = build_candidates(asm, contacts, tol.gap, RegionSettings())
    return asm, tol, contacts, cand


def _balance(asm, contacts, fixels) -> None:
    """Compressive contact forces and the fixels' reported forces balance gravity."""
    from fixturing.core.verification import with_fixels

    wm = with_fixels(asm, None, contacts, fixels)
    n_c = wm.n_columns - len(fixels)
    W = wm.W.tocsc()
    x_fix = np.array([f.force for f in fixels]) / wm.force_scale
    res = lp.solve(np.zeros(n_c), A_eq=W[:, :n_c], b_eq=-wm.g - W[:, n_c:] @ x_fix)
    assert res.ok
    x = np.r_[res.x, x_fix]
    assert np.all(x >= -1e-9)
    assert np.abs(W @ x + wm.g).max() <= 1e-7 * np.abs(wm.g).max()


def _robust_checked(monkeypatch, asm, contacts, cand, tol):
    """Robust synthesis on the priced split path; each case's answer beside the optimum of
    the LP over every region (the same columns: contacts, kept fixels, all regions),
    solved afresh."""
    monkeypatch.setattr(fixel_lp, "SPLIT_SIMPLEX_MIN_REGIONS", 1)
    pairs = []
    real = region_pricing.RegionWorkingLP.solve

    def solve(self, b_eq):
        res = real(self, b_eq)
        full = lp.solve(self.c, A_eq=self.A_eq, b_eq=b_eq, A_ub=self.A_ub, b_ub=self.b_ub)
        # (x copied: the caller maps res.x back to the unsplit variables)
        pairs.append((res, full, int(self.inside.sum()), self.layout.nr, self, res.x.copy(),
                      self.A_ub.copy(), self.b_ub.copy()))
        return res

    monkeypatch.setattr(region_pricing.RegionWorkingLP, "solve", solve)
    syn = synthesize(asm, contacts, cand, tol, SynthesisSettings(mode="robust"))
    return syn, pairs


def _assert_every_case_is_the_full_optimum(asm, contacts, syn, pairs) -> None:
    assert syn.ok, syn.message
    assert len(pairs) == 13
    for res, full, _, _, _, x, A_ub, b_ub in pairs:
        assert res.ok and full.ok
        assert res.objective == pytest.approx(full.objective, rel=1e-6)
        # The answer is a point of the full LP: its half-plane rows hold, x >= 0.
        scale = max(float(np.abs(x).max()), 1.0)
        assert np.all(x >= -1e-9 * scale)
        assert np.all(A_ub @ x <= b_ub + 1e-7 * scale)
    assert syn.verification.cases_held == syn.verification.cases_total == 13
    _balance(asm, contacts, syn.fixels)


def test_priced_robust_cases_reach_the_optimum_over_every_region(monkeypatch):
    """A toppling 8-box tower, robust: each of the 13 cases, solved on a working set that
    leaves regions out, has the optimum of the LP over every region with the same kept
    fixels (1e-6 relative), and its point satisfies the full LP's rows; the fixture is
    verified, holds 13 of 13 cases, and its forces balance the weight."""
    _needs_highspy()
    asm, tol, contacts, cand = _scene(8)
    syn, pairs = _robust_checked(monkeypatch, asm, contacts, cand, tol)
    _assert_every_case_is_the_full_optimum(asm, contacts, syn, pairs)
    inside, nr = pairs[-1][2], pairs[-1][3]
    assert inside < nr  # regions were priced out, not all added
    assert all(res.size["pricing_rounds"] >= 1 for res, *_ in pairs)
    assert any(res.size["pricing_rounds"] > 1 for res, *_ in pairs)  # regions were added


def test_priced_fixture_equals_the_full_lps_fixture_force_per_case(monkeypatch):
    """The same robust synthesis without the pricing (every region in the LP): the first
    case (gravity, no fixel kept yet) is the same LP, so its optimum is the same (1e-6);
    both fixtures are verified and hold every case."""
    _needs_highspy()
    asm, tol, contacts, cand = _scene(8)
    syn, pairs = _robust_checked(monkeypatch, asm, contacts, cand, tol)
    monkeypatch.setattr(fixel_lp, "REGION_PRICING", False)
    plain, objectives = _robust_with_objectives(monkeypatch, asm, contacts, cand, tol, shared=False)
    assert plain.ok and syn.ok
    assert len(objectives) == 13
    assert pairs[0][0].objective == pytest.approx(objectives[0], rel=1e-6)
    assert plain.verification.cases_held == syn.verification.cases_held == 13


def test_artificials_carrying_force_make_the_full_lp_decide(monkeypatch):
    """With artificial columns cheaper than any region, the first working LP's duals price
    every region out while the artificials carry the load: the pricing must not stop
    there; every region is added with the artificials fixed at 0, and each case still has
    the full LP's optimum."""
    _needs_highspy()
    monkeypatch.setattr(region_pricing, "ARTIFICIAL_COST", 1e-6)
    asm, tol, contacts, cand = _scene(6)
    syn, pairs = _robust_checked(monkeypatch, asm, contacts, cand, tol)
    _assert_every_case_is_the_full_optimum(asm, contacts, syn, pairs)
    assert pairs[0][4].full
    assert pairs[0][2] == pairs[0][3]  # every region in


def test_round_limit_adds_every_region(monkeypatch):
    """After ``MAX_ROUNDS`` rounds every region is added (the full LP, warm): with a limit of
    one round each case still has the full LP's optimum."""
    _needs_highspy()
    monkeypatch.setattr(region_pricing, "MAX_ROUNDS", 1)
    asm, tol, contacts, cand = _scene(6)
    syn, pairs = _robust_checked(monkeypatch, asm, contacts, cand, tol)
    _assert_every_case_is_the_full_optimum(asm, contacts, syn, pairs)
    assert pairs[0][4].full


def _two_region_lp(L: float = 2.0):
    """A split-form LP of two square regions ``[-1, 1]^2`` on one part (force and two
    moment rows), with the layout of :func:`fixturing.core.fixel_lp._split_form`."""
    return _square_regions_lp((1.0, 2.0), (1.0, 1.1), L)


def _square_regions_lp(force, cost, L: float = 2.0):
    """Square regions ``[-1, 1]^2`` on one part: region ``k``'s unit force gives
    ``force[k]`` on the force row and costs ``cost[k]``."""
    nr, base = len(force), 0
    n_cols = base + 3 * nr
    n = n_cols + 2 * nr
    A = np.zeros((3, n))
    for k, sign in enumerate(force):
        A[0, base + k] = sign  # the force row
        A[1, base + k] = 0.1 * sign  # the moment of the region's origin
        A[1, base + nr + k] = A[2, base + 2 * nr + k] = 1.0  # ds, dt moments
    A[:, n_cols:] = -A[:, base + nr:base + 3 * nr]
    c = np.r_[np.asarray(cost, dtype=float), np.full(2 * nr, 1e-3), np.full(2 * nr, 1e-3)]
    H = np.array([[1.0, 0, 1], [-1, 0, 1], [0, 1, 1], [0, -1, 1]])
    rows = []
    for k in range(nr):
        for h1, h2, hb in H:
            r = np.zeros(n)
            r[base + nr + k], r[n_cols + k] = h1, -h1
            r[base + 2 * nr + k], r[n_cols + nr + k] = h2, -h2
            r[base + k] = -hb / L
            rows.append(r)
    square = np.array([[-1.0, -1], [1, -1], [1, 1], [-1, 1]])
    layout = region_pricing.RegionLayout(base, nr, n_cols, 4 * np.arange(nr + 1), [square] * nr,
                                         np.zeros(nr, dtype=int), L)
    return c, sp.csc_matrix(A), sp.csr_matrix(np.array(rows)), np.zeros(len(rows)), layout


def test_a_load_no_region_can_hold_is_infeasible_as_without_pricing():
    """A pull (negative force) that no compressive region force balances: the working LP
    reaches it with artificials only, so the full LP (every region, artificials at 0)
    decides: infeasible, like the LP over every region solved afresh.  A push is held,
    at the fresh LP's optimum."""
    _needs_highspy()
    c, A, A_ub, b_ub, layout = _two_region_lp()
    wlp = region_pricing.RegionWorkingLP(c, A, A_ub, b_ub, layout, Tolerances())
    pull = np.array([-1.0, 0.0, 0.0])
    res = wlp.solve(pull)
    fresh = lp.solve(c, A_eq=A, b_eq=pull, A_ub=A_ub, b_ub=b_ub)
    assert fresh.status in lp.NO_FEASIBLE_POINT_IF_BOUNDED
    assert res.status in lp.NO_FEASIBLE_POINT_IF_BOUNDED and not res.ok
    assert wlp.full
    push = np.array([2.0, 0.3, -0.4])
    res = wlp.solve(push)
    fresh = lp.solve(c, A_eq=A, b_eq=push, A_ub=A_ub, b_ub=b_ub)
    assert res.ok and fresh.ok
    assert res.objective == pytest.approx(fresh.objective, rel=1e-9)
    assert np.abs(A @ res.x - push).max() <= 1e-9


def test_a_held_load_is_priced_in_and_reaches_the_fresh_optimum():
    """The same two regions, a push: the first working LP (no region, the artificials
    carry it) prices the cheaper region in; the answer has the fresh full LP's optimum,
    with the artificials at 0, without the full LP being needed."""
    _needs_highspy()
    c, A, A_ub, b_ub, layout = _two_region_lp()
    wlp = region_pricing.RegionWorkingLP(c, A, A_ub, b_ub, layout, Tolerances())
    push = np.array([2.0, 0.3, -0.4])
    res = wlp.solve(push)
    fresh = lp.solve(c, A_eq=A, b_eq=push, A_ub=A_ub, b_ub=b_ub)
    assert res.ok and not wlp.full
    assert res.size["pricing_rounds"] >= 2
    assert res.objective == pytest.approx(fresh.objective, rel=1e-9)
    assert np.abs(A @ res.x - push).max() <= 1e-9
    assert np.all(A_ub @ res.x <= b_ub + 1e-9)


def test_an_optimum_without_duals_makes_the_full_lp_decide(monkeypatch):
    """A working LP answered without row duals (a solver fallback) cannot be priced: its
    artificials may still carry the load.  The full LP decides instead, and the answer
    balances the push at the fresh LP's optimum."""
    _needs_highspy()
    c, A, A_ub, b_ub, layout = _two_region_lp()
    wlp = region_pricing.RegionWorkingLP(c, A, A_ub, b_ub, layout, Tolerances())
    real = warmlp.SharedMatrixLP.solve

    def no_duals(self, b_eq):
        res = real(self, b_eq)
        res.row_duals = None
        return res

    monkeypatch.setattr(warmlp.SharedMatrixLP, "solve", no_duals)
    push = np.array([2.0, 0.3, -0.4])
    res = wlp.solve(push)
    fresh = lp.solve(c, A_eq=A, b_eq=push, A_ub=A_ub, b_ub=b_ub)
    assert res.ok and fresh.ok and wlp.full
    assert res.objective == pytest.approx(fresh.objective, rel=1e-9)
    assert np.abs(A @ res.x - push).max() <= 1e-9


def test_a_region_priced_slightly_below_zero_is_added_in_a_later_round():
    """Four regions on one part.  Against the artificials' duals the first three (force 1,
    cost 1) price lowest and are added first; at the optimum over them the fourth (force
    0.5, cost 0.4995: 0.1 % cheaper per newton) prices at about -5e-4, far above the first
    round's prices but below ``-tol.reduced_cost``: it must come in, and the answer is the
    fresh full LP's (a threshold such as -1e-2 would stop 0.1 % above it)."""
    _needs_highspy()
    c, A, A_ub, b_ub, layout = _square_regions_lp((1.0, 1.0, 1.0, 0.5), (1.0, 1.0, 1.0, 0.4995))
    wlp = region_pricing.RegionWorkingLP(c, A, A_ub, b_ub, layout, Tolerances())
    push = np.array([1.0, 0.1, 0.0])
    res = wlp.solve(push)
    fresh = lp.solve(c, A_eq=A, b_eq=push, A_ub=A_ub, b_ub=b_ub)
    assert res.ok and fresh.ok and not wlp.full
    assert fresh.objective == pytest.approx(0.999, rel=1e-9)
    assert res.objective == pytest.approx(fresh.objective, rel=1e-9)
    assert res.size["pricing_rounds"] >= 3 and wlp.inside[3]
    assert res.x[3] == pytest.approx(2.0, rel=1e-9)


def test_region_prices_are_the_lowest_reduced_cost_over_each_polygon():
    """For random duals the price of each region equals the least reduced cost
    ``c - y . a`` of a unit force's column ``a`` at points sampled densely in its polygon
    (never below; reached at a vertex to 1e-12)."""
    rng = np.random.default_rng(7)
    nr, m, L = 5, 6, 2.5
    base = 2
    n_cols = base + 3 * nr + 1
    A = sp.random(m, n_cols, density=0.6, random_state=3, format="csc")
    c = np.r_[np.zeros(base), rng.uniform(0.5, 1.5, nr), np.zeros(2 * nr + 1)]
    polys = [rng.uniform(-3, 3, (4, 2)) for _ in range(nr)]
    polys = [p[np.argsort(np.arctan2(*(p - p.mean(0)).T[::-1]))] for p in polys]
    layout = region_pricing.RegionLayout(base, nr, n_cols, np.arange(nr + 1), polys,
                                         np.zeros(nr, dtype=int), L)
    y = rng.normal(size=m)
    prices = region_pricing.region_prices(A, c, layout, y)
    Ad = A.toarray()
    for k, poly in enumerate(polys):
        w = rng.dirichlet(np.ones(len(poly)), 400)
        pts = np.vstack([w @ poly, poly])
        cols = (Ad[:, base + k][None] + pts[:, :1] / L * Ad[:, base + nr + k][None]
                + pts[:, 1:] / L * Ad[:, base + 2 * nr + k][None])
        rc = c[base + k] - cols @ y
        assert prices[k] <= rc.min() + 1e-12
        assert prices[k] == pytest.approx(rc[-len(poly):].min(), abs=1e-12)


def test_warm_lp_added_rows_and_bounds_give_the_fresh_optimum():
    """``SharedMatrixLP.add_rows`` and ``set_upper_bounds`` on a warm model: the next
    solves equal fresh solves of the same LP."""
    _needs_highspy()
    rng = np.random.default_rng(5)
    m, n = 6, 30
    A = sp.csr_matrix(rng.uniform(-1, 1, (m, n)))
    c = rng.uniform(0.5, 2.0, n)
    b = A @ rng.uniform(0, 1, n)
    warm = warmlp.SharedMatrixLP(c, A_eq=A, backend="highspy")
    assert warm.solve(b).ok
    R = sp.csr_matrix(rng.uniform(0, 1, (3, n)))
    bu = np.full(3, 0.8 * float((R @ warm.solve(b).x).max()))
    warm.add_rows(R, bu)
    warm.set_upper_bounds(np.array([0, 1]), np.zeros(2))
    for scale in (1.0, 1.3):
        res = warm.solve(scale * b)
        hi = np.full(n, np.inf)
        hi[:2] = 0.0
        fresh = lp.solve(c, A_eq=A, b_eq=scale * b, A_ub=R, b_ub=bu, ub=hi)
        assert res.status == fresh.status
        if fresh.ok:
            assert res.objective == pytest.approx(fresh.objective, rel=1e-9)
            assert np.all(R @ res.x <= bu + 1e-7) and np.all(res.x[:2] <= 1e-9)


def test_fixel_extraction_tests_every_region_as_region_contains_does():
    """``fixel_lp._in_regions`` (all loaded regions in one pass) gives exactly
    ``Region.contains`` of each, on points inside, outside, and on the boundary shifted by
    just less and just more than the slack."""
    asm, tol, contacts, cand = _scene(4)
    prob = fixel_lp._Problem(asm, contacts, cand, [])
    rng = np.random.default_rng(11)
    ks = np.arange(len(prob.regions))
    slack = 0.5 * tol.region_slack
    pts = []
    for k in ks:
        reg = prob.regions[k]
        tol_k = slack * max(asm.parts[reg.part].size, 1.0)
        a, b, c = reg.halfplanes[rng.integers(len(reg.halfplanes))]
        on_edge = reg.polygon.mean(0) + rng.normal(size=2)
        on_edge -= (a * on_edge[0] + b * on_edge[1] - c) / (a * a + b * b) * np.array([a, b])
        n = np.array([a, b]) / np.hypot(a, b)
        pts.append([reg.polygon.mean(0), on_edge + 0.5 * tol_k * n, on_edge + 2.0 * tol_k * n,
                    reg.polygon[0] + rng.normal(scale=10.0, size=2)])
    pts = np.array(pts)  # (regions, 4, 2)
    seen = set()
    for j in range(pts.shape[1]):
        got = fixel_lp._in_regions(prob, ks, pts[:, j, 0], pts[:, j, 1], slack)
        want = [prob.regions[k].contains(pts[k, j, 0], pts[k, j, 1],
                                         slack * max(asm.parts[prob.regions[k].part].size, 1.0)) for k in ks]
        assert got.tolist() == want
        seen.update(want)
    assert seen == {True, False}
