"""Writing fixtures and fall-down motions back into a FreeCAD document."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

import FreeCAD as App
import Part

from ..core.errors import InputError
from . import documents, element_markers, objects
from .proxies import describe, lost_proxies
from .objects import FixelProxy, FixtureProxy, MotionArrowProxy, RESULT_ROLE


def find_results(doc) -> list:
    """Result groups made by the workbench in ``doc``."""
    return [o for o in doc.Objects if getattr(o, "Role", "") == RESULT_ROLE]


def clear_results(doc) -> int:
    """Remove every result group and its children; returns the count removed."""
    names: list[str] = []
    for grp in find_results(doc):
        names.extend(o.Name for o in grp.Group)
        names.append(grp.Name)
    for name in names:
        if doc.getObject(name) is not None:
            doc.removeObject(name)
    return len(names)


def _sizes(run) -> tuple[float, float]:
    sizes = [p.size for p in run.analysis.assembly.parts if not p.fixed] or [1.0]
    s = float(np.median(sizes))
    tip = float(run.tip_radius or 0.0)
    return 0.25 * s, max(tip, 0.025 * s)


def write_results(doc, run, *, label: str = "Fixture") -> object:
    """Replace the document's previous result with this run's.

    Parameters
    ----------
    doc : App.Document
    run : fixturing.api.Run
    label : str

    Returns
    -------
    App.DocumentObject
        The new result group.
    """
    clear_results(doc)
    res, syn = run.analysis, run.synthesis
    grp = doc.addObject("App::DocumentObjectGroupPython", "Fixture")
    FixtureProxy(grp)
    grp.Label = label
    grp.Mode = syn.mode if syn is not None else str(run.mode)
    grp.VerdictBefore = res.verdict
    grp.VerdictAfter = syn.verification.verdict if syn is not None and syn.verification else res.verdict
    grp.Summary = syn.message if syn is not None else res.summary()
    grp.Verified = bool(syn.ok) if syn is not None else res.verdict != "unstable"
    grp.TotalForce = float(syn.total_force) if syn is not None else 0.0
    grp.GapTolerance = float(res.tolerances.gap)
    pin_len, pin_r = _sizes(run)
    objs_by_part = _objects_by_part(doc, run)
    children = []
    if syn is not None:
        for k, f in enumerate(syn.fixels, 1):
            ob = doc.addObject("Part::FeaturePython", f"Fixel{k:03d}")
            FixelProxy(ob)
            part = res.assembly.parts[f.part]
            ob.Label = f"Fixel{k:03d} {part.label}.{f.face}"
            target = objs_by_part.get(f.part)
            if target is not None:
                ob.Part = target[0]
                ob.SubPath = target[1]
            ob.PartName = part.name
            ob.Face = f.face
            ob.Point = objects._vec(f.point)
            ob.Normal = objects._vec(f.normal)
            ob.Force = float(f.force)
            ob.PinLength = pin_len
            ob.PinRadius = pin_r
            children.append(ob)
        children += element_markers.add_element_markers(doc, run, pin_len, pin_r)
    st = res.stability
    if st.motion:
        for m in st.motion:
            part = res.assembly.parts[m.part]
            if np.linalg.norm(m.v) < 1e-9:
                continue
            ob = doc.addObject("Part::FeaturePython", "FallArrow")
            MotionArrowProxy(ob)
            ob.Label = f"Falls: {part.label}"
            target = objs_by_part.get(m.part)
            if target is not None:
                ob.Part = target[0]
            ob.PartName = part.name
            ob.Start = objects._vec(part.com)
            ob.Velocity = objects._vec(m.v)
            ob.AngularVelocity = objects._vec(m.w)
            ob.ArrowLength = max(2.0 * pin_len * float(np.linalg.norm(m.v)), 0.75 * pin_len)
            ob.ArrowRadius = pin_r * 0.6
            children.append(ob)
    grp.Group = children
    doc.recompute()
    # View providers are the GUI's business: fixturing.gui.viewproviders
    # attaches them to new and reopened result groups.
    return grp


def _objects_by_part(doc, run) -> dict:
    """Part index -> (document object, selection sub-path) of its solid."""
    out = {}
    for i, rec in enumerate(run.records):
        name = getattr(rec, "object_name", "")
        obj = doc.getObject(name) if name else None
        if obj is not None:
            out[i] = (obj, getattr(rec, "subpath", ""))
    return out


def _refuse_lost_proxies(doc, source: str, target: Path) -> None:
    """Raise InputError when saving ``doc`` would drop Python classes it was saved with."""
    lost = lost_proxies(doc, source)
    if lost:
        raise InputError(
            f"{target.name} not saved: FreeCAD could not restore the Python class of "
            f"{describe(lost)} from {os.path.basename(source)}, and saving would drop it "
            "(open the document in FreeCAD or run with freecadcmd, with the workbench "
            "that defines it installed)"
        )


def save_with_results(run, path) -> Path:
    """Save a copy of the run's document with the result in it.

    The input file and the documents it links to are never replaced, and
    ``path`` is replaced only by a complete, checked copy (as every output
    of :func:`fixturing.api.write_outputs`).
    """
    from ..core.atomic import AtomicOutputs
    from .fcstd import check_fcstd
    from .guard import check_targets, protected_files

    path = Path(path)
    check_targets({"save": path}, protected_files(getattr(run, "source_path", ""),
                                                  getattr(run, "doc", None)))
    with AtomicOutputs() as out:
        out.stage(path, lambda p: write_copy(run, p, path), check_fcstd)
        return out.commit()[0]


def write_copy(run, temp, final) -> Path:
    """Write the run's document with the result in it to ``temp``.

    ``final`` is where the file will be moved to: relative links to other
    documents are rewritten to resolve from its folder.  For a file input
    its document is opened again (hidden), given the result and saved; an
    open document (GUI, macro) gets the result and is saved as a copy,
    keeping its own file name.  For STEP input a new document is made from
    the solids.

    Raises
    ------
    ValueError
        A link to another document would not resolve from ``final``'s folder.
    """
    from .fcstd import rewrite_links

    temp, final = Path(temp), Path(final)
    if temp.exists():
        temp.unlink()  # FreeCAD would keep a numbered backup of it
    target = os.fspath(temp.resolve())
    doc = run.doc
    source = run.source_path
    if doc is not None:
        _refuse_lost_proxies(doc, getattr(doc, "FileName", "") or "", final)
        write_results(doc, run)
        doc.saveCopy(target)
        source = getattr(doc, "FileName", "") or ""
    else:
        before = documents.open_documents()
        try:
            if source and source.lower().endswith(".fcstd"):
                doc = documents.open_document(source)
                _refuse_lost_proxies(doc, source, final)
            else:
                doc = App.newDocument("FixturingResult")
                for rec, part in zip(run.records, run.analysis.assembly.parts):
                    ob = doc.addObject("Part::Feature", part.name.replace("#", "_"))
                    ob.Shape = rec.solid
                    ob.Label = part.label
                    ob.addProperty("App::PropertyBool", "Fixed", "Fixturing", "Part does not move")
                    ob.Fixed = part.fixed
                    rec.object_name = ob.Name
                source = ""
            write_results(doc, run)
            doc.saveAs(target)
        finally:
            documents.close_opened_since(before)
    if source:
        lost = rewrite_links(temp, os.path.dirname(os.path.abspath(source)),
                             os.path.dirname(os.path.abspath(final)))
        if lost:
            raise ValueError(f"linked document(s) {', '.join(lost)} would not be found from "
                             f"{final.parent}; save next to the input instead")
    return temp
