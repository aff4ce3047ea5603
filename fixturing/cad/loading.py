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


def read_path_with_records(
    path: str, *, fixed_names: Sequence[str] = (), density: float = reader.DEFAULT_DENSITY,
    gravity: Sequence[float] = (0.0, 0.0, -9.80665), deflection: float | None = None,
) -> tuple[Assembly, list, Any]:
    """Read a file; returns the assembly, the records and the open document.

    STEP/BREP files give ``None`` as document.  A ``.FCStd`` document opened
    here stays open (hidden); close it with :func:`close_document`.
    """
    path = os.fspath(path)
    if not os.path.isfile(path):
        raise InputError(f"file not found: {path}")
    ext = os.path.splitext(path)[1].lower()
    if ext in reader.SHAPE_EXTENSIONS:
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
