"""Helpers of the fault-injection tests: bad inputs and failing outputs, built with FreeCAD's Python.

Every case checks the exit code, that the message is one line, that no
traceback appears, and (by sha256) that the input and every linked file are
byte-identical afterwards.
"""

from __future__ import annotations

import contextlib
import os
import subprocess
import sys
import tempfile
import uuid
from pathlib import Path

import pytest

_TESTS = Path(__file__).resolve().parents[1]
if str(_TESTS) not in sys.path:
    sys.path.insert(0, str(_TESTS))

from clikit import (HAVE_FREECAD, ROOT, TIMEOUT, add_box, assert_one_line_failure, cli,  # noqa: E402,F401
                    digests, save_doc, sha256)


def no_staging_left(folder) -> bool:
    return not [p for p in Path(folder).iterdir() if ".fixturing-" in p.name]


def block_on_floor(doc):
    """A block resting on a fixed floor: neutral (it can slide), needs no fixture in gravity mode."""
    add_box(doc, "Floor", (100, 100, 10), (-50, -50, -10), True)
    add_box(doc, "Block", (20, 20, 20), (0, 0, 0))


def overhang(doc):
    """A box overhanging the edge of another on a fixed floor: unstable."""
    add_box(doc, "Floor", (200, 200, 10), (-50, -50, -10), True)
    add_box(doc, "Base", (40, 40, 30), (0, 0, 0))
    add_box(doc, "Over", (40, 20, 20), (30, 10, 30))


def linked_assembly(folder: Path, *, missing_part: bool = False) -> tuple[Path, Path]:
    """``asm.FCStd`` with a fixed floor, a block and an ``App::Link`` to a box in
    ``parts/part.FCStd`` resting on the block.  Returns (assembly, part file)."""
    import FreeCAD

    part_path = folder / "parts" / "part.FCStd"
    asm_path = folder / "asm.FCStd"
    part_path.parent.mkdir(parents=True, exist_ok=True)
    pdoc = FreeCAD.newDocument("P" + uuid.uuid4().hex[:10])
    adoc = FreeCAD.newDocument("A" + uuid.uuid4().hex[:10])
    try:
        box = add_box(pdoc, "Box", (10, 10, 10), (0, 0, 0))
        pdoc.recompute()
        pdoc.saveAs(str(part_path))
        adoc.saveAs(str(asm_path))
        add_box(adoc, "Floor", (100, 100, 10), (-50, -50, -10), True)
        add_box(adoc, "Block", (20, 20, 20), (0, 0, 0))
        link = adoc.addObject("App::Link", "PartLink")
        link.LinkedObject = box
        link.Placement = FreeCAD.Placement(FreeCAD.Vector(5, 5, 20), FreeCAD.Rotation())
        adoc.recompute()
        adoc.save()
    finally:
        FreeCAD.closeDocument(adoc.Name)
        FreeCAD.closeDocument(pdoc.Name)
    if missing_part:
        part_path.unlink()
    return asm_path, part_path


@contextlib.contextmanager
def tmpfs(size_kb: int):
    """A small tmpfs mounted for the block; always unmounted."""
    if os.geteuid() != 0:
        pytest.skip("mounting a tmpfs needs root")
    mnt = Path(tempfile.mkdtemp(prefix="fixturing-tmpfs-"))
    proc = subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size_kb}k", "tmpfs", str(mnt)],
                          capture_output=True, text=True)
    if proc.returncode != 0:
        mnt.rmdir()
        pytest.skip(f"cannot mount a tmpfs: {proc.stderr.strip()}")
    try:
        yield mnt
    finally:
        subprocess.run(["umount", "-l", str(mnt)], capture_output=True)
        with contextlib.suppress(OSError):
            mnt.rmdir()


def remount_read_only(mnt: Path) -> None:
    subprocess.run(["mount", "-o", "remount,ro", str(mnt)], check=True, capture_output=True)


def fill(folder: Path) -> None:
    """Fill the file system of ``folder`` until no byte is left."""
    fd = os.open(folder / "filler", os.O_WRONLY | os.O_CREAT)
    try:
        for chunk in (1 << 16, 4096, 1):
            while True:
                try:
                    if os.write(fd, b"\0" * chunk) < chunk:
                        break
                except OSError:
                    break
    finally:
        os.close(fd)
