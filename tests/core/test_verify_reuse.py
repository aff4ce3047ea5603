"""Verification reuses gravity forces it is given, only after checking them itself.

A toppling 6-box tower's gravity fixture: forces that balance gravity on
verification's own matrix hold the gravity case without its LP and give the
same verdict and messages; forces that do not balance, or pull, are
ignored and the LP runs as without them.
"""

from __future__ import annotations

import copy

import numpy as np
import pytest

from fixturing.core import lp, verification
from fixturing.core.contacts import find_contacts
from fixturing.core.model import Assembly
from fixturing.core.polyhedron import box_part
from fixturing.core.regions import RegionSettings, build_candidates
from fixturing.core.synthesis import SynthesisSettings, synthesize
from fixturing.core.tolerance import Tolerances
from fixturing.core.verification import verify, with_fixels
from fixturing.core.warmlp import SharedMatrixLP


class _Counting(SharedMatrixLP):
    calls = 0

    def solve(self, b_eq):
        type(self).calls += 1
        return super().solve(b_eq)


@pytest.fixture
def tower():
    parts = [box_part("Floor", (200, 200, 10), (-100, -100, -10), fixed=True)]
    parts += [box_part(f"B{i}", (20, 20, 10), (-10 + 12.0 * i, -10, 10 * i)) for i in range(6)]
    asm = Assembly(parts)
    tol = Tolerances().resolved(asm.size)
    contacts = find_contacts(asm, tol).contacts
    cand = build_candidates(asm, contacts, tol.gap, RegionSettings())
    return asm, tol, contacts, cand


def _same(a, b):
    assert (a.ok, a.verdict, a.messages, a.free_text, a.cases_held, a.cases_total) == \
        (b.ok, b.verdict, b.messages, b.free_text, b.cases_held, b.cases_total)


def test_given_gravity_forces_replace_the_gravity_lp_only_when_they_balance(tower, monkeypatch):
    asm, tol, contacts, cand = tower
    monkeypatch.setattr(verification, "SharedMatrixLP", _Counting)
    syn = synthesize(asm, contacts, cand, tol, SynthesisSettings(mode="gravity"))
    assert syn.ok, syn.message
    # The synthesis handed verification its gravity forces: no case LP was solved there.
    assert _Counting.calls == 0
    fixels = syn.fixels
    wm = with_fixels(asm, None, contacts, fixels)
    cases = [("gravity", wm.g)]
    _Counting.calls = 0
    plain = verify(asm, contacts, fixels, cand, tol, cases)
    assert plain.ok and _Counting.calls == 1
    # Least fixel force (as the synthesis' LP) on the same matrix: another equilibrium.
    cost = np.zeros(wm.n_columns)
    cost[len(wm.point_contact) - len(fixels):] = 1.0
    x = lp.solve(cost, A_eq=wm.W, b_eq=-wm.g).x
    # It balances the weight: fixel and contact forces on every box's six rows.
    assert np.linalg.norm(wm.W @ np.maximum(x, 0) + wm.g) <= 1e-9 * np.linalg.norm(wm.g)
    _Counting.calls = 0
    reused = verify(asm, contacts, fixels, cand, tol, cases, gravity_x=x)
    assert _Counting.calls == 0
    _same(reused, plain)
    assert reused.residual <= tol.lp_feasibility
    # Forces that do not balance gravity (twice the weight), or that pull: the LP decides.
    pulling = x.copy()
    pulling[int(np.argmax(x))] *= -1.0
    for bad in (2.0 * x, pulling, x[:-1]):
        _Counting.calls = 0
        out = verify(asm, contacts, fixels, cand, tol, cases, gravity_x=bad)
        assert _Counting.calls == 1
        _same(out, plain)
        assert out.residual == plain.residual


def test_the_synthesis_matrix_of_the_fixels_is_verifications_own(tower, monkeypatch):
    """The gravity-forces LP's matrix, handed to verification, is entry for entry the
    one verification builds for those fixels; given it, verification builds none and
    answers the same.  A matrix of other fixels (one column short) is not used."""
    asm, tol, contacts, cand = tower
    from fixturing.core import synthesis

    seen = []
    real_verify = synthesis.verify

    def spy(*args, **kw):
        seen.append((args, kw))
        return real_verify(*args, **kw)

    monkeypatch.setattr(synthesis, "verify", spy)
    syn = synthesize(asm, contacts, cand, tol, SynthesisSettings(mode="gravity"))
    assert syn.ok, syn.message
    args, kw = seen[-1]
    given, key = kw["fixel_wrench"]
    fixels = args[2]
    assert np.array_equal(key, verification.fixel_key(fixels))
    own = with_fixels(asm, None, contacts, fixels)
    assert given.W.shape == own.W.shape
    assert (given.W != own.W).nnz == 0 and np.array_equal(given.g, own.g)
    cases = [("gravity", own.g)]
    built = []
    real_with = verification.with_fixels

    def counting(*a, **k):
        built.append(1)
        return real_with(*a, **k)

    monkeypatch.setattr(verification, "with_fixels", counting)
    plain = verify(asm, contacts, fixels, cand, tol, cases)
    assert len(built) == 1
    built.clear()
    reused = verify(asm, contacts, fixels, cand, tol, cases, fixel_wrench=(given, key))
    assert not built
    assert reused == plain
    # A matrix of one fixel fewer, or of other fixels with the same count (one moved
    # along its face): not used, the matrix is built here and the answer is the same.
    short = real_with(asm, None, contacts, fixels[:-1])
    moved = [copy.copy(f) for f in fixels]
    moved[0].point = moved[0].point + 1.0 * np.cross(moved[0].normal, [0.0, 0.0, 1.0] if abs(
        moved[0].normal[2]) < 0.9 else [1.0, 0.0, 0.0])
    other = real_with(asm, None, contacts, moved)
    for wrong in ((short, verification.fixel_key(fixels[:-1])), (other, verification.fixel_key(moved))):
        built.clear()
        out = verify(asm, contacts, fixels, cand, tol, cases, fixel_wrench=wrong)
        assert out == plain
        assert len(built) == 1
