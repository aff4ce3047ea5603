# SPDX-License-Identifier: LGPL-2.1-or-later
"""The current selection, as the workbench's actions want it."""

from __future__ import annotations

import FreeCADGui as Gui


def _ours(obj) -> bool:
    """True for objects made by the workbench (results, settings)."""
    module = str(getattr(type(getattr(obj, "Proxy", None)), "__module__", "") or "")
    return module == "fixturing" or module.startswith("fixturing.")


def selected_objects(doc) -> list:
    """Selected document objects of ``doc`` (not the workbench's own)."""
    if doc is None:
        return []
    out = []
    for obj in Gui.Selection.getSelection(doc.Name):
        if obj.Document is doc or obj.Document.Name == doc.Name:
            if not _ours(obj) and all(o.Name != obj.Name for o in out):
                out.append(obj)
    return out


def _leaf(obj, sub: str):
    """(object owning the element, element name) for a selection sub-name."""
    if "." not in sub:
        return obj, sub
    path, element = sub.rsplit(".", 1)
    try:
        leaf = obj.getSubObject(path + ".", 1)
    except Exception:  # noqa: BLE001
        leaf = None
    return (leaf if leaf is not None else obj), element


def selected_faces(doc) -> list[str]:
    """Selected faces of ``doc`` as ``Object.FaceN`` strings."""
    return [entry for entry, _point in picked_faces(doc)]


def picked_faces(doc) -> list[tuple[str, tuple | None]]:
    """Selected faces of ``doc``: (``Object.FaceN``, picked point in mm or None)."""
    if doc is None:
        return []
    out: list[tuple[str, tuple | None]] = []
    try:  # unresolved: the top-level object and the full sub-name through links
        picks = Gui.Selection.getSelectionEx(doc.Name, 0)
    except TypeError:
        picks = Gui.Selection.getSelectionEx(doc.Name)
    for sel in picks:
        points = list(getattr(sel, "PickedPoints", []) or [])
        for k, sub in enumerate(sel.SubElementNames):
            obj, element = _leaf(sel.Object, sub)
            if not element.startswith("Face") or _ours(obj):
                continue
            # Through links and containers the leaf's Name is not the part (three
            # Assembly4 links all show a "Body"): keep the selection path, which
            # names the part uniquely (fixturing.core.names matches it).
            path = sub.rsplit(".", 1)[0] if "." in sub else ""
            entry = f"{sel.Object.Name}.{path}.{element}" if path else f"{obj.Name}.{element}"
            if all(entry != e for e, _p in out):
                p = points[k] if k < len(points) and len(points) == len(sel.SubElementNames) else None
                out.append((entry, None if p is None else (float(p.x), float(p.y), float(p.z))))
    return out


def select_objects(doc, names) -> None:
    """Make ``names`` the selection (in the tree and the 3-D view)."""
    Gui.Selection.clearSelection()
    for name in names:
        if doc.getObject(name) is not None:
            Gui.Selection.addSelection(doc.Name, name)
