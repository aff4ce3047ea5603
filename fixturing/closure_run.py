"""``python -m fixturing closure``: is each part held against any load?

Reads the document (or STEP file), takes the fixels (and the contact
points of line and plane elements) from a fixture run's JSON (``--fixels``)
or from the document's own Fixture group, and reports
per part form/force closure, the Ferrari-Canny epsilons and the gravity
margins (:mod:`fixturing.core.fixture_quality`).
"""

from __future__ import annotations

import json
import os
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from .core.errors import InputError
from .core.fixture_quality import FixtureQuality, fixture_quality
from .core.model import Assembly, Contact


@dataclass
class ClosureRun:
    """The analysis, the fixels used and the quality figures."""

    run: object
    fixels: list[Contact]
    fixel_source: str
    quality: FixtureQuality


def fixels_from_json(path, assembly: Assembly) -> list[Contact]:
    """Fixels of a ``fixture --json`` output as contacts with the fixture.

    Raises
    ------
    InputError
        Unreadable file, no ``fixels`` list, or a fixel on an unknown part.
    """
    try:
        with open(path, encoding="utf-8") as fh:
            data = json.load(fh)
    except (OSError, ValueError) as exc:
        raise InputError(f"--fixels {os.fspath(path)}: cannot read it as JSON ({exc})") from None
    fx = data.get("fixels") if isinstance(data, dict) else None
    if not isinstance(fx, list):
        raise InputError(f"--fixels {os.fspath(path)}: no 'fixels' list (is it a fixture run's JSON?)")
    out = []
    for k, f in enumerate(fx, 1):
        try:
            part = assembly.index(str(f["part"]))
            point = np.asarray(f["point_mm"], dtype=float)
            normal = np.asarray(f["normal"], dtype=float)
        except (KeyError, TypeError, ValueError) as exc:
            raise InputError(f"--fixels {os.fspath(path)}: fixel {k} is not usable ({exc})") from None
        out.append(Contact(part, -1, point[None, :], normal, "fixel", str(f.get("face", "")), ""))
    for k, e in enumerate(data.get("elements") or [], 1):
        # Line and plane elements (fixture --elements): every contact point.
        try:
            part = assembly.index(str(e["part"]))
            pts = np.asarray(e["points_mm"], dtype=float).reshape(-1, 3)
            nrm = np.asarray(e["normals"], dtype=float).reshape(-1, 3)
            if len(pts) != len(nrm) or not len(pts):
                raise ValueError("points and normals differ")
        except (KeyError, TypeError, ValueError) as exc:
            raise InputError(f"--fixels {os.fspath(path)}: element {k} is not usable ({exc})") from None
        out += [Contact(part, -1, p[None, :], n, "fixel", str(e.get("face", "")), str(e.get("form", "")))
                for p, n in zip(pts, nrm)]
    return out


def fixels_from_document(path, assembly: Assembly) -> list[Contact]:
    """Fixels stored in a document's Fixture group (none for STEP files)."""
    if not str(path).lower().endswith(".fcstd"):
        return []
    from .cad import import_freecad

    App = import_freecad()
    from .cad.results import find_results

    doc = App.openDocument(os.fspath(path), True) if _hidden_ok(App) else App.openDocument(os.fspath(path))
    try:
        out = []
        for grp in find_results(doc):
            for ob in grp.Group:
                if all(hasattr(ob, a) for a in ("PartName", "Points", "Normals")):
                    out += _element_contacts(ob, assembly)
                    continue
                if not all(hasattr(ob, a) for a in ("PartName", "Point", "Normal")):
                    continue
                try:
                    part = assembly.index(ob.PartName)
                except InputError:
                    raise InputError(f"{ob.Label}: its part {ob.PartName!r} is not in the document") from None
                p, n = ob.Point, ob.Normal
                out.append(Contact(part, -1, np.array([[p.x, p.y, p.z]]), np.array([n.x, n.y, n.z]),
                                   "fixel", str(getattr(ob, "Face", "")), ""))
        return out
    finally:
        App.closeDocument(doc.Name)


def _element_contacts(ob, assembly: Assembly) -> list[Contact]:
    """The contact points of a line or plane element's marker (``cad/element_markers.py``)."""
    try:
        part = assembly.index(ob.PartName)
    except InputError:
        raise InputError(f"{ob.Label}: its part {ob.PartName!r} is not in the document") from None
    return [Contact(part, -1, np.array([[p.x, p.y, p.z]]), np.array([n.x, n.y, n.z]), "fixel",
                    str(getattr(ob, "Face", "")), str(getattr(ob, "Form", "")))
            for p, n in zip(ob.Points, ob.Normals)]


def _hidden_ok(App) -> bool:
    import inspect

    try:
        return "hidden" in str(inspect.signature(App.openDocument))
    except (TypeError, ValueError):
        return False


def closure_path(source, *, parts: Sequence[str] = (), fixels=None, fixed: Sequence[str] = (),
                 density=None, gravity=None, tolerance=None, backend=None, friction: float = 0.0,
                 cone_edges: int = 8) -> ClosureRun:
    """Closure and quality of the parts of a document with its fixture.

    Parameters
    ----------
    source : path
    parts : sequence of str
        Parts to report (default every movable part).
    fixels : path, optional
        A fixture run's JSON; default: the document's Fixture group.
    friction : float
        Coefficient at every contact (0: form closure).
    cone_edges : int
        Friction cone edges.

    Returns
    -------
    ClosureRun
    """
    from . import api

    if not (np.isfinite(friction) and friction >= 0):
        raise InputError(f"--friction must be a number >= 0, got {friction}")
    if cone_edges < 3:
        raise InputError(f"--cone-edges must be at least 3, got {cone_edges}")
    run = api.analyze_path(source, fixed=fixed, density=density, gravity=gravity,
                           tolerance=tolerance, backend=backend)
    asm = run.analysis.assembly
    if fixels is not None:
        fx, where = fixels_from_json(fixels, asm), os.fspath(fixels)
    else:
        fx, where = fixels_from_document(source, asm), "the document's Fixture group"
    idx = [asm.index(p) for p in parts] if parts else None
    for i in idx or []:
        if asm.parts[i].fixed:
            raise InputError(f"--part {asm.parts[i].display} is fixed: it needs no closure")
    contacts = list(run.analysis.contacts) + fx
    per_part: dict = {}
    for k, ld in enumerate(api.document_loads(source, asm), 1):
        per_part.setdefault(asm.index(ld.part), []).append((ld.name or f"load {k}", ld.force,
                                                             ld.moment, ld.at))
    q = fixture_quality(asm, contacts, parts=idx, mu=friction, edges=cone_edges, backend=backend,
                        loads=per_part or None, tol=run.analysis.tolerances)
    return ClosureRun(run, fx, where, q)


def closure_dict(cr: ClosureRun) -> dict:
    """The JSON dictionary of a closure run."""
    res = cr.run.analysis
    return {"schema": "fixturing.closure", "source": res.source, "fixels_from": cr.fixel_source,
            "fixel_count": len(cr.fixels), "gap_tolerance_mm": res.tolerances.gap,
            **cr.quality.as_dict(res.assembly)}
