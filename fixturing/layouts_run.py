"""``python -m fixturing layouts``: topologically different fixture layouts of one part.

The part's open faces (convex candidate regions, as for synthesis) give
contact pairs with point and plane elements; its contacts with fixed parts
are always present.  :func:`fixturing.core.layouts.search_layouts` finds the
layouts that pass the necessary condition; each is then placed (one
position per point fixel) and ranked by epsilon L1.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Sequence

import numpy as np

from .core.errors import InputError
from .core.layouts import (LayoutSearch, RankedLayout, _pair_columns, realise, search_layouts,
                           spatial_contact_pairs, spatial_pairs)
from .core.margins import part_point_contacts
from .core.regions import RegionSettings, build_candidates


@dataclass
class LayoutsRun:
    """The search, the ranked layouts and what they were built from."""

    part: str
    pair_names: list[str]
    search: LayoutSearch
    ranked: list[RankedLayout]
    length: float
    #: Force direction (into the part) of each contact pair, for drawing pins.
    normals: list = field(default_factory=list)


def layouts_path(source, *, part: str, max_elements: int = 7, top: int = 10,
                 elements: Sequence[str] = ("point",), friction: float = 0.0,
                 fixed: Sequence[str] = (), forbid: Sequence[str] = (), density=None, gravity=None,
                 tolerance=None, backend=None) -> LayoutsRun:
    """Enumerate and rank layouts for one part of a document or STEP file."""
    from . import api

    if max_elements < 1:
        raise InputError(f"--max-elements must be at least 1, got {max_elements}")
    if top < 1:
        raise InputError(f"--top must be at least 1, got {top}")
    bad = [e for e in elements if e not in ("point", "plane")]
    if bad:
        raise InputError(f"--elements: unknown element {bad[0]!r} (use point, plane)")
    run = api.analyze_path(source, fixed=fixed, density=density, gravity=gravity,
                           tolerance=tolerance, backend=backend)
    res = run.analysis
    asm = res.assembly
    p = asm.index(part)
    if asm.parts[p].fixed:
        raise InputError(f"--part {asm.parts[p].display} is fixed: it needs no fixture")
    between = [c for c in res.contacts if c.b >= 0]
    cand = build_candidates(asm, between, res.tolerances.gap, RegionSettings(forbid=list(forbid)))
    regions = [r for r in cand.regions if r.part == p]
    if not regions:
        raise InputError(f"{asm.parts[p].display}: no open face for fixture elements")
    sp = spatial_pairs(regions, tuple(elements))
    com, L = asm.parts[p].com, max(asm.parts[p].size / 2, 1e-9)
    cps = spatial_contact_pairs(sp, com, L, friction)
    base_pc = part_point_contacts(asm, between, p, friction)
    base = np.hstack([_pair_columns(np.array([c.point]), c.normal, c.mu, com, L, 8) for c in base_pc]) \
        if base_pc else np.zeros((6, 0))
    # the fixed contacts are always there: add them to every pair's set is
    # wrong (they would count as a pair); give the search a root instead.
    search = search_layouts(_with_root(cps, base), max_elements=max_elements, backend=backend)
    ranked = [realise(lay, sp, base, com, L, friction) for lay in search.layouts]
    ranked.sort(key=lambda r: (-r.epsilon, len(r.pairs)))
    return LayoutsRun(asm.parts[p].label, [c.name for c in cps], search, ranked[:top], L,
                      normals=[tuple(float(c) for c in q.normal) for q in sp])


def _with_root(cps, base):
    """Pairs whose span includes the part's fixed contacts (same for all: a root set)."""
    from .core.layouts import ContactPair

    if base.shape[1] == 0:
        return cps
    return [ContactPair(c.name, [np.hstack([base] + c.samples)]) for c in cps]


def layouts_dict(lr: LayoutsRun) -> dict:
    """The JSON dictionary of a layouts run."""
    s = lr.search
    return {
        "schema": "fixturing.layouts", "part": lr.part, "contact_pairs": lr.pair_names,
        "nodes_checked": s.checked, "tree_nodes": s.tree_size, "supersets_skipped": s.skipped_supersets,
        "candidates": len(s.layouts), "search_seconds": s.seconds,
        "characteristic_length_mm": lr.length,
        "layouts": [{"pairs": r.names, "closure": r.closed, "epsilon_l1": r.epsilon,
                     "points_mm": [[list(map(float, q)) for q in pts] for pts in r.points]}
                    for r in lr.ranked],
    }
