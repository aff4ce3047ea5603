"""Walking a FreeCAD document's object tree down to its solids.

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

The marks on the objects (Fixed, Mass ...) are read by
:mod:`fixturing.cad.marks`; :mod:`fixturing.cad.reader` puts it together.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any, Iterable, Iterator

from fixturing.core.errors import InputError

from . import import_freecad
from .assembly import link_sources

FreeCAD = import_freecad()
import Part  # type: ignore[import-not-found]  # noqa: E402  (FreeCAD's Part module)

from .objects import RESULT_ROLE  # noqa: E402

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
    entries : tuple of (str, tuple)
        The path as ``(token, objects)`` pairs: each sub-name token with the
        tree object it names and what that object shows through links.
    object_name : str
        Name of ``obj`` (empty without one), kept so that results can be
        written into a fresh copy of the document after it was closed.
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
    entries: tuple = ()
    object_name: str = ""
    volume: float | None = field(default=None, repr=False)

    def __post_init__(self) -> None:
        if not self.object_name and self.obj is not None:
            try:
                self.object_name = str(self.obj.Name)
            except Exception:  # noqa: BLE001 - a deleted object has no Name
                self.object_name = ""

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


def property_names(obj: Any) -> list[str]:
    """Property names of an object (empty on failure)."""
    try:
        return list(obj.PropertiesList)
    except Exception:  # noqa: BLE001
        return []


def display_name(obj: Any) -> str:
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
    props = property_names(obj)
    if "ObjectToGround" in props or "JointType" in props:
        return True
    module = _proxy_module(obj)
    return module == "fixturing" or module.startswith("fixturing.") or _is_result_object(props, obj)


def _is_result_object(props: list[str], obj: Any) -> bool:
    """This workbench's results (Fixture group, pins, arrows) recognised by
    their properties, which survive where the proxy does not (a FreeCAD
    without the workbench restores ``Proxy`` as None)."""
    if "Role" in props and getattr(obj, "Role", "") == RESULT_ROLE:
        return True
    if ("PartA" in props and "MarkerRadius" in props) or "LoadRole" in props:
        return True  # contact markers and process loads
    return "PartName" in props and ("PinLength" in props or "ArrowLength" in props)


def _is_mesh(obj: Any) -> bool:
    """True for mesh features."""
    return _derived(obj, "Mesh::Feature") or (hasattr(obj, "Mesh") and not hasattr(obj, "Shape"))


def _has_shape(obj: Any) -> bool:
    """True for objects with a ``Shape`` (Part features, bodies, Python features)."""
    return _derived(obj, "Part::Feature") or ("Shape" in property_names(obj))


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


def link_values(value: Any) -> Iterator[Any]:
    """Yield the document objects held by a link-type property value."""
    if value is None:
        return
    if hasattr(value, "TypeId") and hasattr(value, "Name"):
        yield value
        return
    if isinstance(value, (list, tuple)):
        for item in value:
            yield from link_values(item)


def _references(consumer: Any, obj: Any) -> bool:
    """True if one of ``consumer``'s link properties holds ``obj``."""
    for prop in property_names(consumer):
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
        if any(_same(v, obj) for v in link_values(value)):
            return True
    return False


def _is_consumer(obj: Any) -> bool:
    """True for features whose inputs become helper geometry (booleans etc.)."""
    if _type_id(obj) in _CONSUMER_TYPES or _derived(obj, "Part::Boolean"):
        return True
    module = _proxy_module(obj)
    return bool(module) and module.startswith(_CONSUMER_MODULES)


def _history_feature(obj: Any, parent: Any) -> bool:
    """True if ``obj`` is a PartDesign feature outside any Body that the feature ``parent`` builds on.

    Before FreeCAD 0.17 PartDesign features had no Body: each Pad, Pocket or
    Mirrored holds the whole solid so far, and only the last one (the tip,
    which no other feature uses) is the part; the earlier ones are its
    history, whatever their stored visibility says.
    """
    if not _type_id(obj).startswith("PartDesign::") or _in_body(obj):
        return False
    if not _derived(parent, "Part::Feature") or _type_id(parent).startswith("PartDesign::Body"):
        return False
    return _references(parent, obj)


def _in_body(obj: Any) -> bool:
    """True if ``obj`` belongs to a PartDesign Body."""
    try:
        for parent in getattr(obj, "InList", ()):
            if _type_id(parent) == "PartDesign::Body":
                return True
    except Exception:  # noqa: BLE001
        return True
    return False


def _consumed(obj: Any) -> bool:
    """True if a visible consuming feature uses ``obj`` as an input (or builds on it, PartDesign)."""
    for parent in getattr(obj, "InList", ()):
        if _same(parent, obj):
            continue
        if _history_feature(obj, parent):
            return True
        if not getattr(parent, "Visibility", True):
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
            raise InputError(f"{display_name(obj)}: placement is not finite (NaN or infinity)")
        for p in getattr(obj, "PlacementList", None) or []:
            values = [p.Base.x, p.Base.y, p.Base.z, *p.Rotation.Q]
            if not all(math.isfinite(v) for v in values):
                raise InputError(f"{display_name(obj)}: an element placement is not finite (NaN or infinity)")


# --------------------------------------------------------------------------- traversal


def _note_problem(walk: _Walk, obj: Any, what: str) -> None:
    """Remember that ``obj`` is not a solid (reported if nothing else is found)."""
    if obj.Name not in walk.problem_names:
        walk.problem_names.add(obj.Name)
        walk.problems.append(f"{display_name(obj)} is {what}, not a solid")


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
    if any(_same(o, obj) for o in _flat(path)):
        return  # a cycle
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
    if target is None:
        return
    if len(path) > _MAX_DEPTH:
        names = ".".join(e.token for e in path[:3])
        raise InputError(f"{display_name(target)}: containers and links are nested more than "
                         f"{_MAX_DEPTH} levels deep (under {names}...); flatten the tree")
    if target is not tree_obj and _never_a_part(target):
        return
    if _is_link(target) and not _is_link_group(target):
        count = int(getattr(target, "ElementCount", 0) or 0)
        linked = _resolve(getattr(target, "LinkedObject", None))
        if linked is None and _object_invalid(target):
            raise InputError(f"{display_name(target)}: the object it links to is missing "
                             f"(a linked document that is not found?)")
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


def _object_invalid(obj: Any) -> bool:
    """True when FreeCAD marks the object as failed (State Invalid or Error)."""
    try:
        state = list(getattr(obj, "State", []) or [])
    except Exception:  # noqa: BLE001
        return False
    return "Invalid" in state or "Error" in state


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
        raise InputError(f"{display_name(leaf.owner)}: cannot get its shape ({exc})") from exc


def describe_nonsolid(shape: Any) -> str:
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
    return walk_document(doc)[0]


def walk_document(doc: Any) -> tuple[list[SolidRecord], list[str]]:
    """Records plus problem messages (shells, meshes) of a document.

    Parameters
    ----------
    doc : App.Document or str
        The document or the name of an open document.

    Returns
    -------
    records : list of SolidRecord
        As for :func:`find_solids`.
    problems : list of str
        Objects that look like parts but are not solids ("Mesh is a mesh,
        not a solid").

    Raises
    ------
    InputError
        As for :func:`find_solids`.
    """
    if isinstance(doc, str):
        try:
            doc = FreeCAD.getDocument(doc)
        except Exception as exc:  # noqa: BLE001
            raise InputError(f"no open document named {doc!r}") from exc
    if doc is None:
        raise InputError("no document given")
    if not doc.Objects:
        raise InputError(f"document {doc.Label or doc.Name} has no objects")
    # Sources of the links in a FreeCAD 1.x assembly are not parts themselves.
    sources = link_sources(doc)
    tops = [o for o in _top_level(doc) if o.Name not in sources]
    walk = _Walk()
    for obj in tops:
        _visit(obj, None, [], walk)
    if not walk.leaves and walk.hidden_skipped:
        # Every candidate is hidden, as in documents written by scripts
        # without the GUI (their view data is missing): use them all.
        walk = _Walk(show_hidden=True)
        for obj in tops:
            _visit(obj, None, [], walk)

    records: list[SolidRecord] = []
    for leaf in walk.leaves:
        chain = _flat(leaf.path)
        _check_placements(chain)
        shape = _global_shape(leaf)
        solids = list(getattr(shape, "Solids", []) or [])
        if not solids:
            what = describe_nonsolid(shape)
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


__all__ = [
    "SolidRecord",
    "describe_nonsolid",
    "display_name",
    "find_solids",
    "link_values",
    "property_names",
    "walk_document",
]
