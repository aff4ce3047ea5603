"""The certificate that no zero-work motion exists, built from the load cases' forces.

:func:`fixturing.core.stability.zero_work_parts` maximises ``+-t^T q`` over
the zero-work cone.  Given compressive forces of several load cases (their
sum balances about ``k g``: robust mode's disturbances cancel in pairs) it
first builds points ``W c + l g + S m = -+t + e`` with ``c >= 0`` by least
squares on the columns those forces load; when ``|e|_1`` is far below the
LPs' threshold both LPs would find nothing, so they are not solved.  These
tests check the points against the mechanics computed here, that the LPs'
optima really are below the bound the points give, that verification
gives the same answer with and without the certificate on robust fixtures
of a wall with a loose brick, of a toppling tower and of a cylinder
standing on a box (a spin axis: there the spin columns ``S m`` carry the
functional's moment about it, which no contact can), and that the
certificate is refused where a part can still move with zero work (one way
only), where the forces do not span the rows, and where the residual is
above its limit: then the LPs decide, as before.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from fixturing.core import lp, stability
from fixturing.core.contacts import find_contacts
from fixturing.core.fixel_lp import load_cases
from fixturing.core.fixels import Fixel
from fixturing.core.model import Assembly
from fixturing.core.polyhedron import box_part, cylinder_part
from fixturing.core.stability import _zero_work_cone, zero_work_parts, zero_work_points
from fixturing.core.synthesis import SynthesisSettings
from fixturing.core.tolerance import Tolerances
from fixturing.core.verification import _cases_held, verify, with_fixels

from test_level_sweep import _fixture, _toppling_tower, _wall_with_a_loose_brick


def _t(wm):
    """The zero-work LPs' random functional (the same seed as :func:`zero_work_parts`)."""
    return np.random.default_rng(12345).normal(size=len(wm.g))


def _robust(parts):
    asm, tol, contacts, cand, syn = _fixture(parts, "robust")
    assert syn.ok, syn.message
    assert syn.verification.verdict == stability.STABLE
    wm = with_fixels(asm, None, contacts, syn.fixels)
    settings = SynthesisSettings(mode="robust")
    cases = load_cases(asm, wm.g, wm.row_of_part, settings, wm.length_scale, wm.force_scale,
                       wm.spin_axes, wm.row_scale, tol)
    held, total, _, sums = _cases_held(wm, cases, tol, None, [])
    assert held == total == 13
    return asm, tol, contacts, cand, syn, wm, sums


@pytest.fixture(scope="module")
def wall_robust():
    return _robust(_wall_with_a_loose_brick())


@pytest.fixture(scope="module")
def tower_robust():
    return _robust(_toppling_tower())


def _cylinder_on_a_box():
    """A cylinder standing on a box on the floor: a body of revolution (one spin axis, Z)."""
    return [box_part("Floor", (200, 200, 10), (-100, -100, -10), fixed=True),
            box_part("Box", (20, 20, 10), (0, 0, 0)),
            cylinder_part("Cyl", 5, 20, (10, 10, 10), (0, 0, 1))]


@pytest.fixture(scope="module")
def cylinder_robust():
    return _robust(_cylinder_on_a_box())


def _lp_optimum(wm, sign, t):
    A, b = _zero_work_cone(wm)
    nq = len(wm.g)
    res = lp.solve(-sign * t, A_ub=A, b_ub=b, lb=-np.ones(nq), ub=np.ones(nq))
    assert res.ok
    return -res.objective


@pytest.mark.parametrize("name", ["wall_robust", "tower_robust", "cylinder_robust"])
def test_points_balance_the_functional_and_bound_the_lps(name, request):
    asm, tol, contacts, cand, syn, wm, (forces, loads) = request.getfixturevalue(name)
    t = _t(wm)
    # The summed loads are 13 g: the twelve disturbances cancel in pairs.
    assert np.allclose(loads, 13.0 * wm.g, rtol=0.0, atol=1e-12 * np.abs(wm.g).max())
    assert np.linalg.norm(wm.W @ forces + loads) <= 1e-8 * np.linalg.norm(loads)
    points = zero_work_points(wm, t, forces, loads, tol)
    assert points is not None
    limit = tol.certificate_share * tol.zero_work * np.abs(t).sum()
    for sign, (c, l, m, S) in zip((1.0, -1.0), points):
        assert np.all(c >= 0) and l >= 0
        e = wm.W @ c + l * wm.g + S @ m + sign * t
        assert np.abs(e).sum() <= limit
        # The bound itself: over the zero-work cone s t^T q <= |e|_1, so the LP finds
        # (to its own feasibility tolerance) nothing above it, and no motion.
        assert _lp_optimum(wm, sign, t) <= np.abs(e).sum() + 1e-7 * np.abs(t).sum()
    solves: list = []
    assert zero_work_parts(wm, tol, solves, case_forces=(forces, loads)) == []
    assert [s["lp"] for s in solves] == ["zero-work-certificate"]  # no LP ran
    solves = []
    assert zero_work_parts(wm, tol, solves) == []
    assert [s["lp"] for s in solves] == ["zero-work", "zero-work"]


@pytest.mark.parametrize("name", ["wall_robust", "tower_robust", "cylinder_robust"])
def test_verification_with_the_certificate_is_the_verification_with_the_lps(name, request, monkeypatch):
    asm, tol, contacts, cand, syn, wm, sums = request.getfixturevalue(name)
    cases = load_cases(asm, wm.g, wm.row_of_part, SynthesisSettings(mode="robust"), wm.length_scale,
                       wm.force_scale, wm.spin_axes, wm.row_scale, tol)
    lps = []  # the zero-work LPs build their cone first (the case LPs do not)
    real = stability._zero_work_cone
    monkeypatch.setattr(stability, "_zero_work_cone", lambda wm: lps.append(1) or real(wm))
    certified = verify(asm, contacts, syn.fixels, cand, tol, cases=cases)
    assert lps == []  # the certificate held: the zero-work LPs did not run
    monkeypatch.setattr(stability, "_zero_work_certificate", lambda *a, **k: False)
    with_lps = verify(asm, contacts, syn.fixels, cand, tol, cases=cases)
    assert lps == [1]
    assert certified.ok and certified == with_lps
    assert certified.verdict == stability.STABLE and certified.cases_held == 13


def test_the_spin_columns_carry_the_functional_about_the_cylinders_axis(cylinder_robust):
    """Frictionless contacts and fixels on a body of revolution push through its axis or along
    it, so no column of ``W`` has a moment about that axis: the functional's component there
    is carried by the spin columns ``S m`` alone (the spin rows keep the LPs from turning
    the cylinder), and without them the residual is that component, far above the limit."""
    asm, tol, contacts, cand, syn, wm, (forces, loads) = cylinder_robust
    (p, axes), = wm.spin_axes.items()
    assert asm.parts[p].name == "Cyl" and len(axes) == 1 and abs(axes[0][2]) == 1.0
    rows = slice(wm.row_of_part[p] + 3, wm.row_of_part[p] + 6)
    assert any(f.part == p for f in syn.fixels)  # the fixture holds the cylinder itself
    spin = axes[0] @ wm.W.toarray()[rows]
    assert np.abs(spin).max() <= 1e-12 * np.abs(wm.W).max()
    t = _t(wm)
    about = abs(axes[0] @ t[rows])
    limit = tol.certificate_share * tol.zero_work * np.abs(t).sum()
    assert about > 1e3 * limit
    for sign, (c, l, m, S) in zip((1.0, -1.0), zero_work_points(wm, t, forces, loads, tol)):
        assert S.shape[1] == 1 and np.isclose(abs(m[0]), about, rtol=1e-9)
        assert np.abs(wm.W @ c + l * wm.g + S @ m + sign * t).sum() <= limit
        assert np.abs(wm.W @ c + l * wm.g + sign * t).sum() >= about * (1 - 1e-9)


def _fixel(part, point, normal):
    return Fixel(part=part, face="Face", point=np.asarray(point, float), normal=np.asarray(normal, float),
                 force=0.0, region=-1)


def _box_free_one_way(side: float):
    """A 10 mm box on a floor, pressed down by three fixels and held on both Y faces and on one
    X face: it can still slide away from that face (along ``side`` X, one way only) with zero work."""
    x_face = 0.0 if side > 0 else 10.0
    fixels = [_fixel(1, (2, 2, 10), (0, 0, -1)), _fixel(1, (8, 3, 10), (0, 0, -1)),
              _fixel(1, (5, 8, 10), (0, 0, -1)),
              _fixel(1, (2, 0, 5), (0, 1, 0)), _fixel(1, (8, 0, 5), (0, 1, 0)),
              _fixel(1, (2, 10, 5), (0, -1, 0)), _fixel(1, (8, 10, 5), (0, -1, 0)),
              _fixel(1, (x_face, 5, 5), (side, 0, 0))]
    parts = [box_part("Floor", (200, 200, 10), (-100, -100, -10), fixed=True),
             box_part("Box", (10, 10, 10), (0, 0, 0))]
    asm = Assembly(parts)
    tol = Tolerances().resolved(asm.size)
    contacts = find_contacts(asm, tol).contacts
    return tol, with_fixels(asm, None, contacts, fixels)


@pytest.mark.parametrize("side", [1.0, -1.0])
def test_a_box_free_one_way_is_refused_and_the_lps_find_it(side):
    tol, wm = _box_free_one_way(side)
    t = _t(wm)
    # Forces that load every column (the X fixel's push is balanced by nothing: they are
    # not an equilibrium of a multiple of gravity on their own), and a correct base: the
    # gravity equilibrium plus every held pair of pushes.
    everything = (np.ones(wm.n_columns), -(wm.W @ np.ones(wm.n_columns)))
    assert zero_work_points(wm, t, *everything, tol) is None
    solves: list = []
    assert zero_work_parts(wm, tol, solves, case_forces=everything) == [1]
    assert [s["lp"] for s in solves] == ["zero-work-certificate", "zero-work", "zero-work"]
    assert solves[0]["status"] == "not certified"
    # One way only: the LP of one sign finds the slide, the other's optimum is 0.
    optima = sorted(_lp_optimum(wm, s, t) for s in (1.0, -1.0))
    assert optima[0] <= 1e-9 and optima[1] > tol.zero_work * np.abs(t).sum()


def test_forces_that_do_not_span_the_rows_are_refused(tower_robust):
    """The gravity case's forces alone load too few columns: the factorisation is singular
    (or its points miss the rows), and the LPs say there is no motion."""
    asm, tol, contacts, cand, syn, wm, sums = tower_robust
    x = stability.equilibrium_forces(wm, tol, [])[0]
    assert np.count_nonzero(x > tol.certificate_support * x.max()) < len(wm.g)
    t = _t(wm)
    points = zero_work_points(wm, t, x, wm.g, tol)
    limit = tol.certificate_share * tol.zero_work * np.abs(t).sum()
    assert points is None or any(np.abs(wm.W @ c + l * wm.g + S @ m + s * t).sum() > limit
                                 for s, (c, l, m, S) in zip((1.0, -1.0), points))
    solves: list = []
    assert zero_work_parts(wm, tol, solves, case_forces=(x, wm.g)) == []
    assert [s["lp"] for s in solves] == ["zero-work-certificate", "zero-work", "zero-work"]


def test_a_residual_above_the_limit_is_refused(wall_robust):
    """The same points, with a limit below their residual: not accepted; the LPs decide."""
    asm, tol, contacts, cand, syn, wm, (forces, loads) = wall_robust
    t = _t(wm)
    points = zero_work_points(wm, t, forces, loads, tol)
    worst = max(np.abs(wm.W @ c + l * wm.g + S @ m + s * t).sum()
                for s, (c, l, m, S) in zip((1.0, -1.0), points))
    assert worst > 0
    share = 0.5 * worst / (tol.zero_work * np.abs(t).sum())
    strict = replace(tol, certificate_share=share)
    solves: list = []
    assert zero_work_parts(wm, strict, solves, case_forces=(forces, loads)) == []
    assert [s["lp"] for s in solves] == ["zero-work-certificate", "zero-work", "zero-work"]
    assert solves[0]["status"] == "not certified"
