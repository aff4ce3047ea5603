"""Form and force closure, Ferrari-Canny epsilon and the expected-force metric.

Facts from the literature (seed 003, Wentink, van der Stappen & Overmars,
section 7, citing Markenscoff, Ni & Papadimitriou 1990): a 3-D part needs
at least seven frictionless point contacts and a well-placed seven suffice;
with friction three point contacts suffice.
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from fixturing.core.closure import PointContact, closure, contact_wrenches, in_cone
from fixturing.core.quality import epsilon_l1, epsilon_linf, expected_force, min_max_force

#: Half side of the test cube (mm); its centre (and centre of mass) is the origin.
H = 2.0

#: Seven frictionless contacts on the cube, symmetric about the plane x = y
#: (the mirror swaps contacts 1<->2, 3<->4, 5<->6 and keeps contact 0).
SEVEN = [
    ((-1, -1, -2), (0, 0, 1)),   # 0: bottom
    ((-2, -1, -1), (1, 0, 0)),   # 1: -X face
    ((-1, -2, -1), (0, 1, 0)),   # 2: -Y face (mirror of 1)
    ((2, 0, 0), (-1, 0, 0)),     # 3: +X face
    ((0, 2, 0), (0, -1, 0)),     # 4: +Y face (mirror of 3)
    ((-1, 0, 2), (0, 0, -1)),    # 5: top
    ((0, -1, 2), (0, 0, -1)),    # 6: top (mirror of 5)
]


def _contacts(spec, mu=0.0):
    return [PointContact(np.array(p, float), np.array(n, float), mu, f"c{k}")
            for k, (p, n) in enumerate(spec)]


def _face_grid():
    """Contacts on a 3 x 3 grid of every face of the cube (54 candidates)."""
    g = (-1.0, 0.0, 1.0)
    out = []
    for u in g:
        for v in g:
            out += [((-H, u, v), (1, 0, 0)), ((H, u, v), (-1, 0, 0)),
                    ((u, -H, v), (0, 1, 0)), ((u, H, v), (0, -1, 0)),
                    ((u, v, -H), (0, 0, 1)), ((u, v, H), (0, 0, -1))]
    return out


def test_seven_well_placed_frictionless_contacts_give_form_closure():
    res = closure(contact_wrenches(_contacts(SEVEN), np.zeros(3), H))
    assert res.closed and res.kind == "form" and res.rank == 6
    # The zero-sum combination is (2, 1, 1, 1, 1, 1, 1) / 8: its least weight is 1/8.
    assert res.margin == pytest.approx(1 / 8, abs=1e-9)
    # Every unit wrench is then resisted: check one independently.
    cw = contact_wrenches(_contacts(SEVEN), np.zeros(3), H)
    assert in_cone(cw.G, np.array([0, 0, 0, 0, 0, -1.0]))


def test_removing_any_one_of_the_seven_breaks_closure():
    for k in range(7):
        spec = SEVEN[:k] + SEVEN[k + 1:]
        res = closure(contact_wrenches(_contacts(spec), np.zeros(3), H))
        assert not res.closed
        assert res.unresisted, "some unit wrench must be left unresisted"
        assert res.free, "a free motion must be named"


def test_six_frictionless_contacts_never_suffice_random_and_structured():
    rng = np.random.default_rng(13)
    grid = _face_grid()
    for _ in range(200):
        idx = rng.choice(len(grid), 6, replace=False)
        cw = contact_wrenches(_contacts([grid[i] for i in idx]), np.zeros(3), H)
        assert not closure(cw, describe=False).closed
    # Random points and normals anywhere (not only a box): still never.
    for _ in range(100):
        pts = rng.normal(size=(6, 3))
        nrm = rng.normal(size=(6, 3))
        cs = [PointContact(p, n) for p, n in zip(pts, nrm)]
        assert not closure(contact_wrenches(cs, np.zeros(3), 1.0), describe=False).closed
    # Structured: the 3-2-1 locating scheme (three below, two behind, one at the side).
    loc321 = [((-1, -1, -2), (0, 0, 1)), ((1, -1, -2), (0, 0, 1)), ((0, 1, -2), (0, 0, 1)),
              ((-1, -2, 0), (0, 1, 0)), ((1, -2, 0), (0, 1, 0)), ((-2, 0, 0), (1, 0, 0))]
    res = closure(contact_wrenches(_contacts(loc321), np.zeros(3), H))
    assert not res.closed
    # Lifting off every locator is free: +X, +Y and +Z slides; pushing in is not.
    assert set(res.free) >= {"slide along +X", "slide along +Y", "slide along +Z"}
    assert {"-FX", "-FY", "-FZ"} <= set(res.unresisted)
    assert {"+FX", "+FY", "+FZ"} <= set(res.resisted)
    assert res.sentence("Bracket").startswith("Bracket is free to slide along +X")


def test_free_motion_words_for_a_box_on_a_floor():
    # Four corners on the floor: it can slide in X and Y (both ways), lift,
    # and turn about Z; it cannot be pushed down or tipped.
    floor = [((sx, sy, -2), (0, 0, 1)) for sx in (-2, 2) for sy in (-2, 2)]
    res = closure(contact_wrenches(_contacts(floor), np.zeros(3), H))
    assert not res.closed
    assert "slide along X" in res.free and "slide along Y" in res.free
    assert "slide along +Z" in res.free and "turn about Z" in res.free
    assert "turn about X" not in res.free
    assert res.sentence("Box") == ("Box is free to slide along X, slide along Y, "
                                   "slide along +Z and to turn about Z")


def test_with_friction_three_contacts_suffice_and_two_never():
    squeeze = [((-H, 0, 0), (1, 0, 0)), ((H, 0, 0), (-1, 0, 0)), ((0, 0, -H), (0, 0, 1))]
    res = closure(contact_wrenches(_contacts(squeeze, mu=0.3), np.zeros(3), H))
    assert res.closed and res.kind == "force"
    # The same three without friction are far from form closure.
    assert not closure(contact_wrenches(_contacts(squeeze), np.zeros(3), H)).closed
    # Two point contacts with friction cannot resist a moment about the line
    # through them: no pair of the face grid is in force closure.
    grid = _face_grid()
    for a, b in itertools.combinations(range(len(grid)), 2):
        cs = _contacts([grid[a], grid[b]], mu=1.0)
        assert not closure(contact_wrenches(cs, np.zeros(3), H, edges=4), describe=False).closed


def test_frictionless_closure_has_no_friction_columns():
    cw = contact_wrenches(_contacts(SEVEN), np.zeros(3), H)
    assert cw.G.shape == (6, 7)
    cw_f = contact_wrenches(_contacts(SEVEN, mu=0.4), np.zeros(3), H, edges=6)
    assert cw_f.G.shape == (6, 42)
    # Every cone edge keeps normal component 1.
    for i, (p, n) in enumerate(SEVEN):
        cols = cw_f.G[:3, cw_f.owner == i]
        assert np.allclose(np.array(n, float) @ cols, 1.0)


def test_epsilon_of_the_symmetric_seven_contact_cube_by_hand():
    r"""Both epsilons of :data:`SEVEN` with L = H = 2 mm, derived by hand.

    Columns ``[n ; r x n / L]`` (r from the centre):

    ====  ==========================================
    w0    ( 0,  0,  1, -1/2,  1/2,    0)
    w1    ( 1,  0,  0,    0, -1/2,  1/2)
    w2    ( 0,  1,  0,  1/2,    0, -1/2)
    w3    (-1,  0,  0,    0,    0,    0)
    w4    ( 0, -1,  0,    0,    0,    0)
    w5    ( 0,  0, -1,    0, -1/2,    0)
    w6    ( 0,  0, -1,  1/2,    0,    0)
    ====  ==========================================

    ``2 w0 + w1 + ... + w6 = 0`` (add the columns), so the origin is inside
    and the seven points are the vertices of a 6-simplex.

    *L1.*  A simplex has one facet opposite each vertex ``j``: the
    hyperplane ``u_j . x = 1`` through the other six.  Solving
    ``u_j . w_i = 1`` (i != j) gives, as one checks line by line,

    ====  ==========================  =========
    j     u_j                         |u_j|^2
    ====  ==========================  =========
    0     (-1, -1,  1,  4, -4,  0)    35
    1     (-1, -1, -3, -4,  4, -8)    107
    2     (-1, -1, -3, -4,  4,  8)    107
    3     ( 7, -1, -3, -4,  4, -8)    155
    4     (-1,  7, -3, -4,  4,  8)    155
    5     (-1, -1,  5, 12,  4,  8)    251
    6     (-1, -1,  5, -4, -12, -8)   251
    ====  ==========================  =========

    (e.g. u_5 . w0 = 5 - 6 + 2 = 1, u_5 . w3 = 1, u_5 . w6 = -5 + 6 = 1;
    u_5 . w5 = -5 - 2 = -7 < 1, so the origin side is right.)  The facet
    distance is ``1 / |u_j|``; the smallest is ``eps_L1 = 1/sqrt(251)``,
    weakest along ``u_5`` (mirror pair 5, 6).

    *Linf.*  The set is the zonotope ``sum_i [0, 1] w_i``.  Each facet is
    parallel to five generators: its normal ``u`` is orthogonal to all but a
    pair ``{i, j}`` and its offset is ``max(0, u.w_i) + max(0, u.w_j)``
    (for ``u`` and ``-u``), divided by ``|u|``.  Leaving out ``{0, 3}``:
    ``u = (1, 0, -1/2, -1, 1, -1)`` is orthogonal to w1, w2, w4, w5, w6
    (e.g. ``u . w1 = 1 - 1/2 - 1/2 = 0``), ``u . w0 = -1/2 + 1/2 + 1/2 = 1/2``
    and ``u . w3 = -1``.  So the facet with normal ``u`` has offset
    ``1/2 / |u|`` with ``|u| = sqrt(17)/2``: ``1/sqrt(17)``; its opposite
    (normal ``-u``) is at ``1 / |u| = 2/sqrt(17)``.  The same computation for
    the other 20 pairs (done in the loop below with the same formula, not
    with a hull code) gives nothing smaller: ``eps_Linf = 1/sqrt(17)``.
    """
    cw = contact_wrenches(_contacts(SEVEN), np.zeros(3), H)
    e1 = epsilon_l1(cw)
    assert e1.value == pytest.approx(1 / math.sqrt(251), rel=1e-9)
    assert e1.length == H and e1.norm == "L1"
    u5 = np.array([-1, -1, 5, 12, 4, 8], float)
    assert abs(e1.direction @ u5 / np.linalg.norm(u5)) == pytest.approx(1.0, abs=1e-9) or \
        abs(e1.direction @ np.array([-1, -1, 5, -4, -12, -8]) / math.sqrt(251)) == pytest.approx(1.0)
    # The zonotope's facets, enumerated directly (independent of qhull).
    W = cw.G.T
    best = math.inf
    for pair in itertools.combinations(range(7), 2):
        rest = [k for k in range(7) if k not in pair]
        _, s, vt = np.linalg.svd(W[rest])
        u = vt[-1]
        for sgn in (1.0, -1.0):
            h = sum(max(0.0, sgn * float(u @ W[i])) for i in pair)
            best = min(best, h)
    assert best == pytest.approx(1 / math.sqrt(17), rel=1e-9)
    einf = epsilon_linf(cw)
    assert einf.value == pytest.approx(1 / math.sqrt(17), rel=1e-9)
    # Bigger contact-force budget per contact: Linf is never below L1.
    assert einf.value >= e1.value


def test_epsilon_scales_with_the_characteristic_length_and_is_zero_without_closure():
    six = SEVEN[:6]
    cw = contact_wrenches(_contacts(six), np.zeros(3), H)
    assert epsilon_l1(cw).value == 0.0 and epsilon_linf(cw).value == 0.0
    # Pure forces do not depend on L; the weakest direction here involves moments.
    a = epsilon_l1(contact_wrenches(_contacts(SEVEN), np.zeros(3), 2.0)).value
    b = epsilon_l1(contact_wrenches(_contacts(SEVEN), np.zeros(3), 20.0)).value
    assert a != pytest.approx(b)


def test_friction_raises_epsilon():
    cw0 = contact_wrenches(_contacts(SEVEN), np.zeros(3), H)
    cw1 = contact_wrenches(_contacts(SEVEN, mu=0.5), np.zeros(3), H, edges=4)
    assert epsilon_l1(cw1).value > epsilon_l1(cw0).value
    # Three squeezing contacts: nothing without friction, a ball with it.
    squeeze = [((-H, 0, 0), (1, 0, 0)), ((H, 0, 0), (-1, 0, 0)), ((0, 0, -H), (0, 0, 1))]
    assert epsilon_linf(contact_wrenches(_contacts(squeeze), np.zeros(3), H)).value == 0.0
    e = epsilon_linf(contact_wrenches(_contacts(squeeze, mu=0.5), np.zeros(3), H, edges=4))
    assert e.value > 0.0 and e.note == ""
    # Too many candidate points: NaN and a reason, never a wrong number.
    big = epsilon_linf(cw1)
    assert (np.isnan(big.value) and "cone edges" in big.note) or big.value > epsilon_linf(cw0).value


def test_expected_force_balances_each_load_and_scales_linearly():
    cw = contact_wrenches(_contacts(SEVEN), np.zeros(3), H)
    loads = [("push -X", cw.wrench([-10.0, 0, 0])),
             ("twist", cw.wrench([0, 0, 0], [0, 0, 50.0])),
             ("press at a corner", cw.wrench([0, 0, -30.0], at=[2, 2, 2]))]
    ef = expected_force(cw, loads)
    assert ef.value == max(ef.per_load) and len(ef.forces) == 3
    for (name, w), per, val in zip(loads, ef.forces, ef.per_load):
        assert np.all(per >= -1e-9)
        assert np.max(per) == pytest.approx(val, rel=1e-7)
        # The forces balance the load: sum over contacts of force * column + load = 0.
        assert np.allclose(cw.G @ per + w, 0.0, atol=1e-7 * max(1.0, np.abs(w).max()))
    double, _ = min_max_force(cw, 2 * loads[0][1])
    assert double == pytest.approx(2 * ef.per_load[0], rel=1e-7)
    # A load the contacts cannot take (only three of them): infinite.
    few = contact_wrenches(_contacts(SEVEN[:3]), np.zeros(3), H)
    assert min_max_force(few, few.wrench([0, 0, -1.0]))[0] == math.inf


def test_l1_epsilon_of_many_wrenches_is_refused_or_zero_never_a_hang(monkeypatch):
    """Beyond the wrench limit the L1 hull is not built: NaN with the reason, or 0 when the
    wrenches do not even positively span R^6 (then no ball fits, whatever the hull)."""
    from fixturing.core import quality

    cw = contact_wrenches(_contacts(SEVEN, mu=0.5), np.zeros(3), H, edges=8)
    below = epsilon_l1(cw)
    assert np.isfinite(below.value) and below.value > 0.0
    monkeypatch.setattr(quality, "L1_MAX_WRENCHES", cw.G.shape[1] - 1)
    over = epsilon_l1(cw)
    assert np.isnan(over.value)
    assert over.note == f"not computed for more than {cw.G.shape[1] - 1} contact wrenches ({cw.G.shape[1]}: 7 contact points)"
    # Six frictionless contacts never give closure: 0 is decided without the hull.
    six = contact_wrenches(_contacts(SEVEN[:6]), np.zeros(3), H)
    monkeypatch.setattr(quality, "L1_MAX_WRENCHES", 2)
    zero = epsilon_l1(six)
    assert zero.value == 0.0 and zero.note

