"""Read a FreeCAD document or a STEP/BREP file into a core :class:`Assembly`.

The one way in, used by the API, the CLI, the GUI and the tests::

    from fixturing.cad.reader import ReadOptions, read
    reading = read("assembly.FCStd", ReadOptions(fixed_names=["Base"]))
    reading.assembly, reading.records

It puts together the three steps, each in its own module:

* :mod:`fixturing.cad.tree` walks the object tree (containers, links,
  assemblies) down to the solids in global placement;
* :mod:`fixturing.cad.marks` reads what the document says about them
  (Fixed, Mass, Density, Friction, grounded joints, A2plus);
* :mod:`fixturing.cad.build` turns them into FreeCAD-free core parts.
"""

from __future__ import annotations

import os
import re
from dataclasses import dataclass, field
from typing import Any, Sequence

from fixturing.core.errors import InputError
from fixturing.core.model import Assembly

from . import import_freecad

FreeCAD = import_freecad()
import Part  # type: ignore[import-not-found]  # noqa: E402  (FreeCAD's Part module)

from . import documents  # noqa: E402
from .assembly import joint_warnings  # noqa: E402
from .build import build_assembly  # noqa: E402
from .labels import user_labels  # noqa: E402
from . import provenance  # noqa: E402
from .marks import (  # noqa: E402
    DEFAULT_DENSITY,
    Marks,
    check_density,
    fixed_reasons,
    frictions,
    masses,
    read_marks,
)
from .solidcheck import MAX_FULL_CHECKS, check_records, check_solid  # noqa: E402
from .tree import SolidRecord, describe_nonsolid, walk_document  # noqa: E402

#: File extensions read as shapes (lower case); STEP keeps product names.
SHAPE_EXTENSIONS = (".step", ".stp", ".brep", ".brp")
#: STEP extensions (lower case), read through FreeCAD's importer.
STEP_EXTENSIONS = (".step", ".stp")
#: File extensions opened as FreeCAD documents (lower case).
DOCUMENT_EXTENSIONS = (".fcstd",)

_IMPORT_PARAMS = "User parameter:BaseApp/Preferences/Mod/Import"


@dataclass(frozen=True)
class ReadOptions:
    """How to read a source.

    Attributes
    ----------
    fixed_names : sequence of str
        Extra fixed parts, by part name, object Name or Label (a
        container's or link's name fixes everything under it; STEP solids
        by ``SolidK`` or product name).
    density : float
        Density in kg/m^3 for objects without ``Mass`` or ``Density``.
    gravity : (3,) sequence of float
        Gravitational acceleration in m/s^2.
    deflection : float, optional
        Chordal deflection (mm) for curved edges; default 1e-3 of the
        model's bounding-box diagonal, at least 1e-3 mm.
    keep_open : bool
        Keep a document that :func:`read` opened from a path open (it is
        then :attr:`Reading.document`); by default it is closed, with any
        document it pulled in through external links.
    """

    fixed_names: Sequence[str] = ()
    density: float = DEFAULT_DENSITY
    gravity: Sequence[float] = (0.0, 0.0, -9.80665)
    deflection: float | None = None
    keep_open: bool = False


@dataclass
class Reading:
    """What :func:`read` returns.

    Attributes
    ----------
    assembly : Assembly
        One part per solid, in document (or file) order.
    records : list of SolidRecord
        The solid behind each part, in the same order: its shape for exact
        checks, its object and selection path for results.  Records keep
        their object's Name after the document is closed.
    document : App.Document or None
        The document read, when it is open after reading: the one given,
        an open document reused for its path, or one opened with
        ``keep_open``.  None for shape files and for documents opened and
        closed again here.
    marks : Marks
        What the document's marks said (fixed, masses, friction).
    warnings : list of str
        What the file is not (a newer FreeCAD wrote it; objects dropped on open),
        and what it holds that the analysis does not model (FreeCAD 1.x joints
        and rigid sub-assemblies between movable parts).
    """

    assembly: Assembly
    records: list[SolidRecord] = field(default_factory=list)
    document: Any = None
    marks: Marks = field(default_factory=Marks)
    warnings: list[str] = field(default_factory=list)


def read(source: Any, options: ReadOptions | None = None) -> Reading:
    """Read a document or a file into an :class:`Assembly` with its records.

    Parameters
    ----------
    source : App.Document, str or path-like
        An open document, or a path: ``.FCStd``, ``.step``/``.stp`` or
        ``.brep``/``.brp`` (any case).
    options : ReadOptions, optional

    Returns
    -------
    Reading

    Raises
    ------
    InputError
        For a missing file, a folder, an unsupported extension, a file
        FreeCAD cannot read, an empty document, a document without solids
        (naming the shells and meshes found instead), non-positive masses
        or densities, non-finite placements and unknown ``fixed_names``.

    Notes
    -----
    A part is fixed when the object, or a container or link above it, has
    a true ``Fixed`` property, when a grounded joint's ``ObjectToGround``
    is the object or one of those, when A2plus' ``fixedPosition`` is true,
    or when it is named in ``fixed_names``.  Fixed parts never fail on
    mass: an invalid value gives them mass 0 (see :mod:`fixturing.cad.marks`).

    Part names are object Names; ``Name#k`` (k from 1) for the solids of a
    multi-solid shape; ``Link#i`` for link-array elements (i is FreeCAD's
    0-based element index, as in ``Link_i0``); copies of an object shown
    again through a link to its container get path names such as
    ``Link.Part.Box``.  Solids of a STEP or BREP file are ``Solid1`` ..
    ``SolidN`` in file order; STEP solids are labelled with their product
    names (``name#1``, ``name#2`` ... where one product holds several
    solids; see :func:`product_labels`).  An open
    document that was saved at the path given is read as it is, not
    reopened.
    """
    options = options or ReadOptions()
    if isinstance(source, (str, os.PathLike)):
        return _read_path(os.fspath(source), options)
    return _read_open_document(source, options)


def _read_open_document(doc: Any, options: ReadOptions) -> Reading:
    """Read an open document."""
    check_density(options.density)
    records, _ = walk_document(doc)
    notes = check_records(records)
    marks = read_marks(records, doc, options.fixed_names, options.density)
    assembly = build_assembly(records, marks, options.gravity, options.deflection)
    user_labels(records, assembly.parts)
    return Reading(assembly=assembly, records=records, document=doc, marks=marks,
                   warnings=notes + joint_warnings(doc, records, marks.fixed))


def _read_path(path: str, options: ReadOptions) -> Reading:
    """Read a file, choosing by its extension."""
    if os.path.isdir(path):
        raise InputError(f"{path} is a folder, not a .FCStd or STEP file")
    if not os.path.isfile(path):
        raise InputError(f"file not found: {path}")
    ext = os.path.splitext(path)[1].lower()
    if ext in STEP_EXTENSIONS:
        return _read_step(path, options)
    if ext in SHAPE_EXTENSIONS:
        return _read_shapes(path, options)
    if ext not in DOCUMENT_EXTENSIONS:
        supported = ", ".join((*DOCUMENT_EXTENSIONS, *SHAPE_EXTENSIONS))
        raise InputError(f"cannot read {os.path.basename(path)}: unsupported file type "
                         f"{ext or '(none)'} (supported: {supported})")
    already = documents.find_open(path)
    if already is not None:
        return _read_open_document(already, options)
    check_density(options.density)
    info = provenance.file_info(path)
    notes: list[str] = []
    if provenance.newer_than_running(info):
        notes.append(provenance.newer_warning(path, info))
        provenance.probe_open(path)  # a crash of FreeCAD on this file is named, not silent
    before = documents.open_documents()
    doc = documents.open_document(path)
    try:
        dropped = provenance.dropped_objects(info, doc)
        if dropped:
            notes.append(provenance.dropped_warning(dropped))
        try:
            reading = _read_open_document(doc, options)
        except InputError as exc:
            unread = provenance.unreadable_types(info, doc) if "has no solids" in str(exc) else ""
            if unread:
                raise InputError(f"{exc}; objects found that could not be read (their workbench "
                                 f"is not installed): {unread}") from exc
            raise
        reading.warnings = notes + reading.warnings
    except BaseException:
        documents.close_opened_since(before)
        raise
    if not options.keep_open:
        documents.close_opened_since(before)
        reading.document = None
    return reading


def _read_shapes(path: str, options: ReadOptions) -> Reading:
    """A STEP or BREP file's solids, ``Solid1``..``SolidN`` in file order."""
    check_density(options.density)
    try:
        shape = Part.read(path)
    except Exception as exc:  # noqa: BLE001
        raise InputError(f"cannot read {path}: {exc}") from exc
    solids = list(getattr(shape, "Solids", []) or [])
    if not solids:
        what = describe_nonsolid(shape) or "empty"
        raise InputError(f"{os.path.basename(path)} has no solids ({what})")
    records = [SolidRecord(obj=None, solid=s, name=f"Solid{i}", label=f"Solid{i}", subpath="")
               for i, s in enumerate(solids, start=1)]
    return _finish_shapes(records, records, options)


def _finish_shapes(records: list[SolidRecord], sources: list[SolidRecord],
                   options: ReadOptions) -> Reading:
    """Marks and model of shape-file records.

    ``records`` are the parts as named in the file (``SolidK``), fixed only
    by ``fixed_names``; ``sources`` are the same solids as read (the
    importer's objects for STEP), whose marks give the masses.
    """
    notes = [note for k, rec in enumerate(records) if (note := check_solid(rec, full=k < MAX_FULL_CHECKS))]
    why = fixed_reasons(records, None, options.fixed_names)
    fixed = [bool(w) for w in why]
    marks = Marks(fixed=fixed, masses=masses(sources, fixed, check_density(options.density)),
                  friction=frictions(sources), fixed_by=why)
    assembly = build_assembly(records, marks, options.gravity, options.deflection)
    return Reading(assembly=assembly, records=records, document=None, marks=marks, warnings=notes)


def _read_step(path: str, options: ReadOptions) -> Reading:
    """STEP through FreeCAD's importer, which keeps the product names.

    The importer crashes headless when it builds link groups, so that
    preference is switched off for the import and restored after it.  When
    the importer is missing or fails, the file is read as shapes alone
    (labels ``SolidK``).
    """
    check_density(options.density)
    try:
        import Import  # type: ignore[import-not-found]
    except ImportError:
        return _read_shapes(path, options)
    params = FreeCAD.ParamGet(_IMPORT_PARAMS)
    saved = params.GetBool("UseLinkGroup", True)
    before = documents.open_documents()
    try:
        doc = documents.new_document("FixturingStepImport")
        params.SetBool("UseLinkGroup", False)
        try:
            Import.insert(path, doc.Name)
            doc.recompute()
        except Exception:  # noqa: BLE001 - fall back to reading the shapes
            return _read_shapes(path, options)
        try:
            found, _ = walk_document(doc)
        except InputError:
            shapes = [o.Shape for o in doc.Objects if hasattr(o, "Shape")]
            what = describe_nonsolid(Part.makeCompound(shapes)) if shapes else ""
            raise InputError(f"{os.path.basename(path)} has no solids ({what or 'empty'})") from None
        known = {str(o.Label) for o in doc.Objects}
        labels = product_labels([_product_name(r, known) for r in found])
        records = []
        for k, (rec, label) in enumerate(zip(found, labels), start=1):
            records.append(SolidRecord(obj=None, solid=rec.solid, name=f"Solid{k}", label=label,
                                       subpath="", volume=rec.volume))
        return _finish_shapes(records, found, options)
    finally:
        params.SetBool("UseLinkGroup", saved)
        documents.close_opened_since(before)


#: Labels FreeCAD's STEP importer gives a shape that has no name of its own:
#: its shape type, with FreeCAD's numeric suffix when repeated (``SOLID001``).
_SHAPE_TYPE_LABEL = re.compile(r"(COMPOUND|COMPSOLID|SOLID|SHELL|FACE|WIRE|EDGE|VERTEX|SHAPE)\d*")
#: FreeCAD's suffix that makes a repeated label unique (``Bracket001``).
_UNIQUE_SUFFIX = re.compile(r"(.*\D)(\d{3})")


def _product_name(rec: SolidRecord, known: set[str]) -> str:
    """The STEP product a solid belongs to, as the importer named it.

    A product with one shape is imported as that shape, labelled with the
    product's name; a product with several representations (a solid and a
    wireframe) or several solids becomes an ``App::Part`` holding them.  An
    unnamed shape there is labelled with its shape type (``SOLID``) and takes
    the label of the innermost container above it.  FreeCAD makes labels
    unique by replacing its trailing digits with a three-digit number
    (FreeCAD 1.0 labels the two solids of product ``Bracket`` ``Bracket`` and
    ``Bracket001``, their container ``Bracket002``; ``Rod1`` repeated is
    ``Rod002``): such a label reads as the label it was made from when that
    is another label of the import (``known``) without a three-digit suffix.
    """
    def stem(label: str) -> str:
        m = _UNIQUE_SUFFIX.fullmatch(label)
        if not m:
            return label
        base = m.group(1).rstrip("0123456789")
        firsts = [k for k in known if k != label and k.rstrip("0123456789") == base
                  and not _UNIQUE_SUFFIX.fullmatch(k)]
        return min(firsts, key=lambda k: (len(k), k)) if firsts else label

    label = str(rec.label or "")
    if label and not _SHAPE_TYPE_LABEL.fullmatch(label):
        return stem(label)
    for obj in reversed(tuple(rec.chain)[:-1]):
        outer = str(getattr(obj, "Label", "") or "")
        if outer and not _SHAPE_TYPE_LABEL.fullmatch(outer):
            return stem(outer)
    return label


def product_labels(products: Sequence[str]) -> list[str]:
    """Labels of STEP solids from their products' names.

    A product that holds one solid gives its name as it is; solids that
    share a product name (the solids of one product, or products of one
    name) are ``name#1``, ``name#2``, ... in file order.
    A solid without any name is ``SolidK`` (its position in the file, from 1).

    Parameters
    ----------
    products : sequence of str
        Product name of each solid, in file order ("" where unknown).

    Returns
    -------
    list of str
    """
    counts: dict[str, int] = {}
    for name in products:
        counts[name] = counts.get(name, 0) + 1
    seen: dict[str, int] = {}
    out = []
    for k, name in enumerate(products, start=1):
        if not name:
            out.append(f"Solid{k}")
        elif counts[name] == 1:
            out.append(name)
        else:
            seen[name] = seen.get(name, 0) + 1
            out.append(f"{name}#{seen[name]}")
    return out


__all__ = [
    "DEFAULT_DENSITY",
    "DOCUMENT_EXTENSIONS",
    "SHAPE_EXTENSIONS",
    "STEP_EXTENSIONS",
    "ReadOptions",
    "Reading",
    "SolidRecord",
    "product_labels",
    "read",
]
