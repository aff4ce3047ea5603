"""Read a FreeCAD document or a STEP file into a core :class:`Assembly`.

Traversal walks down from the document's top-level objects, so placements
of ``App::Part`` containers, FreeCAD 1.0 assemblies and ``App::Link``
objects compose the way FreeCAD displays them; the final global shape of
every leaf is taken from ``Part.getShape(root, subname)``, which is FreeCAD's
own answer for a selection path.

Rules (in order):

* Sketches, datums, origins and their axes/planes, joints, groups of joints
  and objects created by this workbench are never parts.
* ``App::Part`` (and derived containers such as ``Assembly::AssemblyObject``)
  and ``App::LinkGroup`` are walked into; plain groups are transparent.
* ``App::Link`` objects are followed to what they link; link arrays give
  one entry per element.  The visibility of a link's target is ignored (the
  link is what is shown); everything else that is hidden is skipped.
* Objects consumed by a visible boolean, compound, fillet, mirror, extrusion
  and the like (``Base``/``Tool``/``Shapes``/``Links``... of such an
  object) are skipped even when still visible, as happens in scripts.
* A shape with several solids yields one part per solid (``Name#1`` ...).
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, field
from typing import Any, Iterable, Iterator, Sequence

import numpy as np

from fixturing.core.errors import InputError
from fixturing.core.model import Assembly, Part as CorePart

from . import import_freecad

FreeCAD = import_freecad()
import Part  # type: ignore[import-not-found]  # noqa: E402  (FreeCAD's Part module)

from .facedata import solid_to_part  # noqa: E402

#: Density of steel in kg/m^3, the default for objects without Mass/Density.
DEFAULT_DENSITY = 7850.0

#: File extensions read with ``Part.read`` (lower case).
SHAPE_EXTENSIONS = (".step", ".stp", ".brep", ".brp")
#: File extensions opened as FreeCAD documents (lower case).
DOCUMENT_EXTENSIONS = (".fcstd",)

# Object types that consume their inputs (the inputs are helper geometry).
_CONSUMER_TYPES = frozenset(
    {
        "Part::Cut",
        "Part::Fuse",
        "Part::MultiFuse",
        "Part::Common",
        "Part::MultiCommon",
        "Part::Section",
        "Part::Compound",
        "Part::Mirroring",
        "Part::Offset",
        "Part::Offset2D",
        "Part::Thickness",
        "Part::Fillet",
        "Part::Chamfer",
        "Part::Extrusion",
        "Part::Revolution",
        "Part::Loft",
        "Part::Sweep",
        "Part::Refine",
        "Part::Reverse",
        "Part::RuledSurface",
        "PartDesign::Body",
    }
)
# Python feature modules whose objects consume their inputs.
_CONSUMER_MODULES = (
    "BOPTools",
    "CompoundTools",
    "JoinFeatures",
    "draftobjects.array",
    "draftobjects.patharray",
    "draftobjects.pointarray",
)
# Types that are never parts (derived types are matched too).
_SKIP_BASE_TYPES = (
    "Part::Part2DObject",
    "Part::Datum",
    "App::Origin",
    "App::OriginFeature",
    "App::DatumElement",
    "App::LocalCoordinateSystem",
    "Spreadsheet::Sheet",
)
_SKIP_TYPE_PREFIXES = ("Sketcher::", "TechDraw::", "Spreadsheet::", "Fem::", "Assembly::Joint")
_ASSEMBLY_HELPER_GROUPS = ("Assembly::JointGroup", "Assembly::ViewGroup", "Assembly::BomGroup", "Assembly::SimulationGroup")
_MAX_DEPTH = 64


@dataclass
class SolidRecord:
    """One solid of a document, with everything needed to map it back.

    Attributes
    ----------
    obj : App.DocumentObject
        The tree object the solid belongs to: the feature itself, or the
        ``App::Link`` / link element that shows it.
    solid : Part.Solid
        The solid in global coordinates.
    name : str
        Unique part name (object Name, ``#k`` per solid, ``Link#i`` per
        link-array element, path-qualified when a name would repeat).
    label : str
        User-visible label.
    subpath : str
        Selection path from the top-level object, e.g. ``"Assembly.Part.Box."``
        (``root`` is its first entry; the rest is the sub-name FreeCAD's
        selection and ``getSubObject`` expect).
    chain : tuple of App.DocumentObject
        Objects along ``subpath`` (containers, links, link elements, leaf).
    owner : App.DocumentObject
        The object whose shape the solid comes from (the link target for
        links, otherwise ``obj``).
    solid_index : int
        1-based index of the solid in ``owner``'s shape when it has several,
        else 0.
    entries : tuple of (str, tuple)
        The path as ``(token, objects)`` pairs: each sub-name token with the
        tree object it names and what that object shows through links.
    volume : float or None
        Signed volume of ``solid`` in mm^3 once computed (cache).
    """

    obj: Any
    solid: Any
    name: str
    label: str
    subpath: str
    chain: tuple = ()
    owner: Any = None
    solid_index: int = 0
    entries: tuple = ()
    volume: float | None = field(default=None, repr=False)

    @property
    def root(self) -> Any:
        """Top-level object of :attr:`subpath`."""
        return self.chain[0] if self.chain else self.obj

    @property
    def subname(self) -> str:
        """:attr:`subpath` without its first entry (relative to :attr:`root`)."""
        parts = self.subpath.split(".", 1)
        return parts[1] if len(parts) > 1 else ""


@dataclass
class _Entry:
    """One step of a selection path.

    ``token`` is the sub-name entry (an object Name, a link element Name or
    an element index); ``objs`` are the objects it stands for, the tree
    object first and then what it shows through links (the link target).
    """

    token: str
    objs: list


@dataclass
class _Leaf:
    """A shape-bearing object reached by the traversal (before splitting)."""

    path: list
    owner: Any
    tree_obj: Any
    element: int | None = None
    element_label: str = ""


@dataclass
class _Walk:
    """Mutable state of one traversal."""

    leaves: list = field(default_factory=list)
    problems: list = field(default_factory=list)
    problem_names: set = field(default_factory=set)
    show_hidden: bool = False
    hidden_skipped: int = 0


# --------------------------------------------------------------------------- helpers


def _type_id(obj: Any) -> str:
    """TypeId of a document object ("" if it has none)."""
    return str(getattr(obj, "TypeId", ""))


def _derived(obj: Any, type_name: str) -> bool:
    """True if ``obj`` is of type ``type_name`` or derived from it."""
    try:
        return bool(obj.isDerivedFrom(type_name))
    except Exception:  # noqa: BLE001 - unknown type names raise in some versions
        return False


def _proxy_module(obj: Any) -> str:
    """Module of a Python feature's proxy class ("" without a proxy)."""
    proxy = getattr(obj, "Proxy", None)
    if proxy is None or isinstance(proxy, (str, int, float)):
        return ""
    return str(getattr(type(proxy), "__module__", "") or "")


def _props(obj: Any) -> list[str]:
    """Property names of an object (empty on failure)."""
    try:
        return list(obj.PropertiesList)
    except Exception:  # noqa: BLE001
        return []


def _display(obj: Any) -> str:
    """Name for messages: ``Label (Name)`` or just ``Name``."""
    name = getattr(obj, "Name", "?")
    label = getattr(obj, "Label", name)
    return f"{label} ({name})" if label and label != name else str(name)


def _is_link(obj: Any) -> bool:
    """True for ``App::Link`` objects, link elements and Python links."""
    return _derived(obj, "App::Link") or _type_id(obj) in ("App::Link", "App::LinkElement", "App::LinkPython")


def _is_link_group(obj: Any) -> bool:
    """True for ``App::LinkGroup`` objects."""
    return _derived(obj, "App::LinkGroup")


def _is_container(obj: Any) -> bool:
    """App::Part and derived containers (FreeCAD 1.0 assemblies included)."""
    return _derived(obj, "App::Part")


def _is_plain_group(obj: Any) -> bool:
    """True for folders (``App::DocumentObjectGroup``) without placement."""
    return _derived(obj, "App::DocumentObjectGroup") and _type_id(obj) not in _ASSEMBLY_HELPER_GROUPS


def _never_a_part(obj: Any) -> bool:
    """True for helper objects: sketches, datums, origins, joints, our own results."""
    tid = _type_id(obj)
    if tid in _ASSEMBLY_HELPER_GROUPS or tid.startswith(_SKIP_TYPE_PREFIXES):
        return True
    if any(_derived(obj, t) for t in _SKIP_BASE_TYPES):
        return True
    props = _props(obj)
    if "ObjectToGround" in props or "JointType" in props:
        return True
    module = _proxy_module(obj)
    return module == "fixturing" or module.startswith("fixturing.")


def _is_mesh(obj: Any) -> bool:
    """True for mesh features."""
    return _derived(obj, "Mesh::Feature") or (hasattr(obj, "Mesh") and not hasattr(obj, "Shape"))


def _has_shape(obj: Any) -> bool:
    """True for objects with a ``Shape`` (Part features, bodies, Python features)."""
    return _derived(obj, "Part::Feature") or ("Shape" in _props(obj))


def _same(a: Any, b: Any) -> bool:
    """True if two wrappers stand for the same document object."""
    if a is b:
        return True
    if a is None or b is None:
        return False
    try:
        return a.Name == b.Name and a.Document.Name == b.Document.Name
    except Exception:  # noqa: BLE001
        return False


def _link_values(value: Any) -> Iterator[Any]:
    """Yield the document objects held by a link-type property value."""
    if value is None:
        return
    if hasattr(value, "TypeId") and hasattr(value, "Name"):
        yield value
        return
    if isinstance(value, (list, tuple)):
        for item in value:
            yield from _link_values(item)


def _references(consumer: Any, obj: Any) -> bool:
    """True if one of ``consumer``'s link properties holds ``obj``."""
    for prop in _props(consumer):
        try:
            ptype = consumer.getTypeIdOfProperty(prop)
        except Exception:  # noqa: BLE001
            continue
        if not ptype.startswith(("App::PropertyLink", "App::PropertyXLink")):
            continue
        try:
            value = getattr(consumer, prop)
        except Exception:  # noqa: BLE001
            continue
        if any(_same(v, obj) for v in _link_values(value)):
            return True
    return False


def _is_consumer(obj: Any) -> bool:
    """True for features whose inputs become helper geometry (booleans etc.)."""
    if _type_id(obj) in _CONSUMER_TYPES or _derived(obj, "Part::Boolean"):
        return True
    module = _proxy_module(obj)
    return bool(module) and module.startswith(_CONSUMER_MODULES)


def _consumed(obj: Any) -> bool:
    """True if a visible consuming feature uses ``obj`` as an input."""
    for parent in getattr(obj, "InList", ()):
        if _same(parent, obj) or not getattr(parent, "Visibility", True):
            continue
        if _is_consumer(parent) and _references(parent, obj):
            return True
    return False


def _visible_in(parent: Any | None, child: Any) -> bool:
    """Visibility of ``child`` as shown under ``parent`` (None: top level)."""
    if parent is not None and hasattr(parent, "isElementVisible"):
        try:
            vis = int(parent.isElementVisible(child.Name))
        except Exception:  # noqa: BLE001
            vis = -1
        if vis >= 0:
            return bool(vis)
    return bool(getattr(child, "Visibility", True))


def _children(container: Any) -> list[Any]:
    """Direct children of a container, looking through plain groups."""
    if _is_link_group(container):
        items = list(getattr(container, "ElementList", []) or [])
    else:
        items = list(getattr(container, "Group", []) or [])
    result: list[Any] = []
    seen: set[str] = set()
    stack = list(reversed(items))
    while stack:
        obj = stack.pop()
        if obj is None or obj.Name in seen:
            continue
        seen.add(obj.Name)
        if _is_plain_group(obj) and not _is_container(obj):
            stack.extend(reversed(list(getattr(obj, "Group", []) or [])))
            continue
        result.append(obj)
    return result


def _top_level(doc: Any) -> list[Any]:
    """Objects not owned by a container, body, link group or link array."""
    owned: set[str] = set()
    for obj in doc.Objects:
        if _is_link_group(obj):
            owned.update(o.Name for o in (getattr(obj, "ElementList", []) or []) if o is not None)
    result = []
    for obj in doc.Objects:
        if obj.Name in owned or _type_id(obj) == "App::LinkElement":
            continue
        parent = None
        if hasattr(obj, "getParentGeoFeatureGroup"):
            try:
                parent = obj.getParentGeoFeatureGroup()
            except Exception:  # noqa: BLE001
                parent = None
        if parent is not None:
            continue
        if _is_plain_group(obj) and not _is_container(obj):
            continue  # its members are top-level objects themselves
        result.append(obj)
    return result


def _placement_finite(obj: Any) -> bool:
    """True unless the object's Placement holds NaN or infinity."""
    placement = getattr(obj, "Placement", None)
    if placement is None:
        return True
    try:
        base = placement.Base
        values = [base.x, base.y, base.z, *placement.Rotation.Q]
    except Exception:  # noqa: BLE001
        return True
    return all(math.isfinite(v) for v in values)


def _check_placements(objs: Iterable[Any]) -> None:
    """Raise InputError naming the first object with a non-finite placement."""
    for obj in objs:
        if not _placement_finite(obj):
            raise InputError(f"{_display(obj)}: placement is not finite (NaN or infinity)")
        for p in getattr(obj, "PlacementList", None) or []:
            values = [p.Base.x, p.Base.y, p.Base.z, *p.Rotation.Q]
            if not all(math.isfinite(v) for v in values):
                raise InputError(f"{_display(obj)}: an element placement is not finite (NaN or infinity)")


# --------------------------------------------------------------------------- traversal


def _note_problem(walk: _Walk, obj: Any, what: str) -> None:
    """Remember that ``obj`` is not a solid (reported if nothing else is found)."""
    if obj.Name not in walk.problem_names:
        walk.problem_names.add(obj.Name)
        walk.problems.append(f"{_display(obj)} is {what}, not a solid")


def _flat(path: list) -> list:
    """All objects of a path, root first."""
    return [o for entry in path for o in entry.objs if o is not None]


def _visit(obj: Any, parent: Any | None, path: list, walk: _Walk) -> None:
    """Visit a tree object: a top-level object (``parent`` None) or a child.

    Parameters
    ----------
    obj : App.DocumentObject
    parent : App.DocumentObject or None
        The container or link that shows ``obj`` (for its visibility).
    path : list of _Entry
        Path to the parent.
    walk : _Walk
        Collected leaves and problems.
    """
    if len(path) > _MAX_DEPTH or any(_same(o, obj) for o in _flat(path)):
        return
    if _never_a_part(obj) or _consumed(obj):
        return
    if not walk.show_hidden and not _visible_in(parent, obj):
        walk.hidden_skipped += 1
        return
    entry = _Entry(obj.Name, [obj])
    _expand(obj, obj, [*path, entry], walk)


def _expand(target: Any, tree_obj: Any, path: list, walk: _Walk,
            element: int | None = None, element_label: str = "") -> None:
    """Collect what the last path entry shows, ``target`` being its object.

    Parameters
    ----------
    target : App.DocumentObject
        The object shown at the end of ``path`` (already in its entry).
    tree_obj : App.DocumentObject
        The tree object of that entry (the link when following a link).
    path : list of _Entry
        Path including the entry of ``target``.
    walk : _Walk
    element, element_label : int, str
        Link-array element index and label, when inside a link array.
    """
    if target is None or len(path) > _MAX_DEPTH:
        return
    if target is not tree_obj and _never_a_part(target):
        return
    if _is_link(target) and not _is_link_group(target):
        count = int(getattr(target, "ElementCount", 0) or 0)
        linked = _resolve(getattr(target, "LinkedObject", None))
        if linked is None or any(_same(o, linked) for o in _flat(path)):
            return
        if count <= 0:
            path[-1].objs.append(linked)
            _expand(linked, tree_obj, path, walk, element, element_label)
            return
        elements = list(getattr(target, "ElementList", []) or [])
        for i in range(count):
            elem = elements[i] if i < len(elements) else None
            key = elem.Name if elem is not None else str(i)
            try:
                vis = int(target.isElementVisible(key))
            except Exception:  # noqa: BLE001
                vis = -1
            if vis == 0:
                continue
            label = elem.Label if elem is not None else f"{tree_obj.Label}[{i}]"
            entry = _Entry(key, [elem, linked] if elem is not None else [linked])
            _expand(linked, elem if elem is not None else tree_obj, [*path, entry], walk, i, label)
        return
    if _is_container(target) or _is_link_group(target):
        for child in _children(target):
            _visit(child, tree_obj, path, walk)
        return
    if _is_mesh(target):
        _note_problem(walk, target, "a mesh")
        return
    if not _has_shape(target):
        return
    walk.leaves.append(_Leaf(path=path, owner=target, tree_obj=tree_obj,
                             element=element, element_label=element_label))


def _resolve(obj: Any) -> Any:
    """Follow plain links (not link arrays) to the object they show."""
    seen = 0
    if isinstance(obj, tuple):  # (object, sub-names) of a sub-element link
        obj = obj[0] if obj else None
    while obj is not None and _is_link(obj) and seen < _MAX_DEPTH:
        if int(getattr(obj, "ElementCount", 0) or 0) > 0:
            return obj
        nxt = getattr(obj, "LinkedObject", None)
        if isinstance(nxt, tuple):
            nxt = nxt[0] if nxt else None
        if nxt is None or _same(nxt, obj):
            return None
        obj = nxt
        seen += 1
    return obj


def _global_shape(leaf: _Leaf) -> Any:
    """Shape of a leaf in global coordinates, via FreeCAD's own sub-object logic."""
    root = leaf.path[0].objs[0]
    sub = "".join(f"{e.token}." for e in leaf.path[1:])
    try:
        return Part.getShape(root, sub) if sub else Part.getShape(root)
    except Exception as exc:  # noqa: BLE001
        raise InputError(f"{_display(leaf.owner)}: cannot get its shape ({exc})") from exc


def _describe_nonsolid(shape: Any) -> str:
    """Describe a shape without solids: a shell, a face, or nothing (wires, points)."""
    if getattr(shape, "Shells", None):
        return "a shell"
    if getattr(shape, "Faces", None):
        return "a face"
    return ""


def find_solids(doc: Any) -> list[SolidRecord]:
    """List every solid of a document in its global placement.

    Parameters
    ----------
    doc : App.Document
        The document (or its name).

    Returns
    -------
    list of SolidRecord
        One record per solid: top-level objects in document order, the
        contents of containers and links depth first.

    Raises
    ------
    InputError
        If the document has no objects, no solids (naming the shells and
        meshes found instead), or an object's placement is not finite.
    """
    return _find(doc)[0]


def _find(doc: Any) -> tuple[list[SolidRecord], list[str]]:
    """Records plus problem messages (shells, meshes) of a document."""
    if isinstance(doc, str):
        try:
            doc = FreeCAD.getDocument(doc)
        except Exception as exc:  # noqa: BLE001
            raise InputError(f"no open document named {doc!r}") from exc
    if doc is None:
        raise InputError("no document given")
    if not doc.Objects:
        raise InputError(f"document {doc.Label or doc.Name} has no objects")
    walk = _Walk()
    for obj in _top_level(doc):
        _visit(obj, None, [], walk)
    if not walk.leaves and walk.hidden_skipped:
        # Every candidate is hidden, as in documents written by scripts
        # without the GUI (their view data is missing): use them all.
        walk = _Walk(show_hidden=True)
        for obj in _top_level(doc):
            _visit(obj, None, [], walk)

    records: list[SolidRecord] = []
    for leaf in walk.leaves:
        chain = _flat(leaf.path)
        _check_placements(chain)
        shape = _global_shape(leaf)
        solids = list(getattr(shape, "Solids", []) or [])
        if not solids:
            what = _describe_nonsolid(shape)
            if what:
                _note_problem(walk, leaf.owner, what)
            continue
        tokens = [e.token for e in leaf.path]
        if leaf.element is not None:
            array_token = tokens[-2] if len(tokens) > 1 else leaf.tree_obj.Name
            base = f"{array_token}#{leaf.element}"
            label = leaf.element_label
        else:
            base = tokens[-1]
            label = leaf.tree_obj.Label
        subpath = "".join(f"{t}." for t in tokens)
        many = len(solids) > 1
        for k, solid in enumerate(solids, start=1):
            records.append(
                SolidRecord(
                    obj=leaf.tree_obj,
                    solid=solid,
                    name=f"{base}#{k}" if many else base,
                    label=label,
                    subpath=subpath,
                    chain=tuple(chain),
                    owner=leaf.owner,
                    solid_index=k if many else 0,
                    entries=tuple((e.token, tuple(e.objs)) for e in leaf.path),
                )
            )
    _make_unique(records)
    if not records:
        if walk.problems:
            raise InputError("; ".join(walk.problems))
        raise InputError(f"document {doc.Label or doc.Name} has no solids")
    return records, walk.problems


def _through_link(rec: SolidRecord) -> bool:
    """True if the record is shown through a link (a copy, not the original)."""
    return any(len(objs) > 1 or (objs and objs[0] is not None and _is_link(objs[0]))
               for _, objs in rec.entries)


def _make_unique(records: list[SolidRecord]) -> None:
    """Make part names unique.

    Links to containers show the same objects again under the same Names.
    The original (reached without links) keeps its Name; the copies are
    qualified with their path, e.g. ``Link.Part.Box``.
    """
    groups: dict[str, list[SolidRecord]] = {}
    for r in records:
        groups.setdefault(r.name, []).append(r)
    for name, group in groups.items():
        if len(group) < 2:
            continue
        originals = [r for r in group if not _through_link(r)]
        keep = originals[0] if len(originals) == 1 else None
        suffix = name[len(name.split("#")[0]):]
        for r in group:
            if r is not keep:
                r.name = r.subpath.rstrip(".") + suffix
    used: set[str] = set()
    for r in records:
        name, k = r.name, 2
        while name in used:
            name = f"{r.name}~{k}"
            k += 1
        r.name = name
        used.add(name)


# --------------------------------------------------------------------------- properties


def _float_of(value: Any, unit: str, obj: Any, prop: str) -> float:
    """Convert a float, int, string or FreeCAD Quantity to a float in ``unit``."""
    if isinstance(value, bool):
        raise InputError(f"{_display(obj)}: {prop} must be a number, got {value!r}")
    if isinstance(value, (int, float)):
        return float(value)
    if isinstance(value, str):
        try:
            value = FreeCAD.Units.Quantity(value)
        except Exception as exc:  # noqa: BLE001
            raise InputError(f"{_display(obj)}: {prop} {value!r} is not a quantity") from exc
    if hasattr(value, "Value"):
        unit_obj = getattr(value, "Unit", None)
        try:
            dimensionless = unit_obj is None or unit_obj == FreeCAD.Units.Unit()
        except Exception:  # noqa: BLE001
            dimensionless = False
        if dimensionless:
            return float(value.Value)
        try:
            return float(value.getValueAs(unit))
        except Exception as exc:  # noqa: BLE001
            raise InputError(f"{_display(obj)}: {prop} {value} cannot be expressed in {unit}") from exc
    raise InputError(f"{_display(obj)}: {prop} must be a number, got {value!r}")


def _positive(value: float, obj: Any, prop: str, unit: str) -> float:
    """Return ``value`` or raise InputError naming ``obj`` if it is not > 0."""
    if not (math.isfinite(value) and value > 0):
        raise InputError(f"{_display(obj)}: {prop} must be positive, got {value!r} {unit}")
    return value


def _owners(rec: SolidRecord) -> list[tuple[Any, tuple]]:
    """Objects whose properties apply to a record, most specific first.

    Each entry is ``(object, key)``; ``key`` identifies the instance (its
    position in the tree), so that a ``Mass`` on one object is shared by
    exactly the solids shown through that instance.
    """
    if not rec.entries:
        return [(o, (o.Name, ())) for o in reversed(rec.chain)]
    result: list[tuple[Any, tuple]] = []
    tokens = [t for t, _ in rec.entries]
    for i in range(len(rec.entries) - 1, -1, -1):
        key = tuple(tokens[: i + 1])
        for obj in rec.entries[i][1]:
            if obj is not None:
                result.append((obj, (obj.Name, key)))
    return result


def _flag(obj: Any, prop: str) -> bool:
    """Truth value of a boolean property, False when it does not exist."""
    if prop not in _props(obj):
        return False
    try:
        return bool(getattr(obj, prop))
    except Exception:  # noqa: BLE001
        return False


def _grounded(doc: Any) -> set[tuple[str, str]]:
    """Objects grounded by FreeCAD 1.0 grounded joints (``ObjectToGround``)."""
    result: set[tuple[str, str]] = set()
    for obj in doc.Objects:
        if "ObjectToGround" not in _props(obj):
            continue
        target = getattr(obj, "ObjectToGround", None)
        for t in _link_values(target):
            result.add((t.Document.Name, t.Name))
    return result


def _key(obj: Any) -> tuple[str, str]:
    """Document-wide identity of an object: ``(document name, object name)``."""
    return (obj.Document.Name, obj.Name)


def _model_size(solids: Sequence[Any]) -> float:
    """Bounding-box diagonal (mm) of a set of solids."""
    lo = np.full(3, np.inf)
    hi = np.full(3, -np.inf)
    for s in solids:
        bb = s.BoundBox
        lo = np.minimum(lo, (bb.XMin, bb.YMin, bb.ZMin))
        hi = np.maximum(hi, (bb.XMax, bb.YMax, bb.ZMax))
    if not np.all(np.isfinite(lo)) or not np.all(np.isfinite(hi)):
        return 0.0
    return float(np.linalg.norm(hi - lo))


def _default_deflection(solids: Sequence[Any], deflection: float | None) -> float:
    """Validated deflection, or 1e-3 of the model size (>= 1e-3 mm)."""
    if deflection is not None:
        d = float(deflection)
        if not (math.isfinite(d) and d > 0):
            raise InputError(f"deflection must be a positive length in mm, got {deflection!r}")
        return d
    return max(1e-3 * _model_size(solids), 1e-3)


def _check_density(density: float) -> float:
    """Validate the default density (kg/m^3)."""
    try:
        d = float(density)
    except (TypeError, ValueError) as exc:
        raise InputError(f"density must be a number in kg/m^3, got {density!r}") from exc
    if not (math.isfinite(d) and d > 0):
        raise InputError(f"density must be positive, got {density!r} kg/m^3")
    return d


def _volume(rec: SolidRecord) -> float:
    """Signed volume of a record's solid, computed once."""
    if rec.volume is None:
        rec.volume = float(rec.solid.Volume)
    return rec.volume


def _masses(records: list[SolidRecord], fixed: list[bool], density: float) -> list[float]:
    """Mass (kg) of every record from Mass / Density properties or ``density``."""
    volumes = [abs(_volume(r)) for r in records]
    owner_lists = [_owners(r) for r in records]
    # Total volume per Mass holder instance, for splitting a Mass by volume.
    share: dict[tuple, float] = {}
    holders: list[tuple | None] = []
    for owners, vol in zip(owner_lists, volumes):
        holder = None
        for obj, key in owners:
            props = _props(obj)
            if "Mass" in props:
                holder = key
                break
            if "Density" in props:
                break
        holders.append(holder)
        if holder is not None:
            share[holder] = share.get(holder, 0.0) + vol
    masses = []
    for r, owners, vol, holder, is_fixed in zip(records, owner_lists, volumes, holders, fixed):
        try:
            masses.append(_mass_of(owners, vol, holder, share, density))
        except InputError:
            if is_fixed:
                masses.append(0.0)
            else:
                raise
    return masses


def _mass_of(owners: list, vol: float, holder: tuple | None, share: dict, density: float) -> float:
    """Mass of one solid from the first owner with ``Mass`` or ``Density``."""
    for obj, key in owners:
        props = _props(obj)
        if "Mass" in props and key == holder:
            total = _positive(_float_of(obj.Mass, "kg", obj, "Mass"), obj, "Mass", "kg")
            whole = share.get(holder, vol)
            return total * (vol / whole if whole > 0 else 1.0)
        if "Density" in props:
            rho = _positive(_float_of(obj.Density, "kg/m^3", obj, "Density"), obj, "Density", "kg/m^3")
            return rho * vol * 1e-9
    return density * vol * 1e-9


def _fixed_flags(doc: Any | None, records: list[SolidRecord], fixed_names: Sequence[str]) -> list[bool]:
    """Fixed flag of every record (properties, grounded joints, names)."""
    grounded = _grounded(doc) if doc is not None else set()
    flags = []
    for r in records:
        objs = [o for o, _ in _owners(r)]
        flag = any(_flag(o, "Fixed") or _flag(o, "fixedPosition") for o in objs)
        flag = flag or any(_key(o) in grounded for o in objs)
        flags.append(flag)
    wanted = [str(n) for n in (fixed_names or ())]
    if not wanted:
        return flags
    tree_keys: list[set[str]] = []
    shown_keys: list[set[str]] = []
    for r in records:
        tree = {r.name, r.label, r.name.split("#")[0]}
        shown: set[str] = set()
        for _, objs in r.entries:
            for j, o in enumerate(objs):
                if o is not None:
                    (tree if j == 0 else shown).update((o.Name, o.Label))
        tree_keys.append(tree)
        shown_keys.append(shown - tree)
    unknown = []
    for n in wanted:
        hits = [i for i, keys in enumerate(tree_keys) if n in keys]
        if not hits:  # only shown through links: fix every copy
            hits = [i for i, keys in enumerate(shown_keys) if n in keys]
        if not hits:
            unknown.append(n)
        for i in hits:
            flags[i] = True
    if unknown:
        available = ", ".join(sorted({r.name for r in records} | {r.label for r in records}))
        raise InputError(
            f"unknown part name(s) for fixed: {', '.join(unknown)}; available: {available}"
        )
    return flags


def _build(records: list[SolidRecord], fixed: list[bool], masses: list[float],
           gravity: Sequence[float], deflection: float | None) -> Assembly:
    """Convert records into core parts and wrap them in an Assembly."""
    d = _default_deflection([r.solid for r in records], deflection)
    parts: list[CorePart] = []
    for r, f, m in zip(records, fixed, masses):
        parts.append(
            solid_to_part(
                r.solid,
                name=r.name,
                label=r.label,
                fixed=f,
                mass=m,
                object_name=r.obj.Name if r.obj is not None else r.name.split("#")[0],
                subpath=r.subpath,
                deflection=d,
                volume=_volume(r),
            )
        )
    return Assembly(parts=parts, gravity=np.asarray(gravity, dtype=float))


# --------------------------------------------------------------------------- public API


def read_document(
    doc: Any,
    *,
    fixed_names: Sequence[str] = (),
    density: float = DEFAULT_DENSITY,
    gravity: Sequence[float] = (0.0, 0.0, -9.80665),
    deflection: float | None = None,
) -> Assembly:
    """Read every visible solid of a FreeCAD document into an :class:`Assembly`.

    Parameters
    ----------
    doc : App.Document or str
        The document or the name of an open document.
    fixed_names : sequence of str
        Extra fixed parts, by part name, object Name or Label (a container's
        or link's name fixes everything under it).
    density : float
        Density in kg/m^3 for objects without ``Mass`` or ``Density``.
    gravity : (3,) sequence of float
        Gravitational acceleration in m/s^2.
    deflection : float, optional
        Chordal deflection (mm) for curved edges; default 1e-3 of the model's
        bounding-box diagonal, at least 1e-3 mm.

    Returns
    -------
    Assembly
        One part per solid, in document order.

    Raises
    ------
    InputError
        For an empty document, a document without solids (naming shells and
        meshes), non-positive masses or densities, non-finite placements and
        unknown names in ``fixed_names``.

    Notes
    -----
    A part is fixed when the object, or a container or link above it, has a
    true ``Fixed`` property, when a grounded joint's ``ObjectToGround`` is
    the object or one of those, when A2plus' ``fixedPosition`` is true, or
    when it is named in ``fixed_names`` (a name of an object in the tree
    fixes what that object shows; a name found only behind links, such as a
    hidden original, fixes every copy).  ``Mass`` (kg) is the mass of
    everything its object shows and is split by volume over its solids;
    ``Density`` (kg/m^3) applies to each solid.  Fixed parts never fail on
    mass: an invalid value gives them mass 0.

    Part names are object Names; ``Name#k`` (k from 1) for the solids of a
    multi-solid shape; ``Link#i`` for link-array elements (i is FreeCAD's
    0-based element index, as in ``Link_i0``); copies of an object shown
    again through a link to its container get path names such as
    ``Link.Part.Box``.
    """
    rho = _check_density(density)
    records, _ = _find(doc)
    if isinstance(doc, str):
        doc = FreeCAD.getDocument(doc)
    fixed = _fixed_flags(doc, records, fixed_names)
    masses = _masses(records, fixed, rho)
    return _build(records, fixed, masses, gravity, deflection)


def _read_shape_file(path: str, fixed_names: Sequence[str], density: float,
                     gravity: Sequence[float], deflection: float | None) -> Assembly:
    """Read a STEP or BREP file: parts ``Solid1``..``SolidN`` in file order."""
    rho = _check_density(density)
    try:
        shape = Part.read(path)
    except Exception as exc:  # noqa: BLE001
        raise InputError(f"cannot read {path}: {exc}") from exc
    solids = list(getattr(shape, "Solids", []) or [])
    if not solids:
        what = _describe_nonsolid(shape) or "empty"
        raise InputError(f"{os.path.basename(path)} has no solids ({what})")
    records = [
        SolidRecord(obj=None, solid=s, name=f"Solid{i}", label=f"Solid{i}", subpath="", solid_index=i)
        for i, s in enumerate(solids, start=1)
    ]
    fixed = [False] * len(records)
    wanted = [str(n) for n in (fixed_names or ())]
    names = {r.name for r in records}
    unknown = [n for n in wanted if n not in names]
    if unknown:
        raise InputError(
            f"unknown part name(s) for fixed: {', '.join(unknown)}; "
            f"available: Solid1..Solid{len(records)}"
        )
    fixed = [r.name in wanted for r in records]
    masses = [rho * abs(_volume(r)) * 1e-9 for r in records]
    return _build(records, fixed, masses, gravity, deflection)


def read_file(
    path: str | os.PathLike,
    *,
    fixed_names: Sequence[str] = (),
    density: float = DEFAULT_DENSITY,
    gravity: Sequence[float] = (0.0, 0.0, -9.80665),
    deflection: float | None = None,
    keep_open: bool = False,
) -> Assembly:
    """Read a ``.FCStd`` document or a STEP/BREP file into an :class:`Assembly`.

    Parameters
    ----------
    path : str or path-like
        ``.FCStd``, ``.step``/``.stp`` or ``.brep``/``.brp`` (any case).
    fixed_names, density, gravity, deflection
        As for :func:`read_document`.  STEP solids are named ``Solid1`` ..
        ``SolidN`` in file order and are fixed only through ``fixed_names``.
    keep_open : bool
        Keep a document opened by this call open (default: close it and any
        document it pulled in through external links).

    Returns
    -------
    Assembly

    Raises
    ------
    InputError
        If the file does not exist, has an unsupported extension, cannot be
        read, or its content is unusable (see :func:`read_document`).
    """
    path = os.fspath(path)
    if not os.path.isfile(path):
        raise InputError(f"file not found: {path}")
    ext = os.path.splitext(path)[1].lower()
    if ext in SHAPE_EXTENSIONS:
        return _read_shape_file(path, fixed_names, density, gravity, deflection)
    if ext not in DOCUMENT_EXTENSIONS:
        supported = ", ".join((*DOCUMENT_EXTENSIONS, *SHAPE_EXTENSIONS))
        raise InputError(f"cannot read {os.path.basename(path)}: unsupported file type {ext or '(none)'} "
                         f"(supported: {supported})")
    wanted = os.path.realpath(path)
    before = dict(FreeCAD.listDocuments())
    for doc in before.values():
        if doc.FileName and os.path.realpath(doc.FileName) == wanted:
            return read_document(doc, fixed_names=fixed_names, density=density,
                                 gravity=gravity, deflection=deflection)
    try:
        try:
            doc = FreeCAD.openDocument(path, True)
        except TypeError:
            doc = FreeCAD.openDocument(path)
    except Exception as exc:  # noqa: BLE001
        _close_new(before)
        raise InputError(f"cannot open {path}: {exc}") from exc
    try:
        return read_document(doc, fixed_names=fixed_names, density=density,
                             gravity=gravity, deflection=deflection)
    finally:
        if not keep_open:
            _close_new(before)


def _close_new(before: dict) -> None:
    """Close documents opened since ``before`` was taken."""
    for name in list(FreeCAD.listDocuments()):
        if name not in before:
            try:
                FreeCAD.closeDocument(name)
            except Exception:  # noqa: BLE001
                pass


__all__ = [
    "DEFAULT_DENSITY",
    "SolidRecord",
    "find_solids",
    "read_document",
    "read_file",
]
