"""Reading inputs together with the solid records that map parts back.

:func:`fixturing.cad.reader.read_document` returns only the assembly; the
workbench also needs each part's solid (for exact checks) and its object
(to place results), in the same order.
"""

from __future__ import annotations

import os
from typing import Any, Sequence

import FreeCAD

from ..core.errors import InputError
from ..core.model import Assembly
from . import reader


def read_document_with_records(
    doc: Any, *, fixed_names: Sequence[str] = (), density: float = reader.DEFAULT_DENSITY,
    gravity: Sequence[float] = (0.0, 0.0, -9.80665), deflection: float | None = None,
) -> tuple[Assembly, list]:
    """Like :func:`reader.read_document`, also returning the solid records."""
    rho = reader._check_density(density)
    records, _ = reader._find(doc)
    if isinstance(doc, str):
        doc = FreeCAD.getDocument(doc)
    fixed = reader._fixed_flags(doc, records, fixed_names)
    masses = reader._masses(records, fixed, rho)
    return reader._build(records, fixed, masses, gravity, deflection), records


STEP_EXTENSIONS = (".step", ".stp")
_IMPORT_PARAMS = "User parameter:BaseApp/Preferences/Mod/Import"


def _read_step_products(path, fixed_names, density, gravity, deflection):
    """STEP through FreeCAD's importer, which keeps the product names.

    Parts are still called ``Solid1`` .. ``SolidN`` in file order; their
    labels are the products' names, so ``fixed_names`` may use either.  The
    importer crashes headless when it builds link groups, so that preference
    is switched off for the import and restored after it.  Returns None when
    the importer is unavailable or fails (the caller then reads the shapes
    alone, with labels ``SolidK``).
    """
    try:
        import Import
    except ImportError:
        return None
    params = FreeCAD.ParamGet(_IMPORT_PARAMS)
    saved = params.GetBool("UseLinkGroup", True)
    before = dict(FreeCAD.listDocuments())
    doc = FreeCAD.newDocument("FixturingStepImport", hidden=True) if _has_hidden_docs() \
        else FreeCAD.newDocument("FixturingStepImport")
    try:
        params.SetBool("UseLinkGroup", False)
        Import.insert(path, doc.Name)
        doc.recompute()
        asm, records = read_document_with_records(doc, density=density, gravity=gravity,
                                                  deflection=deflection)
    except InputError:
        raise
    except Exception:  # noqa: BLE001 - fall back to reading the shapes
        return None
    finally:
        params.SetBool("UseLinkGroup", saved)
        reader._close_new(before)
    wanted = [str(n) for n in (fixed_names or ())]
    labels = [p.label for p in asm.parts]
    for k, (part, rec) in enumerate(zip(asm.parts, records), start=1):
        part.name = rec.name = f"Solid{k}"
        part.object_name = part.name
        rec.obj = None
        if labels.count(part.label) > 1:  # one product for many solids: names tell them apart
            part.label = rec.label = part.name
    known = {p.name for p in asm.parts} | {p.label for p in asm.parts}
    unknown = [n for n in wanted if n not in known]
    if unknown:
        labels = ", ".join(f"{p.name} ({p.label})" for p in asm.parts[:20])
        raise InputError(f"unknown part name(s) for fixed: {', '.join(unknown)}; available: {labels}")
    for part in asm.parts:
        part.fixed = part.fixed or part.name in wanted or part.label in wanted
    return asm, records


def _has_hidden_docs() -> bool:
    try:
        import inspect

        return "hidden" in str(inspect.signature(FreeCAD.newDocument))
    except (TypeError, ValueError):
        return False


def read_path_with_records(
    path: str, *, fixed_names: Sequence[str] = (), density: float = reader.DEFAULT_DENSITY,
    gravity: Sequence[float] = (0.0, 0.0, -9.80665), deflection: float | None = None,
) -> tuple[Assembly, list, Any]:
    """Read a file; returns the assembly, the records and the open document.

    STEP/BREP files give ``None`` as document.  A ``.FCStd`` document opened
    here stays open (hidden); close it with :func:`close_document`.
    """
    path = os.fspath(path)
    if os.path.isdir(path):
        raise InputError(f"{path} is a folder, not a .FCStd or STEP file")
    if not os.path.isfile(path):
        raise InputError(f"file not found: {path}")
    ext = os.path.splitext(path)[1].lower()
    if ext in reader.SHAPE_EXTENSIONS:
        if ext in STEP_EXTENSIONS:
            named = _read_step_products(path, fixed_names, density, gravity, deflection)
            if named is not None:
                return named[0], named[1], None
        asm = reader._read_shape_file(path, fixed_names, density, gravity, deflection)
        import Part

        solids = list(Part.read(path).Solids)
        records = [reader.SolidRecord(obj=None, solid=s, name=p.name, label=p.label, subpath="")
                   for s, p in zip(solids, asm.parts)]
        return asm, records, None
    if ext not in reader.DOCUMENT_EXTENSIONS:
        supported = ", ".join((*reader.DOCUMENT_EXTENSIONS, *reader.SHAPE_EXTENSIONS))
        raise InputError(f"cannot read {os.path.basename(path)}: unsupported file type "
                         f"{ext or '(none)'} (supported: {supported})")
    before = dict(FreeCAD.listDocuments())
    try:
        try:
            doc = FreeCAD.openDocument(path, True)
        except TypeError:
            doc = FreeCAD.openDocument(path)
    except Exception as exc:  # noqa: BLE001 - FreeCAD raises plain exceptions
        reader._close_new(before)
        reason = " ".join(str(exc).split()) or type(exc).__name__
        raise InputError(f"cannot open {path}: {reason}") from exc
    try:
        asm, records = read_document_with_records(doc, fixed_names=fixed_names, density=density,
                                                  gravity=gravity, deflection=deflection)
    except Exception:
        reader._close_new(before)
        raise
    return asm, records, doc


def close_document(doc: Any) -> None:
    """Close a document (and any it pulled in) if it is still open."""
    try:
        name = doc.Name
    except Exception:  # noqa: BLE001 - already closed
        return
    if name in FreeCAD.listDocuments():
        FreeCAD.closeDocument(name)


def remember_names(records: list) -> None:
    """Store each record's object Name, usable after its document is closed."""
    for rec in records:
        obj = getattr(rec, "obj", None)
        try:
            rec.object_name = obj.Name if obj is not None else ""
        except Exception:  # noqa: BLE001
            rec.object_name = ""
