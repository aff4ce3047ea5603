"""Stability with Coulomb friction cones, against hand mechanics.

Every threshold below is derived in the test's docstring from the statics
of the configuration; the core is run at 0.8x and 1.25x of it (and asked
for the threshold itself through ``min_mu_to_hold``).  Forces are checked
here, independently of the wrench matrix: each part is in force and moment
balance, and every contact force lies inside its Coulomb cone.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from fixturing.core import lp
from fixturing.core.errors import InputError
from fixturing.core.friction import FrictionSettings
from fixturing.core.model import Assembly, Contact
from fixturing.core.pipeline import run_analysis
from fixturing.core.polyhedron import box_part, rotation

G = 9.80665


def run(parts, mu=0.0, fixel_mu=0.0, extra=None, **kw):
    asm = Assembly(list(parts), friction=FrictionSettings(mu=mu, fixel_mu=fixel_mu, **kw))
    return run_analysis(asm, extra_contacts=extra, require_fixed=extra is None)


def check_friction_equilibrium(r, rtol=1e-6):
    """Force and moment balance with force vectors; every force in its cone."""
    asm = r.assembly
    fr = r.stability.friction
    assert r.stability.forces is not None and fr is not None
    vecs = r.contact_force_vectors()
    weight = sum(p.mass for p in asm.parts if not p.fixed) * G
    totals = {i: [np.zeros(3), np.zeros(3)] for i in asm.movable}
    for ci, (ct, f) in enumerate(zip(r.contacts, vecs)):
        mu = fr.coefficients[ci]
        fn = f @ ct.normal
        ft = np.linalg.norm(f - np.outer(fn, ct.normal), axis=1)
        assert np.all(fn >= -1e-9 * weight), "a contact pulls"
        assert np.all(ft <= mu * fn + 1e-7 * weight), "a force lies outside its friction cone"
        for part, sign in ((ct.a, 1.0), (ct.b, -1.0)):
            if part < 0 or asm.parts[part].fixed:
                continue
            com = asm.parts[part].com
            totals[part][0] += sign * f.sum(0)
            totals[part][1] += np.cross(ct.points - com, sign * f).sum(0)
    for i, (F, M) in totals.items():
        p = asm.parts[i]
        assert np.allclose(F + p.mass * asm.gravity, 0, atol=rtol * weight), p.name
        assert np.allclose(M, 0, atol=rtol * weight * p.size), p.name


def check_failure_motion(r):
    """The Farkas motion opens every sliding contact at least mu cos(pi/k) times its slip."""
    asm = r.assembly
    st = r.stability
    k = asm.friction.edges
    assert st.verdict == "unstable" and st.motion
    vel = {m.part: m for m in st.motion}
    top = max(np.abs(m.v).max() + np.abs(m.w).max() * asm.size for m in st.motion)

    def v(p, pts):
        m = vel.get(p)
        return np.zeros_like(pts) if m is None else m.v + np.cross(m.w, pts - asm.parts[p].com)

    for ci, ct in enumerate(r.contacts):
        rel = v(ct.a, ct.points) - (v(ct.b, ct.points) if ct.b >= 0 else 0.0)
        vn = rel @ ct.normal
        vt = np.linalg.norm(rel - np.outer(vn, ct.normal), axis=1)
        mu = st.friction.coefficients[ci]
        assert np.all(vn >= mu * math.cos(math.pi / k) * vt - 1e-7 * top)
    power = sum(asm.parts[m.part].mass * float(asm.gravity @ m.v) for m in st.motion)
    assert power > 0


def incline(slope, azimuth=0.0, size=(10, 10, 10), ramp_friction=None, name="Box", **kw):
    R = rotation((0, 0, 1), azimuth) @ rotation((0, 1, 0), -slope)
    ramp = box_part("Ramp", (400, 200, 10), (-200, -100, -10), rotation_matrix=R, pivot=(0, 0, 0),
                    fixed=True)
    ramp.friction = ramp_friction
    box = box_part(name, size, (0, 0, 0), rotation_matrix=R, pivot=(0, 0, 0), **kw)
    return R, ramp, box


# --------------------------------------------------------------------------- incline


@pytest.mark.parametrize("slope", [20.0, 30.0])
@pytest.mark.parametrize("azimuth", [0.0, 35.0])
def test_box_on_incline_holds_iff_mu_reaches_tan_theta(slope, azimuth):
    """Sliding down needs ``W sin(theta) > mu W cos(theta)``: holds iff mu >= tan(theta)."""
    thr = math.tan(math.radians(slope))
    R, ramp, box = incline(slope, azimuth)
    low = run([ramp, box], mu=0.8 * thr)
    assert low.verdict == "unstable"
    check_failure_motion(low)
    (state,) = low.stability.friction.states
    assert state.state == "slides"
    downhill = R @ np.array([-1.0, 0.0, 0.0])
    assert state.direction @ downhill > 0.95  # least squares (QP): exact; least L1: close
    assert "Box slides down on Ramp" in low.summary()
    assert low.stability.friction.min_mu_to_hold == pytest.approx(thr, abs=1e-6)

    high = run([ramp, box], mu=1.25 * thr)
    assert high.verdict == "stable"
    check_friction_equilibrium(high)
    fr = high.stability.friction
    assert fr.min_mu_to_hold == pytest.approx(thr, abs=1e-6)
    # The friction carries the slope's share of the weight: W sin(theta).
    f = high.contact_force_vectors()[0].sum(0)
    n = high.contacts[0].normal
    assert np.linalg.norm(f - (f @ n) * n) == pytest.approx(box.mass * G * math.sin(math.radians(slope)))
    assert f @ n == pytest.approx(box.mass * G * math.cos(math.radians(slope)))
    assert max(fr.utilisation) <= 1.0 + 1e-9
    assert fr.held_by_friction == {high.assembly.index("Box"): 1}
    assert "Box held by friction at 1 contact" in high.summary()


def test_circumscribed_cone_is_optimistic_by_cos_pi_over_k():
    """One cone edge points down the slope.  The inscribed cone's edges lie on the
    Coulomb cone, so it needs exactly ``tan(theta)``; the circumscribed cone's edges
    are longer by ``1 / cos(pi/k)``, so it already holds at ``tan(theta) cos(pi/k)``
    (optimistic: the real contact does not)."""
    slope, k = 25.0, 8
    thr = math.tan(math.radians(slope))
    R, ramp, box = incline(slope)
    ins = run([ramp, box], mu=1.25 * thr, edges=k).stability.friction.min_mu_to_hold
    out = run([ramp, box], mu=1.25 * thr, edges=k, inscribed=False).stability.friction.min_mu_to_hold
    assert ins == pytest.approx(thr, abs=1e-6)
    assert out == pytest.approx(thr * math.cos(math.pi / k), abs=1e-6)


def test_box_on_table_with_friction_is_stable_and_held_by_friction():
    floor = box_part("Floor", (400, 400, 10), (-200, -200, -10), fixed=True)
    box = box_part("Box", (10, 20, 8), (-5, -10, 0))
    r0 = run([floor, box])
    assert r0.verdict == "neutral"
    r = run([floor, box], mu=0.3)
    assert r.verdict == "stable"
    check_friction_equilibrium(r)
    fr = r.stability.friction
    if lp.has_qp(None):  # the least-squares forces push straight down; an LP vertex need not
        assert np.all(fr.tangential < 1e-9 * box.mass * G)
    assert fr.min_mu_to_hold == 0.0
    assert fr.held_by_friction == {1: 1}


# --------------------------------------------------------------------------- tipping


@pytest.mark.parametrize("delta", [-3.0, 3.0])
def test_tall_box_tips_before_it_slides(delta):
    """A box of width w and height h on an incline with mu = 1.5 slides only above
    atan(1.5) = 56 deg but tips once the centre of mass passes the downhill edge:
    tan(theta) > (w/2) / (h/2).  No coefficient holds a box that tips."""
    w, h = 10.0, 40.0
    tip = math.degrees(math.atan(w / h))  # 14.04 deg
    R, ramp, box = incline(tip + delta, size=(w, 10, h))
    r = run([ramp, box], mu=1.5)
    if delta < 0:
        assert r.verdict == "stable"
        check_friction_equilibrium(r)
        assert r.stability.friction.min_mu_to_hold == pytest.approx(math.tan(math.radians(tip + delta)),
                                                                    abs=1e-6)
    else:
        assert r.verdict == "unstable"
        check_failure_motion(r)
        (state,) = r.stability.friction.states
        assert state.state == "rocks" and state.points_open == 2 and state.points == 4
        m = r.stability.motion[0]
        assert abs(m.w @ (R @ np.array([0, 1.0, 0]))) > 0.99 * np.linalg.norm(m.w)  # turns about the edge
        assert r.stability.friction.min_mu_to_hold is None
        assert "tips" in r.summary()


def test_squat_box_holds_where_a_tall_one_tips():
    slope = 20.0
    R, ramp, squat = incline(slope, size=(40, 10, 10), name="Squat")
    assert run([ramp, squat], mu=1.5).verdict == "stable"
    R, ramp, tall = incline(slope, size=(10, 10, 40), name="Tall")
    assert run([ramp, tall], mu=1.5).verdict == "unstable"


# --------------------------------------------------------------------------- leaning board


def leaning_board(alpha_deg, length=300.0, thick=4.0):
    """A board standing on the floor (z = 0) and leaning on a wall at x = 0."""
    a = math.radians(alpha_deg)
    # Board frame: x along its length, z through its thickness; turn it so that
    # its length makes the angle alpha with the floor, leaning to +x.
    R = rotation((0, 1, 0), -alpha_deg)
    board = box_part("Board", (length, 50, thick), (0, -25, 0), rotation_matrix=R, pivot=(0, 0, 0))
    corners = board.vertices
    # Place it so that its lowest point touches the floor and its highest +x point the wall.
    shift = np.array([-corners[:, 0].max(), 0.0, -corners[:, 2].min()])
    board = box_part("Board", (length, 50, thick), shift + np.array([0.0, -25.0, 0.0]),
                     rotation_matrix=R, pivot=shift)
    floor = box_part("Floor", (1000, 200, 10), (-800, -100, -10), fixed=True)
    wall = box_part("Wall", (10, 200, 600), (0, -100, -10), fixed=True, friction=0.0)
    return floor, wall, board, a


@pytest.mark.parametrize("alpha", [55.0, 70.0])
def test_board_leaning_on_a_frictionless_wall(alpha):
    """Floor contact A, wall contact B (frictionless, horizontal force N_w), centre of mass C.
    Moments about A: N_w (z_B - z_A) = W (x_C - x_A); the floor's friction carries N_w,
    so mu >= (x_C - x_A) / (z_B - z_A), which is cot(alpha) / 2 for a thin board."""
    floor, wall, board, a = leaning_board(alpha)
    V = board.vertices
    foot = V[np.argmin(V[:, 2])]
    top = V[np.argmax(V[:, 0])]
    thr = (board.com[0] - foot[0]) / (top[2] - foot[2])
    assert thr == pytest.approx(1.0 / (2.0 * math.tan(a)), rel=0.05)
    low = run([floor, wall, board], mu=0.8 * thr)
    assert low.verdict == "unstable"
    check_failure_motion(low)
    texts = [s.text for s in low.stability.friction.states]
    assert any("Board slides on Floor" in t for t in texts)
    assert low.stability.friction.min_mu_to_hold == pytest.approx(thr, abs=1e-6)
    high = run([floor, wall, board], mu=1.25 * thr)
    assert high.verdict == "stable"
    check_friction_equilibrium(high)
    for ci, ct in enumerate(high.contacts):
        others = {ct.a, ct.b} - {high.assembly.index("Board")}
        if high.assembly.parts[others.pop()].name == "Wall":
            assert high.stability.friction.coefficients[ci] == 0.0


# --------------------------------------------------------------------------- stacked boxes


@pytest.mark.parametrize("weak", ["bottom", "top"])
def test_two_stacked_boxes_the_pair_with_too_little_friction_slides(weak):
    """Each box needs mu >= tan(theta) at the contact below it (the bottom contact carries
    both boxes, the ratio of friction to normal force is the same).  The pair
    coefficient is the smaller of the two parts' Friction values."""
    slope = 25.0
    thr = math.tan(math.radians(slope))
    R, ramp, lower = incline(slope, size=(30, 30, 10), name="Lower")
    upper = box_part("Upper", (10, 10, 10), (10, 10, 10), rotation_matrix=R, pivot=(0, 0, 0))
    if weak == "bottom":
        ramp.friction, lower.friction, upper.friction = 0.8 * thr, 5.0, 1.25 * thr
    else:
        ramp.friction, lower.friction, upper.friction = 1.25 * thr, 1.5 * thr, 0.8 * thr
    r = run([ramp, lower, upper])
    assert r.verdict == "unstable"
    check_failure_motion(r)
    asm = r.assembly
    sliding = {frozenset((asm.parts[r.contacts[s.contact].a].name,
                          asm.parts[r.contacts[s.contact].b].name))
               for s in r.stability.friction.states if s.state == "slides"}
    if weak == "bottom":
        assert frozenset(("Ramp", "Lower")) in sliding
    else:
        assert sliding == {frozenset(("Lower", "Upper"))}
        assert "Upper slides down on Lower" in r.summary()
    coefs = sorted(r.stability.friction.coefficients)
    assert coefs == pytest.approx(sorted([min(ramp.friction, lower.friction),
                                          min(lower.friction, upper.friction)]))
    r.assembly.parts[0].friction = 5.0
    r.assembly.parts[2].friction = 5.0 if weak == "top" else r.assembly.parts[2].friction
    assert run(r.assembly.parts).verdict == "stable"


# --------------------------------------------------------------------------- one fixel


def fixel_on_downhill_face(slope, h, w=10.0, H=40.0):
    R, ramp, box = incline(slope, size=(w, 10, H))
    fx = Contact(1, -1, [R @ np.array([0.0, 5.0, h])], R @ np.array([1.0, 0.0, 0.0]), "fixel", "Face1")
    return ramp, box, fx


@pytest.mark.parametrize("h", [5.0, 8.0])
def test_box_on_incline_held_by_one_frictionless_fixel(h):
    """Box w x H on a slope theta, a frictionless fixel pushing uphill at height h on the
    downhill face.  Moments about the downhill bottom corner (slope frame):
    sum(x N) = h P + W (w cos - H sin) / 2 must be >= 0.  The fixel force P = W sin - T,
    and the incline's friction T can point downhill, down to -mu W cos, so the box
    holds iff h (sin + mu cos) >= (H sin - w cos) / 2, that is
    mu >= (tan(theta) (H - 2 h) - w) / (2 h).  Below the threshold the box tips over
    the fixel while its base slides uphill."""
    slope, w, H = 30.0, 10.0, 40.0
    t = math.tan(math.radians(slope))
    thr = (t * (H - 2 * h) - w) / (2 * h)
    assert thr > 0
    ramp, box, fx = fixel_on_downhill_face(slope, h, w, H)
    low = run([ramp, box], mu=0.8 * thr, extra=[fx])
    assert low.verdict == "unstable"
    check_failure_motion(low)
    states = {s.state for s in low.stability.friction.states}
    assert "slides" in states
    assert low.stability.friction.min_mu_to_hold == pytest.approx(thr, abs=1e-6)
    high = run([ramp, box], mu=1.25 * thr, extra=[fx])
    assert high.verdict == "stable"
    check_friction_equilibrium(high)


def test_single_fixel_is_a_pivot_without_friction():
    """Above the tipping height the frictionless box stands on the fixel but can turn
    about it in the incline's plane (zero work at first order): neutral.  Friction at
    the incline resists that turning: stable."""
    ramp, box, fx = fixel_on_downhill_face(30.0, 15.0)
    r0 = run([ramp, box], extra=[fx])
    assert r0.verdict == "neutral"
    r = run([ramp, box], mu=0.3, extra=[fx])
    assert r.verdict == "stable"
    check_friction_equilibrium(r)
    assert r.stability.friction.min_mu_to_hold == 0.0


# --------------------------------------------------------------------------- mu = 0


def _scenes():
    floor = box_part("Floor", (400, 400, 10), (-200, -200, -10), fixed=True)
    a = box_part("A", (10, 20, 8), (-5, -10, 0))
    b = box_part("B", (6, 6, 6), (-3, -3, 8))
    c = box_part("C", (6, 6, 6), (4, 0, 8))  # overhangs A: tips
    R, ramp, slider = incline(30.0, 35.0)
    return [[floor, a, b], [floor, a, c], [ramp, slider]]


@pytest.mark.parametrize("scene", range(3))
def test_zero_friction_gives_the_frictionless_results_bit_for_bit(scene):
    parts = _scenes()[scene]
    plain = run_analysis(Assembly(parts))
    for settings in (FrictionSettings(), FrictionSettings(mu=0.0, fixel_mu=0.0, edges=4)):
        for p in parts:
            p.friction = None
        zero = run_analysis(Assembly(parts, friction=settings))
        assert zero.stability.friction is None
        assert zero.verdict == plain.verdict
        assert zero.summary() == plain.summary()
        if plain.stability.forces is None:
            assert zero.stability.forces is None
            for m0, m1 in zip(plain.stability.motion, zero.stability.motion):
                assert np.array_equal(m0.v, m1.v) and np.array_equal(m0.w, m1.w)
        else:
            assert np.array_equal(plain.stability.forces, zero.stability.forces)
        assert (plain.stability.wrench.W != zero.stability.wrench.W).nnz == 0
    # Parts marked Friction = 0 are frictionless too.
    for p in parts:
        p.friction = 0.0
    marked = run_analysis(Assembly(parts, friction=FrictionSettings(mu=0.0)))
    assert marked.stability.friction is None and marked.verdict == plain.verdict


def test_cone_columns_sum_to_the_frictionless_ones():
    """The k edges of a cone average to its normal: the frictionless matrix is the mean
    of each point's cone columns (the friction part cancels)."""
    from fixturing.core.wrench import build_friction_wrench, build_wrench

    parts = _scenes()[0]
    asm = Assembly(parts, friction=FrictionSettings(mu=0.4, edges=6))
    from fixturing.core.contacts import find_contacts
    from fixturing.core.tolerance import Tolerances

    contacts = find_contacts(asm, Tolerances().resolved(asm.size)).contacts
    wf = build_friction_wrench(asm, contacts)
    w0 = build_wrench(Assembly(parts), contacts)
    S = np.zeros((wf.n_columns, wf.n_points))
    S[np.arange(wf.n_columns), wf.column_point] = 1.0 / 6.0
    assert np.allclose((wf.W @ S), w0.W.toarray(), atol=1e-12)
    assert np.allclose(wf.g, w0.g)


# --------------------------------------------------------------------------- bad input


@pytest.mark.parametrize("bad", [-0.2, float("nan"), "steel", float("inf"), True])
def test_bad_part_friction_names_the_part(bad):
    with pytest.raises(InputError, match=r"Friction of Box"):
        box_part("Box", (1, 1, 1), (0, 0, 0), friction=bad)


def test_high_coefficient_warns():
    floor = box_part("Floor", (400, 400, 10), (-200, -200, -10), fixed=True)
    box = box_part("Box", (10, 10, 10), (0, 0, 0), friction=2.5)
    r = run([floor, box], mu=0.3)
    assert any("Friction of Box" in w and "2.5" in w for w in r.warnings)
    assert not any("default coefficient" in w for w in r.warnings)
    r = run([floor, box], mu=3.0)
    assert any("default coefficient of friction is 3" in w for w in r.warnings)


def test_undecided_smallest_coefficient_is_a_warning_not_a_failed_analysis(monkeypatch):
    """The smallest holding coefficient is a report figure: a solve that does not decide it
    leaves it unknown, with a warning, and the verdict stands."""
    from fixturing.core import frictional
    from fixturing.core.errors import SolverError

    def undecided(*args, **kw):
        raise SolverError("friction LP ended with status error (Not Set)")

    monkeypatch.setattr(frictional, "min_mu_to_hold", undecided)
    thr = math.tan(math.radians(30.0))
    _, ramp, box = incline(30.0)
    low = run([ramp, box], mu=0.8 * thr)
    assert low.verdict == "unstable"
    assert low.stability.friction.min_mu_to_hold is None
    assert low.stability.friction.min_mu_undecided
    assert "no coefficient of friction holds it" not in low.summary()
    assert any("smallest coefficient of friction that would hold was not found" in w
               and "Not Set" in w for w in low.warnings)
