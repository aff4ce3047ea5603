"""Building the core model from the solids and their marks.

Each solid of :mod:`fixturing.cad.tree` becomes a FreeCAD-free
:class:`fixturing.core.model.Part` (face data by :mod:`fixturing.cad.facedata`)
with the fixed flag and mass of :mod:`fixturing.cad.marks`.
"""

from __future__ import annotations

import math
from typing import Any, Sequence

import numpy as np

from fixturing.core.errors import InputError
from fixturing.core.model import Assembly, Part as CorePart

from fixturing.core.friction import coefficient

from .facedata import solid_to_part
from .marks import Marks, volume
from .tree import SolidRecord


def model_size(solids: Sequence[Any]) -> float:
    """Bounding-box diagonal (mm) of a set of solids.

    Parameters
    ----------
    solids : sequence of Part.Solid

    Returns
    -------
    float
        0 when there are no solids or a bound is not finite.
    """
    lo = np.full(3, np.inf)
    hi = np.full(3, -np.inf)
    for s in solids:
        bb = s.BoundBox
        lo = np.minimum(lo, (bb.XMin, bb.YMin, bb.ZMin))
        hi = np.maximum(hi, (bb.XMax, bb.YMax, bb.ZMax))
    if not np.all(np.isfinite(lo)) or not np.all(np.isfinite(hi)):
        return 0.0
    return float(np.linalg.norm(hi - lo))


def default_deflection(solids: Sequence[Any], deflection: float | None) -> float:
    """Validated deflection, or 1e-3 of the model size (at least 1e-3 mm).

    Parameters
    ----------
    solids : sequence of Part.Solid
    deflection : float or None
        mm; None for the size-relative default.

    Returns
    -------
    float

    Raises
    ------
    InputError
        If ``deflection`` is given and is not a positive finite length.
    """
    if deflection is not None:
        d = float(deflection)
        if not (math.isfinite(d) and d > 0):
            raise InputError(f"deflection must be a positive length in mm, got {deflection!r}")
        return d
    return max(1e-3 * model_size(solids), 1e-3)


def build_assembly(records: list[SolidRecord], marks: Marks, gravity: Sequence[float],
                   deflection: float | None) -> Assembly:
    """Convert records into core parts and wrap them in an Assembly.

    Parameters
    ----------
    records : list of SolidRecord
    marks : Marks
        Fixed flags and masses, in record order.
    gravity : (3,) sequence of float
        m/s^2.
    deflection : float or None
        Chordal deflection (mm) for curved edges (see :func:`default_deflection`).

    Returns
    -------
    Assembly
        One part per record, in record order.
    """
    d = default_deflection([r.solid for r in records], deflection)
    parts: list[CorePart] = []
    mus = marks.friction if marks.friction else [None] * len(records)
    why = marks.fixed_by if len(marks.fixed_by) == len(records) else [""] * len(records)
    for r, f, m, mu, by in zip(records, marks.fixed, marks.masses, mus, why):
        part = solid_to_part(
            r.solid,
            name=r.name,
            label=r.label,
            fixed=f,
            mass=m,
            object_name=r.obj.Name if r.obj is not None else r.name.split("#")[0],
            subpath=r.subpath,
            deflection=d,
            volume=volume(r),
        )
        if mu is not None:
            part.friction = coefficient(mu, f"Friction of {part.display}")
        part.fixed_by = by if f else ""
        parts.append(part)
    return Assembly(parts=parts, gravity=np.asarray(gravity, dtype=float))


__all__ = ["build_assembly", "default_deflection", "model_size"]
