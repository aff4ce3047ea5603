# SPDX-License-Identifier: LGPL-2.1-or-later
"""Pins drawn in the 3-D view only (Coin nodes), never in the document.

The layouts list of the task panel shows each candidate layout's pins this
way: stepping through layouts changes nothing that could be saved or undone.
"""

from __future__ import annotations

import FreeCAD as App
import FreeCADGui as Gui

from ..cad.objects import pin_shape

#: Document name -> the Coin node shown in its view.
_shown: dict = {}

#: Colour of previewed pins (a layout candidate, not a result).
PREVIEW_COLOR = (0.80, 0.35, 0.85)


def _view(doc):
    gdoc = Gui.getDocument(doc.Name) if doc is not None else None
    view = getattr(gdoc, "ActiveView", None) if gdoc is not None else None
    return view if view is not None and hasattr(view, "getSceneGraph") else None


def show(doc, pins, length: float, radius: float, color=PREVIEW_COLOR) -> int:
    """Draw ``pins`` ((point, normal) pairs, mm) in the document's view; returns how many.

    The previous preview of the document is removed first.
    """
    from pivy import coin

    clear(doc)
    view = _view(doc)
    if view is None or not pins:
        return 0
    root = coin.SoSeparator()
    root.setName("FixturingLayoutPreview")
    depth = coin.SoDepthBuffer()
    depth.test.setValue(False)  # in front of the parts, like the fall arrows
    root.addChild(depth)
    material = coin.SoMaterial()
    material.diffuseColor.setValue(*color)
    root.addChild(material)
    hints = coin.SoShapeHints()
    hints.vertexOrdering.setValue(coin.SoShapeHints.COUNTERCLOCKWISE)
    hints.creaseAngle.setValue(0.6)
    root.addChild(hints)
    count = 0
    for point, normal in pins:
        shape = pin_shape(App.Vector(*map(float, point)), App.Vector(*map(float, normal)), length, radius)
        verts, tris = shape.tessellate(max(radius * 0.05, 1e-6))
        if not tris:
            continue
        sep = coin.SoSeparator()
        coords = coin.SoCoordinate3()
        coords.point.setValues(0, len(verts), [[v.x, v.y, v.z] for v in verts])
        faces = coin.SoIndexedFaceSet()
        index = []
        for a, b, c in tris:
            index.extend((int(a), int(b), int(c), -1))
        faces.coordIndex.setValues(0, len(index), index)
        sep.addChild(coords)
        sep.addChild(faces)
        root.addChild(sep)
        count += 1
    view.getSceneGraph().addChild(root)
    _shown[doc.Name] = (view, root)
    return count


def clear(doc) -> None:
    """Remove the preview of a document (or a document name), if any."""
    if doc is None:
        return
    entry = _shown.pop(doc if isinstance(doc, str) else getattr(doc, "Name", ""), None)
    if entry is None:
        return
    view, root = entry
    try:
        view.getSceneGraph().removeChild(root)
    except Exception:  # noqa: BLE001 - the view is gone
        pass


def shown(doc) -> bool:
    """True while a preview is drawn for ``doc``."""
    return doc is not None and doc.Name in _shown
