"""Fixtures for the FreeCAD (headless) tests of ``fixturing.cad``."""

from __future__ import annotations

import os
import sys
import uuid

import pytest

_ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
if _ROOT not in sys.path:
    sys.path.insert(0, _ROOT)

_TESTS = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
if _TESTS not in sys.path:
    sys.path.insert(0, _TESTS)

from clikit import HAVE_FREECAD, collect_or_skip  # noqa: E402,F401


def pytest_pycollect_makemodule(module_path, parent):
    """Without FreeCAD the test files cannot even be imported: each one is
    collected as a single skipped test instead, so that the run says so."""
    return collect_or_skip(module_path, parent)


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
