"""Fixtures of the fault-injection tests (helpers are in ``faultkit``)."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))

from faultkit import block_on_floor, linked_assembly, overhang, save_doc  # noqa: E402  (puts tests/ on the path)
from clikit import collect_or_skip  # noqa: E402

#: Files that run without FreeCAD (core only).
CORE_ONLY = {"test_memory.py"}


def pytest_pycollect_makemodule(module_path, parent):
    """Without FreeCAD every file but the core-only ones is one visible skip."""
    return collect_or_skip(module_path, parent, CORE_ONLY)


@pytest.fixture
def block_file(tmp_path):
    return save_doc(tmp_path / "block.FCStd", block_on_floor)


@pytest.fixture
def unstable_file(tmp_path):
    return save_doc(tmp_path / "overhang.FCStd", overhang)


@pytest.fixture
def linked_files(tmp_path):
    return linked_assembly(tmp_path / "src")
