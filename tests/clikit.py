"""Helpers shared by the tests that run the command line on saved documents.

``tests/cad`` and ``tests/faults`` both import this module (their conftest
files put this folder on ``sys.path``): running ``python -m fixturing``,
hashing files, building boxes and saving small documents with FreeCAD's
Python, and checking a clean one-line failure.
"""

from __future__ import annotations

import hashlib
import os
import subprocess
import sys
import uuid
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

from fixturing.core.errors import InputError  # noqa: E402

try:
    from fixturing.cad import import_freecad  # noqa: E402

    import_freecad()
    HAVE_FREECAD = True
except InputError:
    HAVE_FREECAD = False

#: Seconds a single CLI run may take before the test fails.
TIMEOUT = 600


class SkippedFile(pytest.File):
    """A test file that needs FreeCAD, shown as one skipped test."""

    def collect(self):
        yield _SkippedItem.from_parent(self, name="needs_freecad")


class _SkippedItem(pytest.Item):
    def runtest(self):
        pytest.skip(f"FreeCAD is not importable: {self.parent.path.name} needs it (set FREECAD_LIB)")

    def reportinfo(self):
        return self.path, 0, f"{self.parent.path.name} (needs FreeCAD)"


def collect_or_skip(module_path, parent, core_only=()):
    """For ``pytest_pycollect_makemodule``: without FreeCAD a test file (not
    named in ``core_only``) cannot even be imported, so it is collected as
    one visible skipped test; with FreeCAD, None (collect as usual)."""
    if not HAVE_FREECAD and module_path.name not in core_only:
        return SkippedFile.from_parent(parent, path=module_path)
    return None


def cli(*args, env=None, timeout=TIMEOUT, **kw) -> subprocess.CompletedProcess:
    """Run ``python -m fixturing ARGS`` from the repository root.

    ``env`` adds to (does not replace) the current environment.
    """
    full = dict(os.environ)
    full.update(env or {})
    return subprocess.run([sys.executable, "-m", "fixturing", *map(str, args)], cwd=ROOT,
                          capture_output=True, text=True, timeout=timeout, env=full, **kw)


def sha256(path) -> str:
    """sha256 of a file's bytes."""
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def digests(*paths) -> dict:
    """sha256 of every file given (folders: every file below them)."""
    out = {}
    for p in paths:
        p = Path(p)
        files = sorted(q for q in p.rglob("*") if q.is_file()) if p.is_dir() else [p]
        for q in files:
            out[str(q)] = sha256(q)
    return out


def traceback_free(proc) -> bool:
    """True when neither stdout nor stderr of ``proc`` shows a Python traceback."""
    return not any("Traceback (most recent call last)" in s for s in (proc.stdout, proc.stderr))


def assert_one_line_failure(proc, code=2, *words, prefix=""):
    """Exit ``code``, exactly one line on stderr containing ``words``, no traceback.

    Returns the line.  ``prefix`` (e.g. ``"error: "``) must start it.
    """
    assert proc.returncode == code, (proc.returncode, proc.stderr, proc.stdout[-2000:])
    assert "Traceback" not in proc.stderr and "Traceback" not in proc.stdout, proc.stderr
    lines = [ln for ln in proc.stderr.strip().splitlines() if ln.strip()]
    assert len(lines) == 1, proc.stderr
    assert lines[0].startswith(prefix), lines[0]
    for word in words:
        assert word in lines[0], lines[0]
    assert "sErrMsg" not in lines[0] and "unexpected" not in lines[0], lines[0]
    return lines[0]


def add_box(doc, name, size, pos, fixed=False):
    """A ``Part::Box`` of ``size`` at ``pos``, with a true ``Fixed`` property when ``fixed``."""
    import FreeCAD

    obj = doc.addObject("Part::Box", name)
    obj.Length, obj.Width, obj.Height = size
    obj.Placement = FreeCAD.Placement(FreeCAD.Vector(*pos), FreeCAD.Rotation())
    if fixed:
        obj.addProperty("App::PropertyBool", "Fixed", "Fixturing", "Part does not move")
        obj.Fixed = True
    return obj


def save_doc(path: Path, build) -> Path:
    """A new document built by ``build(doc)``, recomputed, saved at ``path`` and closed."""
    import FreeCAD

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    doc = FreeCAD.newDocument("F" + uuid.uuid4().hex[:10])
    try:
        build(doc)
        doc.recompute()
        doc.saveAs(str(path))
    finally:
        FreeCAD.closeDocument(doc.Name)
    return path
