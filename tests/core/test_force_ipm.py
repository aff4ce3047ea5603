"""The force LP of large frictionless models by interior point.

From ``stability.FORCE_IPM_MIN_POINTS`` contact point columns on, the force
LP is solved by HiGHS' interior-point method (no crossover, no presolve)
before the simplex; its point is kept only when it is optimal and balances
gravity.  The tests lower the threshold so that small models take that
path, and check the physics independently of the wrench matrix: every part
is in force and moment balance with compressive forces, the verdict and the
free motions are those of the simplex path, and a model that falls still
gets its fall-down motion (the simplex decides after the interior point).
"""

from __future__ import annotations

import numpy as np
import pytest

from fixturing.core import lp, stability
from fixturing.core.polyhedron import box_part

pytestmark = pytest.mark.skipif(lp.highspy is None, reason="the interior-point path needs highspy")


def _standing_tower(n=12):
    rng = np.random.default_rng(7)
    return [box_part(f"Box{k}", (20, 16, 10), (rng.uniform(-1, 1), rng.uniform(-1, 1), 10 * k))
            for k in range(n)]


def _wall(per_row=4, rows=3):
    out = []
    for r in range(rows):
        x0 = 0.0 if r % 2 == 0 else -12.5
        for k in range(per_row + (r % 2)):
            out.append(box_part(f"B{r}_{k}", (25, 12, 8), (x0 + 25 * k, 0, 8 * r)))
    return out


def _lps(result):
    return [s["lp"] for s in result.stability.solves]


def _free(result):
    return sorted((m.part, m.kind, m.text) for m in result.stability.free)


@pytest.mark.parametrize("scene", [_standing_tower, _wall])
def test_interior_forces_balance_every_part(phys, monkeypatch, scene):
    parts = [phys.floor()] + scene()
    simplex = phys.analyse(parts)
    assert "force-ipm" not in _lps(simplex)  # small models: the simplex as before
    monkeypatch.setattr(stability, "FORCE_IPM_MIN_POINTS", 0)
    r = phys.analyse(parts)
    assert _lps(r)[0] == "force-ipm"
    assert "force" not in _lps(r)  # the interior point certified it: no simplex
    rec = r.stability.solves[0]
    assert rec["status"] == lp.OPTIMAL and rec["residual"] <= 1e-6
    assert r.verdict == simplex.verdict == "neutral"
    phys.check_equilibrium(r)
    assert _free(r) == _free(simplex)
    assert r.stability.coupled_free == simplex.stability.coupled_free
    # The floor carries the whole weight (its contacts are horizontal faces).
    total = sum(p.mass for p in parts if not p.fixed) * phys.G
    floor = r.assembly.index("Floor")
    on_floor = sum(float(f.sum()) for c, f in zip(r.contacts, r.contact_forces()) if floor in (c.a, c.b))
    assert np.isclose(on_floor, total, rtol=1e-6)

def test_falling_model_is_decided_by_the_simplex(phys, monkeypatch):
    boxes = [box_part(n, (10, 10, 10), (4 * k, 0, 10 * k)) for k, n in enumerate("ABC")]
    parts = [phys.floor()] + boxes
    before = phys.analyse(parts)
    monkeypatch.setattr(stability, "FORCE_IPM_MIN_POINTS", 0)
    r = phys.analyse(parts)
    names = _lps(r)
    assert names[0] == "force-ipm" and r.stability.solves[0]["status"] != lp.OPTIMAL
    assert "force" in names  # the simplex proved it infeasible
    assert r.verdict == before.verdict == "unstable"
    phys.check_fall_motion(r)
    assert sorted(m.part for m in r.stability.motion) == sorted(m.part for m in before.stability.motion)


def test_scipy_backend_keeps_the_simplex(phys, monkeypatch):
    monkeypatch.setattr(stability, "FORCE_IPM_MIN_POINTS", 0)
    r = phys.analyse([phys.floor()] + _standing_tower(4), backend="scipy")
    assert "force-ipm" not in _lps(r)
    phys.check_equilibrium(r)


def test_elastic_rows_certify_when_the_plain_interior_point_stops(phys, monkeypatch):
    """When the first interior-point solve stops without an answer, the elastic LP's forces are kept."""
    parts = [phys.floor()] + _standing_tower(8)
    monkeypatch.setattr(stability, "FORCE_IPM_MIN_POINTS", 0)
    real = lp.solve

    def stopping(*a, presolve=True, **kw):
        res = real(*a, presolve=presolve, **kw)
        if not presolve:  # the plain solve: as when HiGHS reports no progress
            return lp.LPResult(status=lp.ERROR, solver=res.solver, detail="no progress", size=res.size)
        return res

    monkeypatch.setattr(stability.lp, "solve", stopping)
    r = phys.analyse(parts)
    recs = [s for s in r.stability.solves if s["lp"].startswith("force")]
    assert [s["lp"] for s in recs] == ["force-ipm", "force-ipm"]
    assert recs[0]["status"] == lp.ERROR
    assert recs[1]["method"].endswith("elastic rows") and recs[1]["status"] == lp.OPTIMAL
    assert r.verdict == "neutral"
    phys.check_equilibrium(r)
    # Forces are per contact point of W only (the elastic columns are dropped).
    assert len(r.stability.forces) == r.stability.wrench.n_columns
