"""Independent check of a fixture with line and plane elements.

Like :mod:`fixturing.core.verification`, which it extends, it shares
nothing with the formulation that chose the elements
(:mod:`fixturing.core.elements`, :mod:`fixturing.core.fixel_lp`): the
elements join the stability analysis and every load case as fixed point
contacts, and their points are checked against the faces' own geometry.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from .fixels import Fixel, Verification
from .geometry import point_in_polyhedron
from .model import Assembly, Contact, CurvedFace
from .regions import CandidateSet
from .tolerance import Tolerances
from .verification import verify


def verify_elements(assembly: Assembly, contacts: list[Contact], fixels: list[Fixel],
                    elements: list, candidates: CandidateSet, tol: Tolerances,
                    cases: list | None = None, backend: str | None = None) -> Verification:
    """Verify a fixture of fixels and elements.

    The elements join the stability analysis and every load case as fixed
    point contacts (:func:`fixturing.core.verification.verify`); then every
    element point must lie on its face (the plane, or the cylinder's radius
    from its axis), inside its candidate region, and outside every other part.

    Returns
    -------
    Verification
    """
    extra = [c for e in elements for c in e.contacts()]
    ver = verify(assembly, contacts + extra, fixels, candidates, tol, cases, backend)
    msgs = list(ver.messages)
    on_face, in_region, outside = ver.on_face, ver.in_region, ver.outside_parts
    for e in elements:
        part = assembly.parts[e.part]
        face = part.face_by_name(e.face)
        what = f"{e.form} on {part.display}.{e.face}"
        if face is None:
            on_face = False
            msgs.append(f"{what}: no such face")
            continue
        if isinstance(face, CurvedFace):
            d = np.abs(np.linalg.norm(np.cross(e.points - face.axis_point, face.axis_dir), axis=1)
                       - face.radius)
        else:
            d = np.abs((e.points - face.origin) @ face.normal)
        if float(d.max(initial=0.0)) > tol.gap:
            on_face = False
            msgs.append(f"{what} is {float(d.max()):.3g} mm off its face")
        if e.region >= 0:
            reg = candidates.regions[e.region]
            st = np.column_stack(((e.points - reg.origin) @ reg.e1, (e.points - reg.origin) @ reg.e2))
            slack = tol.region_slack * max(part.size, 1.0)
            if not all(reg.contains(s, t, slack) for s, t in st):
                in_region = False
                msgs.append(f"{what} lies outside its region")
        for j, other in enumerate(assembly.parts):
            if j == e.part or other.curved_faces or not other.planar_faces:
                continue
            box = other.bbox
            near = [p for p in e.points if np.all(p >= box[:3] + tol.gap) and np.all(p <= box[3:] - tol.gap)]
            if any(point_in_polyhedron(p, other.planar_faces, tol.gap) for p in near):
                outside = False
                msgs.append(f"{what} lies inside {other.display}")
    ok = ver.ok and on_face == ver.on_face and in_region == ver.in_region and outside == ver.outside_parts
    ok = ok and on_face and in_region and outside
    return replace(ver, ok=ok, on_face=on_face, in_region=in_region, outside_parts=outside,
                   messages=msgs)


__all__ = ["verify_elements"]
