"""Robust and immobilise modes: one fixel LP for all load cases, warm-started.

The default sequence keeps the fixels of earlier load cases (added to the
LP as columns); the opt-in shared LP (``shared_cases``) only lowers their
cost.  The warm-started path (HiGHS keeps its basis, only the right-hand side and
the reuse costs change) must give the same fixture as building and solving
the same LP afresh for every load case, on the robust cases of
``test_synthesis.py``; both are verified like every fixture.
"""

from __future__ import annotations

import numpy as np
import pytest

from fixturing.core import lp
from fixturing.core.contacts import find_contacts
from fixturing.core.model import Assembly
from fixturing.core.polyhedron import box_part, cylinder_part, rotation
from fixturing.core.regions import RegionSettings, build_candidates
from fixturing.core.synthesis import SynthesisSettings, synthesize
from fixturing.core.tolerance import Tolerances
from fixturing.core.warmlp import SharedMatrixLP


def _incline():
    R = rotation((0, 1, 0), -30)
    ramp = box_part("Ramp", (200, 100, 10), (-100, -50, -10), rotation_matrix=R, pivot=(0, 0, 0), fixed=True)
    box = box_part("Box", (10, 10, 10), (0, 0, 0), rotation_matrix=R, pivot=(0, 0, 0))
    return [ramp, box]


def _tower():
    parts = [box_part("Floor", (200, 200, 10), (-100, -100, -10), fixed=True)]
    for k, dx in enumerate((0, 6, 12)):
        parts.append(box_part(f"B{k}", (10, 10, 10), (dx, 0, 10 * k)))
    return parts


def _cylinder():
    R = rotation((1, 0, 0), 10)
    ramp = box_part("Ramp", (200, 200, 10), (-100, -100, -10), rotation_matrix=R, pivot=(0, 0, 0), fixed=True)
    n = R @ np.array([0, 0, 1.0])
    return [ramp, cylinder_part("Cyl", 5, 20, n * 5, (1, 0, 0))]


CASES = [("incline", _incline, "robust"), ("tower", _tower, "robust"),
         ("cylinder", _cylinder, "robust"), ("free box", lambda: [box_part("Free", (10, 20, 30), (0, 0, 0))],
                                             "immobilise")]


@pytest.mark.parametrize("name, make, mode", CASES, ids=[c[0] for c in CASES])
def test_warm_started_equals_rebuilt(name, make, mode):
    asm = Assembly(make())
    tol = Tolerances().resolved(asm.size)
    contacts = find_contacts(asm, tol).contacts
    cand = build_candidates(asm, contacts, tol.gap, RegionSettings())
    warm = synthesize(asm, contacts, cand, tol, SynthesisSettings(mode=mode, shared_cases=True, warm_start=True))
    cold = synthesize(asm, contacts, cand, tol, SynthesisSettings(mode=mode, shared_cases=True, warm_start=False))
    assert warm.ok and cold.ok, (warm.message, cold.message)
    assert warm.verification.cases_held == warm.verification.cases_total > 1
    key = lambda f: (f.part, f.face, tuple(np.round(f.point, 6)))  # noqa: E731
    assert len(warm.fixels) == len(cold.fixels)
    for a, b in zip(sorted(warm.fixels, key=key), sorted(cold.fixels, key=key)):
        assert (a.part, a.face) == (b.part, b.face)
        np.testing.assert_allclose(a.point, b.point, atol=1e-6 * asm.size)
        assert a.force == pytest.approx(b.force, rel=1e-6, abs=1e-9)
    if lp.has_qp():
        # Every case after the first reused the model.
        fixel_lps = [s for s in warm.solves if s["lp"] != "gravity-forces"]
        assert [s.get("warm_start") for s in fixel_lps] == [False] + [True] * (len(fixel_lps) - 1)


def test_shared_matrix_lp_matches_fresh_solves():
    """min x1 + 2 x2 + 3 x3, x1 + x2 + x3 = b, x2 - x3 = d: the same optimum warm or fresh."""
    A = np.array([[1.0, 1.0, 1.0], [0.0, 1.0, -1.0]])
    c = np.array([1.0, 2.0, 3.0])
    lpw = SharedMatrixLP(c, A_eq=A, warm=True)
    for b in ([1.0, 0.0], [2.0, 1.0], [3.0, -1.0], [1.0, 0.5]):
        fresh = lp.solve(c, A_eq=A, b_eq=np.array(b))
        res = lpw.solve(np.array(b))
        assert res.status == fresh.status == lp.OPTIMAL
        np.testing.assert_allclose(res.x, fresh.x, atol=1e-9)
    lpw.set_costs(np.array([0]), np.array([10.0]))
    res = lpw.solve(np.array([1.0, 0.0]))
    np.testing.assert_allclose(res.x, lp.solve(np.array([10.0, 2, 3]), A_eq=A, b_eq=np.array([1.0, 0])).x,
                               atol=1e-9)
    assert lpw.solve(np.array([-1.0, 0.0])).status in lp.NO_FEASIBLE_POINT_IF_BOUNDED


def _two_syntheses(make, mode, **other):
    """The scene ``make()``, its default synthesis and one with the settings ``other``."""
    asm = Assembly(make())
    tol = Tolerances().resolved(asm.size)
    contacts = find_contacts(asm, tol).contacts
    cand = build_candidates(asm, contacts, tol.gap, RegionSettings())
    return (asm, synthesize(asm, contacts, cand, tol, SynthesisSettings(mode=mode)),
            synthesize(asm, contacts, cand, tol, SynthesisSettings(mode=mode, **other)))


@pytest.mark.parametrize("name, make, mode", CASES, ids=[c[0] for c in CASES])
def test_default_sequence_keeps_earlier_fixels(name, make, mode):
    """Seed 000's sequence (the default) reuses the fixels of earlier load
    cases as fixed contacts, so it never needs more fixels than the shared
    LP, whose cases share fixels only through a lower cost."""
    _, seq, shared = _two_syntheses(make, mode, shared_cases=True)
    assert seq.ok and shared.ok, (seq.message, shared.message)
    assert seq.verification.cases_held == seq.verification.cases_total > 1
    assert len(seq.fixels) <= len(shared.fixels)


@pytest.mark.parametrize("name, make, mode", CASES, ids=[c[0] for c in CASES])
def test_default_sequence_warm_equals_rebuilt(name, make, mode):
    """Seed 000's sequence on one warm-started LP (earlier fixels added as
    columns) gives the fixture of rebuilding every case's LP with the earlier
    fixels as fixed contacts (``warm_start=False``)."""
    asm, warm, cold = _two_syntheses(make, mode, warm_start=False)
    assert warm.ok and cold.ok, (warm.message, cold.message)
    key = lambda f: (f.part, f.face, tuple(np.round(f.point, 6)))  # noqa: E731
    assert len(warm.fixels) == len(cold.fixels)
    for a, b in zip(sorted(warm.fixels, key=key), sorted(cold.fixels, key=key)):
        assert (a.part, a.face) == (b.part, b.face)
        np.testing.assert_allclose(a.point, b.point, atol=1e-6 * asm.size)
        assert a.force == pytest.approx(b.force, rel=1e-6, abs=1e-9)
    assert not any(s.get("warm_start") for s in cold.solves)
    if lp.has_qp():
        fixel_lps = [s for s in warm.solves if s["lp"] != "gravity-forces"]
        assert [s.get("warm_start") for s in fixel_lps] == [False] + [True] * (len(fixel_lps) - 1)


def test_each_warm_solve_gets_its_own_time_limit():
    """HiGHS' run clock keeps counting over the runs of one model: a later
    case must not stop at a limit the earlier cases have used up."""
    rng = np.random.default_rng(7)
    m, n = 100, 400
    A = rng.random((m, n))
    rhs = [A @ rng.random(n) for _ in range(4)]
    model = SharedMatrixLP(rng.random(n) + 1.0, A_eq=A)
    if not model.warm:
        pytest.skip("warm start needs highspy")
    for b in rhs[:3]:
        assert model.solve(b).status == lp.OPTIMAL
    # Half the time the model has run so far: ample for one warm solve.
    model.time_limit = 0.5 * model._h.getRunTime()
    last = model.solve(rhs[3])
    assert last.status == lp.OPTIMAL, last.detail
    assert last.iterations > 0
    np.testing.assert_allclose(A @ last.x, rhs[3], atol=1e-7 * np.abs(rhs[3]).max())


def test_shared_matrix_lp_without_cost_perturbation_matches_fresh_solves():
    """``perturb=False`` (the warm re-solves without HiGHS' cost perturbation) on a
    random LP with distinct costs, new right-hand sides and added columns: the same
    optima as fresh solves."""
    rng = np.random.default_rng(11)
    m, n = 40, 160
    A = rng.random((m, n))
    c = 1.0 + rng.random(n)
    model = SharedMatrixLP(c, A_eq=A, perturb=False)
    if not model.warm:
        pytest.skip("warm start needs highspy")
    cols = []
    for k in range(5):
        b = A @ rng.random(n)
        if k == 3:
            extra = rng.random((m, 7))
            cols.append((extra, 0.1 + rng.random(7)))
            model.add_columns(extra, cols[-1][1])
        res = model.solve(b)
        A_all = np.hstack([A] + [e for e, _ in cols])
        c_all = np.r_[c, *[cc for _, cc in cols]]
        fresh = lp.solve(c_all, A_eq=A_all, b_eq=b)
        assert res.status == fresh.status == lp.OPTIMAL
        assert res.objective == pytest.approx(fresh.objective, rel=1e-9)
        assert np.abs(A_all @ res.x - b).max() <= 1e-7 * np.abs(b).max()
    assert model._h.getOptionValue("dual_simplex_cost_perturbation_multiplier")[1] == 0.0
