# SPDX-License-Identifier: LGPL-2.1-or-later
"""The macro API: every change the workbench makes to a document.

The commands call these functions through ``Gui.doCommand``, so a recorded
macro holds lines such as::

    import fixturing.actions as fa
    fa.set_fixed(App.getDocument('table_and_boxes'), ['Floor'], True)
    fa.fixture(App.getDocument('table_and_boxes'), mode='robust')

and replays them in the GUI or in ``freecadcmd``.  The module therefore
needs only FreeCAD's App side and :mod:`fixturing.api`: FreeCADGui and Qt
are never imported here.  (Macros recorded by earlier versions import
``fixturing.gui.actions``, which re-exports this module.)

Each function that changes the document does it in one transaction
(``Fixturing: ...``), so one undo takes back the whole change; on an error
the transaction is aborted and the document is left as it was.
"""

from __future__ import annotations

import json
import os
import tempfile
from contextlib import contextmanager
from typing import Iterable, Sequence

from .cad import docsettings
from .core.errors import InputError

#: The transaction names (the "Undo" menu shows them).
T_ANALYZE = "Fixturing: analyse stability"
T_FIXTURE = "Fixturing: synthesise fixture"
T_CLEAR = "Fixturing: clear results"
T_FIXED = "Fixturing: mark fixed"
T_MOVABLE = "Fixturing: mark movable"
T_DENSITY = "Fixturing: set density"
T_MASS = "Fixturing: set mass"
T_FORBID = "Fixturing: forbidden faces"
T_FRICTION = "Fixturing: set friction"
T_LOAD = "Fixturing: add load"

# Runs computed by the GUI (in a worker thread) just before it calls
# analyze()/fixture() with the same options: {doc name: (kind, key, run)}.
_prepared: dict = {}
# The run behind each document's current result: {doc name: (group name, run)}.
_last: dict = {}


# --------------------------------------------------------------------------- helpers


@contextmanager
def transaction(doc, name: str):
    """One undoable step; aborted (document unchanged) when the body raises.

    A document with undo off (a hidden document the command line opened)
    gets no transaction.  FreeCAD keeps a transaction that recorded no
    change (undo off, nothing changed, or aborted) open application-wide,
    and the next document with undo on would record under its name; so it
    is closed here whatever happened.
    """
    if not getattr(doc, "UndoMode", 1):
        yield
        return
    doc.openTransaction(name)
    try:
        yield
    except BaseException:
        doc.abortTransaction()
        _close_pending(name, abort=True)
        raise
    doc.commitTransaction()
    _close_pending(name, abort=False)


def _close_pending(name: str, *, abort: bool) -> None:
    """Close FreeCAD's application-wide transaction if it is still ``name``."""
    import FreeCAD as App

    active = getattr(App, "getActiveTransaction", lambda: None)()
    if active and active[0] == name:
        App.closeActiveTransaction(abort)


def _document(doc):
    """An App.Document from a document or its name."""
    import FreeCAD as App

    if isinstance(doc, str):
        found = App.listDocuments().get(doc)
        if found is None:
            raise InputError(f"no open document named {doc!r}")
        return found
    if doc is None:
        raise InputError("no active document: open or create one first")
    return doc


def _display(obj) -> str:
    label = getattr(obj, "Label", "") or obj.Name
    return f"{label} ({obj.Name})" if label != obj.Name else obj.Name


def _objects(doc, names: Iterable[str]) -> list:
    """Document objects by Name (or Label), in order, without repeats."""
    out, seen = [], set()
    for name in names:
        obj = doc.getObject(str(name))
        if obj is None:
            matches = doc.getObjectsByLabel(str(name))
            obj = matches[0] if len(matches) == 1 else None
        if obj is None:
            raise InputError(f"document {doc.Label!r} has no object named {name!r}")
        if obj.Name not in seen:
            seen.add(obj.Name)
            out.append(obj)
    if not out:
        raise InputError("no objects given: select one or more parts first")
    return out


def _key(options: dict) -> str:
    return json.dumps(options, sort_keys=True, default=str)


def clean_options(options: dict) -> dict:
    """Options without the unset ones (None, empty lists, False).

    Parameters
    ----------
    options : dict
        Keyword arguments of :func:`analyze` or :func:`fixture`.

    Returns
    -------
    dict
        The options a call passes on (tuples become lists).
    """
    return {k: (list(v) if isinstance(v, tuple) else v) for k, v in options.items()
            if v is not None and v != [] and v != () and v is not False}


def prepare(doc, kind: str, options: dict, run) -> None:
    """Hand a run computed elsewhere to the next matching analyze()/fixture().

    The GUI solves in a worker thread and then calls the recorded function
    with the same options; that call takes the prepared run instead of
    solving again.  A macro replayed later finds nothing prepared and solves.
    """
    doc = _document(doc)
    _prepared[doc.Name] = (kind, _key(clean_options(options)), run)


def forget_prepared(doc) -> None:
    """Drop a run handed over with :func:`prepare` that no call took.

    Parameters
    ----------
    doc : App.Document or str
    """
    name = doc if isinstance(doc, str) else getattr(doc, "Name", None)
    _prepared.pop(name, None)


def _take_prepared(doc, kind: str, options: dict):
    entry = _prepared.pop(doc.Name, None)
    if entry is None:
        return None
    k, key, run = entry
    run_doc = getattr(run, "doc", None)
    if k == kind and key == _key(clean_options(options)) and getattr(run_doc, "Name", None) == doc.Name:
        return run
    return None


def _store_options(grp, kind: str, options: dict) -> None:
    if "RunOptions" not in grp.PropertiesList:
        grp.addProperty("App::PropertyString", "RunOptions", "Fixturing",
                        "What produced this result (JSON), for reports")
        grp.setEditorMode("RunOptions", 2)
    grp.RunOptions = json.dumps({"kind": kind, "options": clean_options(options)}, sort_keys=True,
                                allow_nan=False)


def _write(doc, run, kind: str, options: dict, title: str):
    from .cad import results

    with transaction(doc, title):
        if kind == "fixture":
            forbid = list(options.get("forbid") or [])
            settings = docsettings.get(doc, create=bool(forbid))
            if settings is not None and list(settings.Forbidden) != forbid:
                settings.Forbidden = forbid
        grp = results.write_results(doc, run)
        _store_options(grp, kind, options)
    _last[doc.Name] = (grp.Name, run)
    return grp


def last_run(doc):
    """The run behind the document's current result (None after reopening)."""
    doc = _document(doc)
    entry = _last.get(doc.Name)
    if entry is None:
        return None
    name, run = entry
    if doc.getObject(name) is None:
        return None
    return run


def result_group(doc):
    """The document's result group (the newest one), or None."""
    from .cad import results

    groups = results.find_results(_document(doc))
    return groups[-1] if groups else None


# --------------------------------------------------------------------------- analyses


def analyze(doc, *, fixed: Sequence[str] = (), density: float | None = None,
            tolerance: float | None = None, backend: str | None = None,
            friction: float | None = None, fixel_friction: float | None = None,
            cone_edges: int | None = None):
    """Analyse stability and write the result (fall-down arrows) into ``doc``.

    Returns
    -------
    App.DocumentObject
        The result group.
    """
    doc = _document(doc)
    options = {"fixed": list(fixed), "density": density, "tolerance": tolerance, "backend": backend,
               "friction": friction, "fixel_friction": fixel_friction, "cone_edges": cone_edges}
    run = _take_prepared(doc, "analyze", options)
    if run is None:
        from . import api

        run = api.analyze_path(doc, **clean_options(options))
    return _write(doc, run, "analyze", options, T_ANALYZE)


def fixture(doc, *, mode: str | None = None, tolerance: float | None = None,
            tip_radius: float | None = None, clearance: float | None = None,
            forbid: Sequence[str] | None = None, approach: Sequence[str] = (), fewest: bool = False,
            fixed: Sequence[str] = (), density: float | None = None,
            disturbance: float | None = None, time_limit: float | None = None,
            backend: str | None = None, friction: float | None = None,
            fixel_friction: float | None = None, cone_edges: int | None = None):
    """Synthesise a fixture and write it (pins, arrows) into ``doc``.

    ``forbid`` None uses the document's stored forbidden faces; a list
    replaces them (stored with the result, in the same transaction).

    Returns
    -------
    App.DocumentObject
        The result group.
    """
    doc = _document(doc)
    if forbid is None:
        forbid = docsettings.forbidden(doc)
    options = {"mode": mode, "tolerance": tolerance, "tip_radius": tip_radius,
               "clearance": clearance, "forbid": list(forbid), "approach": list(approach),
               "fewest": bool(fewest), "fixed": list(fixed), "density": density,
               "disturbance": disturbance, "time_limit": time_limit, "backend": backend,
               "friction": friction, "fixel_friction": fixel_friction, "cone_edges": cone_edges}
    run = _take_prepared(doc, "fixture", options)
    if run is None:
        from . import api

        run = api.fixture_path(doc, **clean_options(options))
    return _write(doc, run, "fixture", options, T_FIXTURE)


def clear_results(doc) -> int:
    """Remove the workbench's results from ``doc``; returns the objects removed."""
    from .cad import results

    doc = _document(doc)
    if not results.find_results(doc):
        return 0
    with transaction(doc, T_CLEAR):
        count = results.clear_results(doc)
    _last.pop(doc.Name, None)
    return count


# --------------------------------------------------------------------------- part properties


def set_fixed(doc, names: Sequence[str], fixed: bool = True) -> list[str]:
    """Add or set the ``Fixed`` property of objects; returns their names."""
    doc = _document(doc)
    objs = _objects(doc, names)
    with transaction(doc, T_FIXED if fixed else T_MOVABLE):
        for obj in objs:
            if "Fixed" not in obj.PropertiesList:
                obj.addProperty("App::PropertyBool", "Fixed", "Fixturing",
                                "The part does not move (fixed to the ground)")
            elif obj.getTypeIdOfProperty("Fixed") != "App::PropertyBool":
                raise InputError(f"{_display(obj)} has a Fixed property that is not a true/false value")
            obj.Fixed = bool(fixed)
    return [o.Name for o in objs]


def _set_float(obj, name: str, value: float, doc_text: str, other: str) -> None:
    if name not in obj.PropertiesList:
        obj.addProperty("App::PropertyFloat", name, "Fixturing", doc_text)
    setattr(obj, name, float(value))
    # A Mass and a Density added by the workbench would contradict each
    # other; the one set last wins.
    if other in obj.PropertiesList and obj.getGroupOfProperty(other) == "Fixturing":
        try:
            obj.removeProperty(other)
        except Exception:  # noqa: BLE001 - a static property stays
            pass


def set_density(doc, names: Sequence[str], *, density: float | None = None,
                mass: float | None = None) -> list[str]:
    """Set ``Density`` (kg/m^3) or ``Mass`` (kg) float properties of objects."""
    doc = _document(doc)
    if (density is None) == (mass is None):
        raise InputError("give either a density or a mass")
    value = density if density is not None else mass
    what = "density" if density is not None else "mass"
    try:
        value = float(value)
    except (TypeError, ValueError):
        raise InputError(f"the {what} must be a number, got {value!r}") from None
    if not value > 0 or value == float("inf"):
        raise InputError(f"the {what} must be positive, got {value:g}")
    objs = _objects(doc, names)
    with transaction(doc, T_DENSITY if density is not None else T_MASS):
        for obj in objs:
            for prop in ("Density", "Mass"):
                if prop in obj.PropertiesList and obj.getTypeIdOfProperty(prop) not in (
                        "App::PropertyFloat", "App::PropertyQuantity", "App::PropertyMass",
                        "App::PropertyDensity", "App::PropertyFloatConstraint"):
                    raise InputError(f"{_display(obj)} has a {prop} property that is not a number "
                                     f"({obj.getTypeIdOfProperty(prop)})")
            if density is not None:
                _set_float(obj, "Density", value, "Density in kg/m^3", "Mass")
            else:
                _set_float(obj, "Mass", value, "Mass in kg", "Density")
    return [o.Name for o in objs]


def set_friction(doc, names: Sequence[str], friction: float) -> list[str]:
    """Set the ``Friction`` float property (coefficient of friction) of objects.

    The value is checked first (a number >= 0, finite); the objects get the
    property in the "Fixturing" group if they have none, all in one undo step.
    """
    from .core.friction import coefficient

    doc = _document(doc)
    value = coefficient(friction, "the coefficient of friction")
    objs = _objects(doc, names)
    with transaction(doc, T_FRICTION):
        for obj in objs:
            if "Friction" in obj.PropertiesList and obj.getTypeIdOfProperty("Friction") not in (
                    "App::PropertyFloat", "App::PropertyFloatConstraint", "App::PropertyQuantity"):
                raise InputError(f"{_display(obj)} has a Friction property that is not a number "
                                 f"({obj.getTypeIdOfProperty('Friction')})")
            if "Friction" not in obj.PropertiesList:
                obj.addProperty("App::PropertyFloat", "Friction", "Fixturing",
                                "Coefficient of friction of the part's contacts (the smaller of "
                                "two parts' values is used)")
            obj.Friction = value
    return [o.Name for o in objs]


# --------------------------------------------------------------------------- process loads


def add_load(doc, face: str, magnitude: float, direction: Sequence[float] | None = None, *,
             point: Sequence[float] | None = None, moment: Sequence[float] | None = None,
             label: str = ""):
    """Place a process load on a face (in the document's ``Loads`` group), one undo step.

    ``fixture --mode loads`` then holds gravity plus each load, and the
    quality metrics report the expected force for it.

    Parameters
    ----------
    face : str
        ``Object.FaceN`` (or ``Link.Path.FaceN``), as picked in the 3-D view.
    magnitude : float
        N.
    direction : (3,) floats, optional
        Default: into the face.
    point : (3,) floats, optional
        mm; default the face's centre.
    moment : (3,) floats, optional
        N mm about the point.
    label : str

    Returns
    -------
    App.DocumentObject
        The load object.
    """
    from .cad import loadobjects

    doc = _document(doc)
    # Check everything before the transaction opens: a bad input changes nothing.
    loadobjects.face_of(doc, face)
    with transaction(doc, T_LOAD):
        obj = loadobjects.add_load(doc, face, magnitude, direction, point=point,
                                   moment=moment or (0.0, 0.0, 0.0), label=label)
    return obj


def loads(doc) -> list:
    """The document's load objects."""
    from .cad import loadobjects

    return loadobjects.load_objects(_document(doc))


# --------------------------------------------------------------------------- forbidden faces


def forbidden_faces(doc) -> list[str]:
    """The document's forbidden faces (``Object.FaceN``)."""
    return docsettings.forbidden(_document(doc))


def set_forbidden(doc, entries: Sequence[str]) -> list[str]:
    """Replace the document's forbidden faces."""
    doc = _document(doc)
    entries = _unique(entries)
    current = docsettings.forbidden(doc)
    if entries == current:
        return current
    with transaction(doc, T_FORBID):
        docsettings.get(doc, create=True).Forbidden = entries
    return entries


def forbid_faces(doc, entries: Sequence[str]) -> list[str]:
    """Add faces to the document's forbidden faces; returns the new list."""
    doc = _document(doc)
    return set_forbidden(doc, docsettings.forbidden(doc) + list(entries))


def allow_faces(doc, entries: Sequence[str]) -> list[str]:
    """Remove faces from the document's forbidden faces; returns the new list."""
    doc = _document(doc)
    drop = {str(e) for e in entries}
    return set_forbidden(doc, [e for e in docsettings.forbidden(doc) if e not in drop])


def _unique(entries: Iterable[str]) -> list[str]:
    out: list[str] = []
    for e in entries:
        e = str(e).strip()
        if e and e not in out:
            out.append(e)
    return out


# --------------------------------------------------------------------------- reports


def export_report(doc, report, *, json_path=None):
    """Write the HTML report (and a JSON file next to it) of ``doc``'s result.

    The run behind the current result is used when it is still in memory;
    otherwise (for example after reopening the document) the analysis or
    synthesis stored with the result is run again; the document is not
    changed.  Without any result, a stability
    analysis is reported.

    Parameters
    ----------
    report : str or path
        The ``.html`` file.
    json_path : str or path, optional
        Defaults to the report's name with ``.json``; ``False`` for none.

    Returns
    -------
    list of Path
        The files written.
    """
    from . import api

    doc = _document(doc)
    report = os.fspath(report)
    if json_path is None:
        json_path = os.path.splitext(report)[0] + ".json"
    run = last_run(doc)
    if run is None:
        grp = result_group(doc)
        kind, options = "analyze", {}
        if grp is not None and getattr(grp, "RunOptions", ""):
            try:
                stored = json.loads(grp.RunOptions)
                kind, options = stored.get("kind", "analyze"), dict(stored.get("options", {}))
            except ValueError:
                pass
        if kind == "fixture":
            run = api.fixture_path(doc, **options)
        else:
            run = api.analyze_path(doc, **options)
    with tempfile.TemporaryDirectory() as tmp:
        view = _snapshot_3d_view(doc, os.path.join(tmp, "FreeCAD_3-D_view.png"))
        return api.write_outputs(run, json_path=json_path or None, report=report,
                                 extra_pictures=[view] if view else None)


def set_view_snapshot(func) -> None:
    """Let :func:`export_report` add a picture of the document's 3-D view.

    The GUI registers a function ``func(doc, path) -> str | None`` that
    saves the view as a PNG at ``path`` (and returns it, or None when it
    cannot); without one (``freecadcmd``) reports have no such picture.

    Parameters
    ----------
    func : callable or None
    """
    global _view_snapshot
    _view_snapshot = func


_view_snapshot = None


def _snapshot_3d_view(doc, path: str) -> str | None:
    """The document's 3-D view as a PNG when the GUI registered a snapshot."""
    if _view_snapshot is None:
        return None
    try:
        return _view_snapshot(doc, path)
    except Exception:  # noqa: BLE001 - the report is still written without it
        return None


__all__ = [
    "T_ANALYZE",
    "T_CLEAR",
    "T_DENSITY",
    "T_FIXED",
    "T_FIXTURE",
    "T_FORBID",
    "T_FRICTION",
    "T_MASS",
    "T_LOAD",
    "T_MOVABLE",
    "add_load",
    "allow_faces",
    "analyze",
    "clean_options",
    "clear_results",
    "export_report",
    "fixture",
    "forbid_faces",
    "forbidden_faces",
    "forget_prepared",
    "last_run",
    "loads",
    "prepare",
    "result_group",
    "set_density",
    "set_fixed",
    "set_forbidden",
    "set_friction",
    "set_view_snapshot",
    "transaction",
]
