"""Exact geometric queries on OpenCASCADE solids for the contact finder."""

from __future__ import annotations

from typing import Any, Sequence

import numpy as np

from ..core.model import Contact
from ..core.tolerance import Tolerances


class SolidOracle:
    """Answers :class:`fixturing.core.pipeline.GeometryOracle` queries.

    Parameters
    ----------
    solids : sequence of Part.Solid
        In global placement, in the order of the assembly's parts.
    """

    def __init__(self, solids: Sequence[Any]):
        self.solids = list(solids)

    def overlap(self, i: int, j: int) -> float:
        """Volume (mm^3) common to solids i and j (0 when the Boolean fails)."""
        try:
            common = self.solids[i].copy().common(self.solids[j].copy())
        except Exception:  # noqa: BLE001 - OCC raises generic errors on bad Booleans
            return 0.0
        return float(sum(s.Volume for s in common.Solids)) if common.Solids else 0.0

    def fallback_contacts(self, i: int, j: int, tol: Tolerances) -> list[Contact]:
        """Contacts from the closest points of two solids (curved faces).

        The normal is the surface normal of the face that carries the
        closest point (of part j, pointing into part i; else of part i,
        reversed); between two edges it is the direction between the
        closest points or, when they coincide, between the centres of mass.
        """
        a, b = self.solids[i], self.solids[j]
        try:
            dist, pairs, info = a.distToShape(b)
        except Exception:  # noqa: BLE001
            return []
        if dist > tol.gap:
            return []
        out: list[Contact] = []
        for (pa, pb), sup in zip(pairs, info):
            pa = np.array([pa.x, pa.y, pa.z])
            pb = np.array([pb.x, pb.y, pb.z])
            n = self._normal(b, sup[3], sup[4], sup[5], pb)
            if n is None:
                n = self._normal(a, sup[0], sup[1], sup[2], pa)
                n = -n if n is not None else None
            if n is None:
                d = pa - pb
                if np.linalg.norm(d) <= 1e-12:
                    d = np.array(a.CenterOfMass) - np.array(b.CenterOfMass)
                n = d / max(np.linalg.norm(d), 1e-300)
            out.append(Contact(i, j, 0.5 * (pa + pb), n, "curved"))
        return out

    @staticmethod
    def _normal(shape, kind: str, index: int, param, point) -> np.ndarray | None:
        """Outward normal of ``shape``'s face at a closest point, or None."""
        if str(kind) != "Face":
            return None
        try:
            face = shape.Faces[int(index)]
            u, v = param
            n = face.normalAt(u, v)
        except Exception:  # noqa: BLE001
            return None
        vec = np.array([n.x, n.y, n.z], dtype=float)
        norm = np.linalg.norm(vec)
        return vec / norm if norm > 0 else None
