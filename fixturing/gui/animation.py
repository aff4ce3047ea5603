# SPDX-License-Identifier: LGPL-2.1-or-later
"""A short animation of the fall-down motion, without touching the document.

For every fall-down arrow of the result, a translucent copy of the falling
part is added to the 3-D view's scene graph (Coin nodes only) and moved a
little along its motion -- the twist found by the stability analysis,
turning about the part's centre of mass -- and back, a few times.  Then the
copies are removed.  The document's data (placements, shapes) never change.
"""

from __future__ import annotations

import math

import FreeCAD as App
import FreeCADGui as Gui
from PySide import QtCore

from . import viewproviders

#: Largest displacement of a point of a part, as a fraction of its size.
AMPLITUDE = 0.18
PERIOD_S = 1.4
CYCLES = 3
FRAME_MS = 33

_playing: dict = {}


def _coin():
    try:
        from pivy import coin
    except ImportError:
        return None
    return coin


def _view(doc):
    gdoc = Gui.getDocument(doc.Name)
    if gdoc is None:
        return None
    try:
        views = gdoc.mdiViewsOfType("Gui::View3DInventor")
    except Exception:  # noqa: BLE001
        views = []
    if views:
        return views[0]
    return getattr(gdoc, "ActiveView", None)


def _global_shape(obj):
    import Part

    shape = Part.getShape(obj)
    if shape.isNull():
        return shape
    try:
        local = obj.Placement
        glob = obj.getGlobalPlacement()
        if not glob.isSame(local, 1e-9):
            shape = shape.copy()
            shape.transformShape((glob.multiply(local.inverse())).toMatrix())
    except Exception:  # noqa: BLE001 - objects without placement stay as they are
        pass
    return shape


class _Ghost:
    """A translucent copy of one falling part, moved by an SoTransform."""

    def __init__(self, coin, arrow):
        obj = arrow.Part
        shape = _global_shape(obj)
        if shape.isNull() or not shape.Faces:
            raise ValueError("nothing to draw")
        size = max(shape.BoundBox.DiagonalLength, 1e-6)
        points, triangles = shape.tessellate(max(size * 0.002, 1e-3))
        self.com = App.Vector(arrow.Start)
        v = App.Vector(arrow.Velocity)
        w = App.Vector(arrow.AngularVelocity)
        reach = v.Length + w.Length * size * 0.5
        self.scale = AMPLITUDE * size / reach if reach > 1e-12 else 0.0
        self.v, self.w = v, w
        self.root = coin.SoSeparator()
        self.root.setName("FixturingFallGhost")
        hints = coin.SoShapeHints()
        hints.vertexOrdering = coin.SoShapeHints.COUNTERCLOCKWISE
        material = coin.SoMaterial()
        material.diffuseColor.setValue(0.95, 0.35, 0.1)
        material.transparency.setValue(0.45)
        self.transform = coin.SoTransform()
        self.transform.center.setValue(self.com.x, self.com.y, self.com.z)
        coords = coin.SoCoordinate3()
        coords.point.setValues(0, len(points), [(p.x, p.y, p.z) for p in points])
        faces = coin.SoIndexedFaceSet()
        index = []
        for a, b, c in triangles:
            index.extend((a, b, c, -1))
        faces.coordIndex.setValues(0, len(index), index)
        for node in (hints, material, self.transform, coords, faces):
            self.root.addChild(node)
        self._coin = coin

    def pose(self, amount: float) -> None:
        s = self.scale * amount
        t = self.v * s
        self.transform.translation.setValue(t.x, t.y, t.z)
        angle = self.w.Length * s
        if angle > 1e-12:
            axis = App.Vector(self.w)
            axis.normalize()
            self.transform.rotation.setValue(self._coin.SbVec3f(axis.x, axis.y, axis.z), angle)
        else:
            self.transform.rotation.setValue(0, 0, 0, 1)


class FallAnimation:
    """Plays the fall-down motion of a document's result once."""

    def __init__(self, doc, arrows, cycles: int = CYCLES):
        self.doc_name = doc.Name
        self.cycles = cycles
        self.frame = 0
        self.frames = max(1, int(cycles * PERIOD_S * 1000 / FRAME_MS))
        self.ghosts: list[_Ghost] = []
        self.graph = None
        coin = _coin()
        view = _view(doc)
        if coin is None or view is None:
            return
        self.graph = view.getSceneGraph()
        for arrow in arrows:
            if getattr(arrow, "Part", None) is None:
                continue
            try:
                ghost = _Ghost(coin, arrow)
            except Exception:  # noqa: BLE001 - a part that cannot be drawn is skipped
                continue
            self.ghosts.append(ghost)
            self.graph.addChild(ghost.root)
        self.timer = QtCore.QTimer()
        self.timer.setInterval(FRAME_MS)
        self.timer.timeout.connect(self.step)

    @property
    def active(self) -> bool:
        return bool(self.ghosts) and self.timer.isActive()

    def start(self) -> bool:
        if not self.ghosts:
            return False
        self.timer.start()
        return True

    def step(self) -> None:
        self.frame += 1
        if self.frame >= self.frames:
            self.stop()
            return
        phase = (self.frame * FRAME_MS / 1000.0) / PERIOD_S
        amount = 0.5 * (1.0 - math.cos(2.0 * math.pi * phase))
        for ghost in self.ghosts:
            ghost.pose(amount)

    def stop(self) -> None:
        if getattr(self, "timer", None) is not None:
            self.timer.stop()
        if self.graph is not None:
            for ghost in self.ghosts:
                try:
                    self.graph.removeChild(ghost.root)
                except Exception:  # noqa: BLE001 - the view may be gone
                    pass
        self.ghosts = []
        if _playing.get(self.doc_name) is self:
            del _playing[self.doc_name]


def arrows(doc) -> list:
    """Fall-down arrows of the document's results."""
    from ..cad import results

    out = []
    for grp in results.find_results(doc):
        out.extend(viewproviders.arrows_of(grp))
    return out


def play(doc, cycles: int = CYCLES):
    """Start the animation of ``doc``'s fall-down motion; None if there is none."""
    stop(doc)
    found = arrows(doc)
    if not found:
        return None
    anim = FallAnimation(doc, found, cycles=cycles)
    if not anim.start():
        return None
    _playing[doc.Name] = anim
    return anim


def stop(doc=None) -> None:
    """Stop the animation of ``doc`` (of every document without one)."""
    names = [doc.Name] if doc is not None else list(_playing)
    for name in names:
        anim = _playing.get(name)
        if anim is not None:
            anim.stop()


def playing(doc) -> bool:
    anim = _playing.get(doc.Name)
    return anim is not None and anim.active
