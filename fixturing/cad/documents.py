"""Opening and closing FreeCAD documents for reading and saving.

The one place that knows how to open a file as a hidden document across
FreeCAD versions, and how to close exactly the documents a step opened
(including those pulled in through external links).
"""

from __future__ import annotations

import inspect
import os
from typing import Any

from fixturing.core.errors import InputError
from fixturing.interrupts import deferred

from . import import_freecad

FreeCAD = import_freecad()


def open_documents() -> dict[str, Any]:
    """The open documents by name (a snapshot for :func:`close_opened_since`).

    Returns
    -------
    dict of str to App.Document
    """
    return dict(FreeCAD.listDocuments())


def find_open(path: str | os.PathLike) -> Any | None:
    """The open document saved at ``path``, if there is one.

    Parameters
    ----------
    path : str or path-like

    Returns
    -------
    App.Document or None
    """
    wanted = os.path.realpath(os.fspath(path))
    for doc in FreeCAD.listDocuments().values():
        if doc.FileName and os.path.realpath(doc.FileName) == wanted:
            return doc
    return None


def open_document(path: str | os.PathLike) -> Any:
    """Open a ``.FCStd`` file as a hidden document where FreeCAD can.

    Parameters
    ----------
    path : str or path-like

    Returns
    -------
    App.Document

    Raises
    ------
    InputError
        ``cannot open PATH: reason`` when FreeCAD refuses the file; any
        document opened on the way is closed again.
    """
    path = os.fspath(path)
    before = open_documents()
    try:
        with deferred():  # restoring proxies runs Python that must not see Ctrl-C
            try:
                return FreeCAD.openDocument(path, True)
            except TypeError:  # FreeCAD without hidden documents
                return FreeCAD.openDocument(path)
    except Exception as exc:  # noqa: BLE001 - FreeCAD raises plain exceptions
        close_opened_since(before)
        reason = " ".join(str(exc).split()) or type(exc).__name__
        raise InputError(f"cannot open {path}: {reason}") from exc


def new_document(name: str) -> Any:
    """A new document, hidden where FreeCAD supports it.

    Parameters
    ----------
    name : str

    Returns
    -------
    App.Document
    """
    try:
        hidden = "hidden" in str(inspect.signature(FreeCAD.newDocument))
    except (TypeError, ValueError):
        hidden = False
    return FreeCAD.newDocument(name, hidden=True) if hidden else FreeCAD.newDocument(name)


def close_opened_since(before: dict) -> None:
    """Close the documents opened since the snapshot ``before`` was taken.

    Parameters
    ----------
    before : dict
        As returned by :func:`open_documents`.
    """
    for name in list(FreeCAD.listDocuments()):
        if name not in before:
            try:
                FreeCAD.closeDocument(name)
            except Exception:  # noqa: BLE001 - closing one already gone
                pass


__all__ = ["close_opened_since", "find_open", "new_document", "open_document", "open_documents"]
