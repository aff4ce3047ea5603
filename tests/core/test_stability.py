"""Stability of frictionless assemblies under gravity, against hand mechanics.

Verdicts: ``unstable`` when some motion lowers the potential energy,
``neutral`` when none does but zero-work motions exist (sliding on a
frictionless floor), ``stable`` otherwise.  Thresholds are derived in the
docstrings from the static equilibrium of each configuration and the core is
tested just below and just above them.
"""

from __future__ import annotations

import numpy as np
import pytest

from fixturing.core import lp
from fixturing.core.contacts import find_contacts
from fixturing.core.model import Assembly
from fixturing.core.polyhedron import box_part, cylinder_part, prism_part, rotation
from fixturing.core.stability import analyze, equilibrium_forces, fall_down_motion
from fixturing.core.tolerance import Tolerances
from fixturing.core.wrench import build_wrench

G = 9.80665
Y = np.array([0.0, 1.0, 0.0])


def contact_between(result, name_a, name_b):
    """Contacts between the two named parts."""
    asm = result.assembly
    want = {asm.index(name_a), asm.index(name_b)}
    return [c for c in result.contacts if {c.a, c.b} == want]


def force_into(result, name, other):
    """Total contact force (N, vector) that ``other`` exerts on ``name``."""
    asm = result.assembly
    i = asm.index(name)
    total = np.zeros(3)
    for ct, fk in zip(result.contacts, result.contact_forces()):
        if {ct.a, ct.b} == {i, asm.index(other)}:
            total += fk.sum() * ct.normal * (1.0 if ct.a == i else -1.0)
    return total


# --------------------------------------------------------------------------- single boxes


def test_box_on_floor(phys):
    box = box_part("Box", (10, 20, 8), (-5, -10, 0))
    r = phys.analyse([phys.floor(), box])
    assert r.verdict == "neutral"
    (ct,) = r.contacts
    assert ct.kind == "face" and np.allclose(ct.normal, [0, 0, 1])
    assert r.assembly.parts[ct.a].name == "Box"
    corners = {(-5, -10), (5, -10), (5, 10), (-5, 10)}
    assert {tuple(np.round(p[:2], 9)) for p in ct.points} == corners
    (f,) = r.contact_forces()
    assert np.all(f >= 0)
    assert np.isclose(f.sum(), box.mass * G, rtol=1e-9)
    # Moments of the contact forces about the centre of mass, computed here.
    moment = np.cross(ct.points - box.com, np.outer(f, ct.normal)).sum(0)
    assert np.allclose(moment, 0, atol=1e-9 * box.mass * G * box.size)
    phys.check_equilibrium(r)
    text = r.stability.free_text(r.assembly)["Box"]
    assert "slide along X and Y" in text and "spin about Z" in text
    assert "roll" not in text
    assert r.stability.motion == []


@pytest.mark.parametrize("azimuth", [0.0, 35.0, 90.0])
def test_box_slides_down_a_frictionless_incline(phys, azimuth):
    slope = 30.0
    R = rotation((0, 0, 1), azimuth) @ rotation((0, 1, 0), -slope)
    ramp = box_part("Ramp", (200, 100, 10), (-100, -50, -10), rotation_matrix=R, pivot=(0, 0, 0), fixed=True)
    box = box_part("Box", (10, 10, 10), (0, 0, 0), rotation_matrix=R, pivot=(0, 0, 0))
    r = phys.analyse([ramp, box])
    assert r.verdict == "unstable"
    (ct,) = r.contacts
    n = R @ np.array([0.0, 0.0, 1.0])
    assert ct.kind == "face" and np.allclose(ct.normal, n)
    phys.check_fall_motion(r)
    (m,) = r.stability.motion
    v = m.v / np.linalg.norm(m.v)
    assert abs(v @ n) < 1e-6  # along the slope
    assert v[2] < 0  # downwards
    if azimuth % 90 == 0:
        # Slope along a world axis: the motion is straight down the fall line.
        # (For other azimuths the L1 term of the velocity LP tilts the motion
        # towards the world axes; it stays in the slope plane and downhill.)
        downhill = np.array([0.0, 0.0, -1.0]) - n * (-n[2])
        downhill /= np.linalg.norm(downhill)
        assert v @ downhill > 1 - 1e-6
    assert np.linalg.norm(m.w) * box.size < 1e-6  # no rotation
    assert np.isclose(np.degrees(np.arccos(n[2])), slope)


def test_overhang_just_inside_stands(phys):
    table = box_part("Table", (100, 60, 20), (-100, -30, -20), fixed=True)
    box = box_part("Box", (20, 10, 10), (-10.01, -5, 0))  # COM 0.01 mm inside the edge x = 0
    r = phys.analyse([table, box])
    assert r.verdict == "neutral"
    phys.check_equilibrium(r)
    # The whole weight is carried by the two points on the table edge.
    (ct,) = r.contacts
    (f,) = r.contact_forces()
    on_edge = np.isclose(ct.points[:, 0], 0.0)
    assert on_edge.sum() == 2
    assert f[on_edge].sum() > 0.99 * box.mass * G


def test_overhang_just_outside_tips_about_the_table_edge(phys):
    table = box_part("Table", (100, 60, 20), (-100, -30, -20), fixed=True)
    box = box_part("Box", (20, 10, 10), (-9.99, -5, 0))  # COM 0.01 mm beyond the edge
    r = phys.analyse([table, box])
    assert r.verdict == "unstable"
    phys.check_fall_motion(r)
    (m,) = r.stability.motion
    w = m.w / np.linalg.norm(m.w)
    # About the edge axis (Y): lowering the centre of mass while every patch
    # point stays up bounds |w_x| by 0.002 |w_y| here.
    assert abs(w[1]) > 0.999
    assert w[1] > 0  # +Y rotation lowers the +X side
    far_end = phys.point_velocity(r.stability.motion, m.part, box.com, [(10.01, 0, 0), (10.01, 0, 10)])
    assert np.all(far_end[:, 2] < 0)  # the overhanging end goes down
    inner_end = phys.point_velocity(r.stability.motion, m.part, box.com, [(-9.99, 0, 0)])
    assert inner_end[0, 2] > 0  # the end on the table lifts


def test_tilted_box_on_its_edge_falls_back(phys):
    box = box_part("Tilt", (10, 10, 10), (0, 0, 0), rotation_matrix=rotation((0, 1, 0), -20))
    assert box.com[0] > 0  # the centre of mass is beyond the supporting edge x = 0
    r = phys.analyse([phys.floor(), box])
    assert r.verdict == "unstable"
    phys.check_fall_motion(r)
    (m,) = r.stability.motion
    assert m.w[1] > 0 and abs(m.w[1]) > 0.999 * np.linalg.norm(m.w)


def test_box_in_a_v_groove_with_end_walls_is_stable(phys):
    """A square bar in a 90-degree groove along Y: only sliding along Y is free."""
    s = 10.0
    bar = box_part("Bar", (s, 40, s), (0, 0, 0), rotation_matrix=rotation((0, 1, 0), -45), pivot=(0, 0, 0))
    assert np.allclose(bar.com[[0, 2]], [0, s / np.sqrt(2)])
    left = box_part("GrooveL", (60, 60, 10), (-60, -10, -10), rotation_matrix=rotation((0, 1, 0), 45),
                    pivot=(0, 0, 0), fixed=True)
    right = box_part("GrooveR", (60, 60, 10), (0, -10, -10), rotation_matrix=rotation((0, 1, 0), -45),
                     pivot=(0, 0, 0), fixed=True)
    # The bar's lowest edge is on the groove's root line, its faces on the flanks.
    r = phys.analyse([left, right, bar])
    assert r.verdict == "neutral"
    texts = r.stability.free_text(r.assembly)["Bar"]
    assert "slide along Y" in texts and "spin" not in texts and "roll" not in texts
    phys.check_equilibrium(r)
    walls = [box_part("WallFront", (20, 5, 20), (-10, -5, 0), fixed=True),
             box_part("WallBack", (20, 5, 20), (-10, 40, 0), fixed=True)]
    r = phys.analyse([left, right, bar] + walls)
    assert r.verdict == "stable"
    assert r.stability.free == [] and r.stability.coupled_free == []
    phys.check_equilibrium(r)


# --------------------------------------------------------------------------- towers


def random_tower(rng, margin):
    """2-6 boxes stacked with random offsets, sizes and densities.

    Returns ``(boxes, falls)`` where ``falls`` is the centre-of-mass rule:
    the tower falls iff for some level k the combined centre of mass of the
    boxes above k is outside the top face of box k (k = -1: all boxes over
    the bottom box's footprint on the floor).  For axis-aligned boxes whose
    footprints equal their top faces this is exact: the patch between k and
    k+1 is the intersection of both footprints and the rule at level k+1
    keeps the upper centre of mass inside box k+1's footprint.  Returns None
    when a centre of mass or a pair of box edges is within ``margin`` of
    each other (the verdict would depend on the tolerances).
    """
    n = int(rng.integers(2, 7))
    boxes, z, centre, half = [], 0.0, np.zeros(2), None
    for k in range(n):
        size = np.array([*rng.uniform(6, 20, 2), rng.uniform(2, 8)])
        if k:
            centre = centre + rng.uniform(-0.5, 0.5, 2) * (half + size[:2] / 2)
        half = size[:2] / 2
        boxes.append(box_part(f"T{k}", size, (*(centre - half), z), density=7850 * rng.uniform(0.3, 3)))
        z += size[2]
    foot = [(b.bbox[:2], b.bbox[3:5]) for b in boxes]
    masses = np.array([b.mass for b in boxes])
    coms = np.array([b.com[:2] for b in boxes])
    falls = False
    for k in range(-1, n - 1):
        lo, hi = foot[max(k, 0)]
        c = masses[k + 1:] @ coms[k + 1:] / masses[k + 1:].sum()
        if np.any(np.abs(c - lo) < margin) or np.any(np.abs(c - hi) < margin):
            return None
        if np.any(c <= lo) or np.any(c >= hi):
            falls = True
    for (lo1, hi1), (lo2, hi2) in zip(foot, foot[1:]):
        edges1, edges2 = np.vstack([lo1, hi1]), np.vstack([lo2, hi2])
        if np.min(np.abs(edges1[:, None, :] - edges2[None, :, :])) < margin:
            return None
    return boxes, falls


def tower_samples(seed, count, margin=1e-3):
    rng = np.random.default_rng(seed)
    out = []
    while len(out) < count:
        s = random_tower(rng, margin)
        if s is not None:
            out.append(s)
    return out


#: A gap tolerance well inside the 1e-3 mm margin of the tower samples.
TIGHT = Tolerances(gap=1e-4)


def test_random_towers_follow_the_centre_of_mass_rule(phys):
    samples = tower_samples(seed=2024, count=200)
    falls = [f for _, f in samples]
    assert 50 < sum(falls) < 150  # both outcomes are well represented
    wrong = []
    for k, (boxes, rule_falls) in enumerate(samples):
        r = phys.analyse([phys.floor()] + boxes, TIGHT)
        expected = "unstable" if rule_falls else "neutral"
        if r.verdict != expected:
            wrong.append((k, len(boxes), expected, r.verdict))
            continue
        if rule_falls:
            phys.check_fall_motion(r)
        elif k % 10 == 0:
            phys.check_equilibrium(r)
    assert not wrong, f"verdicts differing from the centre-of-mass rule: {wrong}"


def test_offset_tower_falls_at_the_lowest_failing_level(phys):
    """Three equal cubes offset by 4 mm each: the top two overhang the bottom one."""
    boxes = [box_part(n, (10, 10, 10), (4 * k, 0, 10 * k)) for k, n in enumerate("ABC")]
    r = phys.analyse([phys.floor()] + boxes)
    # C over B: x = 13 in [4, 14]; B+C over A: x = 11 outside [0, 10].
    assert r.verdict == "unstable"
    phys.check_fall_motion(r)
    # A, on the floor with its centre of mass over its base, cannot go down:
    # the pair B + C does, tipping over A's right edge (+Y rotation).
    mb, mc = phys.motion_of(r, "B"), phys.motion_of(r, "C")
    assert boxes[1].mass * mb.v[2] + boxes[2].mass * mc.v[2] < 0
    assert mb.w[1] > 0


# --------------------------------------------------------------------------- house of cards
#
# Without friction, two leaning cards on a floor slide apart.  Stops at the
# outer bottom edges leave each card one rotation (about the point where its
# floor and stop reaction lines cross); the contact between the cards takes
# one more freedom away, so the pair is still a one-degree-of-freedom
# mechanism when A's edge touches B's face: it stands only at one mass ratio.
# When A's end face is flush with B's face the contact also carries a moment
# and the house is statically determinate; it stands when B is heavy enough
# to take A's axial thrust.


def card_house(alpha, beta, m_a, m_b, *, stops, t=2.0, width=40.0, h_a=60.0, h_b=80.0):
    """Card A leans right by ``alpha`` (degrees from vertical) on card B, which leans left by ``beta``.

    A stands on its bottom-right edge at x = 0; the top-right edge of A,
    ``Q = h_a (sin a, 0, cos a)``, lies exactly on the plane of B's left face
    (B's bottom-left edge is put at ``x_B = Q_x + Q_z tan b``).  With
    ``alpha + beta = 90`` A's top end face is flush with B's face.  Stops
    are fixed blocks against the outer bottom edges (A's bottom-left edge,
    B's bottom-right edge).
    """
    a, b = np.radians(alpha), np.radians(beta)
    A = box_part("A", (t, width, h_a), (-t, 0, 0), rotation_matrix=rotation((0, 1, 0), alpha),
                 pivot=(0, 0, 0), mass=m_a)
    Q = h_a * np.array([np.sin(a), 0.0, np.cos(a)])
    x_b = Q[0] + Q[2] * np.tan(b)
    B = box_part("B", (t, width, h_b), (x_b, 0, 0), rotation_matrix=rotation((0, 1, 0), -beta),
                 pivot=(x_b, 0, 0), mass=m_b)
    parts = [box_part("Floor", (400, 100, 10), (-200, -30, -10), fixed=True), A, B]
    if stops:
        parts.append(box_part("StopA", (10, width + 20, 5), (-t * np.cos(a) - 10, -10, 0), fixed=True))
        parts.append(box_part("StopB", (10, width + 20, 5), (x_b + t * np.cos(b), -10, 0), fixed=True))
    geo = dict(a=a, b=b, t=t, Q=Q, x_b=x_b, A=A, B=B)
    return parts, geo


def edge_house_ratio(alpha, beta):
    """Mass ratio m_A / m_B at which the stopped edge-contact house balances.

    With stops, A touches the floor at P1 = (0, 0) (vertical force) and its
    stop at P2 = (-t cos a, t sin a) (horizontal force); both lines meet at
    I_A = (0, t sin a).  Moments about I_A: ``m_A g x_A = F D_A`` where F is
    the force of B on A along n = (-cos b, 0, -sin b) at Q and
    ``D_A = (Q_z - t sin a) cos b - Q_x sin b``.  For B, about
    I_B = (x_B, t sin b): ``m_B g (x_B - x_cB) = F D_B`` with
    ``D_B = (Q_z - t sin b) cos b + (x_B - Q_x) sin b``.  Each card alone has
    one degree of freedom left (rotation about its I), the contact couples
    them: a one-degree-of-freedom mechanism that balances only when both
    equations give the same F.
    """
    _, g = card_house(alpha, beta, 1.0, 1.0, stops=True)
    a, b, t, Q, x_b = g["a"], g["b"], g["t"], g["Q"], g["x_b"]
    d_a = (Q[2] - t * np.sin(a)) * np.cos(b) - Q[0] * np.sin(b)
    d_b = (Q[2] - t * np.sin(b)) * np.cos(b) + (x_b - Q[0]) * np.sin(b)
    return (x_b - g["B"].com[0]) / d_b * d_a / g["A"].com[0]


def face_house_ratio(alpha):
    """Smallest m_B / m_A for which the stopped face-contact house stands.

    With ``beta = 90 - alpha`` B's force on A is along A's own axis; at the
    top-right edge (force F1) its line passes through A's floor point P1,
    at the top-left edge (F2) it has the arm t.  A's moments about P1:
    ``m_A g x_A + t sin a S_A - t F2 = 0`` with the stop force
    ``S_A = (F1 + F2) cos b``, hence
    ``F2 sin^2 b = m_A g x_A / t + F1 cos^2 b``.  B's moments about
    I_B = (x_B, t sin b): ``F1 d1 + F2 d2 = m_B g (x_B - x_cB)`` where d1, d2
    are the arms of the two pushes.  Eliminating F2, F1 >= 0 requires
    ``m_B (x_B - x_cB) >= d2 m_A x_A / (t sin^2 b)``.
    """
    beta = 90.0 - alpha
    _, g = card_house(alpha, beta, 1.0, 1.0, stops=True)
    a, b, t, Q, x_b = g["a"], g["b"], g["t"], g["Q"], g["x_b"]
    top_left = Q + t * np.array([-np.cos(a), 0.0, np.sin(a)])
    d2 = (top_left[2] - t * np.sin(b)) * np.cos(b) - (top_left[0] - x_b) * np.sin(b)
    return d2 * g["A"].com[0] / (t * np.sin(b) ** 2 * (x_b - g["B"].com[0]))


def stops_pushed_outwards(stopped, unstopped):
    """True if the unstopped fall-down motion moves a stop contact outwards.

    The stop contact points are taken from the analysis with stops; A's stop
    holds its points against moving to -X, B's against moving to +X.  When
    the stopped house has no energy-lowering motion, every fall-down motion
    of the house without stops must violate one of these constraints: the
    bottoms slide apart.
    """
    asm = unstopped.assembly
    out = []
    for name, stop, sign in (("A", "StopA", -1.0), ("B", "StopB", 1.0)):
        (ct,) = contact_between(stopped, name, stop)
        i = asm.index(name)
        v = point_velocity_of(unstopped, i, ct.points)
        out.append(np.max(sign * v[:, 0]))
    return max(out) > 1e-6


def point_velocity_of(result, i, points):
    asm = result.assembly
    for m in result.stability.motion:
        if m.part == i:
            return m.v + np.cross(m.w, points - asm.parts[i].com)
    return np.zeros((len(points), 3))


@pytest.mark.parametrize("alpha, beta", [(20.0, 25.0), (15.0, 35.0)])
def test_house_of_cards_edge_contact(phys, alpha, beta):
    ratio = edge_house_ratio(alpha, beta)
    parts, geo = card_house(alpha, beta, ratio, 1.0, stops=True)
    stopped = r = phys.analyse(parts)
    # A's top edge rests on B's face: two vertex contacts along that edge.
    (ct,) = contact_between(r, "A", "B")
    assert ct.kind in ("vertex", "edge")
    Q = geo["Q"]
    ends = {tuple(np.round(Q, 6)), tuple(np.round(Q + 40 * Y, 6))}
    assert {tuple(np.round(p, 6)) for p in ct.points} == ends
    n_into_a = np.array([-np.cos(geo["b"]), 0.0, -np.sin(geo["b"])])
    assert np.allclose(ct.normal, n_into_a if r.assembly.parts[ct.a].name == "A" else -n_into_a)
    for name, stop in (("A", "StopA"), ("B", "StopB")):
        (sc,) = contact_between(r, name, stop)
        assert sc.kind == "vertex" and np.allclose(np.abs(sc.normal), [1, 0, 0])
    # At the balancing mass ratio the stopped house stands (first order).
    assert r.verdict in ("neutral", "stable")
    phys.check_equilibrium(r)
    vertical = sum(force_into(r, n, "Floor")[2] for n in ("A", "B"))
    assert np.isclose(vertical, (geo["A"].mass + geo["B"].mass) * G, rtol=1e-6)
    # The same house on a frictionless floor without stops: the bottoms slide apart.
    r = phys.analyse(card_house(alpha, beta, ratio, 1.0, stops=False)[0])
    assert r.verdict == "unstable"
    phys.check_fall_motion(r)
    assert stops_pushed_outwards(stopped, r)


@pytest.mark.parametrize("alpha, beta", [(20.0, 25.0), (15.0, 35.0)])
def test_house_of_cards_edge_contact_is_a_mechanism(phys, alpha, beta):
    """Off the balancing ratio r* the stopped house falls, the heavier side down.

    With stops each card keeps one rotation, the contact couples them: one
    degree of freedom.  Since no motion lowers the energy at r*,
    ``r* v_A + v_B >= 0`` (vertical COM velocities, m_B = 1) for every
    admissible motion; a motion lowering ``m_A v_A + v_B`` at m_A = 1.1 r*
    therefore has v_A < 0 < v_B, at 0.9 r* v_B < 0 < v_A.
    """
    ratio = edge_house_ratio(alpha, beta)
    r = phys.analyse(card_house(alpha, beta, 1.1 * ratio, 1.0, stops=True)[0])
    assert r.verdict == "unstable"
    phys.check_fall_motion(r)
    assert phys.motion_of(r, "A").v[2] < 0 < phys.motion_of(r, "B").v[2]
    r = phys.analyse(card_house(alpha, beta, 0.9 * ratio, 1.0, stops=True)[0])
    assert r.verdict == "unstable"
    phys.check_fall_motion(r)
    assert phys.motion_of(r, "B").v[2] < 0 < phys.motion_of(r, "A").v[2]


def test_house_of_cards_equal_cards_fall_without_stops(phys):
    for alpha, beta in ((20.0, 25.0), (45.0, 45.0)):
        r = phys.analyse(card_house(alpha, beta, 1.0, 1.0, stops=False)[0])
        assert r.verdict == "unstable"
        phys.check_fall_motion(r)
        assert contact_between(r, "A", "B"), "the cards must touch"


@pytest.mark.parametrize("alpha", [45.0, 60.0])
def test_house_of_cards_face_contact(phys, alpha):
    beta = 90.0 - alpha
    rho = face_house_ratio(alpha)
    parts, geo = card_house(alpha, beta, 1.0, 1.1 * rho, stops=True)
    stopped = r = phys.analyse(parts)
    (ct,) = contact_between(r, "A", "B")
    assert ct.kind == "face"
    assert len(ct.points) == 4
    top_normal = np.array([np.sin(geo["a"]), 0.0, np.cos(geo["a"])])  # outward normal of A's top
    assert np.allclose(np.abs(ct.normal @ top_normal), 1.0)
    assert r.verdict in ("neutral", "stable")
    phys.check_equilibrium(r)
    vertical = sum(force_into(r, n, "Floor")[2] for n in ("A", "B"))
    assert np.isclose(vertical, (geo["A"].mass + geo["B"].mass) * G, rtol=1e-6)
    # A acts as a strut: the push along its axis is many times its weight.
    push = force_into(r, "A", "B")
    assert np.linalg.norm(push) > 5 * geo["A"].mass * G
    assert np.allclose(np.cross(push, top_normal), 0, atol=1e-6 * np.linalg.norm(push))
    # B not heavy enough: the strut tips it over (A goes down, B up, as in
    # the mechanism test: at rho* nothing lowers the energy).
    r = phys.analyse(card_house(alpha, beta, 1.0, 0.9 * rho, stops=True)[0])
    assert r.verdict == "unstable"
    phys.check_fall_motion(r)
    assert phys.motion_of(r, "A").v[2] < 0 < phys.motion_of(r, "B").v[2]
    # Heavy B but no stops: unstable, and the bottoms slide apart.
    r = phys.analyse(card_house(alpha, beta, 1.0, 1.1 * rho, stops=False)[0])
    assert r.verdict == "unstable"
    phys.check_fall_motion(r)
    assert stops_pushed_outwards(stopped, r)


# --------------------------------------------------------------------------- cylinders, prisms, plates


def test_lying_cylinder_can_roll(phys):
    cyl = cylinder_part("Lying", 5, 20, (0, 0, 5), (0, 1, 0))
    r = phys.analyse([phys.floor(), cyl])
    (ct,) = r.contacts
    assert ct.kind == "line" and len(ct.points) == 2
    assert r.verdict == "neutral"
    text = r.stability.free_text(r.assembly)["Lying"]
    assert "roll about Y" in text
    phys.check_equilibrium(r)
    assert np.isclose(r.contact_forces()[0].sum(), cyl.mass * G, rtol=1e-9)


def test_standing_cylinder(phys):
    cyl = cylinder_part("Standing", 5, 20, (0, 0, 0), (0, 0, 1))
    r = phys.analyse([phys.floor(), cyl])
    (ct,) = r.contacts
    assert ct.kind == "face" and len(ct.points) == 48
    assert r.verdict == "neutral"
    assert "roll" not in r.stability.free_text(r.assembly)["Standing"]
    phys.check_equilibrium(r)
    assert np.isclose(r.contact_forces()[0].sum(), cyl.mass * G, rtol=1e-9)


def test_cylinder_in_a_v_groove(phys):
    """Lines of contact at the tangent points; with end walls only rolling about its own axis is left."""
    left = box_part("GrooveL", (60, 60, 10), (-60, -10, -10), rotation_matrix=rotation((0, 1, 0), 45),
                    pivot=(0, 0, 0), fixed=True)
    right = box_part("GrooveR", (60, 60, 10), (0, -10, -10), rotation_matrix=rotation((0, 1, 0), -45),
                     pivot=(0, 0, 0), fixed=True)
    radius = 5.0
    cyl = cylinder_part("Cyl", radius, 40, (0, 0, radius * np.sqrt(2)), (0, 1, 0))
    r = phys.analyse([left, right, cyl])
    assert len(r.contacts) == 2
    c = radius / np.sqrt(2)
    for ct in r.contacts:
        assert ct.kind == "line"
        x = -c if ct.normal[0] > 0 else c  # the left flank pushes to +X
        assert np.allclose(ct.points[:, [0, 2]], [[x, c], [x, c]])
        assert np.allclose(sorted(ct.points[:, 1]), [0, 40])
    assert r.verdict == "neutral"
    text = r.stability.free_text(r.assembly)["Cyl"]
    assert "slide along Y" in text and "roll about Y" in text
    phys.check_equilibrium(r)
    # Each flank carries m g / (2 cos 45).
    for flank in ("GrooveL", "GrooveR"):
        assert np.isclose(np.linalg.norm(force_into(r, "Cyl", flank)), cyl.mass * G / np.sqrt(2), rtol=1e-6)
    walls = [box_part("WallFront", (20, 5, 20), (-10, -5, 0), fixed=True),
             box_part("WallBack", (20, 5, 20), (-10, 40, 0), fixed=True)]
    r = phys.analyse([left, right, cyl] + walls)
    assert r.verdict == "stable"
    phys.check_equilibrium(r)


def test_l_prism_on_its_long_leg_stands(phys):
    # Profile in (y, z), extruded along X: a 40 mm leg on the floor, a 30 mm leg up.
    ell = prism_part("L", [(0, 0), (40, 0), (40, 5), (5, 5), (5, 30), (0, 30)], 20, axis="x")
    assert np.isclose(ell.volume, (40 * 5 + 25 * 5) * 20)
    assert np.isclose(ell.com[1], (200 * 20 + 125 * 2.5) / 325)
    r = phys.analyse([phys.floor(), ell])
    assert r.verdict == "neutral"
    (ct,) = r.contacts
    assert ct.kind == "face"
    assert np.allclose(sorted(set(np.round(ct.points[:, 1], 9))), [0, 40])
    phys.check_equilibrium(r)


def test_l_prism_with_its_centre_of_mass_off_the_foot_tips(phys):
    # The same kind of L on the end of its long leg, the short leg at the top
    # sticking out over +Y: centre of mass at y = 8.27 > 5 (the foot's width).
    gamma = prism_part("Gamma", [(0, 0), (5, 0), (5, 35), (30, 35), (30, 40), (0, 40)], 20, axis="x")
    assert gamma.com[1] > 5
    r = phys.analyse([phys.floor(), gamma])
    assert r.verdict == "unstable"
    phys.check_fall_motion(r)
    (m,) = r.stability.motion
    assert m.w[0] < 0 and abs(m.w[0]) > 0.999 * np.linalg.norm(m.w)  # the +Y side goes down


def test_plate_with_hole_over_a_support_stands(phys):
    plate = phys.holed_plate("Plate", (0, 0, 60, 60), (20, 20, 40, 40), 10, 14)
    support = box_part("Support", (30, 30, 10), (15, 15, 0), fixed=True)
    r = phys.analyse([support, plate])
    assert r.verdict == "neutral"
    phys.check_equilibrium(r)


def test_hole_decides_whether_the_plate_stands(phys):
    """Support [28, 50]^2 under a plate centred at (30, 30) with a hole [20, 40]^2.

    A solid plate's centre of mass is over the support; with the hole the
    patch loses the corner under the hole and its hull edge x + y = 68 passes
    outside the centre of mass (x + y = 60): the plate tips.
    """
    support = box_part("Support", (22, 22, 10), (28, 28, 0), fixed=True)
    solid = box_part("Plate", (60, 60, 4), (0, 0, 10))
    r = phys.analyse([support, solid])
    assert r.verdict == "neutral"
    holed = phys.holed_plate("Plate", (0, 0, 60, 60), (20, 20, 40, 40), 10, 14)
    r = phys.analyse([support, holed])
    assert r.verdict == "unstable"
    phys.check_fall_motion(r)
    (m,) = r.stability.motion
    # It tips over the cut corner: the corner (0, 0) goes down.
    corner = phys.point_velocity(r.stability.motion, m.part, holed.com, [(0, 0, 10)])
    assert corner[0, 2] < 0


def test_plate_falls_over_a_support_that_fits_the_hole(phys):
    plate = phys.holed_plate("Plate", (0, 0, 60, 60), (20, 20, 40, 40), 10, 14)
    support = box_part("Support", (16, 16, 10), (22, 22, 0), fixed=True)
    r = phys.analyse([support, plate])
    assert r.contacts == []
    assert r.verdict == "unstable"
    (m,) = r.stability.motion
    assert np.allclose(m.v / np.linalg.norm(m.v), [0, 0, -1])
    assert np.allclose(m.w, 0)


# --------------------------------------------------------------------------- cap on two wedges


def mirror(p):
    return np.array([-p[0], p[1]])



def keystone_on_ramps(prism, m, M, *, delta=20.0, b=40.0, H=15.0, u0=5.0, s0=0.3, s1=0.8, width=30.0):
    """A cap wedged between two triangular blocks that sit on a V-shaped base.

    The base is two fixed ramps at ``delta`` degrees falling towards x = 0.
    In the right ramp's frame (u up the slope, w along its normal) the right
    wedge is the triangle (u0, 0), (u0 + b, 0), (u0 + b, H): its outer face
    is square to the ramp and rests against a fixed stop, its inner face
    (the hypotenuse, length l) faces up and inwards.  The cap's two lower
    faces lie flush on the wedges' inner faces between the fractions s0 and
    s1 of the hypotenuse.  The left side is the mirror image.

    Threshold: along the slope the right wedge feels its weight
    ``-m g sin d``, the stop ``-S`` (S >= 0) and the cap ``+f H / l``.  The
    cap's horizontal balance makes both pushes equal, its vertical balance
    gives ``2 f (b cos d - H sin d) / l = M g``.  So
    ``S = M g H / (2 (b cos d - H sin d)) - m g sin d``, which is
    non-negative iff ``M >= M* = 2 m sin d (b cos d - H sin d) / H``.  Below
    M* the wedges slide down the ramps and squeeze the cap upwards.

    Returns the parts, M* and the stop force S predicted for this M.
    """
    d = np.radians(delta)
    tu, nr = np.array([np.cos(d), np.sin(d)]), np.array([-np.sin(d), np.cos(d)])

    def P(u, w):
        return u * tu + w * nr

    def on_hyp(s):
        return P(u0 + s * b, s * H)

    wedge = [P(u0, 0), P(u0 + b, 0), P(u0 + b, H)]
    c0, c1 = on_hyp(s0), on_hyp(s1)
    top = c1[1] + 10
    cap = [mirror(c0), c0, c1, (c1[0], top), (-c1[0], top), mirror(c1)]
    stop = [P(u0 + b, 0), P(u0 + b + 10, 0), P(u0 + b + 10, 6), P(u0 + b, 6)]
    ramp = [P(0, -8), P(120, -8), P(120, 0), P(0, 0)]

    def left(poly):
        return [mirror(np.asarray(p)) for p in poly][::-1]

    parts = [
        prism("RampR", ramp, -10, width + 20, fixed=True),
        prism("RampL", left(ramp), -10, width + 20, fixed=True),
        prism("StopR", stop, -10, width + 20, fixed=True),
        prism("StopL", left(stop), -10, width + 20, fixed=True),
        prism("WedgeR", wedge, 0, width, mass=m),
        prism("WedgeL", left(wedge), 0, width, mass=m),
        prism("Cap", cap, 0, width, mass=M),
    ]
    m_star = 2 * m * np.sin(d) * (b * np.cos(d) - H * np.sin(d)) / H
    stop_force = M * G * H / (2 * (b * np.cos(d) - H * np.sin(d))) - m * G * np.sin(d)
    return parts, m_star, stop_force


def test_cap_on_sliding_wedges_threshold(phys):
    m = 1.0
    _, m_star, _ = keystone_on_ramps(phys.prism_xz, m, 1.0)
    assert 1.0 < m_star / m < 2.0  # this geometry: M* = 1.48 m

    parts, _, stop_force = keystone_on_ramps(phys.prism_xz, m, 1.1 * m_star)
    r = phys.analyse(parts)
    kinds = {(r.assembly.parts[c.a].name, r.assembly.parts[c.b].name): c.kind for c in r.contacts}
    assert kinds == {
        ("WedgeR", "RampR"): "face", ("WedgeL", "RampL"): "face",
        ("WedgeR", "StopR"): "face", ("WedgeL", "StopL"): "face",
        ("WedgeR", "Cap"): "face", ("WedgeL", "Cap"): "face",
    }
    assert r.verdict == "neutral"
    phys.check_equilibrium(r)
    assert stop_force > 0
    for side in "RL":
        push = force_into(r, "Wedge" + side, "Stop" + side)
        assert np.isclose(np.linalg.norm(push), stop_force, rtol=1e-6)

    parts, _, stop_force = keystone_on_ramps(phys.prism_xz, m, 0.9 * m_star)
    assert stop_force < 0  # the stops would have to pull
    r = phys.analyse(parts)
    assert r.verdict == "unstable"
    phys.check_fall_motion(r)
    # Nothing lowers the energy at M*, so a motion that does at 0.9 M* must
    # raise the cap and lower the wedges (seed paper: "the cap is actually
    # rising slightly while the triangles are descending").
    right, left, cap = (phys.motion_of(r, n) for n in ("WedgeR", "WedgeL", "Cap"))
    assert cap.v[2] > 0
    assert right.v[2] + left.v[2] < 0
    # A wedge can only go down by sliding down its ramp, towards the middle.
    d = np.radians(20.0)
    sides = ((right, -1.0, (-np.sin(d), 0, np.cos(d))), (left, 1.0, (np.sin(d), 0, np.cos(d))))
    for w, inwards, normal in sides:
        if w.v[2] < 0:
            assert inwards * w.v[0] > 0
            assert abs(w.v @ np.array(normal)) < 1e-6 * np.linalg.norm(w.v)


def keystone_on_floor(prism, m, M, *, p=5.0, q=45.0, apex=(25.0, 30.0), s0=0.8, s1=0.95, width=30.0):
    """A cap between two wedges on a flat floor that tip outwards about a stop.

    Right wedge: triangle I = (p, 0), O = (q, 0), A = apex with p < A_x < q,
    on the floor; a low fixed stop touches only its outer bottom edge O.  The
    cap sits on the inner faces I-A between the fractions s0 and s1.  The
    cap pushes the wedge outwards and down with f along the inward normal of
    I-A; its vertical balance gives ``f = M g l / (2 (A_x - p))``
    (l = |A - I|).  Moments about O, with the force at the fraction s of
    I-A: the weight resists with ``m g (q - x_c)``, the cap tips with
    ``f (s l^2 - (q - p)(A_x - p)) / l`` and the floor at I can only add to
    the tipping.  The most favourable point is s = s0, so the wedges stay
    iff ``M <= M* = 2 m (q - x_c)(A_x - p) / (s0 l^2 - (q - p)(A_x - p))``:
    here a heavy cap is what breaks the assembly.
    """
    I, O, A = np.array([p, 0.0]), np.array([q, 0.0]), np.array(apex, dtype=float)
    wedge = [I, O, A]
    c0, c1 = I + s0 * (A - I), I + s1 * (A - I)
    top = c1[1] + 10
    cap = [mirror(c0), c0, c1, (c1[0], top), (-c1[0], top), mirror(c1)]
    stop = [(q, 0), (q + 10, 0), (q + 10, 4), (q, 4)]

    def left(poly):
        return [mirror(np.asarray(pt, dtype=float)) for pt in poly][::-1]

    parts = [
        box_part("Floor", (200, 60, 10), (-100, -15, -10), fixed=True),
        prism("StopR", stop, -10, width + 20, fixed=True),
        prism("StopL", left(stop), -10, width + 20, fixed=True),
        prism("WedgeR", wedge, 0, width, mass=m),
        prism("WedgeL", left(wedge), 0, width, mass=m),
        prism("Cap", cap, 0, width, mass=M),
    ]
    x_c = (p + q + A[0]) / 3
    l2 = float((A - I) @ (A - I))
    m_star = 2 * m * (q - x_c) * (A[0] - p) / (s0 * l2 - (q - p) * (A[0] - p))
    return parts, m_star


def test_cap_on_tipping_wedges_threshold(phys):
    m = 1.0
    _, m_star = keystone_on_floor(phys.prism_xz, m, 1.0)
    assert np.isclose(m_star, 10.0 / 3.0)

    r = phys.analyse(keystone_on_floor(phys.prism_xz, m, 0.9 * m_star)[0])
    assert r.verdict == "neutral"
    phys.check_equilibrium(r)
    # The stops take the cap's outward push: M g A_y / (2 (A_x - p)) each.
    for side in "RL":
        push = force_into(r, "Wedge" + side, "Stop" + side)
        assert np.isclose(np.linalg.norm(push), 0.9 * m_star * G * 30 / 40, rtol=1e-6)

    r = phys.analyse(keystone_on_floor(phys.prism_xz, m, 1.1 * m_star)[0])
    assert r.verdict == "unstable"
    phys.check_fall_motion(r)
    right, left, cap = (phys.motion_of(r, n) for n in ("WedgeR", "WedgeL", "Cap"))
    # The wedges' own centres of mass cannot go down on a flat floor: the cap sinks ...
    assert cap.v[2] < 0
    assert right.v[2] + left.v[2] > 0
    # ... because a wedge tips outwards, about its outer bottom edge, which
    # does not move down.
    assert right.w[1] > 1e-9 or left.w[1] < -1e-9
    for name, motion, x in (("WedgeR", right, 45.0), ("WedgeL", left, -45.0)):
        part = r.assembly.parts[r.assembly.index(name)]
        vel = phys.point_velocity(r.stability.motion, motion.part, part.com, [(x, 0, 0), (x, 30, 0)])
        assert np.all(vel[:, 2] >= -1e-9)


# --------------------------------------------------------------------------- table on three pins


PINS = [(10.0, 10.0), (90.0, 10.0), (50.0, 90.0)]


def pin_table(load_mass, load_xy):
    """A 100 x 100 x 5 top on three fixed 2 x 2 pins, with a 10 mm cube load on it."""
    pins = [box_part(f"Pin{k}", (2, 2, 20), (x - 1, y - 1, 0), fixed=True) for k, (x, y) in enumerate(PINS)]
    top = box_part("Top", (100, 100, 5), (0, 0, 20))
    load = box_part("Load", (10, 10, 10), (load_xy[0] - 5, load_xy[1] - 5, 25), mass=load_mass)
    return pins + [top, load], top


def corner_load_threshold(top_mass):
    """Load mass at (90, 90) that brings the combined centre of mass onto the support.

    The support polygon is the hull of the pin tops; its edge from (91, 11)
    to (51, 91) is the line 2x + y = 193.  The top's centre gives
    2x + y = 150, the load's 270: ``m_l (270 - 193) = m_t (193 - 150)``.
    """
    return top_mass * 43.0 / 77.0


@pytest.mark.parametrize("factor", [0.9, 1.1])
def test_three_pin_table_with_a_corner_load(phys, factor):
    _, top = pin_table(1.0, (50, 50))
    m_load = factor * corner_load_threshold(top.mass)
    parts, _ = pin_table(m_load, (90, 90))
    r = phys.analyse(parts)
    for k in range(3):
        (ct,) = contact_between(r, "Top", f"Pin{k}")
        assert ct.kind == "face" and len(ct.points) == 4
    if factor < 1:
        assert r.verdict == "neutral"
        phys.check_equilibrium(r)
        return
    assert r.verdict == "unstable"
    phys.check_fall_motion(r)
    assert phys.motion_of(r, "Load").v[2] < 0
    m = phys.motion_of(r, "Top")
    assert np.linalg.norm(m.w) > 0  # the top tips ...
    corner = phys.point_velocity(r.stability.motion, m.part, top.com, [(100, 100, 20)])
    assert corner[0, 2] < 0  # ... the loaded corner goes down ...
    lifted = phys.point_velocity(r.stability.motion, m.part, top.com, [(10, 10, 20)])
    assert lifted[0, 2] > 0  # ... and the top lifts off the far pin


def test_three_pin_table_with_a_heavy_load_inside(phys):
    _, top = pin_table(1.0, (50, 50))
    parts, _ = pin_table(20 * top.mass, (50, 40))
    r = phys.analyse(parts)
    assert r.verdict == "neutral"
    totals = phys.check_equilibrium(r)
    pins = sum(force_into(r, "Top", f"Pin{k}")[2] for k in range(3))
    assert np.isclose(pins, 21 * top.mass * G, rtol=1e-6)
    assert set(totals) == {r.assembly.index("Top"), r.assembly.index("Load")}


# --------------------------------------------------------------------------- duality, backends


def motion_vector(wm, motion):
    """Rebuild the scaled generalised velocity q from the reported motion."""
    q = np.zeros(len(wm.g))
    for m in motion:
        r0 = wm.row_of_part[m.part]
        q[r0:r0 + 3] = m.v
        q[r0 + 3:r0 + 6] = m.w * wm.length_scale
    # The solver's rows are scaled per part; its velocities are the
    # physical ones divided by the same factors.
    return q / wm.row_scale


def test_force_and_velocity_formulations_agree():
    """Farkas: W c = -g has a solution c >= 0 iff no q with W^T q >= 0 has g^T q > 0."""
    samples = tower_samples(seed=77, count=40)
    seen = set()
    for boxes, _ in samples:
        asm = Assembly([box_part("Floor", (400, 400, 10), (-200, -200, -10), fixed=True)] + boxes)
        tol = TIGHT.resolved(asm.size)
        contacts = find_contacts(asm, tol).contacts
        wm = build_wrench(asm, contacts)
        for backend in ("highspy", "scipy") if lp.highspy is not None else ("scipy",):
            c, resid = equilibrium_forces(wm, tol, [], backend)
            motion, rate = fall_down_motion(wm, tol, [], backend)
            assert (c is not None) == (not motion), backend
            if c is not None:
                assert np.all(c >= 0)
                assert np.linalg.norm(wm.W @ c + wm.g) <= 1e-6 * np.linalg.norm(wm.g)
                assert rate >= -tol.motion * np.abs(wm.g).max()
            else:
                q = motion_vector(wm, motion)
                assert np.all(wm.W.T @ q >= -1e-9 * np.abs(q).max())
                assert wm.g @ q > 0  # -g^T q < 0: the energy goes down
            seen.add(c is None)
    assert seen == {True, False}


def test_lp_backends_give_the_same_verdicts():
    if lp.highspy is None:
        pytest.skip("highspy is not installed")
    for boxes, _ in tower_samples(seed=99, count=30):
        asm = Assembly([box_part("Floor", (400, 400, 10), (-200, -200, -10), fixed=True)] + boxes)
        tol = TIGHT.resolved(asm.size)
        contacts = find_contacts(asm, tol).contacts
        a = analyze(asm, contacts, tol, backend="highspy")
        b = analyze(asm, contacts, tol, backend="scipy")
        assert a.verdict == b.verdict
        assert {s["solver"] for s in a.solves} == {"highspy"}
        assert {s["solver"] for s in b.solves} == {"scipy"}
        if a.forces is not None:
            # Both satisfy the same equilibrium (forces need not be unique).
            for res in (a, b):
                c = res.forces / res.wrench.force_scale
                assert np.linalg.norm(res.wrench.W @ c + res.wrench.g) <= 1e-6 * np.linalg.norm(res.wrench.g)
