"""The frictionless gravity fixel LP of large models, solved in the split form by the simplex.

Above :data:`fixturing.core.fixel_lp.SPLIT_SIMPLEX_MIN_REGIONS` candidate
regions the one-case fixel LP drops its ``|ds| <= u`` rows (``ds = p - m``):
the tests lower the threshold to reach that path on a small toppling tower.
"""

from __future__ import annotations

import numpy as np
import pytest

from fixturing.core import fixel_lp, lp
from fixturing.core.contacts import find_contacts
from fixturing.core.model import Assembly
from fixturing.core.polyhedron import box_part
from fixturing.core.regions import RegionSettings, build_candidates
from fixturing.core.stability import analyze
from fixturing.core.synthesis import SynthesisSettings, synthesize
from fixturing.core.tolerance import Tolerances

SPLIT = "simplex, split tie-break"


def toppling_tower(n: int) -> list:
    """A floor and ``n`` 20 x 20 x 10 boxes, each 12 mm further along x than the one below."""
    parts = [box_part("Floor", (200, 200, 10), (-100, -100, -10), fixed=True)]
    for i in range(n):
        parts.append(box_part(f"B{i}", (20, 20, 10), (-10 + 12.0 * i, -10, 10 * i)))
    return parts


def _scene(n: int):
    parts = toppling_tower(n)
    asm = Assembly(parts)
    tol = Tolerances().resolved(asm.size)
    contacts = find_contacts(asm, tol).contacts
    cand = build_candidates(asm, contacts, tol.gap, RegionSettings())
    return parts, asm, tol, contacts, cand


def _needs_highspy():
    if lp.resolve_backend(None) != "highspy":
        pytest.skip("the split simplex path is taken with highspy only")


def test_split_simplex_fixture_is_verified_with_the_optimal_force_and_balances_weight(monkeypatch):
    """A toppling 8-box tower, gravity mode, with the threshold lowered to 1 region: the
    fixel LP is solved in the split form by the simplex.  The fixture is verified; its
    total fixel force is the unsplit LP's (1e-6 relative); each fixel lies on its
    face, inside its region; the fixel forces with the floor's contact forces balance the
    weight of the boxes; the stability analysis with the fixels says stable."""
    _needs_highspy()
    parts, asm, tol, contacts, cand = _scene(8)
    assert analyze(asm, contacts, tol).verdict == "unstable"
    unsplit = synthesize(asm, contacts, cand, tol, SynthesisSettings(mode="gravity"))
    assert unsplit.ok
    assert [s.get("method") for s in unsplit.solves if s["lp"] == "gravity"] == [None]

    monkeypatch.setattr(fixel_lp, "SPLIT_SIMPLEX_MIN_REGIONS", 1)
    syn = synthesize(asm, contacts, cand, tol, SynthesisSettings(mode="gravity"))
    assert syn.ok, syn.message
    assert [s.get("method") for s in syn.solves if s["lp"] == "gravity"] == [SPLIT]
    grav = [s for s in syn.solves if s["lp"] == "gravity"][0]
    assert grav["rows"] > grav["split_rows"]  # the |ds| <= u rows were dropped
    # The LP optimum (fixel force plus the tie-break) is the unsplit one's.
    assert syn.total_force == pytest.approx(unsplit.total_force, rel=1e-6)
    for f in syn.fixels:
        face = parts[f.part].face_by_name(f.face)
        assert abs((f.point - face.origin) @ face.normal) <= tol.gap
        reg = cand.regions[f.region]
        assert np.all(reg.halfplanes[:, :2] @ f.st <= reg.halfplanes[:, 2] + 1e-6 * max(1.0, np.abs(f.st).max()))
    # Gravity mode holds gravity: with the fixels the tower no longer falls (sliding
    # along the contacts, which does no work, may stay free: neutral).
    st = analyze(asm, contacts + [f.contact() for f in syn.fixels], tol)
    assert st.verdict in ("stable", "neutral")
    # The fixel forces as reported, with compressive contact forces, balance gravity on
    # every box (force and moment rows).
    _assert_fixel_forces_balance(asm, contacts, syn.fixels)


def _assert_fixel_forces_balance(asm, contacts, fixels) -> None:
    """Some contact forces >= 0 and the fixels' reported forces balance gravity exactly."""
    from fixturing.core.verification import with_fixels

    wm = with_fixels(asm, None, contacts, fixels)
    n_c = wm.n_columns - len(fixels)
    W = wm.W.tocsc()
    x_fix = np.array([f.force for f in fixels]) / wm.force_scale
    rhs = -wm.g - W[:, n_c:] @ x_fix
    res = lp.solve(np.zeros(n_c), A_eq=W[:, :n_c], b_eq=rhs)
    assert res.ok
    x = np.r_[res.x, x_fix]
    assert np.all(x >= -1e-9)
    assert np.abs(W @ x + wm.g).max() <= 1e-7 * np.abs(wm.g).max()
    # Without the fixels no compressive contact forces hold the tower.
    assert not lp.solve(np.zeros(n_c), A_eq=W[:, :n_c], b_eq=-wm.g).ok


def test_below_the_threshold_the_fixel_lp_keeps_its_form():
    """Models with fewer regions than the threshold (every test scene) keep the LP with
    the ``|ds| <= u`` rows: the solve record names no method."""
    parts, asm, tol, contacts, cand = _scene(4)
    assert len(cand.regions) < fixel_lp.SPLIT_SIMPLEX_MIN_REGIONS
    syn = synthesize(asm, contacts, cand, tol, SynthesisSettings(mode="gravity"))
    assert syn.ok
    assert all("method" not in s for s in syn.solves)


def _robust_with_objectives(monkeypatch, asm, contacts, cand, tol, shared: bool):
    """Robust synthesis, and the optimum of each of its 13 load cases' LP solves (on the
    one shared LP: in the split form its working set of regions, priced, stands for it)."""
    objectives = []
    real = fixel_lp._SplitCases.solve

    def solve(self, b_eq):
        res = real(self, b_eq)
        objectives.append(res.objective)
        return res

    monkeypatch.setattr(fixel_lp._SplitCases, "solve", solve)
    syn = synthesize(asm, contacts, cand, tol, SynthesisSettings(mode="robust", shared_cases=shared))
    monkeypatch.setattr(fixel_lp._SplitCases, "solve", real)
    return syn, objectives


@pytest.mark.parametrize("shared", [False, True])
def test_robust_load_cases_in_the_split_form_are_verified(monkeypatch, shared):
    """Robust mode (13 load cases on one warm-started LP: each case's fixels kept for the
    next, or with ``shared_cases`` one LP whose used regions get cheaper) with the
    threshold lowered: every case is solved in the split form; the first
    case, the same LP in both forms, has the unsplit optimum (1e-6 relative); the fixture
    is verified and holds all 13 load cases, its forces balancing the weight."""
    _needs_highspy()
    parts, asm, tol, contacts, cand = _scene(6)
    unsplit, obj0 = _robust_with_objectives(monkeypatch, asm, contacts, cand, tol, shared)
    assert unsplit.ok, unsplit.message
    cases = [s for s in unsplit.solves if s["lp"] != "gravity-forces"]
    assert len(cases) == 13 and all(s.get("method") is None for s in cases)

    monkeypatch.setattr(fixel_lp, "SPLIT_SIMPLEX_MIN_REGIONS", 1)
    syn, obj1 = _robust_with_objectives(monkeypatch, asm, contacts, cand, tol, shared)
    assert syn.ok, syn.message
    split = [s for s in syn.solves if s["lp"] != "gravity-forces"]
    assert [s["lp"] for s in split] == [s["lp"] for s in cases]
    assert all(s.get("method") == SPLIT for s in split)
    assert obj1[0] == pytest.approx(obj0[0], rel=1e-6)
    assert syn.verification.cases_held == syn.verification.cases_total == 13
    _assert_fixel_forces_balance(asm, contacts, syn.fixels)


def _assert_same_13_optima(asm, contacts, result, objectives, reference, ref_objectives):
    """Both robust runs succeed; ``result``'s 13 case optima equal ``reference``'s (1e-6
    relative), its fixture holds all 13 cases and its fixel forces balance the weight."""
    assert result.ok and reference.ok, (result.message, reference.message)
    n_cases = len([s for s in result.solves if s["lp"] != "gravity-forces"])
    assert n_cases == 13
    assert objectives[:n_cases] == pytest.approx(ref_objectives[:n_cases], rel=1e-6)
    assert result.verification.cases_held == result.verification.cases_total == 13
    _assert_fixel_forces_balance(asm, contacts, result.fixels)


def test_split_robust_cases_without_cost_perturbation_keep_every_optimum(monkeypatch):
    """The split robust LP's warm re-solves run without HiGHS' cost perturbation
    (``warmlp.WARM_COST_PERTURBATION``): with the threshold lowered, every one of the 13
    load cases reaches the optimum it has with HiGHS' default perturbation (1e-6
    relative), the fixture is verified, holds all 13 cases and balances the weight.
    Below the threshold the shared LP keeps the default (its pivot path and answers)."""
    from fixturing.core import warmlp

    _needs_highspy()
    parts, asm, tol, contacts, cand = _scene(6)
    made = []
    real_init = warmlp.SharedMatrixLP.__init__

    def init(self, *a, **kw):
        real_init(self, *a, **kw)
        made.append(self)

    monkeypatch.setattr(warmlp.SharedMatrixLP, "__init__", init)
    synthesize(asm, contacts, cand, tol, SynthesisSettings(mode="robust"))
    assert made and made[0].perturb  # the fixel LP below the threshold: HiGHS' default

    monkeypatch.setattr(fixel_lp, "SPLIT_SIMPLEX_MIN_REGIONS", 1)
    made.clear()
    monkeypatch.setattr(warmlp, "WARM_COST_PERTURBATION", 1.0)  # HiGHS' default multiplier
    perturbed, obj0 = _robust_with_objectives(monkeypatch, asm, contacts, cand, tol, False)
    assert not made[0].perturb
    monkeypatch.setattr(warmlp, "WARM_COST_PERTURBATION", 0.0)
    plain, obj1 = _robust_with_objectives(monkeypatch, asm, contacts, cand, tol, False)
    h = made[-2]._h  # the fixel LP's model (the last one made is verification's)
    assert h is not None and h.getOptionValue("dual_simplex_cost_perturbation_multiplier")[1] == 0.0
    _assert_same_13_optima(asm, contacts, plain, obj1, perturbed, obj0)


def test_split_robust_cases_start_with_the_kept_fixels_in_the_basis(monkeypatch):
    """On the split path each case's new kept fixels enter the basis in place of their
    regions' forces before the next case (``_KeptCases._kept_into_basis``): the
    exchanges are made, and every one of the 13 cases reaches the optimum it has
    without them (1e-6 relative); the fixture is verified, holds all 13 cases and
    balances the weight."""
    from fixturing.core import warmlp

    _needs_highspy()
    parts, asm, tol, contacts, cand = _scene(6)
    monkeypatch.setattr(fixel_lp, "SPLIT_SIMPLEX_MIN_REGIONS", 1)
    swaps = []
    real_swap = warmlp.SharedMatrixLP.swap_into_basis

    def swap(self, leaving, entering):
        swaps.append(real_swap(self, leaving, entering))
        return swaps[-1]

    monkeypatch.setattr(warmlp.SharedMatrixLP, "swap_into_basis", swap)
    with_swap, obj1 = _robust_with_objectives(monkeypatch, asm, contacts, cand, tol, False)
    assert swaps and sum(swaps) > 0
    monkeypatch.setattr(fixel_lp._KeptCases, "_kept_into_basis", lambda self, added, first: None)
    plain, obj0 = _robust_with_objectives(monkeypatch, asm, contacts, cand, tol, False)
    _assert_same_13_optima(asm, contacts, with_swap, obj1, plain, obj0)
