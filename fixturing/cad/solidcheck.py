"""Refusing solids that would give answers about another model.

A failed recompute leaves an object with its previous (stale) shape; an
open shell or a self-intersecting solid has a wrong volume, so a wrong mass
and centre of mass; a solid with inverted faces (wholly reversed, inside
out) has a negative volume, so its outward sides are guesses.  Each is an
error naming the object, with FreeCAD's "Check geometry" (Part workbench)
suggested.
"""

from __future__ import annotations

from typing import Any, Iterable

from fixturing.core.errors import InputError

from .marks import volume as signed_volume
from .tree import SolidRecord, display_name

_HINT = "run Part > Check geometry on it"
#: Smallest volume accepted as a fraction of the solid's bounding box volume
#: (a self-intersecting solid's signed parts cancel to about zero).
_MIN_FILL = 1e-9


def _who(rec: SolidRecord) -> str:
    if rec.label and rec.label != rec.name:
        return f"{rec.label} ({rec.name})"
    return rec.name


def _failed_state(obj: Any) -> list[str]:
    try:
        state = list(getattr(obj, "State", []) or [])
    except Exception:  # noqa: BLE001
        return []
    return [s for s in state if s in ("Invalid", "Error")]


def check_states(records: Iterable[SolidRecord]) -> None:
    """Refuse parts whose object (or a container or link above it) failed to recompute.

    Raises
    ------
    InputError
        Naming the object: its shape is the one from before the failure.
    """
    seen: set[int] = set()
    for rec in records:
        for obj in (*rec.chain, rec.owner):
            if obj is None or id(obj) in seen:
                continue
            seen.add(id(obj))
            bad = _failed_state(obj)
            if bad:
                raise InputError(f"{display_name(obj)}: FreeCAD marks it {'/'.join(bad)} (its last "
                                 f"recompute failed, so its shape is stale); fix and recompute it")


def check_solid(rec: SolidRecord, full: bool = True) -> str | None:
    """Refuse a solid that is not closed, not valid, inside out or of about zero volume.

    Parameters
    ----------
    rec : SolidRecord
    full : bool
        Also run OpenCASCADE's full check (``isValid``, a few milliseconds
        per ordinary solid) when the solid has at most
        :data:`MAX_FULL_EDGES` edges; closedness and volume are always
        checked.

    Returns
    -------
    str or None
        A note when the full check was skipped for the solid's size.

    Raises
    ------
    InputError
        Naming the part and what is wrong.
    """
    solid = rec.solid
    valid = True
    note = None
    edges = len(solid.Edges) if full else 0
    if edges > MAX_FULL_EDGES:
        full = False
        note = (f"{_who(rec)}: OpenCASCADE's full geometry check skipped ({edges} edges, more than "
                f"{MAX_FULL_EDGES}: it would take minutes); closedness and volume were checked")
    if full:
        try:
            valid = bool(solid.isValid())
        except Exception:  # noqa: BLE001
            valid = False
    try:
        closed = all(bool(sh.isClosed()) for sh in solid.Shells) and bool(solid.Shells)
    except Exception:  # noqa: BLE001
        closed = False
    if not closed:
        raise InputError(f"{_who(rec)}: its solid is not closed (an open shell, faces missing); {_HINT}")
    if not valid:
        raise InputError(f"{_who(rec)}: its solid is not valid geometry (self-intersecting or "
                         f"damaged faces); {_HINT}")
    signed = float(signed_volume(rec))
    volume = abs(signed)
    box = solid.BoundBox
    box_volume = max(box.XLength, 0.0) * max(box.YLength, 0.0) * max(box.ZLength, 0.0)
    if signed < 0 and volume > _MIN_FILL * box_volume:
        raise InputError(f"{_who(rec)}: its solid is inside out (volume {signed:.4g} mm^3 is "
                         f"negative: every face points into the material); {_HINT}, then "
                         f"rebuild it or reverse its shape")
    if not volume > _MIN_FILL * box_volume or not volume > 0:
        raise InputError(f"{_who(rec)}: its volume {volume:.3g} mm^3 is about zero for its size "
                         f"(self-intersecting or inside-out faces?); {_HINT}")
    return note


#: Distinct solids given OpenCASCADE's full check per document; beyond it
#: (large models) only closedness and volume are checked, which catch open
#: shells and self-intersections whose volume cancels.
MAX_FULL_CHECKS = 1000

#: Largest solid (in edges) given OpenCASCADE's full check: its time grows
#: faster than the edge count (measured on FreeCAD 0.20: 1.3 s for a
#: 200-sided prism of 600 edges, 10 s for 1000 sides, 26 s for 2000).
MAX_FULL_EDGES = 4000


def check_records(records: list[SolidRecord]) -> list[str]:
    """:func:`check_states`, then :func:`check_solid` on every record.

    Copies of one object (link arrays, links to one part) are checked
    once; the full check runs on the first :data:`MAX_FULL_CHECKS`
    distinct solids in document order.

    Returns
    -------
    list of str
        Notes on solids whose full check was skipped for their size.
    """
    check_states(records)
    notes: list[str] = []
    done: set = set()
    for rec in records:
        key = (id(rec.owner) if rec.owner is not None else id(rec), len(rec.solid.Faces),
               round(abs(float(signed_volume(rec))), 6))
        if key in done:
            continue
        done.add(key)
        note = check_solid(rec, full=len(done) <= MAX_FULL_CHECKS)
        if note:
            notes.append(note)
    return notes


__all__ = ["check_records", "check_solid", "check_states", "MAX_FULL_CHECKS", "MAX_FULL_EDGES"]
