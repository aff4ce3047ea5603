"""Contact extraction from face data: broad phase and narrow phase.

Every test compares the contacts found with geometry worked out here: which
pairs touch, where the contact points are, and which way the normals point
(``Contact.normal`` points into part ``a``: the force of ``b`` on ``a``).
"""

from __future__ import annotations

import itertools

import numpy as np
import pytest

from fixturing.core.broadphase import candidate_pairs
from fixturing.core.contacts import find_contacts
from fixturing.core.model import Assembly
from fixturing.core.polyhedron import box_part, cylinder_part, polyhedron_part, rotation
from fixturing.core.tolerance import Tolerances

Z = np.array([0.0, 0.0, 1.0])


def contacts_of(parts, gap=None):
    asm = Assembly(list(parts))
    tol = (Tolerances(gap=gap) if gap else Tolerances()).resolved(asm.size)
    return asm, find_contacts(asm, tol).contacts


def same_points(a, b, atol=1e-9):
    """True if the two point sets are equal up to order."""
    a, b = np.atleast_2d(a), np.atleast_2d(b)
    if a.shape != b.shape:
        return False
    d = np.linalg.norm(a[:, None, :] - b[None, :, :], axis=2)
    return bool(np.all(d.min(1) <= atol) and np.all(d.min(0) <= atol))


def box_separation(b1, b2):
    """Per-axis separation of two bounding boxes (negative = overlap)."""
    return np.maximum(b1[:3] - b2[3:], b2[:3] - b1[3:])


def brute_pairs(boxes, gap, fixed=None):
    out = set()
    for i, j in itertools.combinations(range(len(boxes)), 2):
        if fixed is not None and fixed[i] and fixed[j]:
            continue
        if np.all(box_separation(boxes[i], boxes[j]) <= gap):
            out.add((i, j))
    return out


# --------------------------------------------------------------------------- broad phase


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_broad_phase_against_brute_force(seed):
    rng = np.random.default_rng(seed)
    n = 150
    lo = rng.uniform(0, 100, size=(n, 3))
    boxes = np.hstack([lo, lo + rng.uniform(0.5, 12, size=(n, 3))])
    fixed = rng.random(n) < 0.2
    for gap in (0.0, 0.3, 2.0):
        got = {tuple(map(int, p)) for p in candidate_pairs(boxes, gap, fixed)}
        # No pair within the gap is missed ...
        assert brute_pairs(boxes, gap, fixed) <= got
        # ... and nothing is passed on that is not even within twice the gap.
        assert got <= brute_pairs(boxes, 2 * gap, fixed)
        pairs = candidate_pairs(boxes, gap, fixed)
        assert np.all(pairs[:, 0] < pairs[:, 1])
        assert not np.any(fixed[pairs[:, 0]] & fixed[pairs[:, 1]])
    # With zero gap both definitions coincide: exactly the overlapping pairs.
    got = {tuple(map(int, p)) for p in candidate_pairs(boxes, 0.0)}
    assert got == brute_pairs(boxes, 0.0)


def test_broad_phase_lattice_of_touching_cubes():
    """Unit cubes on a lattice: face, edge and corner neighbours all touch."""
    rng = np.random.default_rng(7)
    cells = [c for c in itertools.product(range(6), range(6), range(4)) if rng.random() < 0.5]
    boxes = np.array([[x, y, z, x + 1, y + 1, z + 1] for x, y, z in cells], dtype=float)
    expected = {
        (i, j)
        for i, j in itertools.combinations(range(len(cells)), 2)
        if max(abs(a - b) for a, b in zip(cells[i], cells[j])) <= 1
    }
    got = {tuple(map(int, p)) for p in candidate_pairs(boxes, 1e-6)}
    assert got == expected


# --------------------------------------------------------------------------- narrow phase


def make_brick_wall(rng, rows=5, depth=10.0):
    """Rows of bricks: in a row some touch end to end, others have clear gaps.

    Brick ends of neighbouring rows never line up (no edge-on-edge touches),
    so every touching pair shares a face of positive area.
    """
    while True:
        parts, rows_x, z = [], [], 0.0
        for r in range(rows):
            h = rng.uniform(3, 8)
            x = rng.uniform(-5, 5)
            row = []
            for _ in range(rng.integers(3, 7)):
                length = rng.uniform(5, 20)
                row.append((x, x + length, z, z + h))
                x += length + (0.0 if rng.random() < 0.5 else rng.uniform(0.5, 3.0))
            rows_x.append(row)
            z += h
        ok = True
        for lower, upper in zip(rows_x, rows_x[1:]):
            ends_lo = np.array([e for b in lower for e in b[:2]])
            ends_up = np.array([e for b in upper for e in b[:2]])
            if np.min(np.abs(ends_lo[:, None] - ends_up[None, :])) < 0.05:
                ok = False
        if ok:
            break
    for r, row in enumerate(rows_x):
        for k, (x0, x1, z0, z1) in enumerate(row):
            parts.append(box_part(f"B{r}_{k}", (x1 - x0, depth, z1 - z0), (x0, 0.0, z0)))
    return parts


@pytest.mark.parametrize("seed", [3, 4, 5])
def test_brick_wall_contacts_are_exactly_the_touching_pairs(seed):
    rng = np.random.default_rng(seed)
    floor = box_part("Floor", (300, 40, 10), (-50, -15, -10), fixed=True)
    parts = [floor] + make_brick_wall(rng)
    asm, contacts = contacts_of(parts, gap=1e-3)
    expected = {}
    for i, j in itertools.combinations(range(len(parts)), 2):
        sep = box_separation(parts[i].bbox, parts[j].bbox)
        touching = np.abs(sep) <= 1e-9
        if touching.sum() == 1 and np.all(sep[~touching] < -1e-6):
            expected[(i, j)] = int(np.argmax(touching))
    found = {}
    for ct in contacts:
        key = (min(ct.a, ct.b), max(ct.a, ct.b))
        assert key not in found, "one pair of flush boxes gave several contacts"
        found[key] = ct
    assert set(found) == set(expected)
    for key, ct in found.items():
        axis = expected[key]
        assert ct.kind == "face"
        assert len(ct.points) == 4
        assert abs(abs(ct.normal[axis]) - 1.0) < 1e-12
        # The normal points into part a: from b's centre towards a's.
        assert (asm.parts[ct.a].com - asm.parts[ct.b].com) @ ct.normal > 0
        # The points lie on the shared face plane.
        plane = parts[key[1]].bbox[axis] if parts[key[0]].bbox[axis + 3] <= parts[key[1]].bbox[axis] + 1e-9 \
            else parts[key[0]].bbox[axis]
        assert np.allclose(ct.points[:, axis], plane, atol=1e-9)


def test_box_on_floor_face_contact_at_the_corners(phys):
    asm, contacts = contacts_of([phys.floor(), box_part("Box", (10, 20, 5), (3, -4, 0))])
    assert len(contacts) == 1
    ct = contacts[0]
    assert ct.kind == "face"
    assert asm.parts[ct.a].name == "Box" and asm.parts[ct.b].name == "Floor"
    assert np.allclose(ct.normal, Z)
    corners = [(3, -4, 0), (13, -4, 0), (13, 16, 0), (3, 16, 0)]
    assert same_points(ct.points, corners)


def test_box_turned_on_a_box_touches_with_an_octagon(phys):
    lower = box_part("Lower", (10, 10, 10), (-5, -5, 0))
    upper = box_part("Upper", (10, 10, 10), (-5, -5, 10),
                     rotation_matrix=rotation((0, 0, 1), 45), pivot=(0, 0, 10))
    asm, contacts = contacts_of([phys.floor(), lower, upper])
    (ct,) = [c for c in contacts if asm.parts[c.b].name != "Floor"]
    assert ct.kind == "face" and np.allclose(np.abs(ct.normal), Z)
    k = 5 * (np.sqrt(2) - 1)  # where the turned square's edges cross the fixed one's
    octagon = [(sx * 5, sy * k, 10) for sx in (-1, 1) for sy in (-1, 1)] + \
              [(sx * k, sy * 5, 10) for sx in (-1, 1) for sy in (-1, 1)]
    assert same_points(ct.points, octagon)


def test_flush_stack_has_no_side_contacts(phys):
    """Stacked boxes of equal footprint: their sides are coplanar, not touching."""
    parts = [phys.floor()] + [box_part(f"S{k}", (10, 10, 10), (0, 0, 10 * k)) for k in range(3)]
    asm, contacts = contacts_of(parts)
    assert len(contacts) == 3
    for ct in contacts:
        assert ct.kind == "face"
        assert np.allclose(np.abs(ct.normal), Z)
        assert len(ct.points) == 4
        assert (asm.parts[ct.a].com - asm.parts[ct.b].com) @ ct.normal > 0


def test_tilted_box_rests_on_two_vertices(phys):
    """A box rotated about Y about its corner touches the floor along one edge."""
    box = box_part("Tilt", (10, 10, 10), (0, 0, 0), rotation_matrix=rotation((0, 1, 0), -20))
    assert box.vertices[:, 2].min() > -1e-12
    asm, contacts = contacts_of([phys.floor(), box])
    points = np.vstack([c.points for c in contacts])
    assert all(c.kind == "vertex" for c in contacts)
    assert all(np.allclose(c.normal, Z) for c in contacts)
    assert same_points(points, [(0, 0, 0), (0, 10, 0)])


def test_pyramid_tip_is_one_vertex_contact_and_base_a_face(phys):
    base = [(-5, -5), (5, -5), (5, 5), (-5, 5)]
    tip_down = polyhedron_part(
        "TipDown",
        [(0, 0, 0)] + [(x, y, 10) for x, y in base],
        [[1, 2, 3, 4], [0, 2, 1], [0, 3, 2], [0, 4, 3], [0, 1, 4]],
    )
    _, contacts = contacts_of([phys.floor(), tip_down])
    assert len(contacts) == 1
    assert contacts[0].kind == "vertex"
    assert np.allclose(contacts[0].normal, Z)
    assert same_points(contacts[0].points, [(0, 0, 0)])

    tip_up = polyhedron_part(
        "TipUp",
        [(0, 0, 10)] + [(x, y, 0) for x, y in base],
        [[4, 3, 2, 1], [0, 1, 2], [0, 2, 3], [0, 3, 4], [0, 4, 1]],
    )
    _, contacts = contacts_of([phys.floor(), tip_up])
    assert len(contacts) == 1
    assert contacts[0].kind == "face"
    assert same_points(contacts[0].points, [(x, y, 0) for x, y in base])


@pytest.mark.parametrize("clearance, touching", [(0.02, False), (0.011, False), (0.009, True), (0.0, True)])
def test_side_by_side_boxes_and_the_gap_tolerance(phys, clearance, touching):
    gap = 0.01
    left = box_part("Left", (10, 10, 10), (-10, 0, 0))
    right = box_part("Right", (10, 8, 6), (clearance, 1, 0))
    asm, contacts = contacts_of([phys.floor(), left, right], gap=gap)
    side = [c for c in contacts if {asm.parts[c.a].name, asm.parts[c.b].name} == {"Left", "Right"}]
    if not touching:
        assert side == []
        return
    assert len(side) == 1
    ct = side[0]
    assert ct.kind == "face"
    assert np.allclose(np.abs(ct.normal), [1, 0, 0])
    assert (asm.parts[ct.a].com - asm.parts[ct.b].com) @ ct.normal > 0
    # The overlap of the facing sides: y in [1, 9], z in [0, 6], between the faces.
    assert len(ct.points) == 4
    assert np.all((ct.points[:, 0] >= -1e-12) & (ct.points[:, 0] <= clearance + 1e-12))
    assert np.allclose(sorted(set(np.round(ct.points[:, 1], 9))), [1, 9])
    assert np.allclose(sorted(set(np.round(ct.points[:, 2], 9))), [0, 6])


def test_lying_cylinder_touches_along_a_generator(phys):
    cyl = cylinder_part("Lying", 5, 20, (0, 0, 5), (0, 1, 0))
    _, contacts = contacts_of([phys.floor(), cyl])
    assert len(contacts) == 1
    ct = contacts[0]
    assert ct.kind == "line"
    assert np.allclose(ct.normal, Z)
    assert same_points(ct.points, [(0, 0, 0), (0, 20, 0)])


def test_standing_cylinder_touches_with_its_disc(phys):
    cyl = cylinder_part("Standing", 5, 20, (1, 2, 0), (0, 0, 1), segments=32)
    _, contacts = contacts_of([phys.floor(), cyl])
    assert len(contacts) == 1
    ct = contacts[0]
    assert ct.kind == "face"
    assert np.allclose(ct.normal, Z)
    assert len(ct.points) == 32
    assert np.allclose(ct.points[:, 2], 0)
    assert np.allclose(np.hypot(ct.points[:, 0] - 1, ct.points[:, 1] - 2), 5)


def test_crossed_diamond_bars_touch_edge_on_edge(phys):
    """Two square bars turned 45 degrees about their axes, crossed at right angles."""
    r = 5 / np.sqrt(2)  # half diagonal of a 5 mm square
    lower = box_part("Lower", (60, 5, 5), (-30, -2.5, -2.5), rotation_matrix=rotation((1, 0, 0), 45),
                     pivot=(0, 0, 0), fixed=True)
    upper = box_part("Upper", (5, 60, 5), (-2.5, -30, 2 * r - 2.5), rotation_matrix=rotation((0, 1, 0), 45),
                     pivot=(0, 0, 2 * r))
    assert np.isclose(lower.bbox[5], r) and np.isclose(upper.bbox[2], r)
    asm, contacts = contacts_of([lower, upper])
    assert len(contacts) == 1
    ct = contacts[0]
    assert ct.kind == "edge"
    assert asm.parts[ct.a].name == "Upper"
    assert np.allclose(ct.normal, Z)
    assert same_points(ct.points, [(0, 0, r)], atol=1e-6)


def test_holed_plate_volume_and_centre(phys):
    plate = phys.holed_plate("Plate", (0, 0, 60, 60), (20, 20, 40, 40), 10, 14)
    assert np.isclose(plate.volume, (60 * 60 - 20 * 20) * 4)
    assert np.allclose(plate.com, (30, 30, 12))


def test_plate_hole_over_a_support_keeps_the_outer_overlap(phys):
    plate = phys.holed_plate("Plate", (0, 0, 60, 60), (20, 20, 40, 40), 10, 14)
    support = box_part("Support", (30, 30, 10), (15, 15, 0), fixed=True)
    _, contacts = contacts_of([support, plate])
    assert len(contacts) == 1
    # The patch is a square ring; its hull is the support's top square.
    assert same_points(contacts[0].points, [(15, 15, 10), (45, 15, 10), (45, 45, 10), (15, 45, 10)])


def test_plate_hole_cuts_a_corner_off_the_patch(phys):
    """The support's corner (28, 28) lies under the hole: it is no contact point."""
    plate = phys.holed_plate("Plate", (0, 0, 60, 60), (20, 20, 40, 40), 10, 14)
    support = box_part("Support", (22, 22, 10), (28, 28, 0), fixed=True)
    _, contacts = contacts_of([support, plate])
    assert len(contacts) == 1
    expected = [(40, 28, 10), (50, 28, 10), (50, 50, 10), (28, 50, 10), (28, 40, 10)]
    assert same_points(contacts[0].points, expected)


def test_support_inside_the_hole_gives_no_contact(phys):
    plate = phys.holed_plate("Plate", (0, 0, 60, 60), (20, 20, 40, 40), 10, 14)
    support = box_part("Support", (16, 16, 10), (22, 22, 0), fixed=True)
    _, contacts = contacts_of([support, plate])
    assert contacts == []
