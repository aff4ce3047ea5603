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


def check_solid(rec: SolidRecord, full: bool = True) -> None:
    """Refuse a solid that is not closed, not valid, inside out or of about zero volume.

    Parameters
    ----------
    rec : SolidRecord
    full : bool
        Also run OpenCASCADE's full check (``isValid``, a few milliseconds
        per solid); closedness and volume are always checked.

    Raises
    ------
    InputError
        Naming the part and what is wrong.
    """
    solid = rec.solid
    valid = True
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


#: Distinct solids given OpenCASCADE's full check per document; beyond it
#: (large models) only closedness and volume are checked, which catch open
#: shells and self-intersections whose volume cancels.
MAX_FULL_CHECKS = 1000


def check_records(records: list[SolidRecord]) -> None:
    """:func:`check_states`, then :func:`check_solid` on every record.

    Copies of one object (link arrays, links to one part) are checked
    once; the full check runs on the first :data:`MAX_FULL_CHECKS`
    distinct solids in document order.
    """
    check_states(records)
    done: set = set()
    for rec in records:
        key = (id(rec.owner) if rec.owner is not None else id(rec), len(rec.solid.Faces),
               round(abs(float(signed_volume(rec))), 6))
        if key in done:
            continue
        done.add(key)
        check_solid(rec, full=len(done) <= MAX_FULL_CHECKS)


__all__ = ["check_records", "check_solid", "check_states"]
