"""Verification reuses the robust synthesis' forces of every load case, after checking them.

The LP sequence solved each load case; :func:`fixturing.core.fixel_lp._case_forces`
maps that case's forces onto the columns verification builds (contacts,
then fixels).  Verification accepts them for the case only after the check
its own LP's answer gets (compressive, balancing the case on its own
matrix); a case whose forces fail it is solved by its LP as before.  These
tests check the forces against the mechanics here, that the answer is the
same as with verification's own LPs (also where a case's fixels repeat kept
ones and are merged into them), and that wrong forces are refused, the limit
of the check itself pinned.
"""

from __future__ import annotations

import numpy as np
import pytest

from fixturing.core import fixel_lp, stability, synthesis, verification
from fixturing.core.contacts import find_contacts
from fixturing.core.model import Assembly
from fixturing.core.regions import RegionSettings, build_candidates
from fixturing.core.synthesis import SynthesisSettings, synthesize
from fixturing.core.tolerance import Tolerances
from fixturing.core.verification import verify, with_fixels
from fixturing.core.warmlp import SharedMatrixLP

from test_level_sweep import _toppling_tower, _wall_with_a_loose_brick


def _robust(parts, monkeypatch, **settings):
    asm = Assembly(parts)
    tol = Tolerances().resolved(asm.size)
    contacts = find_contacts(asm, tol).contacts
    cand = build_candidates(asm, contacts, tol.gap, RegionSettings())
    seqs = []
    real = fixel_lp.lp_sequence
    monkeypatch.setattr(synthesis.fixel_lp, "lp_sequence", lambda *a, **k: seqs.append(real(*a, **k)) or seqs[-1])
    syn = synthesize(asm, contacts, cand, tol, SynthesisSettings(mode="robust", **settings))
    assert syn.ok, syn.message
    problem = fixel_lp.fixel_problem(asm, contacts, cand, tol, SynthesisSettings(mode="robust"), None)
    return asm, tol, contacts, cand, syn, seqs[-1], problem.cases


def _count_solves(monkeypatch):
    calls = []
    real = SharedMatrixLP.solve
    monkeypatch.setattr(SharedMatrixLP, "solve", lambda self, b: calls.append(1) or real(self, b))
    return calls


@pytest.mark.parametrize("parts", [_wall_with_a_loose_brick, _toppling_tower])
def test_each_case_forces_balance_their_case_and_replace_its_lp(parts, monkeypatch):
    asm, tol, contacts, cand, syn, seq, cases = _robust(parts(), monkeypatch)
    assert len(seq.case_forces) == len(cases) == 13
    wm = with_fixels(asm, None, contacts, syn.fixels)
    for (name, g), x in zip(cases, seq.case_forces):
        # Compressive (to the LP's feasibility, as verification accepts them), on the
        # contacts and the fixels found up to that case, and balancing the case's wrench
        # on verification's own matrix far inside its limit.
        assert x is not None and len(x) <= wm.n_columns, name
        assert x.min() >= -tol.lp_feasibility * max(float(np.abs(x).max()), 1.0), (name, x.min())
        full = np.r_[x, np.zeros(wm.n_columns - len(x))]
        assert np.linalg.norm(wm.W @ full + g) <= 1e-9 * np.linalg.norm(g), name
    calls = _count_solves(monkeypatch)
    reused = verify(asm, contacts, syn.fixels, cand, tol, cases, case_x=seq.case_forces)
    assert calls == [1]  # gravity's LP only (no gravity_x given): no disturbance's LP
    own = verify(asm, contacts, syn.fixels, cand, tol, cases)
    assert len(calls) == 1 + 13
    assert reused.ok and reused == own and reused.cases_held == 13


def _relative_residual(wm, x, g):
    full = np.r_[x, np.zeros(wm.n_columns - len(x))]
    return np.linalg.norm(wm.W @ full + g) / np.linalg.norm(g)


def test_the_acceptance_limit_is_the_lp_feasibility_residual(monkeypatch):
    """One case's forces scaled so that they miss their case by about ten times
    ``lp_feasibility`` (relative to the load) are refused, its LP runs; another's scaled
    to about a tenth of it are accepted, no LP for it.  A limit more than ten times
    looser or tighter than the tolerance object's changes which LPs run."""
    asm, tol, contacts, cand, syn, seq, cases = _robust(_wall_with_a_loose_brick(), monkeypatch)
    wm = with_fixels(asm, None, contacts, syn.fixels)
    limit = tol.lp_feasibility
    offered = list(seq.case_forces)
    offered[4] = (1.0 + 10.0 * limit) * offered[4]
    offered[9] = (1.0 + 0.1 * limit) * offered[9]
    far = _relative_residual(wm, offered[4], cases[4][1])
    near = _relative_residual(wm, offered[9], cases[9][1])
    assert 5.0 * limit < far < 20.0 * limit  # the scaling moves W x by its own share of g
    assert 0.05 * limit < near < 0.2 * limit
    solved = []
    real = SharedMatrixLP.solve
    monkeypatch.setattr(SharedMatrixLP, "solve", lambda self, b: solved.append(-b) or real(self, b))
    checked = verify(asm, contacts, syn.fixels, cand, tol, cases, case_x=offered)
    # Gravity's LP (no gravity_x given) and case 4's; never case 9's.
    assert len(solved) == 2
    assert np.array_equal(solved[0], cases[0][1]) and np.array_equal(solved[1], cases[4][1])
    assert checked == verify(asm, contacts, syn.fixels, cand, tol, cases)
    assert checked.ok and checked.cases_held == 13


def test_a_repeated_fixels_force_goes_to_the_fixel_it_repeats(monkeypatch):
    """With one LP shared by every case (``shared_cases``) each case extracts its fixels
    afresh, and those that repeat a kept fixel (within the gap, same normal) are merged
    into it: the case's force there is mapped to the nearest fixel.  On the toppling tower
    the upward push's fixel forces all come from such repeats, and every case's mapped
    forces still balance it on verification's matrix, so no disturbance's LP is run."""
    merges = []
    real = fixel_lp._case_forces

    def spy(one, x, new, added, kept):
        ids = {id(f) for f in added}
        merges.append(([f for f in new if id(f) not in ids], list(kept)))
        return real(one, x, new, added, kept)

    monkeypatch.setattr(fixel_lp, "_case_forces", spy)
    asm, tol, contacts, cand, syn, seq, cases = _robust(_toppling_tower(), monkeypatch, shared_cases=True)
    assert len(merges) == len(seq.case_forces) == len(cases) == 13
    wm = with_fixels(asm, None, contacts, syn.fixels)
    for (name, g), x, (merged, kept) in zip(cases, seq.case_forces, merges):
        for f in merged:  # each repeats a kept fixel: same point to the gap, same normal
            assert any(np.linalg.norm(f.point - k.point) <= tol.gap and f.normal @ k.normal > tol.same_normal_cos
                       for k in kept), name
        assert x is not None and np.all(x >= 0), name
        full = np.r_[x, np.zeros(wm.n_columns - len(x))]
        assert np.linalg.norm(wm.W @ full + g) <= 1e-9 * np.linalg.norm(g), name
    # The upward push adds no fixel: every fixel force of that case is a merged repeat's,
    # mapped onto the kept fixels (the shared LP has no columns of its own for them).
    fz = [k for k, (name, _) in enumerate(cases) if name == "FZ+"][0]
    merged, kept = merges[fz]
    x = seq.case_forces[fz]
    n_contact = wm.n_columns - len(syn.fixels)  # one column per frictionless fixel
    assert merged and len(x) == n_contact + len(kept)
    on_fixels = x[n_contact:].sum()
    assert on_fixels > 0
    assert np.isclose(on_fixels, sum(f.force for f in merged) / wm.force_scale, rtol=1e-12)
    calls = _count_solves(monkeypatch)
    reused = verify(asm, contacts, syn.fixels, cand, tol, cases, case_x=seq.case_forces)
    assert calls == [1]  # gravity's LP only (no gravity_x given)
    assert reused == verify(asm, contacts, syn.fixels, cand, tol, cases)
    assert reused.ok and reused.cases_held == 13


def test_forces_that_fail_the_check_are_refused_and_the_lp_decides(monkeypatch):
    asm, tol, contacts, cand, syn, seq, cases = _robust(_wall_with_a_loose_brick(), monkeypatch)
    wrong = list(seq.case_forces)
    wrong[3] = 1.01 * wrong[3]  # 1 % too much force: the residual is far above the limit
    wrong[5] = wrong[5].copy()
    wrong[5][np.argmax(wrong[5])] *= -1.0  # a pulling contact
    wrong[7] = np.r_[wrong[7], np.zeros(10 ** 4)]  # longer than the matrix: not used
    wrong[8] = None
    calls = _count_solves(monkeypatch)
    checked = verify(asm, contacts, syn.fixels, cand, tol, cases, case_x=wrong)
    assert len(calls) == 1 + 4  # gravity's and exactly the four refused cases' LPs
    assert checked == verify(asm, contacts, syn.fixels, cand, tol, cases)
    assert checked.ok and checked.cases_held == 13


def test_a_case_no_fixture_holds_is_not_held_whatever_forces_are_offered(monkeypatch):
    """A 14th case, gravity plus five weights upwards on every brick (a net lift of four
    weights), offered the gravity case's forces: they balance gravity, not this case, so
    they are refused and its LP decides (the only LP beside gravity's); no compressive
    forces of the fixture hold it, so it is named as not held and the verdict is not ok,
    while the thirteen robust cases stay held: every offered force is checked, never
    trusted."""
    asm, tol, contacts, cand, syn, seq, cases = _robust(_wall_with_a_loose_brick(), monkeypatch)
    wm = with_fixels(asm, None, contacts, syn.fixels)
    up = np.zeros_like(wm.g)
    for p, r0 in wm.row_of_part.items():
        up[r0 + 2] = -5.0 * wm.g[r0 + 2]  # five weights upwards
    lifted = cases + [("lift", wm.g + up)]
    offered = list(seq.case_forces) + [seq.case_forces[0]]
    calls = _count_solves(monkeypatch)
    ver = verify(asm, contacts, syn.fixels, cand, tol, lifted, case_x=offered)
    assert len(calls) == 2  # gravity's LP (no gravity_x given) and the lift's
    assert not ver.ok and ver.cases_held == 13 and ver.cases_total == 14
    assert "load case lift is not held" in ver.messages
