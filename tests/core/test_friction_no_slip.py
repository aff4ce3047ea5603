"""The fall-down motion without slip (large cone models), against hand mechanics.

From :data:`fixturing.core.frictional.NO_SLIP_MIN_COLUMNS` cone columns on,
an assembly with no frictionless equilibrium is first searched for an
energy-lowering motion in which no contact slides.  Such a motion is
admissible for the friction cone of every coefficient, so when it exists
the assembly fails at any coefficient: it tips.  The tests lower the
threshold to 0 and check the physics: a box tips exactly when its centre of
mass passes the downhill edge, whatever the friction; a box that slides is
left to the cone's own LPs and keeps its threshold ``tan(theta)``.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from fixturing.core import frictional, stability
from fixturing.core.friction import FrictionSettings
from fixturing.core.frictional import MU_SEARCH_MAX
from fixturing.core.model import Assembly
from fixturing.core.pipeline import run_analysis
from test_friction_large import tower
from test_friction_stability import check_failure_motion, incline, run

CONE_LPS = {"force-ipm", "velocity", "velocity-ipm", "velocity-clean", "min-mu", "min-mu-ipm"}


@pytest.fixture
def no_slip_first(monkeypatch):
    monkeypatch.setattr(frictional, "NO_SLIP_MIN_COLUMNS", 0)


def _slip_and_normal_speeds(r):
    """Per contact point of the failure motion: normal and tangential relative speed."""
    asm, st = r.assembly, r.stability
    vel = {m.part: m for m in st.motion}

    def v(p, pts):
        m = vel.get(p)
        return np.zeros_like(pts) if (p < 0 or m is None) else m.v + np.cross(m.w, pts - asm.parts[p].com)

    out = []
    for ct in r.contacts:
        rel = v(ct.a, ct.points) - v(ct.b, ct.points)
        vn = rel @ ct.normal
        out.append((vn, np.linalg.norm(rel - np.outer(vn, ct.normal), axis=1)))
    top = max(np.abs(m.v).max() + np.abs(m.w).max() * asm.size for m in st.motion)
    return out, top


@pytest.mark.parametrize("delta", [-3.0, 3.0])
def test_tall_box_fails_at_any_coefficient_iff_it_tips(delta, no_slip_first):
    """A w x h box on an incline tips once tan(theta) > w / h, whatever the friction:
    the motion without slip exists exactly then.  Below that angle (mu = 0.8 tan(theta):
    the box slides) there is no such motion and the cone's LPs find the slide and the
    threshold tan(theta)."""
    w, h = 10.0, 40.0
    theta = math.degrees(math.atan(w / h)) + delta
    R, ramp, box = incline(theta, size=(w, 10, h))
    r = run([ramp, box], mu=0.8 * math.tan(math.radians(theta)))
    fr = r.stability.friction
    names = [s["lp"] for s in r.stability.solves]
    assert r.verdict == "unstable"
    check_failure_motion(r)
    assert "no-slip" in names
    (state,) = fr.states
    if delta > 0:
        assert fr.fails_at_any_mu and fr.min_mu_to_hold is None and not fr.min_mu_undecided
        assert state.state == "rocks" and state.points_open == 2 and state.points == 4
        m = r.stability.motion[0]
        assert abs(m.w @ (R @ np.array([0, 1.0, 0]))) > 0.99 * np.linalg.norm(m.w)  # about the edge
        ((vn, vt),), top = _slip_and_normal_speeds(r)
        assert np.all(vt <= 1e-7 * top) and np.all(vn >= -1e-7 * top)
        # Neither the cone's force and velocity LPs nor the bisection ran (on this
        # small model "force" is the cone's force LP).
        assert not (CONE_LPS | {"force"}) & set(names)
        # Even the largest coefficient the search tries does not hold it.
        assert run([ramp, box], mu=MU_SEARCH_MAX).verdict == "unstable"
    else:
        assert not fr.fails_at_any_mu
        assert state.state == "slides"
        assert fr.min_mu_to_hold == pytest.approx(math.tan(math.radians(theta)), abs=1e-6)
        assert run([ramp, box], mu=1.25 * math.tan(math.radians(theta))).verdict == "stable"


def test_box_held_by_friction_on_incline_is_stable_on_the_no_slip_path(no_slip_first):
    """mu = 1.25 tan(30 deg): the slide is resisted, the box stands; min_mu = tan(theta)."""
    R, ramp, box = incline(30.0)
    r = run([ramp, box], mu=1.25 * math.tan(math.radians(30.0)))
    assert r.verdict == "stable"
    assert not r.stability.friction.fails_at_any_mu
    assert r.stability.friction.min_mu_to_hold == pytest.approx(math.tan(math.radians(30.0)), abs=1e-6)


def test_toppling_tower_tips_at_any_coefficient_like_the_direct_path(monkeypatch):
    """Six boxes, each shifted 12 mm on a 20 mm box: the upper stack's centre of mass
    overhangs.  The no-slip path and the cone's own LPs (with the bisection up to
    MU_SEARCH_MAX) agree: unstable, the same boxes move, no coefficient holds; the
    no-slip motion slides nowhere and lowers the weight."""
    parts = tower(6, 12.0)
    monkeypatch.setattr(stability, "QP_MAX_POINTS", 0)
    monkeypatch.setattr(frictional, "NO_SLIP_MIN_COLUMNS", 10 ** 9)
    direct = run_analysis(Assembly(parts, friction=FrictionSettings(mu=0.5)), require_fixed=True)
    monkeypatch.setattr(frictional, "NO_SLIP_MIN_COLUMNS", 0)
    fast = run_analysis(Assembly(parts, friction=FrictionSettings(mu=0.5)), require_fixed=True)
    assert direct.verdict == fast.verdict == "unstable"
    assert direct.stability.friction.min_mu_to_hold is None and not direct.stability.friction.fails_at_any_mu
    fr = fast.stability.friction
    assert fr.fails_at_any_mu and fr.min_mu_to_hold is None and not fr.min_mu_undecided
    assert {m.part for m in fast.stability.motion} == {m.part for m in direct.stability.motion}
    # Only the frictionless force LPs ran before it ("force": the plain matrix).
    assert not CONE_LPS & {s["lp"] for s in fast.stability.solves}
    check_failure_motion(fast)
    speeds, top = _slip_and_normal_speeds(fast)
    for vn, vt in speeds:
        assert np.all(vt <= 1e-7 * top) and np.all(vn >= -1e-7 * top)
    assert all(s.state != "slides" for s in fr.states)
    assert "no coefficient of friction holds it" in fast.summary()


def test_contact_marked_frictionless_may_slide_in_the_no_slip_motion(no_slip_first):
    """A box on a 20 deg ramp marked Friction = 0 (mu = 0.5 elsewhere): that contact
    keeps no friction at any common coefficient, so the motion may slide there (and
    only there).  It slides down, and no coefficient holds it."""
    R, ramp, box = incline(20.0, ramp_friction=0.0)
    r = run([ramp, box], mu=0.5)
    fr = r.stability.friction
    assert r.verdict == "unstable"
    (state,) = fr.states
    assert state.state == "slides"
    assert state.direction @ (R @ np.array([-1.0, 0.0, 0.0])) > 0.95  # down the slope
    assert fr.fails_at_any_mu and fr.min_mu_to_hold is None
    assert "no coefficient of friction holds it (it tips, lifts off or slides where a part has " \
        "Friction = 0)" in r.summary()
    check_failure_motion(r)


def test_reports_say_no_coefficient_holds_a_tipping_tower(no_slip_first, tmp_path):
    """JSON: ``min_mu_to_hold`` null with ``min_mu_fails_at_any`` true; HTML: "none"; a
    frictionless run's JSON has no such key (unchanged)."""
    import json

    from fixturing.report.html import write_analysis_html
    from fixturing.report.jsonout import analysis_dict

    parts = tower(6, 12.0)
    r = run_analysis(Assembly(parts, friction=FrictionSettings(mu=0.5)), require_fixed=True)
    data = json.loads(json.dumps(analysis_dict(r), allow_nan=False))
    assert data["min_mu_to_hold"] is None and data["min_mu_fails_at_any"] is True
    assert data["failure"] is not None
    page = write_analysis_html(tmp_path / "r.html", r, pictures=[]).read_text()
    assert "none: it falls without slipping where friction acts (at any coefficient)" in page
    plain = run_analysis(Assembly(parts), require_fixed=True)
    assert "min_mu_fails_at_any" not in analysis_dict(plain)


def test_imprecise_interior_point_no_slip_solve_is_redone_with_crossover(no_slip_first, monkeypatch):
    """The interior-point method without crossover can end "unknown" on the no-slip LP
    (it did on the 1000-box toppling tower): the same LP is solved again with crossover
    and the tipping motion is found all the same."""
    from fixturing.core import lp

    real = lp.solve
    failed = []

    def imprecise(c, **kw):
        res = real(c, **kw)
        if kw.get("interior") and not kw.get("crossover") and not failed:
            failed.append(1)
            return lp.LPResult(status=lp.ERROR, detail="Unknown", size=res.size)
        return res

    monkeypatch.setattr(frictional.lp, "solve", imprecise)
    r = run_analysis(Assembly(tower(6, 12.0), friction=FrictionSettings(mu=0.5)), require_fixed=True)
    fr = r.stability.friction
    records = [s for s in r.stability.solves if s["lp"] == "no-slip"]
    assert failed and [s["status"] for s in records] == [lp.ERROR, lp.OPTIMAL]
    assert records[1]["method"] == "interior point, crossover"
    assert r.verdict == "unstable" and fr.fails_at_any_mu and fr.min_mu_to_hold is None
    check_failure_motion(r)


def test_no_slip_motion_decides_only_when_the_cone_model_itself_admits_it(monkeypatch):
    """The no-slip LP is built on a four-edge matrix of the same points; its answer
    decides the verdict only after a check against the model's own cone columns.  On
    the toppling tower it passes; add one support that carries the whole weight (a
    column ``-g``, which the no-slip rows do not see) and the same motion would do
    negative work on it: the motion is refused (None: the cone LPs decide)."""
    from dataclasses import replace

    import scipy.sparse as sp

    monkeypatch.setattr(stability, "QP_MAX_POINTS", 0)
    monkeypatch.setattr(frictional, "NO_SLIP_MIN_COLUMNS", 0)
    parts = tower(6, 12.0)
    asm = Assembly(parts, friction=FrictionSettings(mu=0.5))
    r = run_analysis(asm, require_fixed=True)
    wm, tol = r.stability.wrench, r.tolerances
    motion = frictional.no_slip_motion(asm, r.contacts, wm, tol, [], None)
    assert motion
    propped = replace(wm, W=sp.hstack([wm.W, sp.csc_matrix(-wm.g[:, None])], format="csc"))
    assert frictional.no_slip_motion(asm, r.contacts, propped, tol, [], None) is None
