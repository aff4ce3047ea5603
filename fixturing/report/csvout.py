"""Fixels and contact points as CSV tables (one row per point).

Numbers are written with full precision (Python's shortest round-trip
representation), so sums read back from the file match the results.
"""

from __future__ import annotations

import csv
from pathlib import Path

from ..core.model import Assembly
from ..core.pipeline import AnalysisResult

FIXEL_COLUMNS = ("index", "part", "label", "face", "x_mm", "y_mm", "z_mm",
                 "nx", "ny", "nz", "force_N", "region")
#: Added after FIXEL_COLUMNS when the fixture has line or plane elements:
#: the element (``E1``...; empty for a point fixel) and its kind and form.
ELEMENT_COLUMNS = ("element", "kind")
CONTACT_COLUMNS = ("contact", "part_a", "part_b", "kind", "face_a", "face_b", "point",
                   "x", "y", "z", "nx", "ny", "nz", "force_N")


def _f(x) -> float:
    """A float, with negative zero written as 0.0."""
    return float(x) + 0.0


def _open(path: str | Path):
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    return path, path.open("w", newline="", encoding="utf-8")


def write_fixels_csv(path: str | Path, syn, assembly: Assembly) -> Path:
    """Write one row per fixel.

    Parameters
    ----------
    path : str or Path
        Output file; parent folders are created.
    syn : SynthesisResult
    assembly : Assembly
        The assembly the fixels belong to (for part names and labels).

    Returns
    -------
    Path
        ``path``.

    Notes
    -----
    Columns: ``index`` (1-based, as in the HTML report and the pictures),
    ``part`` (name), ``label``, ``face``, ``x_mm, y_mm, z_mm`` (contact
    point), ``nx, ny, nz`` (unit force direction, into the part),
    ``force_N`` (gravity load case) and ``region`` (candidate region index,
    -1 for a point sampled on a curved face).  With line or plane elements
    (``fixture --elements``) each element's contact points follow, one row
    each with its point force, and the columns ``element`` and ``kind``
    are added.
    """
    elements = list(getattr(syn, "elements", None) or [])
    path, fh = _open(path)
    with fh:
        w = csv.writer(fh)
        w.writerow(FIXEL_COLUMNS + (ELEMENT_COLUMNS if elements else ()))
        for k, f in enumerate(syn.fixels, start=1):
            part = assembly.parts[f.part]
            w.writerow([k, part.name, part.label, f.face, *map(_f, f.point), *map(_f, f.normal),
                        _f(f.force), int(f.region)] + (["", "point"] if elements else []))
        k = len(syn.fixels)
        for m, e in enumerate(elements, start=1):
            # Line and plane elements: one row per contact point, its force in the gravity case.
            part = assembly.parts[e.part]
            for p, n, fp in zip(e.points, e.normals, e.point_forces):
                k += 1
                w.writerow([k, part.name, part.label, e.face, *map(_f, p), *map(_f, n), _f(fp),
                            int(e.region), f"E{m}", f"{e.kind} ({e.form})"])
    return path


def write_contacts_csv(path: str | Path, res: AnalysisResult) -> Path:
    """Write one row per contact point of an analysis.

    Parameters
    ----------
    path : str or Path
        Output file; parent folders are created.
    res : AnalysisResult

    Returns
    -------
    Path
        ``path``.

    Notes
    -----
    Columns: ``contact`` (1-based contact index), ``part_a``, ``part_b``
    (part names; ``fixture`` for fixels), ``kind``, ``face_a``, ``face_b``,
    ``point`` (1-based index of the point in its contact), ``x, y, z`` (mm),
    ``nx, ny, nz`` (contact normal, pointing into part a) and ``force_N``
    (empty when the assembly has no equilibrium, i.e. is unstable).
    """
    parts = res.assembly.parts
    have = res.stability.forces is not None
    forces = res.contact_forces()
    path, fh = _open(path)
    with fh:
        w = csv.writer(fh)
        w.writerow(CONTACT_COLUMNS)
        for ci, (c, f) in enumerate(zip(res.contacts, forces), start=1):
            b = parts[c.b].name if c.b >= 0 else "fixture"
            for pi, (p, fp) in enumerate(zip(c.points, f), start=1):
                w.writerow([ci, parts[c.a].name, b, c.kind, c.face_a, c.face_b, pi,
                            *map(_f, p), *map(_f, c.normal), _f(fp) if have else ""])
    return path


__all__ = ["write_fixels_csv", "write_contacts_csv", "FIXEL_COLUMNS", "CONTACT_COLUMNS"]
