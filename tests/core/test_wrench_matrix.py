"""The frictionless wrench matrix, assembled for all contact points at once.

Every column is the unit normal force of one contact point: ``+[n ; (r - x_a)
x n / L]`` on part ``a``'s rows and the opposite on part ``b``'s (none for a
fixed part or a fixel), times the part's row scales.  The test builds each
column from its definition and compares it with the matrix, on a wall whose
bricks touch each other, the fixed floor, and two fixels.
"""

from __future__ import annotations

import numpy as np

from fixturing.core.contacts import find_contacts
from fixturing.core.fixels import Fixel
from fixturing.core.model import Assembly
from fixturing.core.polyhedron import box_part, rotation
from fixturing.core.tolerance import Tolerances
from fixturing.core.wrench import build_wrench, scales


def _wall():
    parts = [box_part("Floor", (400, 200, 10), (-100, -100, -10), fixed=True)]
    for row in range(2):
        x0 = 0.0 if row == 0 else -25.0
        for k in range(3):
            parts.append(box_part(f"B{row}_{k}", (50, 30, 20), (x0 + 50 * k, 0, 20 * row)))
    parts.append(box_part("Tilted", (20, 20, 20), (200, 0, 0), rotation_matrix=rotation((0, 0, 1), 30),
                          pivot=(210, 10, 0)))
    return Assembly(parts)


def test_every_column_is_the_unit_force_of_its_point():
    asm = _wall()
    tol = Tolerances().resolved(asm.size)
    contacts = list(find_contacts(asm, tol).contacts)
    assert any(asm.parts[c.b].fixed for c in contacts if c.b >= 0)
    assert sum(1 for c in contacts if c.b >= 0 and not asm.parts[c.b].fixed) >= 4
    up = np.array([0.0, 0.0, 1.0])
    fixels = [Fixel(2, 0, np.asarray(asm.parts[2].com) + [3.0, -2.0, 10.0], -up, 1.0, -1),
              Fixel(7, 0, np.asarray(asm.parts[7].com) + [0.0, 10.0, 1.0], np.array([0.0, -1.0, 0.0]), 1.0, -1)]
    contacts += [f.contact() for f in fixels]
    wm = build_wrench(asm, contacts)
    L, _ = scales(asm)
    expected = np.zeros(wm.W.shape)
    col = 0
    for ci, ct in enumerate(contacts):
        for r in np.atleast_2d(ct.points):
            for part, sign in ((ct.a, 1.0), (ct.b, -1.0)):
                if part < 0 or asm.parts[part].fixed:
                    continue
                r0 = wm.row_of_part[part]
                lever = np.cross(r - asm.parts[part].com, ct.normal) / L
                expected[r0:r0 + 6, col] = sign * np.r_[ct.normal, lever] * wm.row_scale[r0:r0 + 6]
            assert wm.point_contact[col] == ci
            col += 1
    assert wm.W.shape == (6 * len(asm.movable), col)
    np.testing.assert_allclose(wm.W.toarray(), expected, rtol=0, atol=1e-15)
    # Gravity is the only external load: the weights on the force rows.
    for p, r0 in wm.row_of_part.items():
        assert wm.g[r0 + 2] < 0 and np.allclose(wm.g[r0:r0 + 2], 0.0)


def test_no_contacts_gives_an_empty_matrix():
    asm = _wall()
    wm = build_wrench(asm, [])
    assert wm.W.shape == (6 * len(asm.movable), 0)
    assert len(wm.point_contact) == 0
