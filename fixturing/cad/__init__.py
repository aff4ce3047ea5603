"""FreeCAD side of the Fixturing workbench (App only, never FreeCADGui).

Modules here read documents and STEP files into the FreeCAD-free data
classes of :mod:`fixturing.core.model` and write results back.  Use
:func:`import_freecad` before importing FreeCAD from a plain Python.
"""

from __future__ import annotations

import os
import sys
from types import ModuleType

from fixturing.core.errors import InputError

#: Directories that hold ``FreeCAD.so`` in common installations.
FREECAD_LIB_CANDIDATES: tuple[str, ...] = (
    "/usr/lib/freecad-python3/lib",
    "/usr/lib/freecad/lib",
    "/usr/local/lib/freecad/lib",
    "/usr/lib/freecad-daily-python3/lib",
    "/usr/lib/freecad-daily/lib",
    "/opt/freecad/lib",
    "/Applications/FreeCAD.app/Contents/Resources/lib",
)


def _candidate_dirs() -> list[str]:
    """Return the directories to try, the ``FREECAD_LIB`` variable first.

    Returns
    -------
    list of str
        Existing directories, without duplicates, in the order to try.
    """
    dirs: list[str] = []
    env = os.environ.get("FREECAD_LIB", "")
    for entry in env.split(os.pathsep) if env else []:
        if entry:
            dirs.append(entry)
    dirs.extend(FREECAD_LIB_CANDIDATES)
    seen: set[str] = set()
    result = []
    for d in dirs:
        if d not in seen and os.path.isdir(d):
            seen.add(d)
            result.append(d)
    return result


def _add_module_dirs(freecad: ModuleType) -> None:
    """Make FreeCAD's ``Mod`` folders and ``Ext`` known as FreeCAD's start-up does.

    When FreeCAD is imported from a plain Python, its start-up only scans
    ``<home>/Mod``; packaged installations keep the Python workbenches (for
    example ``PartDesign``, needed to create or load bodies) under the
    resource directory instead, and the user's add-ons under the user data
    folder.  FreeCAD 1.x restores a saved object's Python class (its
    proxy) only from modules inside ``FreeCAD.__ModDirs__``, which is then
    empty, and the Assembly workbench's ``JointObject`` imports from
    ``<resource>/Ext``, which 0.20 does not add.  This puts every ``Mod``
    folder and its sub-folders and ``Ext`` on ``sys.path`` and records the
    module folders in ``FreeCAD.__ModDirs__``.

    Parameters
    ----------
    freecad : module
        The imported ``FreeCAD`` module.
    """
    bases = []
    for getter in ("getHomePath", "getResourceDir", "getUserAppDataDir"):
        func = getattr(freecad, getter, None)
        if func is None:
            continue
        try:
            bases.append(func())
        except Exception:  # noqa: BLE001 - never fail the import on this
            continue
    mod_dirs: list[str] = []
    for base in bases:
        root = os.path.join(base, "Mod")
        if not os.path.isdir(root):
            continue
        entries = [root]
        entries.extend(
            os.path.join(root, d) for d in sorted(os.listdir(root)) if os.path.isdir(os.path.join(root, d))
        )
        for entry in entries:
            if entry not in sys.path:
                sys.path.append(entry)
        mod_dirs.extend(entries[1:])
    for base in bases:
        ext = os.path.join(base, "Ext")
        if os.path.isdir(ext) and ext not in sys.path:
            sys.path.append(ext)
    known = getattr(freecad, "__ModDirs__", None)
    if isinstance(known, list):
        for entry in mod_dirs:
            if entry not in known:
                known.append(entry)
    else:
        try:
            freecad.__ModDirs__ = mod_dirs
        except Exception:  # noqa: BLE001 - an old FreeCAD without the attribute
            pass


def import_freecad() -> ModuleType:
    """Import FreeCAD, extending ``sys.path`` with known locations if needed.

    Inside FreeCAD (GUI or ``freecadcmd``) the module is already importable.
    From a plain ``python3`` the directory holding ``FreeCAD.so`` is looked
    up in the ``FREECAD_LIB`` environment variable (``os.pathsep``-separated
    list) and then in the usual installation directories; FreeCAD's ``Mod``
    directories are then added too, so that Python workbenches such as
    PartDesign load as they do inside FreeCAD.

    Returns
    -------
    module
        The ``FreeCAD`` module.

    Raises
    ------
    InputError
        If FreeCAD cannot be imported from any of the candidate directories.
    """
    if "FreeCAD" in sys.modules and "Part" in sys.modules:
        return _import_freecad()
    from fixturing.interrupts import deferred

    with deferred():  # FreeCAD's start-up runs Python that must not see Ctrl-C
        freecad = _import_freecad()
        try:
            import Part  # noqa: F401 - its start-up runs Python too (materials on 1.0)
        except ImportError:
            pass
    return freecad


def _import_freecad() -> ModuleType:
    try:
        import FreeCAD  # type: ignore[import-not-found]
    except ImportError:
        pass
    else:
        # Also when FreeCAD came in through a .pth file or PYTHONPATH: its
        # Python workbenches (PartDesign ...) are needed to load documents.
        if not getattr(FreeCAD, "GuiUp", False):
            _add_module_dirs(FreeCAD)
        return FreeCAD
    tried = []
    for directory in _candidate_dirs():
        tried.append(directory)
        if directory not in sys.path:
            sys.path.append(directory)
        try:
            import FreeCAD  # type: ignore[import-not-found]
        except ImportError:
            continue
        _add_module_dirs(FreeCAD)
        return FreeCAD
    where = ", ".join(tried) if tried else "none of the usual directories exist"
    raise InputError(
        "FreeCAD could not be imported. Run this from FreeCAD's Python "
        "(freecadcmd) or set FREECAD_LIB to the directory that contains "
        f"FreeCAD.so (tried: {where})."
    )


__all__ = ["import_freecad", "FREECAD_LIB_CANDIDATES"]
