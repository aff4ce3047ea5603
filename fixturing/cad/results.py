"""Writing fixtures and fall-down motions back into a FreeCAD document."""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

import FreeCAD as App
import Part

from ..core.errors import InputError
from ..interrupts import deferred
from . import documents, element_markers, objects
from .proxies import describe, lost_proxies
from .objects import (ContactMarkerProxy, FixelProxy, FixtureProxy, MotionArrowProxy, RESULT_ROLE,
                      add_friction_properties, set_value)

#: At most this many contact markers (the most used contacts) per result.
MAX_CONTACT_MARKERS = 200


def find_results(doc) -> list:
    """Result groups made by the workbench in ``doc``."""
    return [o for o in doc.Objects if getattr(o, "Role", "") == RESULT_ROLE]


def clear_results(doc) -> int:
    """Remove every result group and its children; returns the count removed."""
    names: list[str] = []
    for grp in find_results(doc):
        for o in grp.Group:
            names.extend(c.Name for c in getattr(o, "Group", []) or [])
            names.append(o.Name)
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
    set_value(grp, "TotalForce", float(syn.total_force) if syn is not None else 0.0)
    set_value(grp, "GapTolerance", float(res.tolerances.gap))
    quality = getattr(run, "quality", None)
    if quality is not None:
        grp.addProperty("App::PropertyStringList", "Quality", "Fixturing",
                        "Closure, epsilon and margins of the fixture, in words")
        grp.Quality = list(quality.summary_lines(res.assembly))
        grp.setEditorMode("Quality", 1)
    pin_len, pin_r = _sizes(run)
    objs_by_part = _objects_by_part(doc, run)
    use = utilisation_of(run)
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
            set_value(ob, "Force", float(f.force))
            set_value(ob, "PinLength", pin_len)
            set_value(ob, "PinRadius", pin_r)
            if getattr(f, "utilisation", None) is not None:
                # The synthesis' own gravity-case forces (consistent with Force).
                add_friction_properties(ob)
                ob.Friction = float(res.assembly.friction.fixel_mu)
                set_value(ob, "NormalForce", float(f.force))
                set_value(ob, "TangentialForce", float(f.tangential or 0.0))
                ob.Utilisation = _finite(f.utilisation)
            elif use is not None and k - 1 < len(use.fixels):
                u = use.fixels[k - 1]
                add_friction_properties(ob)
                ob.Friction = u.mu
                set_value(ob, "NormalForce", u.normal_N)
                set_value(ob, "TangentialForce", u.tangential_N)
                ob.Utilisation = _finite(u.utilisation)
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
            set_value(ob, "ArrowLength", max(2.0 * pin_len * float(np.linalg.norm(m.v)), 0.75 * pin_len))
            set_value(ob, "ArrowRadius", pin_r * 0.6)
            children.append(ob)
    if use is not None and use.contacts:
        children.append(_contact_markers(doc, res, use, pin_r))
    grp.Group = children
    doc.recompute()
    # View providers are the GUI's business: fixturing.gui.viewproviders
    # attaches them to new and reopened result groups.
    return grp


def _finite(u: float) -> float:
    """A utilisation a float property can hold (inf, a frictionless contact sliding: 1e9)."""
    u = float(u)
    return 1e9 if u == float("inf") else (0.0 if u != u else u)


def utilisation_of(run):
    """The run's friction utilisation (:mod:`fixturing.core.utilisation`), computed once.

    None without friction.  The GUI computes it in its worker thread, before
    the result is written.
    """
    if "_utilisation" in getattr(run, "__dict__", {}):
        return run.__dict__["_utilisation"]
    from ..core.utilisation import result_utilisation

    res, syn = run.analysis, run.synthesis
    fixels = list(syn.fixels) if syn is not None and syn.fixels else None
    try:
        use = result_utilisation(res.assembly, res.contacts, fixels, res.tolerances,
                                 st=res.stability if fixels is None else None)
    except Exception:  # noqa: BLE001 - colours only: a failed solve leaves them out
        use = None
    try:
        run.__dict__["_utilisation"] = use
    except (AttributeError, TypeError):
        pass
    return use


def _contact_markers(doc, res, use, pin_r: float):
    """A group of balls at the contacts between parts, the most used first."""
    parts = res.assembly.parts
    grp = doc.addObject("App::DocumentObjectGroup", "Contacts")
    grp.Label = "Contacts (friction utilisation)"
    ranked = sorted(use.contacts, key=lambda c: -_finite(c.utilisation))[:MAX_CONTACT_MARKERS]
    markers = []
    for c in ranked:
        ob = doc.addObject("Part::FeaturePython", "Contact")
        ContactMarkerProxy(ob)
        b = parts[c.b].label if c.b >= 0 else "fixel"
        ob.Label = f"Contact {parts[c.a].label} / {b}: {_finite(c.utilisation):.2f}"
        ob.PartA = parts[c.a].name
        ob.PartB = parts[c.b].name if c.b >= 0 else ""
        ob.Point = objects._vec(c.point)
        ob.Normal = objects._vec(c.normal)
        ob.Friction = float(c.mu)
        set_value(ob, "NormalForce", c.normal_N)
        set_value(ob, "TangentialForce", c.tangential_N)
        ob.Utilisation = _finite(c.utilisation)
        set_value(ob, "MarkerRadius", 2.0 * pin_r)
        markers.append(ob)
    grp.Group = markers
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
            with deferred():  # saving calls the proxies' Python back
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
