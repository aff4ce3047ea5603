"""Process loads stored in the document: the ``Loads`` group of load objects.

A load object (``Part::FeaturePython`` with :class:`LoadProxy`) is a force
of a given magnitude and direction, and optionally a moment, applied at a
point on a face of one part: a clamping or machining force.  ``fixture
--mode loads`` holds gravity plus each load (as ``--load``), and the
quality metrics of fixture and closure runs give the expected force for
them.  Each object draws itself as an arrow whose tip touches the point.

Saved ``.FCStd`` files store the import path of :class:`LoadProxy`
(``fixturing.cad.loadobjects``): never move or rename it.
"""

from __future__ import annotations

import math
import os
from typing import Any, Sequence

import FreeCAD as App

from ..core.errors import InputError
from .objects import _Proxy, add_properties, arrow_shape, quantity, value_in

#: ``Role`` of the group that holds the loads.
LOADS_ROLE = "FixturingLoads"
#: ``LoadRole`` of a load object (recognised without its Python class).
LOAD_ROLE = "FixturingLoad"


class LoadProxy(_Proxy):
    """One process load: a force (and moment) on a face of a part."""

    TYPE = "Fixturing::Load"

    def __init__(self, obj):
        super().__init__(obj)
        add_properties(obj, "Load", (
            ("App::PropertyString", "LoadRole", "Marks a process load of the workbench"),
            ("App::PropertyLink", "Part", "The object the load acts on"),
            ("App::PropertyString", "PartName", "The part (object name, or selection path through links)"),
            ("App::PropertyString", "Face", "Face the load is applied to (FaceN)"),
            ("App::PropertyVector", "Point", "Point of application (mm)"),
            ("App::PropertyVector", "Direction", "Direction of the force"),
            ("App::PropertyForce", "Magnitude", "Magnitude of the force"),
            ("App::PropertyVector", "Moment", "Moment about the point (N mm)"),
            ("App::PropertyLength", "ArrowLength", "Drawn arrow length")))
        obj.LoadRole = LOAD_ROLE
        obj.setEditorMode("LoadRole", 2)

    def execute(self, obj):
        """An arrow along the force whose tip touches the point."""
        d = App.Vector(obj.Direction)
        length = max(value_in(obj, "ArrowLength", "mm"), 1e-6)
        if d.Length == 0:
            d = App.Vector(0, 0, -1)
        d.normalize()
        start = App.Vector(obj.Point) - d * length
        obj.Shape = arrow_shape(start, d * length, 0.05 * length)


def find_group(doc, create: bool = False):
    """The document's ``Loads`` group (None when it has none and ``create`` is false)."""
    for obj in doc.Objects:
        if getattr(obj, "Role", "") == LOADS_ROLE:
            return obj
    if not create:
        return None
    grp = doc.addObject("App::DocumentObjectGroup", "Loads")
    grp.addProperty("App::PropertyString", "Role", "Fixturing", "Marks the workbench's process loads")
    grp.Role = LOADS_ROLE
    grp.setEditorMode("Role", 2)
    return grp


def load_objects(doc) -> list:
    """The load objects of ``doc`` (in its ``Loads`` group, or anywhere), in document order."""
    return [o for o in doc.Objects if getattr(o, "LoadRole", "") == LOAD_ROLE]


def _size(shape) -> float:
    try:
        return float(shape.BoundBox.DiagonalLength)
    except Exception:  # noqa: BLE001
        return 100.0


def face_of(doc, entry: str):
    """(owner object, part key, face name, face shape in global placement) of ``Object.[path.]FaceN``.

    Raises
    ------
    InputError
        The object or the face does not exist.
    """
    entry = str(entry).strip()
    if "." not in entry:
        raise InputError(f"load face {entry!r}: give Object.FaceN (a face picked in the 3-D view)")
    head, rest = entry.split(".", 1)
    obj = doc.getObject(head)
    if obj is None:
        matches = doc.getObjectsByLabel(head)
        obj = matches[0] if len(matches) == 1 else None
    if obj is None:
        raise InputError(f"load face {entry!r}: document {doc.Label!r} has no object {head!r}")
    path, face = (rest.rsplit(".", 1) if "." in rest else ("", rest))
    if not face.startswith("Face"):
        raise InputError(f"load face {entry!r}: {face!r} is not a face (FaceN)")
    try:
        shape = obj.getSubObject(rest)
        # FreeCAD 1.0 returns a null shape for a face that does not exist,
        # whose ShapeType raises instead of reading "".
        kind = "" if shape is None or shape.isNull() else shape.ShapeType
    except Exception:  # noqa: BLE001 - reported below
        shape, kind = None, ""
    if kind != "Face":
        raise InputError(f"load face {entry!r}: {obj.Label} has no face {rest!r}")
    key = f"{obj.Name}.{path}" if path else obj.Name
    return obj, key, face, shape


def off_face(face, point) -> float:
    """Distance (mm) of ``point`` from the face."""
    import Part

    return float(face.distToShape(Part.Vertex(App.Vector(point)))[0])


def on_face_tolerance(face) -> float:
    """How far (mm) a picked point may lie from its face (tessellation of the view)."""
    return max(1e-3 * _size(face), 1e-6)


def inward_normal(face, point) -> App.Vector:
    """The face's normal at ``point``, pointing into the solid (against the outward normal)."""
    try:
        u, v = face.Surface.parameter(App.Vector(point))
        n = face.normalAt(u, v)
    except Exception:  # noqa: BLE001 - curved faces without a parameter: the centre's normal
        n = face.normalAt(*face.Surface.parameter(face.CenterOfMass))
    n = App.Vector(n)  # normalAt follows the face's orientation: outward on a solid
    n.normalize()
    return -n


def add_load(doc, face: str, magnitude: float, direction: Sequence[float] | None = None, *,
             point: Sequence[float] | None = None, moment: Sequence[float] = (0.0, 0.0, 0.0),
             label: str = ""):
    """Add a load object to the document's ``Loads`` group (made when missing).

    Parameters
    ----------
    doc : App.Document
    face : str
        ``Object.FaceN`` or ``Link.Path.FaceN`` (as picked in the 3-D view).
    magnitude : float
        N, > 0.
    direction : (3,) floats, optional
        Direction of the force; default into the face (against its outward normal).
    point : (3,) floats, optional
        mm; default the face's centre of mass.
    moment : (3,) floats
        N mm, about the point.
    label : str

    Returns
    -------
    App.DocumentObject
    """
    obj, key, face_name, shape = face_of(doc, face)
    try:
        magnitude = float(magnitude)
    except (TypeError, ValueError):
        raise InputError(f"load on {face}: the magnitude must be a number, got {magnitude!r}") from None
    if not (math.isfinite(magnitude) and magnitude > 0):
        raise InputError(f"load on {face}: the magnitude must be a positive number of N, got {magnitude:g}")
    at = shape.CenterOfMass if point is None else App.Vector(*[float(c) for c in point])
    if point is not None:
        off = off_face(shape, at)
        if off > on_face_tolerance(shape):
            raise InputError(f"load on {face}: the point ({at.x:.4g}, {at.y:.4g}, {at.z:.4g}) is "
                             f"{off:.3g} mm off the face")
    if direction is None:
        d = inward_normal(shape, at)
    else:
        vals = [float(c) for c in direction]
        if len(vals) != 3 or not all(math.isfinite(c) for c in vals):
            raise InputError(f"load on {face}: the direction must be three finite numbers, got {direction!r}")
        d = App.Vector(*vals)
        if d.Length == 0:
            raise InputError(f"load on {face}: the direction is the zero vector")
        d.normalize()
    mvals = [float(c) for c in moment]
    if len(mvals) != 3 or not all(math.isfinite(c) for c in mvals):
        raise InputError(f"load on {face}: the moment must be three finite numbers (N mm), got {moment!r}")
    grp = find_group(doc, create=True)
    ob = doc.addObject("Part::FeaturePython", "Load")
    LoadProxy(ob)
    ob.Label = label or f"Load {magnitude:g} N on {obj.Label}.{face_name}"
    ob.Part = obj
    ob.PartName = key
    ob.Face = face_name
    ob.Point = at
    ob.Direction = d
    ob.Magnitude = quantity(magnitude, "N")
    ob.Moment = App.Vector(*mvals)
    ob.ArrowLength = quantity(0.25 * _size(obj.Shape if hasattr(obj, "Shape") else shape), "mm")
    grp.addObject(ob)
    ob.recompute()
    return ob


def loads_of(doc, assembly) -> list:
    """The document's load objects as :class:`fixturing.core.loads.Load` of ``assembly``'s parts.

    Raises
    ------
    InputError
        A load whose part is not in the analysis, or whose values are unusable.
    """
    from ..core.loads import Load
    from ..core.names import find_parts

    out = []
    for ob in load_objects(doc):
        key = str(getattr(ob, "PartName", "") or "")
        if not key and getattr(ob, "Part", None) is not None:
            key = ob.Part.Name
        try:
            (i,) = find_parts(assembly, key, option=f"load {ob.Label}:")
        except InputError as exc:
            raise InputError(f"{exc} (the part of load object {ob.Label!r})") from None
        d = App.Vector(ob.Direction)
        if d.Length == 0:
            raise InputError(f"load object {ob.Label!r}: its direction is the zero vector")
        d.normalize()
        f = value_in(ob, "Magnitude", "N")
        p, m = ob.Point, ob.Moment
        out.append(Load(part=assembly.parts[i].name, force=(f * d.x, f * d.y, f * d.z),
                        moment=(float(m.x), float(m.y), float(m.z)), at=(p.x, p.y, p.z),
                        name=str(ob.Label)))
    return out


def loads_from_source(source: Any, assembly) -> list:
    """Load objects of an open document or an ``.FCStd`` file (none for STEP files)."""
    if not isinstance(source, (str, os.PathLike)):
        return loads_of(source, assembly)
    path = os.fspath(source)
    if not path.lower().endswith(".fcstd"):
        return []
    from . import documents

    before = documents.open_documents()
    doc = documents.open_document(path)
    try:
        return loads_of(doc, assembly)
    finally:
        documents.close_opened_since(before)
