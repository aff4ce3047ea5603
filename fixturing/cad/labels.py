"""The names users see for parts: the label of the link or container that shows them.

Assembly4 (and any document that links one file's ``Body`` several times)
gives every solid the label of its leaf, so three parts all read ``Body``.
The user sees them in the tree as ``Wheel``, ``Support``, ``Triangle``: the
labels of the links (or containers) that hold them.  A part whose label is
shared by another part takes the innermost label along its path that tells
it apart: alone when that link or container shows only this part
(``Wheel``), else with the part's own label as the tree shows them
(``Bielle_1.M6x20-Screw``, a screw of a linked sub-assembly).  The unique
name (the path, e.g. ``Model.Wheel.Body``) stays available for messages and
options.
"""

from __future__ import annotations

from typing import Any


def _path_labels(rec: Any) -> list[str]:
    """Labels of the tree objects along a record's path, innermost first (the leaf excluded)."""
    return [label for label, _ in _path(rec)]


def _path(rec: Any) -> list[tuple[str, tuple]]:
    """``(label, key)`` of the tree objects along a record's path, innermost
    first (the leaf excluded); ``key`` (the path tokens down to the object)
    tells copies of one object apart."""
    out = []
    entries = list(getattr(rec, "entries", ()) or ())
    tokens = [t for t, _ in entries]
    for i, (_token, objs) in enumerate(entries[:-1]):
        obj = objs[0] if objs else None
        label = str(getattr(obj, "Label", "") or "") if obj is not None else ""
        if label:
            out.append((label, tuple(tokens[: i + 1])))
    return out[::-1]


def user_labels(records: list, parts: list) -> int:
    """Relabel parts whose label repeats with their link's or container's label.

    The innermost link or container label along each part's path is used
    when it tells the parts of the group apart; where several parts share
    that too (the balls of one linked bearing), the object's Name is added:
    ``bearing_1.Ball003``.

    Parameters
    ----------
    records : list of SolidRecord
        In the order of ``parts``.
    parts : list of fixturing.core.model.Part
        Changed in place (and the records' labels with them).

    Returns
    -------
    int
        How many parts were relabelled.
    """
    if len(records) != len(parts):
        return 0
    groups: dict[str, list[int]] = {}
    for k, p in enumerate(parts):
        groups.setdefault(p.label, []).append(k)
    taken = {p.label for p in parts if len(groups[p.label]) == 1}
    paths = [_path(r) for r in records]
    shown: dict[tuple, int] = {}  # how many parts each container (instance) shows
    for path in paths:
        for _, key in path:
            shown[key] = shown.get(key, 0) + 1
    changed = 0
    for label, members in groups.items():
        if len(members) < 2:
            continue
        inner = {}
        for k in members:
            cands = [c for c in paths[k] if c[0] != label]
            inner[k] = cands[0] if cands else ("", ())
        counts: dict[str, int] = {}
        for k in members:
            counts[inner[k][0]] = counts.get(inner[k][0], 0) + 1
        for k in members:
            part, rec = parts[k], records[k]
            path = [c for c, _ in paths[k] if c != label]
            if not path:
                continue
            options = []
            if counts[inner[k][0]] == 1:
                # the link's label alone where it shows only this part (Wheel for
                # Model.Wheel.Body); else link and part as in the tree
                # (Bielle_1.M6x20-Screw: a screw of a linked sub-assembly)
                options.append(path[0] if shown.get(inner[k][1], 0) <= 1 else f"{path[0]}.{label}")
            if len(path) > 1:
                options.append(f"{path[1]}.{path[0]}")  # Bielle_2.Cuve: the outer link tells copies apart
            options.append(f"{path[0]}.{part.object_name or part.name}")
            options.append(part.name)
            cand = next((c for c in options if c not in taken), None)
            if cand is None or cand == part.label:
                continue
            taken.add(cand)
            part.label = rec.label = cand
            changed += 1
    return changed
