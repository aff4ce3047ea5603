"""Shared helpers for the physics tests of the core (no FreeCAD needed).

The helpers check results against mechanics computed here, independently of
the wrench matrix the core builds (the fixture ``phys`` hands them to the
tests as one namespace):

* ``check_equilibrium``: every movable part is in force and moment balance
  under its weight and the reported contact forces, all of them compressive;
* ``check_fall_motion``: the reported fall-down motion violates no contact
  (no point of one part moves into another) and lowers the potential energy.

Factories build the extruded shapes several tests share.
"""

from __future__ import annotations

import sys
from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from fixturing.core.model import Assembly  # noqa: E402
from fixturing.core.pipeline import run_analysis  # noqa: E402
from fixturing.core.polyhedron import box_part, polyhedron_part  # noqa: E402

#: Standard gravity used by :class:`Assembly` (m/s^2).
G = 9.80665


def analyse(parts, tol=None, **kw):
    """Run the whole pipeline on a list of parts (``tol``: unresolved Tolerances)."""
    return run_analysis(Assembly(list(parts)), tol, **kw)


def floor_part(size=400.0, name="Floor"):
    """A fixed slab whose top face is the plane z = 0, centred on the origin."""
    return box_part(name, (size, size, 10.0), (-size / 2, -size / 2, -10.0), fixed=True)


def prism_xz(name, profile, y0, width, **kw):
    """A prism extruded along +Y from a polygon in the XZ plane.

    ``profile`` is a list of ``(x, z)`` points, counter-clockwise with X to
    the right and Z up (as drawn in a front view); the prism spans
    ``y0 <= y <= y0 + width``.
    """
    P = np.asarray(profile, dtype=float)
    k = len(P)
    V = np.array([[x, y0, z] for x, z in P] + [[x, y0 + width, z] for x, z in P])
    faces = [list(range(k)), list(range(2 * k - 1, k - 1, -1))]
    for i in range(k):
        j = (i + 1) % k
        faces.append([i, i + k, j + k, j])
    return polyhedron_part(name, V, faces, **kw)


def holed_plate(name, outer, hole, z0, z1, **kw):
    """A rectangular plate ``outer = (x0, y0, x1, y1)`` between z0 and z1 with a
    rectangular through hole ``hole = (a0, b0, a1, b1)``."""
    x0, y0, x1, y1 = outer
    a0, b0, a1, b1 = hole
    V = [(x0, y0, z0), (x1, y0, z0), (x1, y1, z0), (x0, y1, z0),
         (x0, y0, z1), (x1, y0, z1), (x1, y1, z1), (x0, y1, z1),
         (a0, b0, z0), (a1, b0, z0), (a1, b1, z0), (a0, b1, z0),
         (a0, b0, z1), (a1, b0, z1), (a1, b1, z1), (a0, b1, z1)]
    faces = [[0, 3, 2, 1], [4, 5, 6, 7], [0, 1, 5, 4], [2, 3, 7, 6], [1, 2, 6, 5], [3, 0, 4, 7],
             [8, 12, 13, 9], [10, 14, 15, 11], [9, 13, 14, 10], [11, 15, 12, 8]]
    # Bottom and top faces get the hole as an inner loop (clockwise seen from outside).
    return polyhedron_part(name, V, faces, holes={0: [[8, 9, 10, 11]], 1: [[12, 15, 14, 13]]}, **kw)


def point_velocity(motion, part_index, com, points):
    """Velocity of material points of a part under a fall-down motion."""
    pts = np.atleast_2d(points)
    for m in motion:
        if m.part == part_index:
            return m.v + np.cross(m.w, pts - com)
    return np.zeros_like(pts)


def motion_of(result, name):
    """The PartMotion of the part called ``name`` (zero motion if absent)."""
    asm = result.assembly
    idx = asm.index(name)
    for m in result.stability.motion:
        if m.part == idx:
            return m
    from fixturing.core.stability import PartMotion

    return PartMotion(idx, np.zeros(3), np.zeros(3))


def check_equilibrium(result, rtol=1e-6):
    """Assert force and moment balance of every movable part; return the totals.

    Returns
    -------
    dict
        Part index -> (net contact force (N), net contact moment about the
        centre of mass (N mm)).
    """
    asm = result.assembly
    forces = result.contact_forces()
    assert result.stability.forces is not None, "no equilibrium forces were reported"
    scale_f = max(sum(p.mass for p in asm.parts if not p.fixed) * G, 1e-12)
    totals = {i: (np.zeros(3), np.zeros(3)) for i in asm.movable}
    for ct, fk in zip(result.contacts, forces):
        assert np.all(fk >= -1e-9 * scale_f), "a contact force pulls instead of pushing"
        for part, sign in ((ct.a, 1.0), (ct.b, -1.0)):
            if part < 0 or asm.parts[part].fixed:
                continue
            com = asm.parts[part].com
            f = sign * np.outer(fk, ct.normal)  # (k, 3) forces on this part
            F, M = totals[part]
            F += f.sum(0)
            M += np.cross(ct.points - com, f).sum(0)
    for i, (F, M) in totals.items():
        p = asm.parts[i]
        weight = p.mass * asm.gravity
        size = max(p.size, 1.0)
        assert np.allclose(F + weight, 0.0, atol=rtol * scale_f), (
            f"{p.name}: contact forces {F} do not cancel the weight {weight}")
        assert np.allclose(M, 0.0, atol=rtol * scale_f * size), (
            f"{p.name}: contact moments about the centre of mass {M} do not cancel")
    return totals


def check_fall_motion(result, rtol=1e-7):
    """Assert that the fall-down motion is admissible and lowers the weight.

    Every contact point keeps a non-negative separation rate along its
    normal, and ``sum m_i g . v_i > 0`` (potential energy decreases).
    """
    asm = result.assembly
    st = result.stability
    assert st.verdict == "unstable"
    assert st.motion, "an unstable verdict needs a fall-down motion"
    size = max(asm.size, 1.0)
    speed = max(max(np.linalg.norm(m.v) + np.linalg.norm(m.w) * size for m in st.motion), 1e-300)
    for ct in result.contacts:
        va = point_velocity(st.motion, ct.a, asm.parts[ct.a].com, ct.points)
        if ct.b >= 0:
            vb = point_velocity(st.motion, ct.b, asm.parts[ct.b].com, ct.points)
        else:
            vb = np.zeros_like(va)
        sep = (va - vb) @ ct.normal
        assert np.all(sep >= -rtol * speed), (
            f"motion drives {asm.parts[ct.a].name} into "
            f"{asm.parts[ct.b].name if ct.b >= 0 else 'a fixel'}: {sep.min()}")
    power = sum(asm.parts[m.part].mass * float(asm.gravity @ m.v) for m in st.motion)
    assert power > 0, "the fall-down motion does not lower the potential energy"
    return power


@pytest.fixture(scope="session")
def phys():
    """The helpers of this module as one namespace (``phys.analyse(...)``)."""
    return SimpleNamespace(
        G=G,
        analyse=analyse,
        floor=floor_part,
        prism_xz=prism_xz,
        holed_plate=holed_plate,
        point_velocity=point_velocity,
        motion_of=motion_of,
        check_equilibrium=check_equilibrium,
        check_fall_motion=check_fall_motion,
    )
