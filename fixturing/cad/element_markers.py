"""Line and plane fixture elements as marker shapes in the model.

Each element of a fixture (:class:`fixturing.core.elements.FixtureElement`)
becomes a plain ``Part::Feature`` in the result group, shaped like the
element and lying outside the part against its contact points:

* locator bar: a knife-edged bar whose edge lies on the contact line;
* V-block: a block with a 90-degree groove whose flanks touch the cylinder
  along the two contact lines;
* support plate: the candidate region as a plate against the face;
* three coplanar pins: three pins like the fixels'.

The features carry no Python proxy (nothing to restore in a saved file).
``PartName`` with ``PinLength`` marks them as results, like the pins, so
that the document reader skips them; ``Face``, ``Kind``, ``Form``,
``Force``, ``Points`` and ``Normals`` describe the element (``closure``
reads them back).
"""

from __future__ import annotations

import numpy as np

import FreeCAD as App
import Part

from .objects import pin_shape, set_value


def _v(p) -> App.Vector:
    return App.Vector(float(p[0]), float(p[1]), float(p[2]))


def _unit(v: np.ndarray) -> np.ndarray:
    n = float(np.linalg.norm(v))
    return v / n if n > 0 else v


def bar_shape(a: np.ndarray, b: np.ndarray, normal: np.ndarray, depth: float, width: float) -> Part.Shape:
    """A bar whose knife edge lies on segment ``a``-``b``; ``normal`` points into the part."""
    n = _unit(np.asarray(normal, float))
    u = _unit(b - a)
    w = _unit(np.cross(n, u))
    tri = [a, a - n * depth + w * width, a - n * depth - w * width, a]
    face = Part.Face(Part.makePolygon([_v(p) for p in tri]))
    return face.extrude(_v(b - a))


def vblock_shape(points: np.ndarray, normals: np.ndarray, axis: np.ndarray, depth: float) -> Part.Shape:
    """A V-block touching the cylinder at its four contact points (two lines)."""
    a = _unit(np.asarray(axis, float))
    # Contact lines: points 0-1 on the first, 2-3 on the second (see core.elements).
    p1, p2 = points[0], points[2]
    t = (points[1] - points[0]) @ a
    r1, r2 = -normals[0], -normals[2]  # outward radial directions at the contact lines
    u = _unit(r1 + r2)  # the block's bisector, away from the axis
    radius_guess = float(np.linalg.norm(p1 - p2)) / np.sqrt(2.0)
    centre = p1 - r1 * radius_guess
    apex = centre + u * radius_guess * np.sqrt(2.0)
    e1 = apex + 1.3 * (p1 - apex)
    e2 = apex + 1.3 * (p2 - apex)
    bottom = radius_guess * np.sqrt(2.0) + max(depth, 0.5 * radius_guess)

    def at_depth(p):
        return p + u * (bottom - (p - centre) @ u)

    ring = [e1, apex, e2, at_depth(e2), at_depth(e1), e1]
    face = Part.Face(Part.makePolygon([_v(p) for p in ring]))
    return face.extrude(_v(a * t))


def plate_shape(points: np.ndarray, normal: np.ndarray, thickness: float) -> Part.Shape:
    """A plate with outline ``points`` (a convex polygon on the face), outside the part."""
    n = _unit(np.asarray(normal, float))
    ring = [_v(p) for p in points] + [_v(points[0])]
    face = Part.Face(Part.makePolygon(ring))
    return face.extrude(_v(-n * thickness))


def element_shape(e, pin_length: float, pin_radius: float) -> Part.Shape:
    """The marker shape of one element (sizes in mm from the fixel pins)."""
    if e.form == "bar":
        return bar_shape(e.points[0], e.points[1], e.normals[0], 0.6 * pin_length, 1.5 * pin_radius)
    if e.form == "v-block" and e.axis is not None:
        return vblock_shape(e.points, e.normals, e.axis, 0.5 * pin_length)
    if e.form == "plate":
        return plate_shape(e.points, e.normals[0], 0.2 * pin_length)
    pins = [pin_shape(_v(p), _v(n), pin_length, pin_radius) for p, n in zip(e.points, e.normals)]
    return Part.makeCompound(pins)


def add_element_markers(doc, run, pin_length: float, pin_radius: float) -> list:
    """One marker feature per line or plane element of ``run``'s fixture.

    Parameters
    ----------
    doc : App.Document
    run : fixturing.api.Run
    pin_length, pin_radius : float
        The fixel pins' sizes (mm); the markers are scaled from them.

    Returns
    -------
    list of App.DocumentObject
        The new features (for the result group).
    """
    syn = run.synthesis
    out = []
    for k, e in enumerate(getattr(syn, "elements", None) or [], 1):
        part = run.analysis.assembly.parts[e.part]
        ob = doc.addObject("Part::Feature", f"Element{k:03d}")
        for prop, kind, doc_text in (
            ("PartName", "App::PropertyString", "Part the element holds"),
            ("Face", "App::PropertyString", "Face of the part it touches"),
            ("Kind", "App::PropertyString", "line or plane element"),
            ("Form", "App::PropertyString", "bar, v-block, plate or pins"),
            ("Force", "App::PropertyForce", "Total force in the gravity load case"),
            ("Points", "App::PropertyVectorList", "Contact points (mm)"),
            ("Normals", "App::PropertyVectorList", "Force directions into the part"),
            ("PinLength", "App::PropertyLength", "Fixel pin length the marker is drawn from"),
        ):
            ob.addProperty(kind, prop, "Element", doc_text)
        set_value(ob, "PinLength", pin_length)
        ob.PartName = part.name
        ob.Face = e.face
        ob.Kind = e.kind
        ob.Form = e.form
        set_value(ob, "Force", e.force)
        ob.Points = [_v(p) for p in e.points]
        ob.Normals = [_v(n) for n in e.normals]
        ob.Label = f"Element{k:03d} {e.kind} ({e.form}) {part.label}.{e.face}"
        ob.Shape = element_shape(e, pin_length, pin_radius)
        out.append(ob)
    return out


__all__ = ["add_element_markers", "bar_shape", "element_shape", "plate_shape", "vblock_shape"]
