"""Fixtures for the FreeCAD (headless) tests of ``fixturing.cad``."""

from __future__ import annotations

import os
import sys
import uuid

import pytest

_ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
if _ROOT not in sys.path:
    sys.path.insert(0, _ROOT)

from fixturing.core.errors import InputError  # noqa: E402

try:
    from fixturing.cad import import_freecad  # noqa: E402

    import_freecad()
    HAVE_FREECAD = True
except InputError:
    HAVE_FREECAD = False

if not HAVE_FREECAD:
    # Without FreeCAD these tests cannot even be imported; skip them all.
    collect_ignore_glob = ["test_*.py"]


@pytest.fixture
def doc():
    """A fresh, empty FreeCAD document, closed after the test."""
    import FreeCAD

    name = "T" + uuid.uuid4().hex[:10]
    document = FreeCAD.newDocument(name)
    yield document
    if name in FreeCAD.listDocuments():
        FreeCAD.closeDocument(name)


@pytest.fixture
def no_new_documents():
    """Fail if a test leaves documents open that it did not have before."""
    import FreeCAD

    before = set(FreeCAD.listDocuments())
    yield
    after = set(FreeCAD.listDocuments())
    leaked = after - before
    for name in leaked:
        FreeCAD.closeDocument(name)
    assert not leaked, f"documents left open: {sorted(leaked)}"
